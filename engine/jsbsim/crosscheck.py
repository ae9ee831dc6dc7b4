"""aeset's trims checked by JSBSim (tests, docs script): JSBSim's turn trim (do_trim(5)) beside
aeset's, and JSBSim's accelerations at an aeset equilibrium, for aircraft JSBSim's trim cannot
handle (rockets, gliders).

JSBSim's turn (FGTrim.cpp, setupTurn/updateRates, mode tTurn): the bank phi is held, the body
rates are those of a level turn at psidot = g tan(phi) / u_body, beta is trimmed for vdot and
the throttle for udot; aeset's equivalent is the full system with (V, gamma = 0, turn rate =
the psidot JSBSim used, phi), every other state and control free.

JSBSim's trim moves the throttle for udot, so it fails on a glider (no throttle) and on a
rocket (its propellant flow is frozen while trimming: FGPropulsion::ConsumeFuel returns in trim
mode, FGRocket::Calculate then burns the last step's flow, so "udot doesn't appear to be
trimmable").  Instead the point aeset trimmed is given to JSBSim with its FCS off, the surfaces
and throttles where aeset's steady FCS put them, at the equator heading north (as
``oracle.compare_level_trim``: aeset's gravity is JSBSim's less the centripetal term of the
Earth's rotation), and JSBSim's own accelerations are read: at an equilibrium they vanish.
A rocket's thrust needs real time steps (oracle.Oracle): three of 1e-6 s.
Imported only where JSBSim is the reference, never by the engine.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from .oracle import EARTH_A_FT, FT, OMEGA_EARTH, new_fdm, run_trim, trim_fdm

ACCELERATIONS = ("accelerations/udot-ft_sec2", "accelerations/vdot-ft_sec2", "accelerations/wdot-ft_sec2",
                 "accelerations/pdot-rad_sec2", "accelerations/qdot-rad_sec2", "accelerations/rdot-rad_sec2")
_FDMS: dict = {}


def _fdm(path):
    key = str(path)
    if key not in _FDMS:
        _FDMS[key] = new_fdm(path)
    return _FDMS[key]


def jsbsim_gravity(path, h_ft: float) -> float:
    """The gravity (ft/s^2) JSBSim's dynamics balance at the equator at altitude ``h_ft``: its
    gravity less the centripetal term of the Earth's rotation."""
    fdm = _fdm(path)
    fdm["ic/h-sl-ft"] = h_ft
    fdm["ic/lat-geod-deg"] = 0.0
    fdm["ic/vt-fps"] = 100.0
    fdm.run_ic()
    return fdm["accelerations/gravity-ft_sec2"] - OMEGA_EARTH**2 * (EARTH_A_FT + h_ft)


def condition_for(ac, h_m: float, V: float):
    """aeset's flight condition at (h_m, V m/s) with JSBSim's effective gravity."""
    from ..atmosphere import FlightCondition

    fc = FlightCondition.from_speed(h_m, V, "jsbsim")
    return dataclasses.replace(fc, air=dataclasses.replace(fc.air, g=jsbsim_gravity(ac.path, h_m / FT) * FT))


def jsbsim_accelerations(ac, result) -> np.ndarray:
    """JSBSim's (udot, vdot, wdot) (ft/s^2) and (pdot, qdot, rdot) (rad/s^2) at a full-system
    trim of a ``jsbsim:`` aircraft (``result``: a TrimResult)."""
    x, u = result.state, result.controls
    fc = result.batch.problem.condition
    bu = ac.model
    m = bu.m
    one = np.ones(1)
    env, _ = bu.env_for(one * x["alpha"], one * x["beta"], one * x["p"], one * x["q"], one * x["r"], one * x["V"],
                        {k: one * v for k, v in u.items()}, fc, 0.0)
    fdm = _fdm(ac.path)
    rocket = any(e.engine.kind == "rocket" for e in m.engines)
    fdm["simulation/models/FGFCS/enabled"] = 0
    V, a, b = x["V"] / FT, x["alpha"], x["beta"]
    fdm["ic/h-sl-ft"] = fc.altitude / FT
    fdm["ic/lat-geod-deg"] = 0.0
    fdm["ic/u-fps"], fdm["ic/v-fps"], fdm["ic/w-fps"] = V * np.cos(a) * np.cos(b), V * np.sin(b), V * np.sin(a) * np.cos(b)
    fdm["ic/p-rad_sec"], fdm["ic/q-rad_sec"], fdm["ic/r-rad_sec"] = x["p"], x["q"], x["r"]
    fdm["ic/theta-rad"], fdm["ic/phi-rad"], fdm["ic/psi-true-rad"] = x["theta"], x["phi"], 0.0
    fdm["gear/gear-pos-norm"] = fdm["gear/gear-cmd-norm"] = 0.0
    for k in m.needed:
        if k.startswith("fcs/") and not k.startswith("fcs/throttle"):
            fdm[k] = float(np.ravel(env.get(k))[0])
    if m.engines:
        pos = float(np.ravel(env.get("fcs/throttle-pos-norm"))[0])
        for e in m.engines:
            fdm[f"fcs/throttle-pos-norm[{e.index}]"] = pos
        fdm["propulsion/set-running"] = -1
    fdm.run_ic()
    if m.engines and not rocket:
        fdm.get_propulsion().get_steady_state()
        fdm.run_ic()
    if rocket:
        dt = fdm.get_delta_t()
        fdm.set_dt(1e-6)
        for _ in range(3):
            fdm.run()
        fdm.set_dt(dt)
    acc = np.array([fdm[k] for k in ACCELERATIONS])
    # JSBSim's udot, vdot, wdot are relative to the rotating Earth: remove the Coriolis term
    # -2 Omega x v (the centripetal one is in the effective gravity); at the equator heading
    # north Omega points along local north
    ned_to_body = _ned_to_body(x["theta"], x["phi"])
    uvw = np.array([fdm["ic/u-fps"], fdm["ic/v-fps"], fdm["ic/w-fps"]])
    v_ned = ned_to_body.T @ uvw
    acc[:3] += ned_to_body @ (2.0 * np.cross([OMEGA_EARTH, 0.0, 0.0], v_ned))
    return acc


def _ned_to_body(theta: float, phi: float) -> np.ndarray:
    """Direction cosines from local north-east-down to body axes at heading 0."""
    ct, st, cp, sp = np.cos(theta), np.sin(theta), np.cos(phi), np.sin(phi)
    return np.array([[ct, 0.0, -st], [sp * st, cp, sp * ct], [cp * st, -sp, cp * ct]])


def equilibrium_check(ac, h_m: float, constraints: dict) -> dict:
    """aeset's full-system trim at ``constraints`` (SI) with JSBSim's effective gravity, and
    JSBSim's accelerations there: keys status, result, acc (6,), linear_g (max |udot, vdot,
    wdot| / g), angular (max |pdot, qdot, rdot|, rad/s^2)."""
    from ..trim import trim

    fc = condition_for(ac, h_m, constraints["V"])
    r = trim(ac, fc, "full", constraints)
    out = {"status": r.status, "result": r}
    if r.x is None or not np.all(np.isfinite(list(r.state.values()))):
        return out
    acc = jsbsim_accelerations(ac, r)
    out["acc"] = acc
    out["linear_g"] = float(np.abs(acc[:3]).max() / (fc.air.g / FT))
    out["angular"] = float(np.abs(acc[3:]).max())
    return out


def turn_trim(path, h_ft: float, vt_fps: float, phi: float):
    """JSBSim's own turn trim (do_trim(5), FGTrim tTurn: bank phi held, psidot = g tan(phi) / u,
    beta trimmed by vdot, throttle by udot) at the equator heading north, level, gear up.
    Returns the trimmed values, or None when JSBSim's trim fails."""
    fdm = trim_fdm(path, h_ft, vt_fps)   # the FCS-on JSBSim of oracle.level_trim
    fdm["ic/phi-rad"] = phi
    fdm["ic/beta-rad"] = 0.0
    fdm["propulsion/set-running"] = -1
    seconds = run_trim(fdm, 5)
    if seconds is None:
        return None
    th, ph = fdm["attitude/theta-rad"], fdm["attitude/phi-rad"]
    out = {k: fdm[p] for k, p in (("alpha", "aero/alpha-rad"), ("beta", "aero/beta-rad"), ("theta", "attitude/theta-rad"),
                                   ("phi", "attitude/phi-rad"), ("vt_fps", "velocities/vt-fps"),
                                   ("q", "velocities/q-rad_sec"), ("r", "velocities/r-rad_sec"))}
    out["turn_rate"] = (out["q"] * np.sin(ph) + out["r"] * np.cos(ph)) / np.cos(th)
    out["seconds"] = seconds
    n = fdm.get_propulsion().get_num_engines()
    out["thrust_lbf"] = sum(fdm[f"propulsion/engine[{i}]/thrust-lbs"] for i in range(n))
    out["fdm"] = fdm
    return out


def compare_turn_trim(ac, h_m: float, vt_mps: float, phi: float) -> dict:
    """aeset's full-system turn trim (V, gamma = 0, the turn rate and bank JSBSim trimmed) beside
    JSBSim's do_trim(5).  Keys: status, jsbsim (None if its trim failed), d_alpha, d_beta,
    d_elevator, d_aileron, d_rudder (rad: the surface positions JSBSim's FCS produced), d_thrust."""
    from ..trim import trim

    j = turn_trim(ac.path, h_m / FT, vt_mps / FT, phi)
    out = {"aircraft": ac.name, "altitude": h_m, "V": vt_mps, "phi": phi, "jsbsim": j}
    if j is None:
        return out
    fc = condition_for(ac, h_m, j["vt_fps"] * FT)
    cons = {"V": fc.V, "gamma": 0.0, "turn_rate": j["turn_rate"], "phi": j["phi"]}
    r = trim(ac, fc, "full", cons)
    out["status"], out["aeset"] = r.status, r
    if r.x is None or not np.all(np.isfinite(list(r.state.values()))):
        return out
    bu = ac.model
    one = np.ones(1)
    x = r.state
    env, _ = bu.env_for(one * x["alpha"], one * x["beta"], one * x["p"], one * x["q"], one * x["r"], one * x["V"],
                        {k: one * v for k, v in r.controls.items()}, fc, 0.0)
    fdm = j.pop("fdm")
    for name in ("elevator", "aileron", "rudder"):
        prop = bu.m.bindings.bind[name]
        out[f"d_{name}"] = float(np.ravel(env.get(prop))[0]) - fdm[prop]
    T = sum(float(np.ravel(env.get("propulsion/engine" + (f"[{e.index}]" if e.index else "") + "/thrust-lbs"))[0])
            for e in bu.m.engines)
    out["d_alpha"] = x["alpha"] - j["alpha"]
    out["d_beta"] = x["beta"] - j["beta"]
    out["d_thrust"] = T / j["thrust_lbf"] - 1.0 if j["thrust_lbf"] else float("nan")
    return out
