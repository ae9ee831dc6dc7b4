"""A bundled preset with a configuration parameter: jsbsim-c172p-vg-flaps20 (the c172p's V x gamma
envelope with flaps at 20 deg).  Its equilibria are those of the flapped aircraft, not of the
clean one: at its trims the flapped build-up balances (residual ~0) while the clean build-up
misses by the flaps' lift, and the envelope's low-speed (stall) edge lies at a lower speed than
the clean preset's, as flaps give (more lift at the same alpha, the same CL_max reached slower)."""
import numpy as np
import pytest

pytest.importorskip("jsbsim")

from aeset.engine.aircraft import DATA_DIR  # noqa: E402
from aeset.engine.compute import resolve_aircraft  # noqa: E402
from aeset.engine.equations import Dynamics  # noqa: E402
from aeset.engine.point import section_problem  # noqa: E402
from aeset.engine.presets import PRESETS  # noqa: E402
from aeset.engine.section import Section  # noqa: E402
from aeset.engine.units import DEG  # noqa: E402

NAME = "jsbsim-c172p-vg-flaps20"
FLAPS = Section.load(DATA_DIR / "sections" / f"{NAME}.h5")
CLEAN = Section.load(DATA_DIR / "sections" / "jsbsim-c172p-vg.h5")


def test_the_preset_and_its_section_carry_the_configuration():
    assert dict(PRESETS[NAME].spec.fixed)["flaps"] == pytest.approx(20 * DEG)
    assert FLAPS.attrs["spec"]["fixed"]["flaps"] == pytest.approx(20 * DEG)
    assert FLAPS.attainable.sum() > 100


def test_the_sections_trims_balance_the_flapped_forces_not_the_clean_ones():
    idx = np.argwhere(FLAPS.attainable)
    pick = idx[np.linspace(0, len(idx) - 1, 12).astype(int)]
    clean = resolve_aircraft(PRESETS["jsbsim-c172p-vg"].spec)
    worst_flapped, least_clean = 0.0, np.inf
    for i in map(tuple, pick):
        prob = section_problem(FLAPS, i)          # the section's aircraft, with its flaps
        x, u = FLAPS["x"][i][None], FLAPS["u"][i][None]
        worst_flapped = max(worst_flapped, float(np.max(np.abs(prob.dyn.f(x, u)))))
        assert prob.aircraft is not clean

        f_clean = Dynamics(clean, prob.condition, prob.system).f(x, u)
        # the clean wing misses the flaps' lift: alphadot = (Z_flapped - Z_clean) / (m V) away from 0
        least_clean = min(least_clean, abs(float(f_clean[0, 3])))
    assert worst_flapped <= 1e-8
    assert least_clean > 1e-3   # rad/s: tens of percent of the weight


def test_flaps_lower_the_envelopes_low_speed_edge():
    def slowest(sec):
        V = sec.axes[0].values
        return float(V[np.flatnonzero(sec.attainable.any(axis=1))[0]])
    assert slowest(FLAPS) < slowest(CLEAN) - 1.0   # m/s
