"""JSBSim itself as a force oracle (tests, docs script, benchmark): the `jsbsim` package, no time stepping.

Recipe (shared measurements of JSBSim 1.3.3): FCS and FGAccelerations disabled, the state set
through ic/ properties, surfaces and FCS outputs set directly, gear up, engines running,
``run_ic()`` (two passes at dt = 0, so aero/cl-squared settles), then the body-axis forces and
moments read from forces/ and moments/.  The engine spools are brought to steady state with
FGPropulsion::GetSteadyState.  Imported only where JSBSim is the reference, never by the engine.
"""
from __future__ import annotations

import numpy as np

FT = 0.3048
_READ = ("forces/fbx-aero-lbs", "forces/fby-aero-lbs", "forces/fbz-aero-lbs",
         "moments/l-aero-lbsft", "moments/m-aero-lbsft", "moments/n-aero-lbsft",
         "forces/fbx-prop-lbs", "forces/fby-prop-lbs", "forces/fbz-prop-lbs",
         "moments/l-prop-lbsft", "moments/m-prop-lbsft", "moments/n-prop-lbsft")
_BACK = ("aero/alpha-rad", "aero/beta-rad", "velocities/vt-fps", "velocities/p-aero-rad_sec",
         "velocities/q-aero-rad_sec", "velocities/r-aero-rad_sec", "position/h-sl-ft")


def new_fdm(path, debug: int = 0):
    import jsbsim

    import tempfile

    fdm = jsbsim.FGFDMExec(None)
    fdm.set_debug_level(debug)
    fdm.set_output_path(tempfile.gettempdir())   # models with <output> elements write files there
    from pathlib import Path

    path = Path(path)
    if path.parent.parent.name == "aircraft" and path.stem == path.parent.name:
        fdm.set_aircraft_path(str(path.parent.parent))
        fdm.load_model(path.stem)
    else:
        fdm.set_aircraft_path(str(path.parent.parent))
        fdm.load_model(path.parent.name)
    fdm.disable_output()   # models with <output> elements would write files
    return fdm


class Oracle:
    """Forces and moments of one JSBSim model at given states, one point at a time."""

    def __init__(self, path, n_engines: int, stepped: bool = False, gear: float = 0.0, hyst_max: float = float("inf")):
        """``gear``: gear position (1 for fixed gear); ``hyst_max``: the stall latch's upper alpha
        (JSBSim's latch is reset, by a pass at alpha 0, before a point below it)."""
        self.fdm = fdm = new_fdm(path)
        fdm["simulation/models/FGFCS/enabled"] = 0
        fdm["simulation/models/FGAccelerations/enabled"] = 0
        self.n_engines = n_engines
        # a rocket burns the previous step's propellant flow (FGRocket::Calculate) and does
        # nothing while integration is suspended: its thrust needs real steps, kept tiny so the
        # state does not move (1e-6 s: the altitude changes by ~1e-3 ft)
        self.stepped = stepped
        if stepped:
            fdm.set_dt(1e-6)
        self.gear = gear
        self.hyst_max = hyst_max

    def evaluate(self, h_ft, alpha, beta, V_fps, p, q, r, props: dict, throttle=None, read=(), settle=None):
        """Arrays (N,) of the state; ``props`` {name: (N,) or scalar} set before run_ic.

        Returns (out (N, 12) as _READ, back (N, 7) the state JSBSim used as _BACK), and with
        ``read`` (property names) a third array (N, len(read)) of those properties.  ``settle``
        (seconds): instead of GetSteadyState, JSBSim runs at its own rate for that long with the
        state frozen (FGPropagate off): governed propellers, whose governor GetSteadyState's 0.5 s
        steps make oscillate, settle so."""
        fdm = self.fdm
        n = len(alpha)
        out = np.zeros((n, len(_READ)))
        back = np.zeros((n, len(_BACK)))
        more = np.zeros((n, len(read)))
        for i in range(n):
            if alpha[i] <= self.hyst_max and fdm["aero/stall-hyst-norm"] > 0.5:
                fdm["ic/u-fps"], fdm["ic/v-fps"], fdm["ic/w-fps"] = 100.0, 0.0, 0.0
                fdm.run_ic()
            ca, sa, cb, sb = np.cos(alpha[i]), np.sin(alpha[i]), np.cos(beta[i]), np.sin(beta[i])
            fdm["ic/h-sl-ft"] = float(np.broadcast_to(h_ft, (n,))[i])
            fdm["ic/u-fps"] = V_fps[i] * ca * cb
            fdm["ic/v-fps"] = V_fps[i] * sb
            fdm["ic/w-fps"] = V_fps[i] * sa * cb
            fdm["ic/p-rad_sec"], fdm["ic/q-rad_sec"], fdm["ic/r-rad_sec"] = p[i], q[i], r[i]
            fdm["ic/phi-rad"] = fdm["ic/theta-rad"] = fdm["ic/psi-true-rad"] = 0.0
            fdm["gear/gear-pos-norm"] = fdm["gear/gear-cmd-norm"] = self.gear
            for k, v in props.items():
                fdm[k] = float(np.broadcast_to(v, (n,))[i])
            if throttle is not None:
                for e in range(self.n_engines):
                    fdm[f"fcs/throttle-pos-norm[{e}]"] = float(np.broadcast_to(throttle, (n,))[i])
                    fdm[f"fcs/advance-pos-norm[{e}]"] = 1.0   # aeset's propeller lever: forward
                fdm["propulsion/set-running"] = -1
                for k, v in props.items():   # set-running puts the mixture lever at 1
                    if k.startswith("fcs/mixture"):
                        fdm[k] = float(np.broadcast_to(v, (n,))[i])
            fdm.run_ic()
            if throttle is not None and settle:
                fdm["propulsion/set-running"] = -1   # once more: a first start before run_ic may not catch
                for k, v in props.items():
                    if k.startswith(("fcs/mixture", "fcs/advance")) or k.endswith("blade-angle"):
                        fdm[k] = float(np.broadcast_to(v, (n,))[i])
                fdm.run_ic()
                fdm["simulation/models/FGPropagate/enabled"] = 0
                fdm["propulsion/fuel_freeze"] = 1   # no fuel burnt: the mass and cg stay the file's
                for _ in range(int(round(settle / fdm.get_delta_t()))):
                    fdm.run()
                fdm["simulation/models/FGPropagate/enabled"] = 1
            elif throttle is not None and not self.stepped:
                fdm.get_propulsion().get_steady_state()
                fdm.run_ic()
            out[i, :6] = [fdm[k] for k in _READ[:6]]
            back[i] = [fdm[k] for k in _BACK]
            if throttle is not None and self.stepped:
                for _ in range(3):
                    fdm.run()
            out[i, 6:] = [fdm[k] for k in _READ[6:]] if self.n_engines else 0.0
            more[i] = [fdm[k] for k in read]
        return (out, back, more) if read else (out, back)


OMEGA_EARTH = 7.292115e-5            # rad/s (JSBSim's default planet)
EARTH_A_FT = 20925646.3255           # WGS84 semi-major axis, ft


_TRIM_FDMS: dict = {}


def trim_fdm(path, h_ft: float, vt_fps: float, gear: float = 0.0):
    """The JSBSim (FCS on) that trims this model, one per model (loading costs more than a trim),
    with the initial conditions of a trim at the equator heading north, level: altitude, true
    airspeed and gear position set."""
    key = str(path)
    if key not in _TRIM_FDMS:
        _TRIM_FDMS[key] = new_fdm(path)
    fdm = _TRIM_FDMS[key]
    fdm["ic/h-sl-ft"] = h_ft
    fdm["ic/vt-fps"] = vt_fps
    fdm["ic/gamma-deg"] = 0.0
    fdm["ic/psi-true-deg"] = 0.0
    fdm["ic/lat-geod-deg"] = 0.0
    fdm["gear/gear-cmd-norm"] = fdm["gear/gear-pos-norm"] = gear
    return fdm


def run_trim(fdm, mode: int) -> float | None:
    """``run_ic()`` then JSBSim's ``do_trim(mode)``: the trim's own time (s), None if it failed."""
    import time

    try:
        fdm.run_ic()
        t0 = time.perf_counter()
        fdm.do_trim(mode)
    except Exception:   # noqa: BLE001 - JSBSim raises TrimFailureException (a RuntimeError)
        return None
    return time.perf_counter() - t0


def level_trim(path, h_ft: float, vt_fps: float, gear: float = 0.0, mixture: float | None = None, blades=None):
    """JSBSim's own longitudinal trim (do_trim(0)) at the equator heading north, gear up,
    engines running.  Returns a dict of the trimmed values, or None when JSBSim's trim fails.

    ``g_eff`` is the gravity JSBSim's trim balanced: its gravity less the centripetal term of the
    Earth's rotation (vertical at the equator; heading north the Coriolis term vanishes)."""
    fdm = trim_fdm(path, h_ft, vt_fps, gear)
    for i in range(fdm.get_propulsion().get_num_engines()):
        fdm[f"fcs/advance-cmd-norm[{i}]"] = 1.0   # propeller lever forward (aeset's default)
    fdm["propulsion/set-running"] = -1
    for i in range(fdm.get_propulsion().get_num_engines() if mixture is not None else 0):
        fdm[f"fcs/mixture-cmd-norm[{i}]"] = mixture   # after set-running, which sets the lever to 1
    for i, angle in enumerate(blades or ()):   # a governed propeller held at the given blade angle
        fdm[f"propulsion/engine[{i}]/constant-speed-mode"] = 0
        fdm[f"propulsion/engine[{i}]/blade-angle"] = angle
    seconds = run_trim(fdm, 0)
    if seconds is None:
        return None
    n = fdm.get_propulsion().get_num_engines()
    out = {"alpha": fdm["aero/alpha-rad"], "elevator_pos": fdm["fcs/elevator-pos-rad"],
           "theta": fdm["attitude/theta-rad"], "vt_fps": fdm["velocities/vt-fps"], "h_ft": fdm["position/h-sl-ft"],
           "throttle_cmd": fdm["fcs/throttle-cmd-norm"], "seconds": seconds,
           "g_eff_fps2": fdm["accelerations/gravity-ft_sec2"] - OMEGA_EARTH**2 * (EARTH_A_FT + h_ft)}
    out["thrust_lbf"] = sum(fdm[f"propulsion/engine[{i}]/thrust-lbs"] for i in range(n))
    return out


def compare_level_trim(ac, h_m: float, vt_mps: float) -> dict:
    """aeset's full-system level trim (gamma = turn rate = beta = 0, V given) beside JSBSim's
    do_trim(0) at the same altitude, speed and effective gravity.  Keys: status, jsbsim (None if
    its trim failed), d_alpha, d_elevator (rad; the surface position JSBSim's FCS produced),
    d_thrust (fraction)."""
    import dataclasses

    import numpy as np

    from ..atmosphere import FlightCondition
    from ..trim import trim

    pistons = [e.engine.engine for e in ac.model.m.engines if getattr(e.engine, "kind", "") == "piston"]
    mix = None
    if pistons and not any(k.startswith("fcs/mixture-pos-norm") for k in ac.model.m.writers):
        from .atmosphere import air_english   # JSBSim's engines get aeset's best-power mixture

        mix = float(pistons[0].best_mixture(air_english(h_m / FT)["P"] * 47.88))
    j = level_trim(ac.path, h_m / FT, vt_mps / FT, 1.0 if ac.model.m.gear_down else 0.0, mix)
    out = {"aircraft": ac.name, "altitude": h_m, "V": vt_mps, "jsbsim": j}
    fc = FlightCondition.from_speed(h_m, vt_mps if j is None else j["vt_fps"] * FT, "jsbsim")
    if j is not None:
        fc = dataclasses.replace(fc, air=dataclasses.replace(fc.air, g=j["g_eff_fps2"] * FT))
    r = trim(ac, fc, "full", {"V": fc.V, "gamma": 0.0, "turn_rate": 0.0, "beta": 0.0})
    out["status"] = r.status
    out["aeset"] = r
    if r.x is None or j is None or not np.all(np.isfinite(list(r.state.values()))):
        return out
    bu = ac.model
    one = np.ones(1)
    u = {k: one * v for k, v in r.controls.items()}
    env, _ = bu.env_for(one * r.state["alpha"], 0 * one, 0 * one, 0 * one, 0 * one, one * fc.V, u, fc, 0.0)
    T = sum(float(env.get("propulsion/engine" + (f"[{e.index}]" if e.index else "") + "/thrust-lbs")[0])
            for e in bu.m.engines)
    out["d_alpha"] = r.state["alpha"] - j["alpha"]
    prop = bu.m.bindings.bind["elevator"]   # the surface position aeset's elevator sets (the T38's is normalised)
    jsb = j["elevator_pos"] if prop == "fcs/elevator-pos-rad" else _TRIM_FDMS[str(ac.path)][prop]
    out["d_elevator"] = float(np.ravel(env.get(prop))[0]) - jsb
    out["d_thrust"] = T / j["thrust_lbf"] - 1.0 if j["thrust_lbf"] else float("nan")
    out["thrust_lbf"] = T
    return out


ALTITUDES_M = (300.0, 2500.0, 5000.0, 8000.0, 11500.0)
LBF = 4.4482216152605


def random_states(ac, rng, n):
    """n random states inside X and U: alpha, beta (half its range), Mach 0.15..0.95 within X,
    p, q, r in +-1 rad/s, surfaces within their limits, throttle 0..1 (1/20 of them at 1)."""
    a = rng.uniform(*ac.alpha_range, n)
    b = rng.uniform(*ac.beta_range, n) * 0.5
    mach = rng.uniform(max(ac.mach_range[0], 0.15), min(ac.mach_range[1], 0.95), n)
    p, q, r = rng.uniform(-1.0, 1.0, (3, n))
    u = rng.uniform(ac.control_min, ac.control_max, (n, 4))
    u[: n // 20, 3] = ac.control_max[3]
    return a, b, mach, p, q, r, u


def sampled_states(ac, rng, per_altitude: int, mach: float, sampler, altitudes=ALTITUDES_M):
    """For each of ``altitudes`` (m): ``per_altitude`` random states from ``sampler(ac, rng, n)``
    (a, b, mach, p, q, r, u) at the condition of that altitude (``mach`` sets only the
    atmosphere's reference), with aeset's environment and its body-axis aerodynamic and thrust
    forces and moments there: yields (h, fc, (a, b, p, q, r, V), env, (F, M), (Ft, Mt))."""
    from ..atmosphere import FlightCondition

    bu = ac.model
    for h in altitudes:
        fc = FlightCondition.from_mach(h, mach, "jsbsim")
        a, b, mach_s, p, q, r, u = sampler(ac, rng, per_altitude)
        V = mach_s * fc.air.a
        controls = {"elevator": u[:, 0], "aileron": u[:, 1], "rudder": u[:, 2], "throttle": u[:, 3]}
        env, _ = bu.env_for(a, b, p, q, r, V, controls, fc, 0.0)
        yield h, fc, (a, b, p, q, r, V), env, bu.m.aero_body(env), bu.m.thrust_body(env, u[:, 3])


def force_check(ac, seed: int = 12, per_altitude: int = 100) -> dict:
    """aeset's body-axis aerodynamic and thrust forces and moments against JSBSim's at
    ``per_altitude`` random states at each of ALTITUDES_M.  Returns the largest |difference|
    over qS (forces) and qSb, qSc, qSb (moments): keys aero_force, aero_moment, thrust_force,
    thrust_moment, and n (states checked).  JSBSim is given the FCS outputs aeset computed."""
    m = ac.model.m
    orc = Oracle(m.path, len(m.engines), stepped=any(e.engine.kind == "rocket" for e in m.engines),
                 gear=1.0 if m.gear_down else 0.0, hyst_max=m.hyst_max)
    rng = np.random.default_rng(seed)
    worst = dict.fromkeys(("aero_force", "aero_moment", "thrust_force", "thrust_moment"), 0.0)
    n = 0
    ref_len = np.array([1.0, 1.0, 1.0, ac.b, ac.cbar, ac.b])
    for h, fc, (a, b, p, q, r, V), env, (F, M), (Ft, Mt) in sampled_states(ac, rng, per_altitude, 0.5, random_states):
        props = {k: env.get(k) for k in m.needed if k.startswith(("fcs/", "gear/gear-pos")) and not k.startswith("fcs/throttle")}
        pos = env.get("fcs/throttle-pos-norm") if m.engines else None
        out, back = orc.evaluate(h / FT, a, b, V / FT, p, q, r, props, throttle=pos)
        if np.abs(back[:, 0] - a).max() > 1e-9:
            raise AssertionError("JSBSim did not fly the state it was given")
        qS = (0.5 * fc.air.rho * V * V * ac.S)[:, None]
        si = np.array([LBF] * 3 + [LBF * FT] * 3)
        mine = np.concatenate([F.T, M.T], axis=1) * si / ref_len / qS
        ref = out[:, :6] * si / ref_len / qS
        worst["aero_force"] = max(worst["aero_force"], float(np.abs(mine[:, :3] - ref[:, :3]).max()))
        worst["aero_moment"] = max(worst["aero_moment"], float(np.abs(mine[:, 3:] - ref[:, 3:]).max()))
        if m.engines:
            mine = np.concatenate([Ft.T, Mt.T], axis=1) * si / ref_len / qS
            ref = out[:, 6:] * si / ref_len / qS
            worst["thrust_force"] = max(worst["thrust_force"], float(np.abs(mine[:, :3] - ref[:, :3]).max()))
            worst["thrust_moment"] = max(worst["thrust_moment"], float(np.abs(mine[:, 3:] - ref[:, 3:]).max()))
        n += per_altitude
    worst["n"] = n
    return worst
