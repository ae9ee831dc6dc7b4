"""Rockets and gliders of the jsbsim package (jsbsim==1.3.3) against JSBSim's own dynamics.

JSBSim's trim cannot trim them (a glider has no throttle for udot; a rocket's propellant flow
is frozen while trimming), so aeset's equilibria are handed to JSBSim and its accelerations
read (engine/jsbsim/crosscheck.py).  Their forces and moments at 500 random states are in
tests/test_jsbsim.py with every other supported model.
"""
from __future__ import annotations

import numpy as np
import pytest

jsbsim = pytest.importorskip("jsbsim")

from aeset.engine.aircraft import load_aircraft  # noqa: E402
from aeset.engine.atmosphere import FlightCondition  # noqa: E402
from aeset.engine.jsbsim.oracle import Oracle  # noqa: E402
from aeset.engine.jsbsim.xml import JSBSimError  # noqa: E402
from aeset.engine.units import DEG, FT  # noqa: E402


def _jsbsim_thrust(ac, h_ft, throttle, engines=1):
    """JSBSim's total thrust (lbf) at altitude and throttle, after three 1e-6 s steps."""
    orc = Oracle(ac.model.m.path, engines, stepped=True)
    one = np.ones(1)
    out, _ = orc.evaluate(h_ft, one * 0.05, one * 0.0, one * 1500.0, one * 0, one * 0, one * 0, {}, throttle=throttle)
    return float(np.linalg.norm(out[0, 6:9]))


def test_liquid_rocket_thrust_is_isp_times_flow_less_nozzle_pressure_and_flames_out_below_min_throttle():
    """x24b's XLR-99 (isp 260 s, 91.5 + 105.2 lb/s, exit area 8.04 ft^2, minthrottle 0.4,
    JSBSim-Team/jsbsim engine/XLR99.xml, xlr99_nozzle.xml): aeset's throttle range is where it
    burns, and JSBSim gives no thrust below it."""
    ac = load_aircraft("jsbsim:x24b")
    assert ac.control_min[3] == pytest.approx(0.4) and ac.control_max[3] == pytest.approx(1.0)
    m = ac.model.m
    fc = FlightCondition.from_mach(9000.0, 0.8, "jsbsim")
    env, _ = ac.model.env_for(np.ones(1) * 0.05, np.zeros(1), np.zeros(1), np.zeros(1), np.zeros(1),
                              np.ones(1) * fc.V, {"elevator": 0, "aileron": 0, "rudder": 0, "throttle": 0.7}, fc, 0.0)
    p_psf = float(env.get("atmosphere/P-psf"))
    mine = float(np.ravel(m.engines[0].engine.thrust_lb(env, np.ones(1) * 0.7))[0])
    assert mine == pytest.approx(260.0 * (91.5 + 105.2) * 0.7 - p_psf * 8.04, rel=1e-12)
    assert _jsbsim_thrust(ac, 9000.0 / FT, 0.7) == pytest.approx(mine, rel=1e-6)
    assert _jsbsim_thrust(ac, 9000.0 / FT, 0.3) == 0.0


def test_starved_rocket_makes_the_aircraft_unpowered():
    """The X-15 file ships with its oxidizer tanks empty: JSBSim's XLR-99 is starved (no thrust
    at full throttle), and aeset treats the aircraft as unpowered."""
    ac = load_aircraft("jsbsim:X15")
    assert not ac.model.m.engines and ac.model.m.starved and "starved" in ac.caveat
    assert _jsbsim_thrust(ac, 30000.0, 1.0) == 0.0


def test_solid_rocket_vehicle_is_refused_with_the_reason():
    with pytest.raises(JSBSimError) as e:
        load_aircraft("jsbsim:J246")
    assert "solid rocket motor" in str(e.value) and "\n" not in str(e.value)


@pytest.mark.parametrize("name, h_m, mach, gamma_deg", [("x24b", 10000.0, 1.5, 40.0), ("x24b", 10000.0, 1.5, 60.0),
                                                        ("sgs126", 300.0, None, -3.0)])
def test_jsbsim_holds_aesets_rocket_climb_and_glider_descent(name, h_m, mach, gamma_deg):
    """At aeset's attainable full-system trim JSBSim's own accelerations vanish: linear below
    1e-6 g, angular below 1e-6 rad/s^2 (measured: 2e-7 g and 3e-8 rad/s^2 for the rocket, whose
    thrust is read after three 1e-6 s steps; 1e-8 for the glider).  A wrong thrust, airbrake
    or attitude shows as >= 1e-3 g."""
    from aeset.engine.jsbsim.crosscheck import equilibrium_check

    ac = load_aircraft(f"jsbsim:{name}")
    V = FlightCondition.from_mach(h_m, mach, "jsbsim").V if mach else 30.0
    c = equilibrium_check(ac, h_m, {"V": V, "gamma": gamma_deg * DEG, "turn_rate": 0.0, "beta": 0.0})
    assert c["status"] == "attainable"
    assert c["linear_g"] < 1e-6 and c["angular"] < 1e-6, c["acc"]


def test_rockets_research_aircraft_and_the_t38_are_supported():
    # a regression guard (docs/jsbsim.md lists every model): the T38 through its sidecar
    # (normalised surfaces), the Shuttle's surfaces behind lag filters with clipped inputs
    for name in ("x24b", "X15", "Shuttle", "T38"):
        load_aircraft(f"jsbsim:{name}")
    assert "normalised" in load_aircraft("jsbsim:T38").caveat


@pytest.mark.parametrize("name", ["ball", "mk82"])
def test_bodies_without_control_surfaces_are_refused_with_the_reason(name):
    with pytest.raises(JSBSimError) as e:
        load_aircraft(f"jsbsim:{name}")
    assert "reads no elevator" in str(e.value) and "\n" not in str(e.value)
