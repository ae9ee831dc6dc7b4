"""Propeller aircraft against JSBSim (tests, docs script): thrust, torque, forces and moments at
random states, JSBSim's own steady state (FGPropulsion::GetSteadyState) as the reference.

JSBSim's steady state is a time march (0.5 s steps until the thrust changes by less than 1e-4 lbf
for 120 steps), not repeatable at throttle 0.95 and above: the states here keep throttle <= 0.8.
Imported only where JSBSim is the reference, never by the engine.
"""
from __future__ import annotations

import numpy as np

from .oracle import FT, LBF, Oracle, sampled_states

ALTITUDES_M = (300.0, 1500.0, 3000.0)
MACH = (0.08, 0.28)
THROTTLE_MAX = 0.8
SETTLE_S = 60.0
FLOOR = 10.0   # lbf, lbf ft: thrust and torque errors are relative to their size or this


def random_prop_states(ac, rng, n):
    """n random states: alpha, beta (half its range) in X, Mach 0.08..0.28, p, q, r in +-0.5
    rad/s, surfaces within their limits, throttle 0..0.8."""
    a = rng.uniform(*ac.alpha_range, n)
    b = rng.uniform(*ac.beta_range, n) * 0.5
    mach = rng.uniform(*MACH, n)
    p, q, r = rng.uniform(-0.5, 0.5, (3, n))
    u = rng.uniform(ac.control_min, ac.control_max, (n, 4))
    u[:, 3] = rng.uniform(0.0, THROTTLE_MAX, n)
    return a, b, mach, p, q, r, u


def governed(ac) -> bool:
    return any(e.engine.prop.variable and e.engine.prop.constant_speed for e in ac.model.m.engines)


def prop_force_check(ac, seed: int = 17, per_altitude: int | None = None) -> dict:
    """Largest differences from JSBSim over ``per_altitude`` random states at each of ALTITUDES_M:
    thrust and torque of each engine relative to JSBSim's (|dT| / max(|T|, FLOOR)),
    propulsive force and moment relative to the size of JSBSim's, aerodynamic force and moment
    over qS (qSb, qSc).  Governed propellers: JSBSim's reference is its own run at its rate for
    SETTLE_S with the state frozen (8 states an altitude), GetSteadyState's governor oscillates."""
    settle = SETTLE_S if governed(ac) else None
    per_altitude = per_altitude or (8 if settle else 40)
    m = ac.model.m
    orc = Oracle(m.path, len(m.engines), gear=1.0 if m.gear_down else 0.0, hyst_max=m.hyst_max)
    rng = np.random.default_rng(seed)
    sfx = [f"[{e.index}]" if e.index else "" for e in m.engines]
    read = [f"propulsion/engine{s}/{k}" for s in sfx for k in ("thrust-lbs", "propeller-torque-ftlb", "engine-rpm")]
    worst = dict.fromkeys(("thrust", "torque", "rpm", "prop_force", "prop_moment", "aero_force", "aero_moment"), 0.0)
    worst.update(unexplained=0, other_steady_state=0, jsbsim_engine_off=0)
    n = 0
    ref_len = np.array([1.0, 1.0, 1.0, ac.b, ac.cbar, ac.b])
    si = np.array([LBF] * 3 + [LBF * FT] * 3)
    for h, fc, (a, b, p, q, r, V), env, (F, M), (Ft, Mt) in sampled_states(ac, rng, per_altitude, 0.2,
                                                                             random_prop_states, ALTITUDES_M):
        mine = np.stack([env.get(name) for name in read], axis=1)
        # JSBSim's FCS and systems are off: it is given what aeset's steady FCS computed, the
        # systems' outputs too (the DHC6 sums its engines' thrust coefficients in a system)
        props = {k: env.get(k) for k in m.needed if k.startswith(("fcs/", "systems/")) and not k.startswith("fcs/throttle")}
        props.update(mixtures(m, env))
        out, back, ref = orc.evaluate(h / FT, a, b, V / FT, p, q, r, props, throttle=env.get("fcs/throttle-pos-norm"),
                                      read=read, settle=settle)
        if np.abs(back[:, 0] - a).max() > 1e-9:
            raise AssertionError("JSBSim did not fly the state it was given")
        # a windmilling propeller can have several steady speeds; JSBSim's time march settles on
        # one by its history: where it differs from aeset's, it must be a steady state of aeset's too
        same = np.ones(per_altitude, dtype=bool)
        for j, e in enumerate(m.engines):
            rj = ref[:, 3 * j + 2]
            off = rj <= 0.0   # JSBSim's engine did not run up (its start-up, not a steady state)
            worst["jsbsim_engine_off"] += int(np.sum(off & same))
            same &= ~off
            differs = np.abs(mine[:, 3 * j + 2] - rj) > 1e-3 * np.maximum(rj, 1.0)
            if np.any(differs):
                other = np.abs(e.engine.surplus(env, env.get("fcs/throttle-pos-norm"), env.values["__cg_in"],
                                                rj / e.engine.prop.gear_ratio)) < 1e-3
                worst["unexplained"] += int(np.sum(differs & ~other & same))
                worst["other_steady_state"] += int(np.sum(differs & other & same))
                same &= ~(differs & other)
        n += int(same.sum())
        if not same.any():
            continue
        for k, key in enumerate(("thrust", "torque", "rpm")):
            cols = slice(k, None, 3)
            floor = FLOOR if key != "rpm" else 1e-9
            err = np.abs(mine[same][:, cols] - ref[same][:, cols]) / np.maximum(np.abs(ref[same][:, cols]), floor)
            worst[key] = max(worst[key], float(err.max()))
        prop = np.concatenate([Ft.T, Mt.T], axis=1)[same]
        jprop = out[same][:, 6:]
        for key, cols in (("prop_force", slice(0, 3)), ("prop_moment", slice(3, 6))):
            size = np.maximum(np.linalg.norm(jprop[:, cols], axis=1), FLOOR)
            worst[key] = max(worst[key], float((np.abs(prop[:, cols] - jprop[:, cols]).max(axis=1) / size).max()))
        qS = (0.5 * fc.air.rho * V * V * ac.S)[same][:, None]
        aero = np.concatenate([F.T, M.T], axis=1)[same] * si / ref_len / qS
        jaero = out[same][:, :6] * si / ref_len / qS
        worst["aero_force"] = max(worst["aero_force"], float(np.abs(aero[:, :3] - jaero[:, :3]).max()))
        worst["aero_moment"] = max(worst["aero_moment"], float(np.abs(aero[:, 3:] - jaero[:, 3:]).max()))
    worst["n"] = n
    return worst


def mixtures(m, env) -> dict:
    """JSBSim's mixture lever of each piston engine, set to the one aeset's engine used."""
    out = {}
    for e in m.engines:
        if e.engine.kind in ("piston", "turboprop"):
            out[f"fcs/advance-pos-norm[{e.index}]"] = 1.0   # aeset's propeller lever: forward
            if e.engine.prop.variable:   # JSBSim's march starts from aeset's blade angle (only a start)
                out[f"propulsion/engine[{e.index}]/blade-angle"] = e.engine.quantity(
                    env, "blade-angle", m.throttle_position(env, e.index), env.values["__cg_in"])
        if getattr(e.engine, "kind", "") == "piston":
            thr = m.throttle_position(env, e.index)
            out[f"fcs/mixture-pos-norm[{e.index}]"] = e.engine.quantity(env, "mixture", thr, env.values["__cg_in"])
    return out


def compare_governed_trim(ac, h_m: float, vt_mps: float) -> dict:
    """A level trim of an aircraft with governed propellers beside JSBSim's do_trim(0).

    JSBSim's trim cannot settle a governor (GetSteadyState's 0.5 s steps make it oscillate:
    "udot doesn't appear to be trimmable"), so aeset trims first, and JSBSim then trims with each
    propeller in manual pitch at aeset's blade angle (at an equilibrium the governor's only part
    is that angle).  Keys as oracle.compare_level_trim, plus rpm (aeset, JSBSim)."""
    import dataclasses

    from ..atmosphere import FlightCondition
    from ..trim import trim
    from . import oracle

    path = ac.path
    h_ft = h_m / FT
    gear = 1.0 if ac.model.m.gear_down else 0.0
    fdm = oracle.trim_fdm(path, h_ft, vt_mps / FT, gear)   # the one JSBSim level_trim below trims
    try:
        fdm.run_ic()
    except Exception:   # noqa: BLE001 - JSBSim cannot run the model (fokker50: a property it lacks)
        return {"aircraft": ac.name, "altitude": h_m, "V": vt_mps, "status": "-", "aeset": None, "jsbsim": None}
    g = (fdm["accelerations/gravity-ft_sec2"] - oracle.OMEGA_EARTH ** 2 * (oracle.EARTH_A_FT + h_ft)) * FT
    fc = FlightCondition.from_speed(h_m, vt_mps, "jsbsim")
    fc = dataclasses.replace(fc, air=dataclasses.replace(fc.air, g=g))
    r = trim(ac, fc, "full", {"V": vt_mps, "gamma": 0.0, "turn_rate": 0.0, "beta": 0.0})
    out = {"aircraft": ac.name, "altitude": h_m, "V": vt_mps, "status": r.status, "aeset": r, "jsbsim": None}
    if r.x is None or not np.all(np.isfinite(list(r.state.values()))):
        return out
    one = np.ones(1)
    env, _ = ac.model.env_for(one * r.state["alpha"], 0 * one, 0 * one, 0 * one, 0 * one, one * vt_mps,
                              {k: one * v for k, v in r.controls.items()}, fc, 0.0)
    m = ac.model.m
    sfx = [f"[{e.index}]" if e.index else "" for e in m.engines]
    blades = [float(np.ravel(env.get(f"propulsion/engine{s}/blade-angle"))[0]) for s in sfx]
    lever = mixture_lever(m, env)
    j = oracle.level_trim(path, h_ft, vt_mps / FT, gear, lever, blades)
    out["jsbsim"] = j
    if j is None:
        return out
    out["d_alpha"] = r.state["alpha"] - j["alpha"]
    out["d_elevator"] = float(np.ravel(env.get("fcs/elevator-pos-rad"))[0]) - j["elevator_pos"]
    out["d_throttle"] = r.controls["throttle"] - j["throttle_cmd"]
    out["rpm"] = (float(np.ravel(env.get("propulsion/engine/propeller-rpm"))[0]), fdm["propulsion/engine/propeller-rpm"])
    return out


def mixture_lever(m, env):
    """The mixture command to give JSBSim's FCS for aeset's mixture: None (JSBSim's own, 1) where
    the model's FCS writes the mixture position itself (the c310's automatic mixture control)."""
    if any(k.startswith("fcs/mixture-pos-norm") for k in m.writers):
        return None
    mix = mixtures(m, env)
    return next((float(np.ravel(v)[0]) for k, v in mix.items() if k.startswith("fcs/mixture")), None)
