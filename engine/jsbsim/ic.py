"""An equilibrium of a JSBSim aircraft, exported for JSBSim itself: an initial-conditions file
(``<initialize>``) and a short Python script that runs JSBSim from it.

The point is a full-system trim of a ``jsbsim:`` aircraft.  The initial conditions give the body
velocities, attitude (heading north), rates, altitude and latitude 0 (the equator, where aeset's
comparison with JSBSim's trim is made: docs/jsbsim.md).  JSBSim's initial-conditions file has no
controls, so the script sets them: with JSBSim's FCS disabled it writes every FCS output aeset's
build-up evaluated at the point (surface positions, leading-edge flap, each engine's throttle
position), and so holds the controls at trim as ``aeset simulate`` does; the engines are brought
to their steady state.  It then runs for the given time and prints the start, the end and the
drift as JSON.  Writing needs no jsbsim; running the script does.

JSBSim's gravity at the equator includes the centripetal term of the Earth's rotation: trim with
``g`` equal to JSBSim's effective gravity (as ``oracle.compare_level_trim`` does) for JSBSim to
hold the point exactly; with the jsbsim atmosphere's plain gravity the difference is ~0.3 %.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..errors import SpecError

FT = 0.3048
READ = ("aero/alpha-rad", "aero/beta-rad", "velocities/vt-fps", "velocities/p-rad_sec", "velocities/q-rad_sec",
        "velocities/r-rad_sec", "attitude/theta-rad", "attitude/phi-rad", "position/h-sl-ft")


def _check(result):
    from .aircraft import JSBSimBuildup

    problem = result.batch.problem
    if not isinstance(problem.aircraft.model, JSBSimBuildup):
        raise SpecError(f"{problem.aircraft.name} is not a JSBSim aircraft: a JSBSim initial-conditions file needs "
                        "--aircraft jsbsim:NAME")
    if problem.system.name != "full":
        raise SpecError("a JSBSim initial-conditions file needs a full-system point (the reduced system has no "
                        "attitude or speed equation)")
    if not result.attainable:
        raise SpecError(f"the point is not attainable ({result.reason})")
    return problem


def fcs_positions(result) -> dict[str, float]:
    """The FCS outputs aeset's build-up evaluated at the point, by JSBSim property name: surface
    positions and each engine's throttle position (what JSBSim's FCS would produce)."""
    problem = _check(result)
    bu = problem.aircraft.model
    x, one = result.state, np.ones(1)
    env, _ = bu.env_for(one * x["alpha"], one * x["beta"], one * x["p"], one * x["q"], one * x["r"], one * x["V"],
                        {k: one * v for k, v in result.controls.items()}, problem.condition, 0.0)
    out = {"gear/gear-cmd-norm": 0.0, "gear/gear-pos-norm": 0.0}  # aeset's configuration: gear up unless set
    for name in sorted(env.values):
        if name.startswith(("fcs/", "gear/")) and "[" not in name and "cmd" not in name:
            if np.isfinite(v := float(np.ravel(env.get(name))[0])):   # a NaN: a mixture no FCS sets
                out[name] = v
    pos = float(np.ravel(env.get("fcs/throttle-pos-norm"))[0])
    for e in bu.m.engines:
        out[f"fcs/throttle-pos-norm[{e.index}]"] = pos
        if e.engine.kind in ("piston", "turboprop"):   # the propeller lever forward, the engine's mixture
            out[f"fcs/advance-pos-norm[{e.index}]"] = 1.0
            if e.engine.kind == "piston":
                mix = e.engine.quantity(env, "mixture", env.get("fcs/throttle-pos-norm"), env.values["__cg_in"])
                out[f"fcs/mixture-pos-norm[{e.index}]"] = float(np.ravel(mix)[0])
    return out


def ic_xml(result) -> str:
    """The JSBSim ``<initialize>`` file of the point (body velocities, attitude, rates, altitude)."""
    problem = _check(result)
    x = result.state
    V, a, b = x["V"], x["alpha"], x["beta"]
    uvw = (V * np.cos(a) * np.cos(b), V * np.sin(b), V * np.sin(a) * np.cos(b))

    def row(tag, unit, v):
        return f"  <{tag} unit=\"{unit}\"> {float(v):.15g} </{tag}>\n"

    return ("<?xml version=\"1.0\"?>\n"
            f"<!-- aeset: {problem.aircraft.name} equilibrium, constraints "
            f"{', '.join(f'{k} = {float(v):.6g}' for k, v in zip(problem.constraint_names, result.y))} (SI) -->\n"
            "<initialize name=\"aeset-point\">\n"
            + row("ubody", "M/SEC", uvw[0]) + row("vbody", "M/SEC", uvw[1]) + row("wbody", "M/SEC", uvw[2])
            + row("latitude", "DEG", 0.0) + row("longitude", "DEG", 0.0)
            + row("phi", "RAD", x["phi"]) + row("theta", "RAD", x["theta"]) + row("psi", "RAD", 0.0)
            + row("altitude", "M", problem.condition.altitude)
            + row("p", "RAD/SEC", x["p"]) + row("q", "RAD/SEC", x["q"]) + row("r", "RAD/SEC", x["r"])
            + "</initialize>\n")


SCRIPT = '''"""Run JSBSim from the equilibrium aeset exported to {ic_name}, controls held at trim.

    python {script_name} [SECONDS]      (default 10; needs: pip install jsbsim=={jsbsim_version})

Prints JSON: the state at the start and at the end (alpha, beta rad; V m/s; p, q, r rad/s;
theta, phi rad; altitude m) and the drift between them.
"""
import json
import sys
import tempfile
from pathlib import Path

import jsbsim

MODEL = {model!r}
AIRCRAFT_DIR = {aircraft_dir!r}  # None: the model ships with jsbsim
IC = Path(__file__).with_name({ic_name!r})
FCS = {fcs}  # FCS outputs at the trim (JSBSim property: value)
READ = {read}
FT = 0.3048


def state(fdm):
    s = [fdm[k] for k in READ]
    s[2] *= FT
    s[8] *= FT
    return dict(zip(("alpha", "beta", "V", "p", "q", "r", "theta", "phi", "altitude"), s))


def main(seconds=10.0):
    fdm = jsbsim.FGFDMExec(None)
    fdm.set_debug_level(0)
    fdm.set_output_path(tempfile.gettempdir())
    if AIRCRAFT_DIR:
        fdm.set_aircraft_path(AIRCRAFT_DIR)
    fdm.load_model(MODEL)
    fdm.disable_output()
    fdm.load_ic(str(IC), False)
    fdm["simulation/models/FGFCS/enabled"] = 0  # the surfaces and throttles stay where set
    for k, v in FCS.items():
        fdm[k] = v
    fdm["propulsion/set-running"] = -1
    for k, v in FCS.items():  # set-running puts the mixture lever at 1
        if "mixture" in k:
            fdm[k] = v
    fdm.run_ic()
    fdm.get_propulsion().get_steady_state()
    start = state(fdm)
    while fdm.get_sim_time() < seconds - 1e-9:
        fdm.run()
    end = state(fdm)
    print(json.dumps({{"seconds": fdm.get_sim_time(), "start": start, "end": end,
                      "drift": {{k: end[k] - start[k] for k in start}}}}))


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 10.0)
'''


def write_jsbsim_point(result, path) -> tuple[Path, Path]:
    """Write the initial-conditions file ``path`` (.xml) and ``<stem>_run.py`` beside it."""
    from .aircraft import package_root

    problem = _check(result)
    path = Path(path)
    if path.suffix.lower() != ".xml":
        raise SpecError(f"a JSBSim initial-conditions file is XML: {path.name} should end in .xml")
    model_file = Path(problem.aircraft.path)
    root = package_root()
    shipped = root is not None and Path(root).resolve() in model_file.resolve().parents
    model = model_file.stem if model_file.stem == model_file.parent.name else model_file.parent.name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(ic_xml(result))
    script = path.with_name(f"{path.stem}_run.py")
    try:
        import jsbsim

        version = jsbsim.__version__
    except ImportError:
        version = "1.3.3"
    script.write_text(SCRIPT.format(ic_name=path.name, script_name=script.name, jsbsim_version=version,
                                    model=model, aircraft_dir=None if shipped else str(model_file.parent.parent),
                                    fcs=json.dumps(fcs_positions(result), indent=4).replace("\n", "\n"),
                                    read=repr(READ)))
    return path, script


__all__ = ["ic_xml", "fcs_positions", "write_jsbsim_point", "READ"]
