"""The bundled atlas preset (F-16 alpha x beta over Mach 0.2-0.6 x altitude 0-10 km): it is of its
preset, sound, xarray opens it, and its tasks equal a fresh computation."""
import numpy as np
import pytest
import xarray as xr

from aeset.engine.aircraft import DATA_DIR
from aeset.engine.atlas import Atlas, validate_atlas
from aeset.engine.compute import compute
from aeset.engine.presets import ATLAS_PRESETS
from aeset.engine.section_checks import verify_file

from conftest import assert_section_sound

PATH = DATA_DIR / "atlases" / "f16-envelope.h5"


def test_bundled_atlas_is_of_its_preset_and_sound():
    preset = ATLAS_PRESETS["f16-envelope"]
    validate_atlas(preset.atlas)
    assert verify_file(PATH, max_bytes=None) is True  # sealed: its SHA-256 in the user block holds
    at = Atlas(PATH)
    assert at.attrs["format"] == "aeset-atlas/2"
    assert at.spec == preset.atlas  # the file is of this preset, not an older one
    assert at.sweep_names == ("mach", "altitude") and at.shape == (5, 3)
    assert at.sweep_values["mach"][0] == 0.2 and at.sweep_values["mach"][-1] == 0.6
    assert at.sweep_values["altitude"] == [0.0, 5000.0, 10000.0]
    for idx in np.ndindex(at.shape):
        sec = at.section(idx)
        assert_section_sound(sec)
        assert sec.attainable.any()
        assert sec.attrs["condition"]["mach"] == at.sweep_values["mach"][idx[0]]
        assert sec.attrs["condition"]["altitude"] == at.sweep_values["altitude"][idx[1]]
    with xr.open_dataset(PATH, engine="h5netcdf") as ds:
        assert ds["status"].dims == ("mach", "altitude", "alpha", "beta")
        assert np.array_equal(ds["status"].values, at.read("status"))


@pytest.mark.parametrize("idx", [(0, 0), (2, 1), (4, 2)])
def test_bundled_atlas_matches_fresh_computation(idx):
    at = Atlas(PATH)
    old = at.section(idx)
    fresh = compute(at.spec.task_spec(idx))
    assert np.array_equal(old["status"], fresh["status"]) and np.array_equal(old["stability"], fresh["stability"])
    att = old.attainable
    # deterministic algorithm, same data: equal to rounding (Newton converged to 1e-10 of ranges)
    assert np.allclose(old["x"][att], fresh["x"][att], atol=1e-8)
    assert np.allclose(old["u"][att], fresh["u"][att], atol=1e-8)
