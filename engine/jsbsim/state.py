"""The state's JSBSim properties for a batch of points (English units, JSBSim's names): what a
model's functions read of alpha, beta, the rates, the airspeed and the air (engine/jsbsim/model.py
evaluates them; derived ones are computed only when a model reads them)."""
from __future__ import annotations

import numpy as np

from . import atmosphere as jatm
from ..units import FT, LBF

SLUG_FT3 = LBF / FT / FT**3     # kg/m^3 per slug/ft^3


def state_inputs(model, alpha, beta, p, q, r, V_mps, altitude_m, weight_lb=None,
                 rho=None, a=None, T=None) -> dict:
    """The state's JSBSim properties (English units) for arrays of points at one altitude, air
    from JSBSim's standard atmosphere; or given rho (kg/m^3), a (m/s), T (K), per point too."""
    h = altitude_m / FT
    if rho is not None:   # arrays (N,) too: the points' own conditions (trim.TrimProblem.over)
        air = {"rho": rho / SLUG_FT3, "a": a / FT, "T": T * 1.8}
        air["P"] = air["rho"] * jatm.R_ENG * air["T"]
    else:
        air = jatm.air_english(h)
    V = np.asarray(V_mps, dtype=float) / FT
    alpha = np.asarray(alpha, dtype=float)
    beta = np.asarray(beta, dtype=float)
    mach = V / air["a"]
    rho = air["rho"]
    kt = 1.0 / 1.6878098571011957
    wlb = model.mass.weight_lb if weight_lb is None else weight_lb
    out = {
        "aero/alpha-rad": alpha, "aero/beta-rad": beta, "velocities/mach": mach, "velocities/vt-fps": V,
        "aero/qbar-psf": 0.5 * rho * V * V, "aero/bi2vel": model.b / (2.0 * V), "aero/ci2vel": model.cbar / (2.0 * V),
        "velocities/p-aero-rad_sec": p, "velocities/q-aero-rad_sec": q, "velocities/r-aero-rad_sec": r,
        "velocities/p-rad_sec": p, "velocities/q-rad_sec": q, "velocities/r-rad_sec": r,
        "atmosphere/rho-slugs_ft3": rho, "atmosphere/density-altitude": h, "atmosphere/T-R": air["T"],
        "atmosphere/P-psf": air["P"], "atmosphere/a-fps": air["a"], "atmosphere/sigma": rho / jatm.RHO_SL,
        "position/h-sl-ft": h, "position/h-agl-ft": h, "aero/h_b-mac-ft": h / model.b, "aero/h_b-cg-ft": h / model.b,
        "inertia/weight-lbs": wlb, "inertia/mass-slugs": wlb / 32.174049,
        "aero/alpha-wing-rad": lambda: alpha + model.iw,
    }
    # derived inputs computed only when a model reads them
    trig = lambda: (np.cos(alpha), np.sin(alpha), np.cos(beta), np.sin(beta))  # noqa: E731
    uvw = {"u": lambda t: V * t[0] * t[2], "v": lambda t: V * t[3], "w": lambda t: V * t[1] * t[2]}
    for k, f in uvw.items():
        out[f"velocities/{k}-aero-fps"] = out[f"velocities/{k}-fps"] = (lambda f=f: f(trig()))
    out["aero/Re"] = lambda: V * model.cbar * rho * (198.72 + air["T"]) / (2.26969e-08 * air["T"] ** 1.5)  # Sutherland
    out["aero/alpha-deg"] = lambda: np.degrees(alpha)
    out["aero/beta-deg"] = lambda: np.degrees(beta)
    out["aero/qbarUW-psf"] = lambda: 0.5 * rho * V * V * np.cos(beta) ** 2
    out["aero/qbarUV-psf"] = lambda: 0.5 * rho * V * V * (1.0 - (np.sin(alpha) * np.cos(beta)) ** 2)
    vc = lambda: jatm.calibrated_airspeed_fps(mach, air["P"])  # noqa: E731
    out["velocities/vc-fps"] = vc
    out["velocities/vc-kts"] = lambda: vc() * kt
    out["velocities/ve-fps"] = lambda: V * np.sqrt(rho / jatm.RHO_SL)
    out["velocities/ve-kts"] = lambda: V * np.sqrt(rho / jatm.RHO_SL) * kt
    return out
