import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from aeset.engine.aircraft import AIRCRAFT_DIR
from aeset.engine.section import check_invariants

ROOT = Path(__file__).resolve().parents[1]


def assert_section_sound(sec, residual_tol=1e-9):
    """The invariant checker, run on every section a test computes."""
    lower = np.array(sec.attrs["region_lower"])
    upper = np.array(sec.attrs["region_upper"])
    problems = check_invariants(sec, residual_tol=residual_tol, lower=lower, upper=upper)
    assert problems == [], problems


@pytest.fixture
def aircraft_copy(tmp_path):
    """A writable copy of a bundled aircraft folder: (folder, its parsed json, save function)."""

    def make(name="f16-sl", new_name=None):
        dst_root = tmp_path / "aircraft"
        dst = dst_root / (new_name or name)
        shutil.copytree(AIRCRAFT_DIR / name, dst)
        doc = json.loads((dst / "aircraft.json").read_text())

        def save(d=None, text=None):
            (dst / "aircraft.json").write_text(text if text is not None else json.dumps(d if d is not None else doc))

        return dst, doc, save

    return make


@pytest.fixture(scope="session")
def ab_section_30x24():
    """A small reduced f16-sl section (alpha -10..45 deg x beta -20..20 deg, Omega_V = 0), shared by
    the figure and scene tests."""
    from aeset.engine.compute import AxisSpec, SectionSpec, compute
    from aeset.engine.units import DEG

    return compute(SectionSpec("f16-sl", "reduced", ("alpha", "beta", "omega_v"),
                               (AxisSpec("alpha", -10 * DEG, 45 * DEG, 30), AxisSpec("beta", -20 * DEG, 20 * DEG, 24)),
                               fixed=(("omega_v", 0.0),)))
