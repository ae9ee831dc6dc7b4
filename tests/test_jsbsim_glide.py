"""Gliders without an airbrake in the full system: no thrust and nothing for the throttle to
move, so the throttle is held at 0 and the flight-path angle is what the steady glide gives
(trim.TrimProblem.glide).  Checked by physics: the residuals vanish, L/D = 1/tan(-gamma)
(a steady straight glide balances drag against the weight's component along the path, lift
against the rest), and JSBSim's own accelerations at aeset's trim vanish."""
import math
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("jsbsim")

from aeset.engine import FlightCondition, SpecError, load_aircraft  # noqa: E402
from aeset.engine.equations import Dynamics  # noqa: E402
from aeset.engine.trim import trim  # noqa: E402
from aeset.engine.units import DEG  # noqa: E402

SGS = load_aircraft("jsbsim:SGS")


@pytest.mark.parametrize("V", [20.0, 25.0, 28.0])
def test_steady_glide_trims_with_zero_residual_and_glide_ratio_from_gamma(V):
    assert SGS.thrustless and "gamma is the steady glide's result" in SGS.caveat
    fc = FlightCondition.from_speed(1000.0, V, "jsbsim")
    r = trim(SGS, fc, "full", {"V": V, "turn_rate": 0.0, "beta": 0.0})
    assert r.status == "attainable", r.reason
    assert r.controls["throttle"] == 0.0
    prob = r.batch.problem
    dyn = Dynamics(SGS, fc, prob.system)   # afresh: f(x, u) = 0 at the trim
    assert np.max(np.abs(dyn.f(r.x[None], r.u[None]))) <= 1e-9
    ax, ay, az = (float(f[0]) for f in dyn.forces(r.x[None], r.u[None])[:3])
    a, b = r.state["alpha"], r.state["beta"]
    lift = -(az * math.cos(a) - ax * math.sin(a))
    drag = -(ax * math.cos(a) * math.cos(b) + ay * math.sin(b) + az * math.sin(a) * math.cos(b))
    gamma = float(dyn.outputs(r.x[None], r.u[None])["gamma"][0])
    assert -10 * DEG < gamma < -1 * DEG                 # a sailplane glides at a few degrees
    assert lift / drag == pytest.approx(1.0 / math.tan(-gamma), rel=1e-9)


def test_jsbsim_holds_aesets_steady_glide():
    """JSBSim's accelerations at aeset's glide trim (its FCS off, the same surfaces): below 1e-6 g
    and 1e-6 rad/s^2; a glide at a wrong gamma shows as ~1e-3 g per 0.06 deg."""
    from aeset.engine.jsbsim.crosscheck import equilibrium_check

    c = equilibrium_check(SGS, 1000.0, {"V": 25.0, "turn_rate": 0.0, "beta": 0.0})
    assert c["status"] == "attainable"
    assert c["linear_g"] < 1e-6 and c["angular"] < 1e-6, c["acc"]


def test_gamma_is_refused_as_a_constraint_of_a_glide_with_the_reason():
    fc = FlightCondition.from_speed(1000.0, 25.0, "jsbsim")
    with pytest.raises(SpecError, match="no thrust: in the full system its throttle is held at 0"):
        trim(SGS, fc, "full", {"V": 25.0, "gamma": -3 * DEG, "turn_rate": 0.0, "beta": 0.0})


def test_cli_trims_a_glide_and_prints_the_glide_angle():
    out = subprocess.run([sys.executable, "-m", "aeset.engine.cli", "trim", "--aircraft", "jsbsim:SGS",
                          "--system", "full", "--altitude-m", "1000", "--atmosphere", "jsbsim", "--set", "V_mps=25",
                          "--set", "turn_rate=0", "--set", "beta=0"], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert "status: attainable" in out.stdout and "gamma -2.5" in out.stdout, out.stdout
    assert "throttle 1 to min" not in out.stdout   # no margin for a throttle that is held
