"""Flight figures at an equilibrium and handling-qualities levels after MIL-F-8785C.

Flight figures: load factors n_z, n_y (body axes, aerodynamic, docs/conventions.md), bank angle
phi, flight-path angle gamma, turn rate Omega and radius R (full system), V, Mach, dynamic
pressure, thrust (full system), omega_v, and each control's margin to its nearest limit.

Handling-qualities levels of the bare airframe (no stability augmentation) for a Class IV
(high-manoeuvrability) airplane, flight-phase Category A (default) or B, after MIL-F-8785C
(Military Specification, Flying Qualities of Piloted Airplanes, 5 November 1980):

- short period: damping ratio limits of Table IV (3.2.2.1.2) and the control anticipation
  parameter CAP = omega_sp^2 / (n/alpha) of Figures 1 (Category A) and 2 (Category B)
  (3.2.2.1.1), with n/alpha = d n_z / d alpha at the trim (g/rad);
- Dutch roll: minimum zeta_d, zeta_d omega_d and omega_d of Table VI (3.3.1.1);
- roll mode: maximum time constant (3.3.1.2);
- spiral: minimum time to double amplitude of an unstable spiral (3.3.1.3).

The numbers are those of the specification as reproduced in Nelson, Flight Stability and
Automatic Control, 2nd ed. (1998), Tables 10.1-10.3 (lateral) and the MIL-F-8785C text (short
period).  Level 4 stands for "worse than Level 3" (an unstable mode, or below the Level 3 floor);
0 means "not assessed" (the mode is coupled or not present at this point).
"""
from __future__ import annotations

import numpy as np

from .modes import DUTCH_ROLL, ROLL, SHORT_PERIOD, SPIRAL, find_mode, mode_table
from .stability import COMPLEX_TOL, UNSTABLE_TOL

NOT_ASSESSED, LEVEL_1, LEVEL_2, LEVEL_3, WORSE = 0, 1, 2, 3, 4
LEVEL_NAMES = ("not assessed", "Level 1", "Level 2", "Level 3", "worse than Level 3")
SOURCE = "MIL-F-8785C (1980), Class IV airplane, bare airframe"

# Table IV: short-period damping ratio (min, max) per level; Level 3 has a minimum only
SP_DAMPING = {"A": ((0.35, 1.30), (0.25, 2.00), (0.15, np.inf)),
              "B": ((0.30, 2.00), (0.20, 2.00), (0.15, np.inf))}
# Figures 1-2: CAP (1/(g s^2)) bounds and the minimum omega_sp (rad/s) of
# Levels 1 and 2; outside the Level 2 bounds is Level 3
SP_CAP = {"A": ((0.28, 3.6), (0.16, 10.0)), "B": ((0.085, 3.6), (0.038, 10.0))}
SP_OMEGA_MIN = {"A": (1.0, 0.6), "B": (0.0, 0.0)}
# Table VI, Class IV: (min zeta_d, min zeta_d omega_d (rad/s), min omega_d (rad/s)) per level
DR_MIN = {"A": ((0.19, 0.35, 1.0), (0.02, 0.05, 0.4), (0.02, 0.0, 0.4)),
          "B": ((0.08, 0.15, 0.4), (0.02, 0.05, 0.4), (0.02, 0.0, 0.4))}
# 3.3.1.2, Class IV: maximum roll-mode time constant (s) per level
ROLL_TAU_MAX = {"A": (1.0, 1.4, 10.0), "B": (1.4, 3.0, 10.0)}
# 3.3.1.3, Class IV: minimum time to double amplitude of an unstable spiral (s) per level
SPIRAL_T2_MIN = {"A": (12.0, 12.0, 4.0), "B": (20.0, 12.0, 4.0)}
CATEGORIES = ("A", "B")


def _check_category(category: str) -> None:
    from .errors import SpecError

    if category not in CATEGORIES:
        raise SpecError(f"unknown flight-phase category {category!r}; known: {', '.join(CATEGORIES)}")


# -- level rules, vectorised over points ------------------------------------------------------

def short_period_level(omega: np.ndarray, zeta: np.ndarray, cap: np.ndarray, category: str = "A") -> np.ndarray:
    """Level (1-4) from damping ratio (Table IV) and CAP with the omega_sp floor (Figs. 1-2): the
    worse of the two.  NaN inputs give 0 (not assessed)."""
    omega, zeta, cap = (np.asarray(a, dtype=float) for a in (omega, zeta, cap))
    damp = np.full(zeta.shape, WORSE, dtype=np.int8)
    for lvl in (3, 2, 1):
        lo, hi = SP_DAMPING[category][lvl - 1]
        damp[(zeta >= lo) & (zeta <= hi)] = lvl
    capl = np.full(cap.shape, LEVEL_3, dtype=np.int8)
    for lvl in (2, 1):
        lo, hi = SP_CAP[category][lvl - 1]
        capl[(cap >= lo) & (cap <= hi) & (omega >= SP_OMEGA_MIN[category][lvl - 1])] = lvl
    out = np.maximum(damp, capl).astype(np.int8)
    out[~(np.isfinite(omega) & np.isfinite(zeta) & np.isfinite(cap))] = NOT_ASSESSED
    return out


def dutch_roll_level(omega: np.ndarray, zeta: np.ndarray, category: str = "A") -> np.ndarray:
    """Level (1-4) of the Dutch roll from Table VI; NaN gives 0."""
    omega, zeta = np.asarray(omega, dtype=float), np.asarray(zeta, dtype=float)
    out = np.full(omega.shape, WORSE, dtype=np.int8)
    for lvl in (3, 2, 1):
        z, zw, w = DR_MIN[category][lvl - 1]
        out[(zeta >= z) & (zeta * omega >= zw) & (omega >= w)] = lvl
    out[~(np.isfinite(omega) & np.isfinite(zeta))] = NOT_ASSESSED
    return out


def roll_level(tau: np.ndarray, category: str = "A") -> np.ndarray:
    """Level of the roll mode from its time constant (s; 3.3.1.2); an unstable roll mode (tau < 0)
    is worse than Level 3."""
    tau = np.asarray(tau, dtype=float)
    out = np.full(tau.shape, WORSE, dtype=np.int8)
    for lvl in (3, 2, 1):
        out[(tau > 0) & (tau <= ROLL_TAU_MAX[category][lvl - 1])] = lvl
    out[~np.isfinite(tau)] = NOT_ASSESSED
    return out


def spiral_level(lam: np.ndarray, category: str = "A") -> np.ndarray:
    """Level of the spiral from its real eigenvalue (1/s): stable is Level 1, unstable by its time
    to double amplitude (3.3.1.3)."""
    lam = np.asarray(lam, dtype=float)
    with np.errstate(divide="ignore"):
        t2 = np.where(lam > UNSTABLE_TOL, np.log(2.0) / np.maximum(lam, 1e-300), np.inf)
    out = np.full(lam.shape, WORSE, dtype=np.int8)
    for lvl in (3, 2, 1):
        out[t2 >= SPIRAL_T2_MIN[category][lvl - 1]] = lvl
    out[~np.isfinite(lam)] = NOT_ASSESSED
    return out


# -- the equivalent second-order short period and the Dutch roll of a batch --------------------

def second_order(eigenvalues: np.ndarray, codes: np.ndarray, code: int) -> tuple[np.ndarray, np.ndarray]:
    """(omega_n, zeta) of the mode ``code`` per row: from its complex pair (the least stable one if
    several), or from two real roots of that name (omega_n^2 = l1 l2, 2 zeta omega_n = -(l1 + l2));
    NaN where neither, or where the two real roots have opposite signs."""
    w = np.asarray(eigenvalues)
    mask = np.asarray(codes) == code
    osc = mask & (w.imag > COMPLEX_TOL * np.maximum(1.0, np.abs(w)))
    real = mask & ~(np.abs(w.imag) > COMPLEX_TOL * np.maximum(1.0, np.abs(w)))
    pick = np.argmax(np.where(osc, w.real, -np.inf), axis=-1)
    lam = np.take_along_axis(w, pick[..., None], axis=-1)[..., 0]
    has_pair = osc.any(axis=-1)
    omega = np.where(has_pair, np.abs(lam), np.nan)
    zeta = np.where(has_pair, -lam.real / np.where(has_pair, np.abs(lam), 1.0), np.nan)
    two = ~has_pair & (real.sum(axis=-1) == 2)
    prod = np.prod(np.where(real, w.real, 1.0), axis=-1)
    s = np.sum(np.where(real, w.real, 0.0), axis=-1)
    ok = two & (prod > 0)
    wn = np.sqrt(np.where(ok, prod, 1.0))
    omega = np.where(ok, wn, omega)
    zeta = np.where(ok, -s / (2.0 * wn), zeta)
    return omega, zeta


def n_alpha(problem, x: np.ndarray, u: np.ndarray) -> np.ndarray:
    """d n_z / d alpha (g/rad) at fixed other states and controls, central difference, (N,)."""
    x, u = np.atleast_2d(x), np.atleast_2d(u)
    ia = problem.system.states.index("alpha")
    h = 1e-5
    xp, xm = x.copy(), x.copy()
    xp[:, ia] += h
    xm[:, ia] -= h
    N = x.shape[0]
    dyn = problem.at(np.tile(np.arange(N), 2)).dyn if hasattr(problem, "at") else problem.dyn
    out = dyn.outputs(np.concatenate([xp, xm]), np.concatenate([u, u]))["n_z"]
    return (out[:N] - out[N:]) / (2 * h)


def level_arrays(problem, x, u, eigenvalues, codes, category: str = "A") -> dict[str, np.ndarray]:
    """Short-period and Dutch-roll levels for a batch of attainable points, each (N,) int8."""
    _check_category(category)
    omega, zeta = second_order(eigenvalues, codes, SHORT_PERIOD)
    na = n_alpha(problem, x, u)
    with np.errstate(divide="ignore", invalid="ignore"):
        cap = np.where(na > 0, omega ** 2 / na, np.nan)
    sp = short_period_level(omega, zeta, cap, category)
    sp[np.isfinite(omega) & ~(zeta > 0)] = WORSE  # an unstable short period: reachable only with real roots
    wd, zd = second_order(eigenvalues, codes, DUTCH_ROLL)
    dr = dutch_roll_level(wd, zd, category)
    return {"hq_short_period": sp, "hq_dutch_roll": dr}


def empty_point_arrays(N: int, n: int) -> dict[str, np.ndarray]:
    """Per-point mode names, participation factors and levels, unset, for N points of n states."""
    return {"mode_name": np.full((N, n), -1, dtype=np.int8), "participation": np.full((N, n, n), np.nan),
            "hq_short_period": np.zeros(N, dtype=np.int8), "hq_dutch_roll": np.zeros(N, dtype=np.int8)}


def point_arrays(problem, x, u, eigenvalues, eigenvectors) -> dict[str, np.ndarray]:
    """Mode names (N, n), participation factors (N, n, n) and the short-period and Dutch-roll
    levels (N,) (Category A) of N attainable points: what a section stores per point."""
    from .modes import name_modes

    codes, P = name_modes(eigenvectors, problem.system.states, np.asarray(x)[:, problem.system.states.index("alpha")])
    return {"mode_name": codes, "participation": P, **level_arrays(problem, x, u, eigenvalues, codes)}


# -- one point ----------------------------------------------------------------------------------

def flight_figures(problem, x: np.ndarray, u: np.ndarray) -> dict:
    """Flight figures of one equilibrium (x (n,), u (m,); SI and radians)."""
    dyn, ac, cond = problem.dyn, problem.aircraft, problem.condition
    out = {k: float(v[0]) for k, v in dyn.outputs(x[None, :], u[None, :]).items()}
    V = out["V"]
    out["mach"] = V / cond.air.a
    out["qbar"] = 0.5 * cond.air.rho * V * V
    out["altitude"] = cond.altitude
    if "phi" in out:
        out["bank"] = out.pop("phi")
        out.pop("theta", None)
        thr = float(u[problem.system.controls.index("throttle")])
        at_state = getattr(ac.model, "thrust_at_state", None)   # a JSBSim engine depends on the whole state
        out["thrust"] = (at_state(problem, x, u) if at_state is not None else
                         float(np.asarray(ac.thrust(cond.altitude, np.array([out["mach"]]), np.array([thr])))[0]))
        if not np.isfinite(out["radius"]) or abs(out["turn_rate"]) < 1e-12:
            out["radius"] = None  # straight flight
    margins = {}
    n = problem.system.n
    for j, name in enumerate(problem.system.controls):
        if name == "throttle" and getattr(problem, "glide", False):
            continue   # held at 0: no thrust to set
        lo, hi = float(problem.lower[n + j]), float(problem.upper[n + j])
        val = float(u[j])
        to_lo, to_hi = val - lo, hi - val
        margins[name] = {"value": val, "min": lo, "max": hi, "margin": min(to_lo, to_hi),
                         "unit": problem.aircraft.control_unit(name),
                         "margin_fraction": min(to_lo, to_hi) / (hi - lo),
                         "nearest_limit": "min" if to_lo <= to_hi else "max"}
    out["control_margins"] = margins
    return out


def handling_qualities(problem, x: np.ndarray, u: np.ndarray, eigenvalues: np.ndarray,
                       eigenvectors: np.ndarray, *, category: str = "A") -> dict:
    """Levels of the short period, Dutch roll, roll mode and spiral at one point, with the figures
    they were judged on and the limits that applied."""
    _check_category(category)
    states = problem.system.states
    alpha = float(x[states.index("alpha")])
    rows = mode_table(eigenvalues, eigenvectors, states, alpha)
    from .modes import name_modes

    codes, _ = name_modes(np.asarray(eigenvectors)[None], states, np.array([alpha]))
    w = np.asarray(eigenvalues)[None]
    out = {"source": f"{SOURCE}, flight-phase Category {category}", "category": category,
           "level_names": list(LEVEL_NAMES)}
    omega, zeta = (float(a[0]) for a in second_order(w, codes, SHORT_PERIOD))
    na = float(n_alpha(problem, x[None, :], u[None, :])[0])
    cap = omega ** 2 / na if (np.isfinite(omega) and na > 0) else float("nan")
    sp = int(short_period_level(np.array([omega]), np.array([zeta]), np.array([cap]), category)[0])
    if np.isfinite(omega) and not zeta > 0:
        sp = WORSE
    out["short_period"] = {"level": sp, "natural_frequency": _f(omega), "damping_ratio": _f(zeta),
                           "n_alpha": na, "cap": _f(cap),
                           "limits": {"damping_ratio": [list(_inf(b)) for b in SP_DAMPING[category]],
                                      "cap": [list(b) for b in SP_CAP[category]],
                                      "omega_min": list(SP_OMEGA_MIN[category])},
                           "table": "Table IV (3.2.2.1.2), Figures 1-2 (3.2.2.1.1)"}
    wd, zd = (float(a[0]) for a in second_order(w, codes, DUTCH_ROLL))
    out["dutch_roll"] = {"level": int(dutch_roll_level(np.array([wd]), np.array([zd]), category)[0]),
                         "natural_frequency": _f(wd), "damping_ratio": _f(zd),
                         "zeta_omega": _f(wd * zd),
                         "limits": {"min_zeta_zetaomega_omega": [list(b) for b in DR_MIN[category]]},
                         "table": "Table VI (3.3.1.1)"}
    roll = find_mode(rows, "roll")
    tau = -1.0 / roll["eigenvalue"][0] if roll else float("nan")
    out["roll"] = {"level": int(roll_level(np.array([tau]), category)[0]), "time_constant": _f(tau),
                   "limits": {"max_time_constant": list(ROLL_TAU_MAX[category])}, "table": "3.3.1.2"}
    spiral = find_mode(rows, "spiral")
    lam = spiral["eigenvalue"][0] if spiral else float("nan")
    out["spiral"] = {"level": int(spiral_level(np.array([lam]), category)[0]),
                     "time_to_double": spiral["time_to_double"] if spiral else None,
                     "limits": {"min_time_to_double": list(SPIRAL_T2_MIN[category])}, "table": "3.3.1.3"}
    for k in ("short_period", "dutch_roll", "roll", "spiral"):
        out[k]["level_name"] = LEVEL_NAMES[out[k]["level"]]
    return out


def _f(v: float):
    return float(v) if np.isfinite(v) else None


def _inf(b):
    return tuple(None if not np.isfinite(v) else v for v in b)


__all__ = ["empty_point_arrays", "point_arrays", "LEVEL_NAMES", "SOURCE", "CATEGORIES", "flight_figures", "handling_qualities", "level_arrays",
           "short_period_level", "dutch_roll_level", "roll_level", "spiral_level", "second_order", "n_alpha",
           "ROLL", "SPIRAL"]
