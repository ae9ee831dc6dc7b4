"""JSBSim propeller aircraft against JSBSim itself (jsbsim==1.3.3): the propeller, the piston
engine at steady state, the fixed gear, the slipstream in the aerodynamics, and level trims.

The reference is FGPropulsion::GetSteadyState (JSBSim's own time march to a steady propeller
speed), with the state, surfaces, fixed gear, mixture and propeller lever set as aeset has them
(engine/jsbsim/prop_check.py).  The issue's tolerances: thrust, torque and forces within 0.5 %;
trims at 80, 100, 120 kt and 5,000 ft within 0.05 deg alpha, 0.1 deg elevator, 0.01 throttle.
"""
from __future__ import annotations

import numpy as np
import pytest

jsbsim = pytest.importorskip("jsbsim")

from aeset.engine.aircraft import load_aircraft  # noqa: E402
from aeset.engine.atmosphere import FlightCondition  # noqa: E402
from aeset.engine.units import DEG, FT  # noqa: E402

FIXED_PITCH = ("c172p", "c172r", "J3Cub", "dr1")


def test_piston_propeller_aircraft_load():
    for name in ("c172p", "c172r", "c182", "pa28", "c310"):
        ac = load_aircraft(f"jsbsim:{name}")
        assert all(e.engine.kind == "piston" for e in ac.model.m.engines), name


@pytest.mark.parametrize("name", FIXED_PITCH)
def test_thrust_torque_and_forces_equal_jsbsims_steady_state(name):
    from aeset.engine.jsbsim.prop_check import prop_force_check

    w = prop_force_check(load_aircraft(f"jsbsim:{name}"))
    assert w["unexplained"] == 0, w   # where JSBSim settles elsewhere, it is another steady state of aeset's
    assert w["n"] >= 110, w
    # measured: thrust 1.2e-5, torque 3.3e-6, aerodynamics 1e-13 / 5e-8 (the slipstream's share)
    for k in ("thrust", "torque", "prop_force", "prop_moment"):
        assert w[k] < 1e-4, (k, w)
    assert w["aero_force"] < 1e-6 and w["aero_moment"] < 1e-6, w


@pytest.mark.parametrize("name, speeds", (("c172p", (80.0, 100.0, 120.0)), ("c172r", (80.0, 100.0, 120.0)),
                                          ("J3Cub", (50.0, 60.0, 70.0))))
def test_level_trims_agree_with_jsbsims_trim(name, speeds):
    """The issue's c172p trims at 80, 100, 120 kt and 5,000 ft; the c172r there too, the J3Cub at
    its own speeds (measured: alpha 2e-4 deg, elevator 2e-3 deg, throttle 1e-4)."""
    from aeset.engine.jsbsim.oracle import compare_level_trim

    ac = load_aircraft(f"jsbsim:{name}")
    for kt in speeds:
        c = compare_level_trim(ac, 5000 * FT, kt * 0.514444)
        _assert_trims_agree(c, kt, c["aeset"].controls["throttle"] - c["jsbsim"]["throttle_cmd"])


def _assert_trims_agree(c, kt, d_throttle):
    """aeset's and JSBSim's level trims at ``kt`` agree: alpha within 0.05 deg, elevator within
    0.1 deg, throttle within 0.01 (the issue's tolerances)."""
    assert c["jsbsim"] is not None and c["status"] == "attainable", (kt, c["status"])
    assert abs(c["d_alpha"]) < 0.05 * DEG, (kt, c["d_alpha"] / DEG)
    assert abs(c["d_elevator"]) < 0.1 * DEG, (kt, c["d_elevator"] / DEG)
    assert abs(d_throttle) < 0.01, kt


def _c172p_env(alpha, V, throttle, p=0.0, q=0.0, r=0.0, h=1500.0):
    ac = load_aircraft("jsbsim:c172p")
    fc = FlightCondition.from_speed(h, V, "jsbsim")
    n = np.size(throttle)
    one = np.ones(n)
    u = {"elevator": 0 * one, "aileron": 0 * one, "rudder": 0 * one, "throttle": throttle * one}
    env, _ = ac.model.env_for(alpha * one, 0 * one, p * one, q * one, r * one, V * one, u, fc, 0.0)
    return ac, env


def test_steady_propeller_speed_balances_power_and_thrust_follows_its_coefficients():
    """Power absorbed (C_P rho n^3 D^5) equals the engine's power at the solved speed, and the
    thrust is C_T rho n^2 D^4 at that speed's advance ratio."""
    ac, env = _c172p_env(0.05, 50.0, np.linspace(0.1, 0.9, 9))
    unit = ac.model.m.engines[0].engine
    rpm = env.get("propulsion/engine/propeller-rpm")
    s = unit.steady(env, env.get("fcs/throttle-pos-norm"), env.values["__cg_in"])
    p_eng = unit.engine.power_hp(env, rpm, s["throttle"], **s["extra"]) * 550.0
    np.testing.assert_allclose(s["power"], p_eng, rtol=1e-9)
    rho, n, D = env.get("atmosphere/rho-slugs_ft3"), rpm / 60.0, unit.prop.D
    ct, _ = unit.prop.coefficients(env.get("propulsion/engine/advance-ratio"), 0.0, s["mtip"])
    np.testing.assert_allclose(env.get("propulsion/engine/thrust-lbs"), ct * rho * n * n * D ** 4, rtol=1e-12)
    assert np.all(np.diff(rpm) > 0)   # more throttle, faster propeller


def test_torque_and_gyroscopic_moment_enter_the_moments():
    """The engine torque reacts on the airframe as a rolling moment -P / omega (sense 1), and a
    pitch rate with the spinning propeller gives JSBSim's gyroscopic yawing moment q I omega."""
    ac, env = _c172p_env(0.05, 50.0, 0.6)
    m = ac.model.m
    _, M0 = m.thrust_body(env, 0.6)
    power = env.get("propulsion/engine/propeller-power-ftlbps")
    omega = env.get("propulsion/engine/propeller-rpm") / 60 * 2 * np.pi
    np.testing.assert_allclose(env.get("propulsion/engine/propeller-torque-ftlb"), -power / omega, rtol=1e-12)
    # the thrust arm about the cg gives no rolling moment: the roll moment is the torque
    np.testing.assert_allclose(M0[0], -power / omega, rtol=1e-9)
    ac, env_q = _c172p_env(0.05, 50.0, 0.6, q=0.2)
    _, Mq = m.thrust_body(env_q, 0.6)
    h = m.engines[0].engine.prop.ixx * env_q.get("propulsion/engine/propeller-rpm") / 60 * 2 * np.pi
    # pqr x (h, 0, 0) = (0, r h, -q h); the P-factor and the local flow change a little with q too
    assert Mq[2] - M0[2] == pytest.approx(-0.2 * h, rel=0.05)


def test_fixed_gear_is_down_and_retractable_gear_up():
    assert load_aircraft("jsbsim:c172p").model.m.gear_down          # no <retractable> contact
    assert load_aircraft("jsbsim:pa28").model.m.gear_down
    assert not load_aircraft("jsbsim:c310").model.m.gear_down       # retractable
    for name, want in (("pa28", 1.0), ("c310", 0.0)):
        ac = load_aircraft(f"jsbsim:{name}")
        fc = FlightCondition.from_speed(1000.0, 50.0, "jsbsim")
        one = np.ones(1)
        env, _ = ac.model.env_for(0.05 * one, 0 * one, 0 * one, 0 * one, 0 * one, 50 * one,
                                  {"elevator": 0 * one, "aileron": 0 * one, "rudder": 0 * one, "throttle": 0.5 * one},
                                  fc, 0.0)
        assert float(np.ravel(env.get("gear/gear-pos-norm"))[0]) == want, name


def test_slipstream_feeds_the_c172p_aerodynamics_and_the_stall_latch_is_the_lower_branch():
    ac, env = _c172p_env(0.05, 40.0, np.array([0.1, 0.9]))
    vi = env.get("propulsion/engine/prop-induced-velocity_fps")
    assert vi[1] > vi[0] > 0
    u = env.get("velocities/u-aero-fps")
    np.testing.assert_allclose(env.get("aero/function/velocity-induced-fps"), u + 2 * vi, rtol=1e-12)
    assert np.all(env.get("aero/stall-hyst-norm") == 0.0)   # alpha below 0.36 rad: unstalled branch
    _, env_hi = _c172p_env(0.37, 40.0, 0.5)
    assert float(np.ravel(env_hi.get("aero/stall-hyst-norm"))[0]) == 1.0


def test_best_power_mixture_maximises_power_and_is_capped_at_full_rich():
    ac, env = _c172p_env(0.05, 50.0, 0.7, h=3000.0)
    eng = ac.model.m.engines[0].engine.engine
    p = env.get("atmosphere/P-psf") * 47.88
    best = float(eng.best_mixture(p))
    rpm, thr = np.full(41, 2300.0), np.full(41, 0.7)
    levers = np.linspace(0.5, 1.0, 41)
    hp = eng.power_hp(env, rpm, thr, levers)
    assert hp.max() <= float(eng.power_hp(env, rpm[:1], thr[:1], np.array([best]))[0]) + 1e-9
    assert float(eng.best_mixture(101325.0 * 1.2)) == 1.0


@pytest.mark.parametrize("name, tol", (("c182", 1e-4), ("c310", 1e-4), ("B17", 1e-4), ("DHC6", 1e-4), ("pc7", 1e-4),
                                       ("pa28", 0.005)))
def test_governed_propellers_equal_jsbsim_settled_at_its_own_rate(name, tol):
    """Constant-speed propellers (pistons and the DHC6's and pc7's turboprops): JSBSim's
    GetSteadyState lets the governor oscillate (its 0.5 s steps), so the reference is JSBSim run
    at its own rate for 60 s with the state and the fuel frozen.  Points where JSBSim's engine did
    not run up are counted apart.  Measured: c182 4e-7, DHC6 1e-12, pc7 9e-7; the pa28's governor
    is still creeping at a blade-angle stop after 60 s (4e-3 of 10 lbf at a near-zero thrust)."""
    from aeset.engine.jsbsim.prop_check import prop_force_check

    w = prop_force_check(load_aircraft(f"jsbsim:{name}"))
    assert w["unexplained"] == 0 and w["n"] >= 10, w
    for k in ("thrust", "torque", "prop_force", "prop_moment"):
        assert w[k] < tol, (k, w)   # the 0.5 % at most
    assert w["aero_force"] < 1e-6 and w["aero_moment"] < 1e-6, w


@pytest.mark.parametrize("name, speeds", (("c182", (80.0, 100.0, 120.0)), ("pa28", (80.0, 100.0)),
                                          ("c310", (100.0, 120.0)), ("DHC6", (90.0, 110.0, 130.0)),
                                          ("pc7", (120.0, 150.0))))
def test_governed_level_trims_agree_with_jsbsims_trim_at_aesets_blade_angle(name, speeds):
    from aeset.engine.jsbsim.prop_check import compare_governed_trim

    ac = load_aircraft(f"jsbsim:{name}")
    for kt in speeds:
        c = compare_governed_trim(ac, 5000 * FT, kt * 0.514444)
        _assert_trims_agree(c, kt, c["d_throttle"])
        assert c["rpm"][0] == pytest.approx(c["rpm"][1], rel=1e-3)


def test_cli_trim_of_a_propeller_aircraft_reports_its_thrust_and_exports_for_jsbsim(tmp_path):
    """`aeset trim` of a JSBSim aircraft prints the flight figures (the thrust at the state) and
    writes JSBSim's initial conditions with the mixture and propeller lever aeset used."""
    import json
    import subprocess
    import sys

    cmd = [sys.executable, "-m", "aeset.engine.cli", "trim", "--aircraft", "jsbsim:c172p", "--system", "full",
           "--altitude-m", "1524", "--atmosphere", "jsbsim", "--set", "V_kt=100", "--set", "gamma=0",
           "--set", "turn_rate=0", "--set", "beta=0", "--jsbsim-ic", str(tmp_path / "p.xml")]
    out = subprocess.run(cmd, capture_output=True, text=True, cwd=tmp_path)
    assert out.returncode == 0, out.stderr[-2000:]
    assert "thrust" in out.stdout and "c172 (JSBSim c172p)" in out.stdout
    script = (tmp_path / "p_run.py").read_text()
    fcs = json.loads(script.split("FCS = ", 1)[1].split("  # FCS outputs", 1)[0])
    assert fcs["gear/gear-pos-norm"] == 1.0 and fcs["fcs/advance-pos-norm[0]"] == 1.0
    assert 0.9 < fcs["fcs/mixture-pos-norm[0]"] <= 1.0   # best power at 5,000 ft (0.952)
