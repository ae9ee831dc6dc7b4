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
from .rowops import row_all, row_max, rows_finite
from .status import ATTAINABLE, CONTROL_SATURATED, NOT_CONVERGED, SINGULAR_JACOBIAN, STATE_OUTSIDE

# Newton's cycles stopped besides the exact two-cycle check: periods, and how closely a period's
# iterates must repeat, relative to its shortest step (the cycles of bench/live.py's section repeat to
# 1e-8 of their steps; a converging point's iterates never come back closer than its steps)
CYCLE_PERIODS = (2, 3, 4)
CYCLE_RATIO = 1e-6
CYCLE_ROUNDING = 1e-13  # repeat distances (in ranges) that differ by less are equal: rounding
CYCLE_FROM = 4  # fresh steps in a row before a point is watched (its period's iterates must be fresh ones)


def newton(problem, y: np.ndarray, z: np.ndarray, options, jac=None, failed_residuals: bool = True) -> dict:
    """Iterate every row of z (N, k) towards f = 0, g = y; z is updated in place.  Returns the
    status arrays (status, limit, limit_side, limit_value, iterations, residual_norm, converged).
    ``jac``: the per-point kept inverse Jacobians (``engine/reuse.Jacobians``); None: plain Newton.
    ``failed_residuals`` False: the final residual is evaluated only at the points that stopped
    converged; the others (their status is set already) are ``residual_deferred`` with a NaN
    residual_norm, which the caller evaluates later at their z (a drag step, with its state matrix:
    a flood wave whose points all fail then takes no model call for its final residuals)."""
    it = Newton(problem, y, z, options, jac)
    while it.iterating:
        with np.errstate(all="ignore"):  # a wild iterate is caught in step, not warned about
            F, J = it.jac.evaluate(problem.at(it.active), it.active, *it.request(), options.fd_step)
        it.step(F, J)
    rows = it.due()
    if not failed_residuals:
        it.deferred[rows[~it.is_conv[rows]]] = True
        rows = rows[it.is_conv[rows]]
    with np.errstate(all="ignore"):
        F = problem.at(rows, bounds=False).residual(z[rows], y[rows]) if rows.size else np.zeros((0, z.shape[1]))
    it.settle(rows, F)
    return it.result()


class Newton:
    """One batched Newton solve taken a step at a time, so that a caller can evaluate the steps
    of several solves in one model call (``engine/lockstep.py``): while ``iterating``,
    ``request()`` gives the (z, y) of the points ``active`` whose residual and Jacobian ``step``
    takes.  A point that stops (converged or not) is ``due()`` its final residual, which
    ``settle`` takes (a point's result is complete then); ``result()`` is ``newton``'s dict."""

    def __init__(self, problem, y: np.ndarray, z: np.ndarray, options, jac=None):
        if jac is None:
            jac = Jacobians(z.shape[0], z.shape[1], None)
        N, k = z.shape
        self.problem, self.y, self.z, self.options, self.jac = problem, y, z, options, jac
        for name, v in point_results(N).items():   # status, limit, limit_side, limit_value, ...
            setattr(self, name, v)
        lower, upper, rng = problem.lower, problem.upper, problem.range
        soft_lo = lower - options.excursion * rng
        soft_hi = upper + options.excursion * rng
        self.stop_lo = np.maximum(soft_lo, problem.hard_lower)
        self.stop_hi = np.minimum(soft_hi, problem.hard_upper)
        self.active = np.arange(N)
        self.before = np.full((N, k), np.nan)  # each point's iterate two steps back (the cycle check)
        self.before3 = np.full((N, k), np.nan)  # and three steps back
        self.trail = np.full((max(CYCLE_PERIODS, default=1) + 1, N, k), np.nan)  # the last iterates (a ring)
        self.trail[0] = z
        self.run = np.zeros(N, dtype=np.int16)  # fresh steps in a row that led to the current iterate
        self.hits = np.zeros((N, len(CYCLE_PERIODS)), dtype=np.int8)  # steps in a row that repeated a period
        self.apart = np.full((N, len(CYCLE_PERIODS)), np.inf)  # each period's last repeat distance (of a hit)
        self.last = np.full((N, k), np.nan)
        self.final_residual = np.full((N, k), np.nan)  # each point's residual at its last iterate (``settle``)
        self.left = []   # points stopped since the last ``due()``
        self.is_conv = np.zeros(N, dtype=bool)
        self.deferred = np.zeros(N, dtype=bool)  # final residual left to the caller (``newton``'s failed_residuals)
        self.closed = False
        self.count = 0   # iterations taken

    @property
    def iterating(self) -> bool:
        return self.active.size > 0 and self.count < self.options.max_iterations

    def request(self) -> tuple[np.ndarray, np.ndarray]:
        return self.z[self.active], self.y[self.active]

    def step(self, F: np.ndarray, J: np.ndarray) -> None:
        """One iteration of the points ``active`` given their residuals F (A, k) and Jacobians J."""
        options, jac, system, z = self.options, self.jac, self.problem.system, self.z
        active = self.active
        k = z.shape[1]
        za = z[active]
        r = _rows(self.problem.range, active)
        lost = ~rows_finite(F)  # the equations themselves broke down
        J[lost] = np.eye(k)
        F[lost] = 0.0
        dz, singular = jac.step(active, J, -F) if jac.record else solve_stack(J, -F)
        bad = singular | ~rows_finite(dz) | lost
        rel = row_max(np.abs(dz) / r)
        factor = np.minimum(1.0, options.max_step / np.where(bad, 1.0, np.maximum(rel, 1e-300)))
        zn = za + np.where(bad[:, None], 0.0, factor[:, None] * dz)
        over = np.maximum((zn - _rows(self.stop_hi, active)) / r, (_rows(self.stop_lo, active) - zn) / r)
        out = (row_max(over) > 0) & ~bad
        retry, back = jac.judge(active, za, rel, (bad & ~lost) | out | (factor < 1.0))
        if np.any(retry):  # a kept inverse's step not taken (engine/reuse.py)
            zn[retry], bad, out = back, bad & ~retry, out & ~retry
        za = zn
        z[active] = za
        self.iterations[active] += 1
        # stopped: singular Jacobian, non-finite equations, or an iterate past the excursion band
        self.status[active[bad]] = SINGULAR_JACOBIAN
        self.status[active[lost]] = NOT_CONVERGED
        if np.any(out):
            o = active[out]
            mark_limit(system, o, za[out], over[out], za[out] > _rows(self.problem.lower, o) + 0.5 * _rows(self.problem.range, o),
                       self.status, self.limit, self.limit_side, self.limit_value)
        done = (factor >= 1.0) & (rel < options.step_tol) & ~bad & ~out & ~retry
        # a Newton step (a fresh Jacobian) that lands where the point was two or three steps before
        # (after fresh steps only), to the convergence tolerance, repeats for ever: Newton's map is
        # deterministic.  Stopped, not converged (the f16's flap switch at alpha 5 deg: the loads
        # jump across the equilibrium; period 3: points of bench/live.py's x_cg sweep past a fold)
        fresh = ~(jac.kept[active] | retry | bad | out | done)
        before, before3 = self.before[active], self.before3[active]
        cycles = fresh & ((row_max(np.abs(za - before) / r) <= options.step_tol)
                          | (row_max(np.abs(za - before3) / r) <= options.step_tol))
        cycles |= self._repeats(active, za, fresh, r)
        keep = fresh[:, None]
        self.before3[active] = np.where(keep, before, np.nan)
        self.before[active], self.last[active] = np.where(keep, self.last[active], np.nan), za
        self.is_conv[active[done]] = True
        stops = bad | out | done | cycles
        self.left.append(active[stops])
        self.active = active[~stops]
        self.count += 1

    def _repeats(self, active, za, fresh, r) -> np.ndarray:
        """The points (of ``active``, at their new iterates za) that went round a cycle of period p
        in ``CYCLE_PERIODS`` twice by fresh steps: each of their last p iterates came within
        ``CYCLE_RATIO`` of its step of the one p steps before it (counted step by step in ``hits``,
        from a point's ``CYCLE_FROM``-th fresh step in a row on: most points have converged by then).
        Newton's map is deterministic; a point on such a cycle (steps of a tenth of the ranges that
        repeat to 1e-9, the f16-sl's discontinuous tables: period 2 and 3) would run to the
        iteration limit and end not converged, as it does when stopped here."""
        L = self.trail.shape[0]
        t = self.count + 1  # the index of the new iterates
        self.trail[t % L, active] = za
        run = np.where(fresh, self.run[active] + 1, 0)
        self.run[active] = run
        out = np.zeros(active.size, dtype=bool)
        cand = np.flatnonzero(run >= CYCLE_FROM)
        young = active[run < CYCLE_FROM]
        self.hits[young], self.apart[young] = 0, np.inf
        if cand.size == 0 or not CYCLE_PERIODS:
            return out
        pts, rc = active[cand], r if np.ndim(r) == 1 else r[cand]
        back = self.trail[((t - np.arange(1, L)) % L)[:, None], pts[None, :]]  # z_t-1, ..., z_t-L+1
        d = np.max(np.abs(za[cand][None] - back) / rc, axis=-1)  # (L - 1, C): |z_t - z_t-j|, j = 1, 2, ...
        hits, apart = self.hits[pts], self.apart[pts]
        for i, p in enumerate(CYCLE_PERIODS):
            # a hit: the iterate repeats the one p steps back to CYCLE_RATIO of its step, and not
            # farther than at the last hit (beyond rounding): a point leaving an unstable cycle of
            # Newton's map (the repeats growing step by step) is not stopped; it may still converge
            near = d[p - 1] <= CYCLE_RATIO * d[0]
            hit = near & (d[p - 1] <= apart[:, i] + CYCLE_ROUNDING)
            hits[:, i] = np.where(hit, hits[:, i] + 1, 0)
            apart[:, i] = np.where(hit, d[p - 1], np.where(near, d[p - 1], np.inf))
            out[cand] |= hits[:, i] >= p
        self.hits[pts], self.apart[pts] = hits, apart
        return out

    def due(self) -> np.ndarray:
        """The points whose final residual is due: stopped since the last call, and once the
        iterations are over the points still active."""
        out, self.left = self.left, []
        if not self.iterating and not self.closed:
            out.append(self.active)
            self.closed = True
        return np.concatenate(out) if out else np.zeros(0, dtype=int)

    @property
    def finished(self) -> bool:
        return self.closed and not self.left

    def settle(self, rows: np.ndarray, F: np.ndarray) -> None:
        """The final status of the points rows, given their residuals F (R, k)."""
        options, z = self.options, self.z
        residual_norm = self.residual_norm
        lower, upper, rng = self.problem.lower, self.problem.upper, self.problem.range
        residual_norm[rows] = row_max(np.abs(F)) if rows.size else 0.0
        self.final_residual[rows] = F
        conv = rows[self.is_conv[rows]]
        if conv.size:
            rn = residual_norm[conv]
            ok = np.isfinite(rn) & (rn <= options.residual_tol)
            zc = z[conv]
            lo_c, hi_c, r_c = _rows(lower, conv), _rows(upper, conv), _rows(rng, conv)
            excess = np.maximum((zc - hi_c) / r_c, (lo_c - zc) / r_c)
            inside = row_all(excess < 0)
            self.status[conv[ok & inside]] = ATTAINABLE
            sat = ok & ~inside
            if np.any(sat):
                above = zc > lo_c + 0.5 * r_c
                mark_limit(self.problem.system, conv[sat], zc[sat], excess[sat], above[sat], self.status, self.limit,
                           self.limit_side, self.limit_value)

    def result(self, rows=None) -> dict:
        """``newton``'s dict, of the points rows (None: all).  ``final_residual`` (N, k): the residual
        [f; g - y] at the iterate each point ended on (z as it is now), as ``settle`` got it: its f is
        a drag step's base row of the state matrix (``linearise.state_matrix``'s ``f0``)."""
        rn = self.residual_norm
        converged = self.is_conv & np.isfinite(rn) & (rn <= self.options.residual_tol)
        out = dict(status=self.status, limit=self.limit, limit_side=self.limit_side, limit_value=self.limit_value,
                   iterations=self.iterations, residual_norm=rn, converged=converged,
                   final_residual=self.final_residual, residual_deferred=self.deferred)
        return out if rows is None else {k: v[rows] for k, v in out.items()}


def point_results(N: int) -> dict:
    """Per-point result arrays before any iteration: not converged, no limit, no iterations."""
    return {"status": np.full(N, NOT_CONVERGED, dtype=np.int8), "limit": np.full(N, -1, dtype=np.int8),
            "limit_side": np.zeros(N, dtype=np.int8), "limit_value": np.full(N, np.nan),
            "iterations": np.zeros(N, dtype=np.int16), "residual_norm": np.full(N, np.nan)}


def _rows(a, idx):
    """A bound shared by all points (k,) or per point (N, k): the rows idx."""
    return a if a.ndim == 1 else a[idx]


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
