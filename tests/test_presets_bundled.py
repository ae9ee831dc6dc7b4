"""Every paper preset validates; its bundled section is sound and matches a fresh computation."""
import numpy as np
import pytest

from aeset.engine.aircraft import DATA_DIR
from aeset.engine.compute import compute, resolve_aircraft, validate_spec
from aeset.engine.lines import compute_line
from aeset.engine.presets import PRESETS
from aeset.engine.section import Section
from aeset.engine.section_checks import verify_file

from conftest import assert_section_sound

BUNDLED = DATA_DIR / "sections"


@pytest.mark.parametrize("name", list(PRESETS))
def test_preset_validates_and_bundled_file_sound(name):
    p = PRESETS[name]
    validate_spec(p.spec, resolve_aircraft(p.spec))
    sec = Section.load(BUNDLED / f"{name}.h5")
    assert_section_sound(sec)
    assert sec.attrs["spec"] == p.spec.to_dict()  # the file is of this preset, not an older one
    assert sec.attainable.any()


@pytest.mark.parametrize("name", list(PRESETS))
def test_bundled_file_carries_its_checksum(name):
    """Written by the sealing writer (scripts/make_bundled_sections.py): the SHA-256 in its user
    block matches, so a damaged shipped file is refused before libhdf5 reads it."""
    assert verify_file(BUNDLED / f"{name}.h5") is True


def test_bundled_sections_total_size():
    total = sum(f.stat().st_size for f in BUNDLED.glob("*.h5"))
    assert total < 30e6  # the budget for shipped sections


@pytest.mark.parametrize("name", list(PRESETS))
def test_bundled_matches_fresh_computation(name):
    p = PRESETS[name]
    fresh = compute_line(p.spec) if p.kind == "line" else compute(p.spec)
    old = Section.load(BUNDLED / f"{name}.h5")
    rng = np.random.default_rng(0)
    flat = rng.choice(old["status"].size, size=min(200, old["status"].size), replace=False)
    idx = np.unravel_index(flat, old.shape)
    assert np.array_equal(old["status"][idx], fresh["status"][idx])
    assert np.array_equal(old["stability"][idx], fresh["stability"][idx])
    att = old.attainable[idx]
    # deterministic algorithm, same data: equal to rounding (Newton converged to 1e-10 of ranges)
    assert np.allclose(old["x"][idx][att], fresh["x"][idx][att], atol=1e-8)
    assert np.allclose(old["u"][idx][att], fresh["u"][idx][att], atol=1e-8)
    assert [e["type"] for e in old.events] == [e["type"] for e in fresh.events]
