"""The batched Newton-Raphson of the constrained trim (``trim.TrimProblem.solve``).

Unknowns z = (x, u), n + m of them, for N points at once; each iteration takes the residual
and its forward-difference Jacobian of the still active points in one vectorised call
(``TrimProblem.residual_jacobian``), limits the step, and stops a point when it converged,
its Jacobian is singular, its equations broke down, or it left X x U by more than the allowed
excursion.  The region may differ from point to point (a problem over several flight
conditions: V's interval follows each point's speed of sound): ``problem.at(rows)`` is the
problem of those points, and its bounds are per point or shared.
"""
from __future__ import annotations

import numpy as np

from .reuse import Jacobians
from .status import ATTAINABLE, CONTROL_SATURATED, NOT_CONVERGED, SINGULAR_JACOBIAN, STATE_OUTSIDE


def newton(problem, y: np.ndarray, z: np.ndarray, options, jac=None) -> dict:
    """Iterate every row of z (N, k) towards f = 0, g = y; z is updated in place.  Returns the
    status arrays (status, limit, limit_side, limit_value, iterations, residual_norm, converged).
    ``jac``: the per-point kept inverse Jacobians (``engine/reuse.Jacobians``); None: plain Newton."""
    if jac is None:
        jac = Jacobians(z.shape[0], z.shape[1], None)
    N, k = z.shape
    status = np.full(N, NOT_CONVERGED, dtype=np.int8)
    limit = np.full(N, -1, dtype=np.int8)
    side = np.zeros(N, dtype=np.int8)
    limit_value = np.full(N, np.nan)
    iterations = np.zeros(N, dtype=np.int16)
    residual_norm = np.full(N, np.nan)
    rows = lambda a, idx: a if a.ndim == 1 else a[idx]  # noqa: E731  shared (k,) or per point (N, k)
    lower, upper, rng = problem.lower, problem.upper, problem.range
    soft_lo = lower - options.excursion * rng
    soft_hi = upper + options.excursion * rng
    stop_lo = np.maximum(soft_lo, problem.hard_lower)
    stop_hi = np.minimum(soft_hi, problem.hard_upper)
    system = problem.system
    active = np.arange(N)
    before = np.full((N, k), np.nan)  # each point's iterate two steps back (the cycle check)
    last = np.full((N, k), np.nan)
    converged_idx = []
    for _ in range(options.max_iterations):
        if active.size == 0:
            break
        za, ya = z[active], y[active]
        r = rows(rng, active)
        with np.errstate(all="ignore"):  # a wild iterate is caught below, not warned about
            F, J = jac.evaluate(problem.at(active), active, za, ya, options.fd_step)
        lost = ~np.all(np.isfinite(F), axis=1)  # the equations themselves broke down
        J[lost] = np.eye(k)
        F[lost] = 0.0
        dz, singular = jac.step(active, J, -F) if jac.record else solve_stack(J, -F)
        bad = singular | ~np.all(np.isfinite(dz), axis=1) | lost
        rel = np.max(np.abs(dz) / r, axis=1)
        factor = np.minimum(1.0, options.max_step / np.where(bad, 1.0, np.maximum(rel, 1e-300)))
        zn = za + np.where(bad[:, None], 0.0, factor[:, None] * dz)
        over = np.maximum((zn - rows(stop_hi, active)) / r, (rows(stop_lo, active) - zn) / r)
        out = (np.max(over, axis=1) > 0) & ~bad
        retry, back = jac.judge(active, za, rel, (bad & ~lost) | out | (factor < 1.0))
        if np.any(retry):  # a kept inverse's step not taken (engine/reuse.py)
            zn[retry], bad, out = back, bad & ~retry, out & ~retry
        za = zn
        z[active] = za
        iterations[active] += 1
        # stopped: singular Jacobian, non-finite equations, or an iterate past the excursion band
        status[active[bad]] = SINGULAR_JACOBIAN
        status[active[lost]] = NOT_CONVERGED
        if np.any(out):
            o = active[out]
            mark_limit(system, o, za[out], over[out], za[out] > rows(lower, o) + 0.5 * rows(rng, o),
                       status, limit, side, limit_value)
        done = (factor >= 1.0) & (rel < options.step_tol) & ~bad & ~out & ~retry
        # a Newton step (a fresh Jacobian) that lands where the point was two steps before, to the
        # convergence tolerance, repeats for ever: Newton's map is deterministic.  Stopped, not
        # converged (the f16's flap switch at alpha 5 deg: the loads jump across the equilibrium)
        fresh = ~(jac.kept[active] | retry | bad | out | done)
        cycles = fresh & (np.max(np.abs(za - before[active]) / r, axis=1) <= options.step_tol)
        before[active], last[active] = np.where(fresh[:, None], last[active], np.nan), za
        converged_idx.append(active[done])
        active = active[~(bad | out | done | cycles)]
    conv = np.concatenate(converged_idx) if converged_idx else np.zeros(0, dtype=int)
    if conv.size:
        F = problem.at(conv, bounds=False).residual(z[conv], y[conv])
        rn = np.max(np.abs(F), axis=1)
        residual_norm[conv] = rn
        ok = np.isfinite(rn) & (rn <= options.residual_tol)
        zc = z[conv]
        lo_c, hi_c, r_c = rows(lower, conv), rows(upper, conv), rows(rng, conv)
        excess = np.maximum((zc - hi_c) / r_c, (lo_c - zc) / r_c)
        inside = np.all(excess < 0, axis=1)
        status[conv[ok & inside]] = ATTAINABLE
        sat = ok & ~inside
        if np.any(sat):
            above = zc > lo_c + 0.5 * r_c
            mark_limit(system, conv[sat], zc[sat], excess[sat], above[sat], status, limit, side, limit_value)
    stopped = np.setdiff1d(np.arange(N), conv)
    if stopped.size:
        with np.errstate(all="ignore"):
            F = problem.at(stopped, bounds=False).residual(z[stopped], y[stopped])
        residual_norm[stopped] = np.max(np.abs(F), axis=1)
    converged = np.zeros(N, dtype=bool)
    converged[conv] = np.isfinite(residual_norm[conv]) & (residual_norm[conv] <= options.residual_tol)
    return dict(status=status, limit=limit, limit_side=side, limit_value=limit_value, iterations=iterations,
                residual_norm=residual_norm, converged=converged)


def mark_limit(system, idx, z, excess, above, status, limit, side, limit_value):
    """Record the variable furthest outside its interval for each point of idx.  ``above``:
    each variable is on the max side of its interval (above its middle; a value exactly on its
    max is there too, which ``z > upper`` missed)."""
    j = np.argmax(excess, axis=1)
    rows = np.arange(idx.size)
    n = system.n
    status[idx] = np.where(j >= n, CONTROL_SATURATED, STATE_OUTSIDE)
    limit[idx] = j
    side[idx] = np.where(above[rows, j], 1, -1)
    limit_value[idx] = z[rows, j]


def solve_stack(J: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Solve J dz = b for a stack; singular systems give NaN rows and a True flag."""
    singular = np.zeros(J.shape[0], dtype=bool)
    try:
        dz = np.linalg.solve(J, b[..., None])[..., 0]
    except np.linalg.LinAlgError:
        dz = np.empty_like(b)
        for i in range(J.shape[0]):
            try:
                dz[i] = np.linalg.solve(J[i], b[i])
            except np.linalg.LinAlgError:
                dz[i] = np.nan
                singular[i] = True
    return dz, singular
