"""Configuration parameters of JSBSim aircraft (flaps, speedbrake, spoilers, gear) against
JSBSim 1.3.3 itself.

Two halves, together the forces at a configuration: (1) the levers set as JSBSim's commands and
carried through aeset's steady-state FCS give the surface positions JSBSim's own FCS settles to;
(2) at 500 random states per aircraft with the configuration set, aeset's forces and moments
equal JSBSim's (its FCS off, given those positions) to 1e-6 of qS, qSb, qSc.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

jsbsim = pytest.importorskip("jsbsim")

from aeset.engine.aircraft import load_aircraft  # noqa: E402
from aeset.engine.atmosphere import FlightCondition  # noqa: E402
from aeset.engine.compute import AxisSpec, SectionSpec, compute, resolve_aircraft, spec_key  # noqa: E402
from aeset.engine.errors import SpecError  # noqa: E402
from aeset.engine.jsbsim.config import COMMANDS, available, configure  # noqa: E402
from aeset.engine.jsbsim.oracle import force_check, new_fdm  # noqa: E402
from aeset.engine.units import DEG, FT  # noqa: E402

# (model, configuration in SI): flaps in degrees (A320, MD11), normalised (737), speedbrake,
# spoilers, gear; the f16's speedbrake runs through its alpha-limiter switch and gear schedule
CASES = [("737", {"flaps_norm": 0.6, "speedbrake": 0.5, "spoilers": 0.3, "gear": 1.0}),
         ("A320", {"flaps": 20 * DEG, "speedbrake": 0.4, "gear": 1.0}),
         ("MD11", {"flaps": 15 * DEG, "gear": 1.0}),
         ("f16", {"speedbrake": 1.0, "gear": 1.0})]


def _settled(name, config, seconds=40.0):
    """JSBSim with its FCS on and the state held (no accelerations), the levers set as
    commands, run until every kinematic reaches its detent (the 737's flaps take ~30 s)."""
    fdm = new_fdm(load_aircraft(f"jsbsim:{name}").path)
    fdm["simulation/models/FGAccelerations/enabled"] = 0
    fdm["ic/h-sl-ft"], fdm["ic/vt-fps"], fdm["ic/alpha-rad"] = 3000.0, 250.0, 0.05
    fdm["gear/gear-cmd-norm"] = fdm["gear/gear-pos-norm"] = 0.0
    fdm.run_ic()
    for k, v in config.items():
        fdm[k] = v
    for _ in range(int(seconds * 120)):
        fdm.run()
    return fdm


@pytest.mark.parametrize("name, config", CASES, ids=[c[0] for c in CASES])
def test_levers_give_the_positions_jsbsims_own_fcs_settles_to(name, config):
    ac = configure(load_aircraft(f"jsbsim:{name}"), config)
    bu = ac.model
    fdm = _settled(name, bu.config)
    fc = FlightCondition.from_speed(fdm["position/h-sl-ft"] * FT, fdm["velocities/vt-fps"] * FT, "jsbsim")
    one = np.ones(1)
    env, _ = bu.env_for(one * fdm["aero/alpha-rad"], one * fdm["aero/beta-rad"], 0 * one, 0 * one, 0 * one, one * fc.V,
                        {"elevator": 0 * one, "aileron": 0 * one, "rudder": 0 * one, "throttle": 0 * one}, fc, 0.0)
    checked = [k for k in bu.m.needed if any(s in k for s in ("flap-pos", "speedbrake-pos", "spoiler-pos", "gear-pos"))]
    assert checked
    moved = 0
    for k in checked:
        mine = float(np.ravel(env.get(k))[0])
        assert mine == pytest.approx(fdm[k], abs=1e-9), k
        moved += mine > 0.1
    assert moved >= len(config) - 1   # the levers did move the surfaces (not all zero)


@pytest.mark.parametrize("name, config", CASES, ids=[c[0] for c in CASES])
def test_forces_at_a_configuration_equal_jsbsims_at_500_states(name, config):
    base = load_aircraft(f"jsbsim:{name}")
    ac = configure(base, config)
    w = force_check(ac)
    assert w["n"] >= 500
    assert max(w[k] for k in ("aero_force", "aero_moment", "thrust_force", "thrust_moment")) < 1e-6, w
    # and the configuration matters: the same state has other forces when retracted
    fc = FlightCondition.from_mach(1000.0, 0.3, "jsbsim")
    one = np.ones(1)
    args = (one * 0.08, 0 * one, 0 * one, 0 * one, 0 * one, one * fc.V, 0 * one, 0 * one, 0 * one, 0.5 * one, fc, 0.0)
    assert abs(ac.model.loads(*args)[2][0] - base.model.loads(*args)[2][0]) > 1e-3 * abs(base.model.loads(*args)[2][0])


def test_configuration_rides_in_the_spec_cache_key_and_section_file(tmp_path):
    from aeset.engine.section import Section

    def spec(**cfg):
        return SectionSpec("jsbsim:A320", "full", ("V", "turn_rate", "gamma", "beta"),
                           (AxisSpec("V", 70.0, 120.0, 4), AxisSpec("gamma", -5 * DEG, 5 * DEG, 3)),
                           fixed=tuple(sorted({"beta": 0.0, "turn_rate": 0.0, **cfg}.items())),
                           altitude=1000.0, atmosphere="jsbsim")

    clean, flaps = spec(), spec(flaps=20 * DEG, gear=1.0)
    assert spec_key(clean, resolve_aircraft(clean)) != spec_key(flaps, resolve_aircraft(flaps))
    sec = compute(flaps, boundaries=False)
    sec.save(tmp_path / "s.h5")
    back = Section.load(tmp_path / "s.h5")
    assert back.attrs["spec"]["fixed"]["flaps"] == pytest.approx(20 * DEG)
    assert SectionSpec.from_dict(back.attrs["spec"]) == flaps
    assert not np.allclose(compute(clean, boundaries=False)["x"], sec["x"], equal_nan=True)


def test_bad_configuration_is_one_line():
    ac = load_aircraft("jsbsim:737")
    assert "flaps" not in available(ac.model.m) and "flaps_norm" in available(ac.model.m)
    for cfg, words in (({"flaps": 10 * DEG}, "flaps_norm"), ({"gear": 1.5}, "range 0..1"),
                       ({"flaps_norm": 0.5, "flaps": 0.1}, "flaps")):
        with pytest.raises(SpecError) as e:
            configure(ac, cfg)
        assert words in str(e.value) and "\n" not in str(e.value)
    with pytest.raises(SpecError, match="JSBSim aircraft"):
        configure(load_aircraft("f16"), {"flaps": 0.1})
    a320 = available(load_aircraft("jsbsim:A320").model.m)
    assert a320["flaps"][1] == pytest.approx(math.radians(40.0))   # A320.xml: flaps kinematic to 40 deg
    assert set(COMMANDS) >= set(a320)


def test_cli_set_flaps_deg_and_over(tmp_path):
    import subprocess
    import sys

    common = ["--aircraft", "jsbsim:A320", "--system", "full", "--altitude-m", "1000", "--atmosphere", "jsbsim",
              "--set", "V_kt=160", "--set", "gamma=0", "--set", "turn_rate=0", "--set", "beta=0"]
    out = {}
    for f in ("0", "20"):
        p = subprocess.run([sys.executable, "-m", "aeset.engine.cli", "trim", *common, "--set", f"flaps_deg={f}",
                            "--json"], capture_output=True, text=True, timeout=120)
        assert p.returncode == 0, p.stderr
        import json

        out[f] = json.loads(p.stdout)["state"]["alpha"]
    assert out["20"] < out["0"] - 0.5 * DEG   # flaps down: the same lift at a lower alpha
    p = subprocess.run([sys.executable, "-m", "aeset.engine.cli", "trim", *common, "--set", "flaps_deg=90"],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and "range 0..40 deg" in p.stderr and "Traceback" not in p.stderr
