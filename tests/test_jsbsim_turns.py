"""aeset's full-system turn trim against JSBSim's own (do_trim(5), jsbsim==1.3.3).

JSBSim's tTurn holds the bank and flies a level turn at psidot = g tan(phi) / u
(JSBSim-Team/jsbsim, src/initialization/FGTrim.cpp, updateRates); aeset trims the full system at
the same V, gamma = 0, turn rate and bank with beta and every control free, at the equator
heading north with JSBSim's effective gravity (engine/jsbsim/crosscheck.py).
"""
from __future__ import annotations

import pytest

jsbsim = pytest.importorskip("jsbsim")

from aeset.engine.aircraft import load_aircraft  # noqa: E402
from aeset.engine.jsbsim.crosscheck import compare_turn_trim  # noqa: E402
from aeset.engine.units import DEG  # noqa: E402

KNOT = 0.514444


def test_f16_turn_trims_agree_with_jsbsims_turn_trim():
    """Aims (the issue's, for level trims): alpha 0.02 deg, surfaces 0.05 deg, thrust 0.5 %;
    measured 2e-4 deg alpha and beta, 1.3e-3 deg rudder, 6e-3 % thrust (docs/jsbsim.md)."""
    ac = load_aircraft("jsbsim:f16")
    compared = 0
    for h, kt, phi in ((3000.0, 400.0, 30.0), (3000.0, 500.0, 60.0), (7500.0, 500.0, 45.0), (7500.0, 300.0, 15.0)):
        c = compare_turn_trim(ac, h, kt * KNOT, phi * DEG)
        assert c["jsbsim"] is not None, (h, kt, phi)   # JSBSim trims these (it fails at 250-300 kt above 15 deg)
        assert c["status"] == "attainable"
        assert abs(c["jsbsim"]["phi"] - phi * DEG) < 1e-9 and c["jsbsim"]["turn_rate"] > 0.01
        assert abs(c["d_alpha"]) < 0.02 * DEG and abs(c["d_beta"]) < 0.02 * DEG, c
        for k in ("d_elevator", "d_aileron", "d_rudder"):
            assert abs(c[k]) < 0.05 * DEG, (k, c[k] / DEG)
        assert abs(c["d_thrust"]) < 0.005
        compared += 1
    assert compared == 4
