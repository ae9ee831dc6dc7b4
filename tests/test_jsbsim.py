"""JSBSim aircraft against JSBSim itself (jsbsim==1.3.3, pinned in pyproject.toml).

For every shipped model aeset supports: mass, cg and inertia equal JSBSim's after run_ic(), and
at 500 random states inside X (5 altitudes x 100: alpha, beta, p, q, r, V, surfaces, throttle)
the body-axis aerodynamic and propulsive forces and moments equal JSBSim's to 1e-6 of qS (qSb,
qSc for moments).  The oracle recipe is engine/jsbsim/oracle.py; JSBSim is given the FCS outputs
aeset computed at steady state (its own FCS is off), so this checks the build-up, the axes, the
moment transfer, the atmosphere and the engines; tests below check the FCS paths separately.
"""
from __future__ import annotations

import numpy as np
import pytest

jsbsim = pytest.importorskip("jsbsim")

from aeset.engine.aircraft import load_aircraft  # noqa: E402
from aeset.engine.atmosphere import FlightCondition  # noqa: E402
from aeset.engine.jsbsim.aircraft import shipped_models  # noqa: E402
from aeset.engine.jsbsim.oracle import Oracle  # noqa: E402
from aeset.engine.jsbsim.xml import JSBSimError  # noqa: E402
from aeset.engine.units import FT  # noqa: E402


def _supported():
    out = []
    for name in shipped_models():
        try:
            load_aircraft(f"jsbsim:{name}")
        except JSBSimError:
            continue
        out.append(name)
    return out


SUPPORTED = _supported()
TOL = 1e-6
# propeller aircraft have their own checks against JSBSim's steady state (tests/test_jsbsim_prop.py)
PROPS = [n for n in SUPPORTED if any(e.engine.kind in ("piston", "turboprop") for e in load_aircraft(f"jsbsim:{n}").model.m.engines)]


def test_the_simple_jets_and_gliders_are_supported():
    # a regression guard on the loader: these models must keep loading (docs/jsbsim.md lists all)
    for name in ("f16", "f15", "737", "A320", "B747", "T37", "XB-70", "SGS", "global5000"):
        assert name in SUPPORTED, name


@pytest.mark.parametrize("name", SUPPORTED)
def test_mass_cg_inertia_equal_jsbsim_after_run_ic(name):
    ac = load_aircraft(f"jsbsim:{name}")
    m = ac.model.m
    orc = Oracle(m.path, len(m.engines))
    orc.fdm.run_ic()
    fdm = orc.fdm
    assert m.mass.weight_lb == pytest.approx(fdm["inertia/weight-lbs"], rel=1e-9)
    cg = [fdm["inertia/cg-x-in"], fdm["inertia/cg-y-in"], fdm["inertia/cg-z-in"]]
    np.testing.assert_allclose(m.mass.cg_in, cg, rtol=0, atol=1e-9 * max(1.0, np.abs(cg).max()))
    J = np.array(fdm.get_mass_balance().get_J())
    np.testing.assert_allclose(m.mass.J, J, rtol=0, atol=1e-9 * np.abs(J).max())


@pytest.mark.parametrize("name", [n for n in SUPPORTED if n not in PROPS])
def test_forces_and_moments_equal_jsbsim_at_500_random_states(name):
    from aeset.engine.jsbsim.oracle import force_check

    ac = load_aircraft(f"jsbsim:{name}")
    w = force_check(ac)
    assert w["n"] >= 500
    assert max(w[k] for k in ("aero_force", "aero_moment", "thrust_force", "thrust_moment")) < TOL, w


def test_loads_are_the_sum_of_aerodynamics_and_thrust():
    """What the equations of motion call (loads, SI) is the checked aero plus thrust build-up."""
    ac = load_aircraft("jsbsim:f16")
    bu, m = ac.model, ac.model.m
    fc = FlightCondition.from_mach(5000.0, 0.6, "jsbsim")
    from aeset.engine.jsbsim.oracle import random_states

    a, b, mach, p, q, r, u = random_states(ac, np.random.default_rng(1), 50)
    V = mach * fc.air.a
    env, _ = bu.env_for(a, b, p, q, r, V, {"elevator": u[:, 0], "aileron": u[:, 1], "rudder": u[:, 2],
                                           "throttle": u[:, 3]}, fc, 0.0)
    (F, M), (Ft, Mt) = m.aero_body(env), m.thrust_body(env, u[:, 3])
    total = bu.loads(a, b, p, q, r, V, u[:, 0], u[:, 1], u[:, 2], u[:, 3], fc, 0.0)
    np.testing.assert_allclose(np.array(total[:3]), (F + Ft) * 4.4482216152605, rtol=1e-12)
    np.testing.assert_allclose(np.array(total[3:]), (M + Mt) * 4.4482216152605 * FT, rtol=1e-12)


def test_unsupported_element_is_refused_naming_file_element_and_line(tmp_path):
    import shutil

    shutil.copytree(shipped_models()["f16"].parent, tmp_path / "f16bad")
    src = shipped_models()["f16"].read_text()
    bad = src.replace("<product>\n     <property>aero/qbar-psf</property>", "<product>\n     <random/>\n     <property>aero/qbar-psf</property>", 1)
    assert bad != src
    f = tmp_path / "f16bad" / "f16bad.xml"
    f.write_text(bad)
    line = bad[: bad.index("<random/>")].count("\n") + 1
    with pytest.raises(JSBSimError) as e:
        load_aircraft(f"jsbsim:{f}")
    msg = str(e.value)
    assert "\n" not in msg and str(f) in msg and "<random>" in msg and f"line {line}" in msg


def test_supercharged_piston_aircraft_are_refused_with_the_reason():
    with pytest.raises(JSBSimError, match="supercharged"):
        load_aircraft("jsbsim:p51d")


def _settled_fcs(name, alpha, mach, h_m, props, seconds=6.0):
    """JSBSim with its FCS on, the state held (no accelerations), run until the FCS settles."""
    from aeset.engine.jsbsim.oracle import new_fdm

    fdm = new_fdm(shipped_models()[name])
    fdm["simulation/models/FGAccelerations/enabled"] = 0
    fc = FlightCondition.from_mach(h_m, mach, "jsbsim")
    V = fc.V / FT
    fdm["ic/h-sl-ft"] = h_m / FT
    fdm["ic/u-fps"], fdm["ic/v-fps"], fdm["ic/w-fps"] = V * np.cos(alpha), 0.0, V * np.sin(alpha)
    fdm["ic/theta-rad"] = alpha        # level: the state holds without accelerations
    fdm["ic/p-rad_sec"] = fdm["ic/q-rad_sec"] = fdm["ic/r-rad_sec"] = 0.0
    fdm["gear/gear-cmd-norm"] = fdm["gear/gear-pos-norm"] = 0.0
    for k, v in props.items():
        fdm[k] = v
    fdm.run_ic()
    for _ in range(int(seconds * 120)):
        fdm.run()
    return fdm, fc


def test_f16_leading_edge_flap_and_flaperon_mix_equal_jsbsims_settled_fcs():
    """The f16's LEF switch (alpha, Mach, gear) and its aileron/TEF flaperon mix (switch on
    calibrated airspeed, kinematics, Mach-scheduled aileron gain, clipped summers) evaluated at
    steady state equal JSBSim's FCS run to rest.  With fcs/fbw-override = 1 the roll command
    reaches the flaperon path without the roll-rate PID; aeset's aileron of 0.375 c holds the
    same roll command c (the aerosurface_scale inverted)."""
    ac = load_aircraft("jsbsim:f16")
    bu = ac.model
    rng = np.random.default_rng(3)
    worst_lef = worst_mix = 0.0
    for k in range(16):
        alpha = rng.uniform(-0.15, 0.7)
        mach = rng.uniform(0.2, 1.1)
        h = rng.uniform(500.0, 9000.0)
        c = rng.uniform(-1.0, 1.0)
        fdm, _ = _settled_fcs("f16", alpha, mach, h, {"fcs/fbw-override": 1, "fcs/aileron-cmd-norm": c})
        # the state JSBSim holds after the run (its position moved on along the flight path)
        fc = FlightCondition.from_speed(fdm["position/h-sl-ft"] * FT, fdm["velocities/vt-fps"] * FT, "jsbsim")
        env, _ = bu.env_for(np.array([fdm["aero/alpha-rad"]]), np.zeros(1), np.zeros(1), np.zeros(1), np.zeros(1),
                            np.array([fc.V]), {"elevator": np.zeros(1), "aileron": np.array([0.375 * c]),
                                               "rudder": np.zeros(1), "throttle": np.zeros(1)}, fc, 0.0)
        worst_lef = max(worst_lef, abs(float(env.get("fcs/lef-pos-rad")[0]) - fdm["fcs/lef-pos-rad"]))
        worst_mix = max(worst_mix, abs(float(env.get("fcs/flaperon-mix-rad")[0]) - fdm["fcs/flaperon-mix-rad"]))
    # 1e-6 rad: JSBSim's FCS ran on the state of the frame before the one read back (Mach moves
    # by ~1e-9 a frame while the position advances); a wrong gain, clip or switch is >= 1e-3 off
    assert worst_lef < 1e-12 and worst_mix < 1e-6, (worst_lef, worst_mix)


JETS = [n for n in SUPPORTED if load_aircraft(f"jsbsim:{n}").model.m.engines and n not in PROPS]


@pytest.mark.parametrize("name", JETS)
def test_level_trim_agrees_with_jsbsims_own_trim(name):
    """aeset's full-system level trim against JSBSim's do_trim(0) at M 0.3..0.8 (5 speeds) and
    3 km, 7.5 km, wherever JSBSim's trim succeeds.  The issue's aims: alpha 0.02 deg, elevator
    0.05 deg, thrust 0.5 %; measured agreement is ~1e-4 deg and ~0.01 % (docs/jsbsim.md)."""
    from aeset.engine.jsbsim.oracle import compare_level_trim
    from aeset.engine.units import DEG

    ac = load_aircraft(f"jsbsim:{name}")
    compared = 0
    lo, hi = max(0.3, ac.mach_range[0] + 0.01), min(0.8, ac.mach_range[1] - 0.01)
    for h in (3000.0, 7500.0):
        for mach in np.linspace(lo, hi, 5):
            c = compare_level_trim(ac, h, FlightCondition.from_mach(h, mach, "jsbsim").V)
            if "d_alpha" not in c:
                continue
            if c["status"] == "state_outside":   # JSBSim trimmed on clamped tables: alpha beyond X
                assert not ac.alpha_range[0] < c["jsbsim"]["alpha"] < ac.alpha_range[1], c["jsbsim"]["alpha"]
                continue
            assert c["status"] in ("attainable", "control_saturated"), c["status"]
            assert abs(c["d_alpha"]) < 0.02 * DEG, (h, mach, c["d_alpha"] / DEG)
            assert abs(c["d_elevator"]) < 0.05 * DEG, (h, mach, c["d_elevator"] / DEG)
            assert abs(c["d_thrust"]) < 0.005, (h, mach, c["d_thrust"])
            compared += 1
    if name == "f16":
        assert compared == 10   # JSBSim trims the f16 at every one of the 10 points


def test_glider_descends_steadily_with_its_airbrake_as_throttle():
    """sgs126 (no engine, speedbrake in its aerodynamics): 'throttle' is the airbrake.  Steeper
    than its best glide the airbrake holds the path; shallower it would need a negative airbrake
    (saturated at 0); much steeper it runs out (saturated at 1)."""
    from aeset.engine.trim import trim
    from aeset.engine.units import DEG

    ac = load_aircraft("jsbsim:sgs126")
    assert "airbrake" in ac.caveat
    fc = FlightCondition.from_speed(1000.0, 30.0, "jsbsim")

    def at(gamma_deg):
        return trim(ac, fc, "full", {"V": 30.0, "gamma": gamma_deg * DEG, "turn_rate": 0.0, "beta": 0.0})

    r = at(-3.0)
    assert r.status == "attainable" and 0.0 < r.controls["throttle"] < 1.0
    assert at(-1.0).status == "control_saturated" and at(-1.0).controls["throttle"] < 0.0
    assert at(-10.0).status == "control_saturated" and at(-10.0).controls["throttle"] > 1.0


def test_aeset_aircraft_lists_the_models_from_the_cache(tmp_path, monkeypatch, capsys):
    """Seen: ``aeset aircraft`` built every shipped model (~35) at every call to say which are
    supported, although the explorer keeps that listing in its cache.  A second call in a new
    process (nothing in memory) with the listing in its cache builds none and prints the same."""
    from aeset.engine.cli import main
    from aeset.engine.jsbsim import listing

    assert main(["aircraft", "--cache", str(tmp_path)]) == 0  # builds what this process has not yet
    first = capsys.readouterr().out
    assert (tmp_path / listing.FILE).is_file()
    monkeypatch.setattr(listing, "_MEMORY", {})  # a new process: nothing built in memory
    before = listing.builds
    assert main(["aircraft", "--cache", str(tmp_path)]) == 0
    assert listing.builds == before, "models built although the cache lists them"
    assert capsys.readouterr().out == first
    assert f"of {len(shipped_models())} supported" in first
