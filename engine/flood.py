"""Continuation over a grid of trims: the flood from converged neighbours, the start and the
coarse multi-start that ``compute`` runs per section or stack slice (see ``compute``'s module
docstring for the algorithm), and the per-point state they fill.  ``grid`` is a ``compute.Grid``."""
from __future__ import annotations

import functools
import itertools
import math

import numpy as np

from .errors import AesetError
from .lockstep import Lockstep
from .newton import point_results
from .status import ATTAINABLE
from .trim import TrimOptions


class Cancelled(AesetError):
    """The computation was cancelled by the caller."""

def fields(b):
    out = {"z": np.concatenate([b.x, b.u], axis=1), "status": b.status, "limit": b.limit,
           "limit_side": b.limit_side, "limit_value": b.limit_value, "iterations": b.iterations,
           "residual_norm": b.residual_norm, "converged": b.converged}
    if b.jacobian_inverse is not None:
        out["jacobian_inverse"] = b.jacobian_inverse
    if b.final_residual is not None:
        out["final_residual"] = b.final_residual
    if b.residual_deferred is not None:
        out["residual_deferred"] = b.residual_deferred
    return out


class State:
    """Per-point results while a grid is being filled."""

    def __init__(self, P, k):
        self.z = np.full((P, k), np.nan)
        for name, v in point_results(P).items():   # status, limit, limit_side, limit_value, ...
            setattr(self, name, v)
        self.converged = np.zeros(P, dtype=bool)
        self.attempted = np.zeros(P, dtype=bool)
        self.jacobian_inverse = None  # (P, k, k) Newton's last inverse Jacobians, when kept (a warm start's)
        # (P, k) the residual Newton's last evaluation gave at z (NaN: none): a drag step's A reuses its f
        self.final_residual = np.full((P, k), np.nan)
        self.deferred = np.zeros(P, dtype=bool)  # residual_norm still to evaluate at z (newton's failed_residuals)

    def keep_jacobians(self) -> None:
        self.jacobian_inverse = np.full(self.z.shape + (self.z.shape[1],), np.nan)

    def store(self, idx, r):
        """Store results; a failure never overwrites an earlier converged solution."""
        keep = r["converged"] | ~self.converged[idx]
        self.attempted[idx] = True
        i = idx[keep]
        self.z[i] = r["z"][keep]
        for k in ("status", "limit", "limit_side", "limit_value", "residual_norm", "converged"):
            getattr(self, k)[i] = r[k][keep]
        if self.jacobian_inverse is not None and "jacobian_inverse" in r:
            self.jacobian_inverse[i] = r["jacobian_inverse"][keep]
        self.final_residual[i] = r["final_residual"][keep] if "final_residual" in r else np.nan
        self.deferred[i] = r["residual_deferred"][keep] if "residual_deferred" in r else False
        self.iterations[idx] += r["iterations"].astype(np.int16)


class Progress:
    def __init__(self, callback, cancel, total):
        self.callback, self.cancel, self.total = callback, cancel, max(total, 1)

    def __call__(self, done, message=""):
        if self.cancel is not None and self.cancel.is_set():
            raise Cancelled("computation cancelled")
        if self.callback is not None:
            self.callback(min(1.0, done / self.total), message)


@functools.lru_cache(maxsize=16)
def neighbours(shape, axes=None):
    """Neighbour directions within the given axes (all by default): (flat offset, validity mask,
    is_face).  Face neighbours (one axis) come first, then diagonals (the corners of the 3 x 3
    block): with diagonals the flood reaches a point in Chebyshev rather than Manhattan
    distance, so a 40 x 40 section fills in about half as many waves.  Kept per (shape, axes),
    masks read-only: a live drag step asks three times (its flood, ``front``), 1 ms each."""
    P = math.prod(shape)
    axes = tuple(range(len(shape))) if axes is None else tuple(axes)
    grid_idx = np.unravel_index(np.arange(P), shape)
    strides = [math.prod(shape[d + 1:]) for d in range(len(shape))]
    out = []
    for steps in itertools.product((-1, 0, 1), repeat=len(axes)):
        if not any(steps):
            continue
        off = 0
        ok = np.ones(P, dtype=bool)
        for d, s_ in zip(axes, steps):
            off += s_ * strides[d]
            ok &= (grid_idx[d] + s_ >= 0) & (grid_idx[d] + s_ < shape[d])
        ok.flags.writeable = False
        out.append((off, ok, sum(map(abs, steps)) == 1))
    out.sort(key=lambda t: not t[2])
    return tuple(out)


def flood(grid, st: "State", points: np.ndarray, options: TrimOptions, progress, done_before: int,
           axes_for_neighbours: tuple[int, ...] | None = None, once: bool = False):
    """Continuation over the points (flat indices of one section or slice) from converged points.
    A point that fails is retried from each of its other converged neighbours; with ``once`` (a
    live drag step) only from neighbours that converged after its attempt."""
    nbrs = neighbours(grid.shape, axes_for_neighbours)
    member = np.zeros(grid.P, dtype=bool)
    member[points] = True
    tried = np.zeros((grid.P, len(nbrs)), dtype=bool)
    offs = np.array([nbrs[j][0] for j in range(len(nbrs))])
    free_idx = np.flatnonzero(member & ~st.converged)
    while True:
        # the free points whose choice can have changed: after the first wave only those just
        # tried (and failed) and the neighbours of those just converged; any other kept its
        # choice of none (its neighbours and its tried directions are as they were)
        if free_idx.size == 0:
            break
        chosen = np.full(free_idx.size, -1)
        best = np.full(free_idx.size, -1)
        for j, (off, ok, face) in enumerate(nbrs):
            valid = ok[free_idx] & ~tried[free_idx, j]
            nb = np.where(valid, free_idx + off, 0)
            good = valid & member[nb] & st.converged[nb]
            # prefer an attainable neighbour over a converged-but-saturated one, a face
            # neighbour over a diagonal one
            rank = np.where(good, np.where(st.status[nb] == ATTAINABLE, 3, 1) + face, 0)
            better = rank > best
            chosen = np.where(better & good, j, chosen)
            best = np.maximum(best, rank)
        sel = chosen >= 0
        if not np.any(sel):
            break
        pts = free_idx[sel]
        dirs = chosen[sel]
        tried[pts, dirs] = True
        seeds = st.z[pts + offs[dirs]]
        r = grid.solve(pts, seeds, options)
        st.store(pts, r)
        failed, newly = pts[~r["converged"]], pts[r["converged"]]
        if once:
            for j, (off, ok, _) in enumerate(nbrs):
                nb = np.where(ok[failed], failed + off, 0)
                tried[failed, j] |= ok[failed] & st.converged[nb]
        near = [newly[ok[newly]] + off for off, ok, _ in nbrs]
        free_idx = np.unique(np.concatenate([failed] + near))
        free_idx = free_idx[member[free_idx] & ~st.converged[free_idx]]
        progress(done_before + int(np.sum(st.converged[points])), "continuation")


def coarse_points(shape, points_mask=None):
    idx = []
    for n in shape:
        step = max(1, round(n / 6))
        idx.append(np.unique(np.r_[np.arange(step // 2, n, step), n // 2]))
    mesh = np.meshgrid(*idx, indexing="ij")
    return np.ravel_multi_index(tuple(m.ravel() for m in mesh), shape)


def fill(grid, st: "State", points: np.ndarray, sub_shape_axes, options: TrimOptions, progress,
          done_before: int, alternates: list, seed_first: bool):
    """Start (unless seeded already), flood, multi-start islands, flood again."""
    # multi-start on a coarse sub-grid of these points, solved with the start point (it does not
    # depend on the flood): the two share model calls
    sub = np.array(sorted(set(points[coarse_local(points, grid.shape, sub_shape_axes)])), dtype=int)
    first = [] if seed_first else [points[points.size // 2]]   # the start point: nearest the centre of the points
    starts = solve_together(grid, [(np.array(first, dtype=int), options.for_start()), (sub, options.for_multistart())])
    if not seed_first:
        st.store(np.array(first), starts[0])
    flood(grid, st, points, options, progress, done_before, sub_shape_axes)
    if sub.size:
        r = starts[1]
        newly = r["converged"] & ~st.converged[sub]
        if np.any(newly):
            st.store(sub[newly], {k: v[newly] for k, v in r.items()})
            flood(grid, st, points, options, progress, done_before, sub_shape_axes)
        # points no flood reached get their own start from a default guess: an island, or at
        # least the reason why the point is unattainable
        rest = points[~st.attempted[points]]
        if rest.size:
            r2 = grid.solve(rest, None, options)
            st.store(rest, r2)
            if np.any(r2["converged"]):
                flood(grid, st, points, options, progress, done_before, sub_shape_axes)
        # a different attainable equilibrium at a point the flood already solved
        both = (r["status"] == ATTAINABLE) & (st.status[sub] == ATTAINABLE) & ~newly
        if np.any(both):
            diff = np.max(np.abs(r["z"][both] - st.z[sub[both]]) / grid.range, axis=1)
            for i, dz, zz in zip(sub[both], diff, r["z"][both]):
                if dz > 1e-4:
                    alternates.append({"flat": int(i), "z": zz.tolist()})


def solve_together(grid, jobs) -> list[dict]:
    """``grid.solve(idx, None, options)`` of each (idx, options) of ``jobs`` (from default guesses),
    the solves advanced together so that they share model calls (``engine/lockstep.py``: the same
    results).  Grids solved with kept Jacobians or in one batch over their flight conditions (a
    warm start's) solve one job after the other."""
    if grid.warm:
        return [grid.solve(idx, None, opts) if idx.size else {} for idx, opts in jobs]
    ls = Lockstep()
    out = []
    for idx, opts in jobs:
        res: dict = {}
        out.append(res)
        for g in np.unique(grid.group[idx]):
            sel = np.flatnonzero(grid.group[idx] == g)
            prob = grid.problems[g]
            y = grid.y[idx[sel]]
            z = prob.default_guess(y)

            def part(rows, r, sel=sel, z=z, res=res, n=idx.size):
                for k, v in {"z": z[rows], **r}.items():
                    if k not in res:
                        res[k] = np.empty((n,) + v.shape[1:], v.dtype)
                    res[k][sel[rows]] = v
            ls.add(prob, y, z, opts, part)
    ls.run()
    return out


class Overlap:
    """Solves of a warm grid (``Grid(..., warm=True)``) of one flight condition from default guesses
    that run in the background of its other solves (``Grid.background``: a live exact step's coarse
    multi-start, then its default guesses, while its flood runs): each foreground solve
    (``Grid.solve`` without kept inverses) and the background ones advance together, one model call
    a round (``engine/lockstep.py``), so the background's long runs (points that never converge take
    all of their 80 or 30 iterations) share the flood's model calls instead of taking their own after
    it.  Every solve's result is the one it gets alone: its rows are evaluated and stepped as alone,
    with the inverse Jacobians kept as a warm grid's solves keep them.  A cancel (``Grid.cancel``,
    compute's) stops them between two rounds."""

    def __init__(self, grid):
        self.grid, self.problem, self.lockstep = grid, grid.problems[0], Lockstep()

    def _add(self, idx, z0, options) -> tuple:
        from .reuse import Jacobians

        y = self.grid.y[idx]
        z = self.problem.default_guess(y) if z0 is None else np.array(z0, dtype=float)
        jac = Jacobians(idx.size, self.grid.k, None, record=True)
        return self.lockstep.add(self.problem, y, z, options, lambda rows, r: None, jac=jac), z, jac

    def start(self, idx, options) -> "Background":
        """A background solve of the points idx from default guesses."""
        job = self._add(idx, None, options)
        return Background(lambda: self._finish(job))

    def _finish(self, job) -> dict:
        """The result of a solve (``Grid.solve``'s dict), advancing all until it is complete."""
        it, z, jac = job
        cancel = self.grid.cancel
        while not it.finished:
            if cancel is not None and cancel.is_set():  # a newer live target: given up within a round
                raise Cancelled("computation cancelled")
            self.lockstep.round()
        return {"z": z, **it.result(), "jacobian_inverse": jac.H}

    def solve(self, idx, z0, options) -> dict:
        """A foreground solve: ``Grid.solve(idx, z0, options)``, the background advancing with it."""
        return self._finish(self._add(idx, z0, options))


class Background:
    """A solve started by ``Grid.background``: ``finish()`` gives its result (``Grid.solve``'s dict)."""

    def __init__(self, finish):
        self.finish = finish


def coarse_local(points, shape, axes_sel):
    """Positions within ``points`` of a coarse sub-grid (points is one full section/slice)."""
    coarse = set(coarse_points(shape).tolist())
    if axes_sel is None:
        return np.array([i for i, p in enumerate(points) if p in coarse], dtype=int)
    # a slice of a stack: coarse in the slice's own axes
    idx = np.unravel_index(points, shape)
    keep = np.ones(points.size, dtype=bool)
    for d in axes_sel:
        n = shape[d]
        step = max(1, round(n / 6))
        ok = np.zeros(n, dtype=bool)
        ok[np.unique(np.r_[np.arange(step // 2, n, step), n // 2])] = True
        keep &= ok[idx[d]]
    return np.flatnonzero(keep)
