"""Warm start: solve a section, line or stack seeded from an existing one on the same grid.

Dragging a flight condition (Mach, altitude, x_cg, the rotor momentum) or a section's fixed
value moves every equilibrium a little; the section already computed is then a far better seed
than the cold start's single default guess and the waves of continuation from it.

Algorithm (``warm_fill``):
1. Seed: every grid point that was attainable in ``warm`` is trimmed from its own old solution,
   all in one batched Newton solve.
   When ``warm`` was itself warm-started from a section that differs from it in the one value
   that differs between ``warm`` and the new section (a drag along one slider), each seed is
   extrapolated along that value (``engine/predictor.py``: a parabola or a line through the
   solutions of the last sections along it); the Newton iteration then starts orders of the step
   closer (an x_cg step's seeds on ``bench/live.py``'s section: 1e-6 of a range from the
   solutions instead of 1e-2; the same labels).
2. Fallback: points whose seed failed, or that had none, are reached by the usual flood from
   converged neighbours (``flood.flood``, all axes), then points no flood reached get a
   default-guess trim (so each has a reason), as a cold compute does.
3. Islands and other branches: the cold compute's coarse multi-start (a bounded number of
   iterations from default guesses) runs too.  New islands are flooded from it.  Where it finds
   another attainable equilibrium at a coarse point than the one stored there, the stored one
   (the warm seed's, continued from the warm section) stays on the grid and the multi-start's is
   kept in ``Section.alternates``, as a cold compute keeps its flood's one and lists the
   multi-start's (``tests/test_alternates.py``: seeded past the F/A-18's lift peak, the grid
   holds the post-stall trims, the alternates the pre-stall ones).  Only a warm-seeded point
   whose solution jumps from all its converged face neighbours' (by more than 0.2 of a range:
   its seed alone crossed to another branch, typically at a fold) is re-solved from a neighbour,
   as the cold compute's flood would reach it; if that gives another equilibrium, the grid takes
   it and the warm one becomes the alternate (``"source": "warm"``).  Those points are counted
   in ``attrs["warm_branch_points"]``.

A drag step (``step``, ``compute(..., multistart=False)``) leaves out 3 and solves to the looser
``DRAG_TOL`` in at most ``DRAG_ITERATIONS``; the explorer follows it with the exact step on release.

Warm and cold results are the same set to within the multi-start's reach: ``bench/live.py``
measures the label agreement over Mach and x_cg sweeps, ``tests/test_live.py`` asserts it.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from . import front
from .predictor import predicted_seeds, seed_slope
from .errors import SpecError
from .rowops import rows_finite
from .status import Status

ATTAINABLE = Status.ATTAINABLE
# a drag step's Newton tolerances (steps relative to the ranges, residual): its classes need far
# less than the exact step's 1e-10 and 1e-9, which the exact step then reaches in one or two steps.
# 2e-6 rather than 1e-6: a Mach step of bench/live.py's section then stops its seeds after one
# Newton step (3.8 model calls a step instead of 5.2), with the same labels over both sweeps
DRAG_TOL = 2e-6
# and at most this many Newton iterations: a predicted seed converges in one to three, a point that
# has not after 12 has lost its equilibrium (the same labels over bench/live.py's sweeps as with 30)
DRAG_ITERATIONS = 12
# a drag step's seeds get at most this many: over both sweeps of bench/live.py 15 of 43,700
# converged seeds took 5 (the flood then reaches them from their neighbours), none more, while the
# seeds of points that lost their equilibrium ran 6 or 8 before they stopped, and the step's flood
# waited for them (x_cg sweep: 12.1 -> 11.3 model calls a step, the same labels)
SEED_ITERATIONS = 4
# a drag step's solves evaluate the final residual only at points that stopped converged; the
# failed ones' (their residual_norm) ride in the state matrix's model call (``compute._assemble``):
# a flood wave whose points all fail, most x_cg steps of bench/live.py, then takes one model call
# less.  Every array of the step the same bit for bit (``tests/test_live.py``)
DEFER_FAILED_RESIDUALS = True


def drag_options(options):
    """The Newton options of a drag step (``compute(..., multistart=False)``): ``DRAG_TOL`` at least."""
    return replace(options, step_tol=max(options.step_tol, DRAG_TOL), residual_tol=max(options.residual_tol, DRAG_TOL),
                   max_iterations=min(options.max_iterations, DRAG_ITERATIONS))


def check_compatible(grid, warm) -> None:
    """A warm-start section must have the same grid shape, system and states as the new one."""
    if tuple(warm.shape) != tuple(grid.shape):
        raise SpecError(f"warm start: grid {tuple(warm.shape)} differs from the new grid {tuple(grid.shape)}")
    if tuple(warm.states) != tuple(grid.system.states) or tuple(warm.controls) != tuple(grid.system.controls):
        raise SpecError(f"warm start: the section is of another system ({warm.attrs.get('system')!r})")


def warm_seeds(grid, warm) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """Flat indices of the seeded points, their (x, u) seeds, (k,) rows, and the inverse Jacobians
    they were found with (k, k; NaN: none) or None: every converged point of a section computed in
    this process (``Section.seeds``, ``Section.jacobian_inverses``; extrapolated along its
    ``seed_slope``, ``predicted_seeds``), else (a section read from a file) its attainable points."""
    P = grid.P
    if warm.seeds is not None and warm.seeds.shape == (P, grid.k):
        idx = np.flatnonzero(rows_finite(warm.seeds))
        jac = warm.jacobian_inverses
        jac = jac[idx] if jac is not None and jac.shape == (P, grid.k, grid.k) else None
        z = predicted_seeds(grid, warm)
        return idx, (warm.seeds if z is None else z)[idx], jac
    x = np.asarray(warm.data["x"], dtype=float).reshape(P, -1)
    u = np.asarray(warm.data["u"], dtype=float).reshape(P, -1)
    z = np.concatenate([x, u], axis=1)
    ok = (np.asarray(warm.data["status"]).reshape(P) == ATTAINABLE) & rows_finite(z)
    idx = np.flatnonzero(ok)
    return idx, z[idx], None


def problem_over(grid, idx: np.ndarray):
    """One problem over the flight conditions of grid points ``idx`` (``TrimProblem.over``)."""
    from .trim import TrimProblem

    return TrimProblem.over(grid.aircraft, [grid.problems[g].condition for g in grid.group[idx]], grid.system,
                            grid.names)


def solve_over(grid, idx: np.ndarray, z0, options, jacobian_inverse=None) -> dict:
    """``Grid.solve`` as one Newton batch over the points' flight conditions (``TrimProblem.over``)
    instead of one batch per condition: a section with an altitude or Mach axis has tens of them,
    and a warm start's iterations are so few that the per-batch cost dominated (a drag step of the
    40 x 40 reduced f16-sl alpha x altitude section: 0.45-1.0 s CPU -> 0.14-0.27 s, the same trims;
    load 6, 2026-12-19).  Each point's iteration is the same as in its condition's batch."""
    from .flood import fields

    return fields(problem_over(grid, idx).solve(grid.y[idx], z0, options, linearize_result=False, jacobian_inverse=jacobian_inverse,
                             record_jacobian=grid.warm, failed_residuals=grid.failed_residuals))


def warm_fill(grid, st, warm, options, progress, alternates: list, flood, multistart_points,
              step: bool = False) -> tuple[int, dict | None]:
    """Fill ``st`` for every grid point from ``warm`` (see the module docstring); returns the
    number of points where the warm start followed another branch than the continuation, and
    (a drag step) its failed front tries (``engine/front.py``, for ``Section.front_tries``).
    ``step``: a live drag step (no multi-start points): the flood tries a failing point from
    one neighbour (again only from neighbours that converge later), leaves out front points that
    keep failing (``front.unchanged``), and points that neither a seed nor the flood reaches keep
    the reason ``warm`` gave them, instead of a default-guess trim."""
    check_compatible(grid, warm)
    points = np.arange(grid.P)
    idx, seeds, jac = warm_seeds(grid, warm)
    if not grid.warm:
        raise ValueError("warm_fill needs a warm start's grid: Grid(spec, aircraft, warm=True)")
    st.keep_jacobians()
    if idx.size:
        seed_options = replace(options, max_iterations=min(options.max_iterations, SEED_ITERATIONS)) if step else options
        st.store(idx, grid.solve(idx, seeds, seed_options, jacobian_inverse=jac))
    warm_z = st.z.copy()
    warm_ok = st.status == ATTAINABLE
    progress(int(np.sum(st.converged)), "warm start")
    if not np.any(st.converged):  # nothing carried over: a cold start
        centre = np.array([grid.P // 2])
        st.store(centre, grid.solve(centre, None, options.for_start()))
    if step:  # front points that keep failing are left out a step or two (engine/front.py)
        skipped = front.unchanged(grid, st, warm.front_tries)
        flood(grid, st, np.setdiff1d(points, skipped), options, progress, 0, None, once=True)
        _keep_reasons(grid, st, warm, points[~st.attempted])
        return 0, front.record(grid, st, warm.front_tries, skipped)
    # the coarse multi-start of a cold compute: islands, and the branch continuation would take;
    # each phase starts with a progress call, where a cancel (a newer live target) stops it.  It and
    # the default guesses of the points the flood leaves (a superset of those the multi-start's own
    # flood leaves) run in the background of the flood (Grid.background: the same results)
    sub = multistart_points
    started = grid.background(sub, options.for_multistart()) if sub.size else None
    flood(grid, st, points, options, progress, 0, None)
    rest0 = points[~st.attempted]
    guesses = grid.background(rest0, options) if rest0.size else None
    progress(int(np.sum(st.converged)), "multi-start")
    if sub.size:
        r = started.finish()
    else:
        r = {"converged": np.zeros(0, bool), "status": np.zeros(0, np.int8), "z": np.zeros((0, grid.k))}
    newly = r["converged"] & ~st.converged[sub]
    if np.any(newly):
        st.store(sub[newly], {k: v[newly] for k, v in r.items()})
        flood(grid, st, points, options, progress, 0, None)
    rest = points[~st.attempted]
    progress(int(np.sum(st.converged)), "default guesses")
    if rest.size:
        r2 = guesses.finish()
        r2 = {k: v[np.searchsorted(rest0, rest)] for k, v in r2.items()}
        st.store(rest, r2)
        if np.any(r2["converged"]):
            flood(grid, st, points, options, progress, 0, None)
    both = (r["status"] == ATTAINABLE) & (st.status[sub] == ATTAINABLE) & ~newly
    moved = 0
    if np.any(both):
        diff = np.max(np.abs(r["z"][both] - st.z[sub[both]]) / grid.range, axis=1)
        far = sub[both][diff > 1e-4]
        zz_far = r["z"][both][diff > 1e-4]
        progress(int(np.sum(st.converged)), "other branches")
        moved = _follow_continuation(grid, st, far, zz_far, warm_z, warm_ok, options, alternates, flood)
    return moved, None


def warm_section(sec, grid, warm, options, moved: int, tries: dict | None) -> None:
    """What a warm-started section ``sec`` records: that it was, its points on another branch, its
    Newton options (a drag step's are looser, ``drag_options``), and in memory its ``seed_slope``
    and (a drag step) its failed front tries (``engine/front.py``)."""
    sec.attrs.update(warm_start=1, warm_branch_points=int(moved), options=options.as_dict())
    sec.seed_slope, sec.front_tries = seed_slope(grid, warm, sec.seeds), tries


def point_analysis_data(sec, spec, aircraft) -> dict:
    """The point analysis a section computed with ``point_analysis=False`` left out, as the data
    arrays to put in ``sec.data`` (B, eigenvectors, mode names, participation, levels, breakpoint
    flags, with A, eigenvalues and classes recomputed the same way, so equal); {} if it has it.
    Then ``del sec.attrs["point_analysis"]``.  The explorer shows an exact live section on its
    classes first and completes it after (``app/live_steps.py``)."""
    from .compute import Grid
    from .linearise import empty_linearization

    if sec.attrs.get("point_analysis", 1):
        return {}
    grid = Grid(spec, aircraft)
    n, m = grid.system.n, grid.system.m
    x, u = sec.data["x"].reshape(grid.P, n), sec.data["u"].reshape(grid.P, m)
    att = np.flatnonzero(np.asarray(sec.data["status"]).reshape(grid.P) == ATTAINABLE)
    lin = empty_linearization(grid.P, n, m)
    linearise_points(grid, lin, att, x, u, True)
    return {k: v.reshape(grid.shape + v.shape[1:]) for k, v in lin.items()}


def linearise_points(grid, lin: dict, att: np.ndarray, x: np.ndarray, u: np.ndarray, point_analysis: bool,
                     drag: bool = False, f0: np.ndarray | None = None, due=None):
    """``fill_linearization`` of the grid points ``att`` (flat; x, u (P, n), (P, m)) into ``lin``:
    per flight condition, or (a warm start's grid without ``point_analysis``: a drag step, A,
    eigenvalues and classes only) in one batch over all of them, as ``solve_over`` solves them.
    ``drag``: a drag step (its A with the rates' columns by forward differences, ``linearise.DRAG_FORWARD``);
    ``f0`` (P, n): f(x, u) from the points' final residuals, the forward differences' base rows
    (``linearise.state_matrix``; not used unless every point of ``att`` has a finite one).  ``due``
    (flat indices, z (R, k)): points whose residuals (R, k) are returned, evaluated in the state
    matrix's model call when all are of one flight condition (a drag step's failed points, whose
    Newton left them out: ``newton``'s failed_residuals), else in one call of their own."""
    from .linearise import fill_linearization

    if f0 is not None and not rows_finite(f0[att]).all():
        f0 = None
    if due is not None and due[0].size:
        pts, z = due
        both = np.unique(grid.group[np.concatenate([att, pts])])
        if both.size > 1 or point_analysis or att.size == 0:  # their own call
            linearise_points(grid, lin, att, x, u, point_analysis, drag, f0)
            prob = grid.problems[both[0]] if both.size == 1 else problem_over(grid, pts)
            return prob.residual(z, grid.y[pts])
        g = both[0]
        return fill_linearization(lin, att, grid.problems[g], x[att], u[att], point_analysis=False, drag=drag,
                                  f0=None if f0 is None else f0[att], extra=(z, grid.y[pts]))
    groups = np.unique(grid.group[att])
    if groups.size > 1 and grid.warm and not point_analysis:
        fill_linearization(lin, att, problem_over(grid, att), x[att], u[att], point_analysis=False, drag=drag,
                           f0=None if f0 is None else f0[att])
        return
    for g in groups:
        i = att[grid.group[att] == g]
        fill_linearization(lin, i, grid.problems[g], x[i], u[i], point_analysis=point_analysis, drag=drag,
                           f0=None if f0 is None else f0[i])


def _keep_reasons(grid, st, warm, idx: np.ndarray) -> None:
    """Points of a drag step that nothing reached: the status, limit and residual ``warm`` gave them."""
    if idx.size == 0:
        return
    flat = {k: np.asarray(warm.data[k]).reshape(grid.P) for k in
            ("status", "limit", "limit_side", "limit_value", "residual_norm")}
    r = {k: v[idx] for k, v in flat.items()}
    r.update(z=np.full((idx.size, grid.k), np.nan), iterations=np.zeros(idx.size, np.int16),
             converged=np.zeros(idx.size, bool))
    r["status"] = np.where(r["status"] == ATTAINABLE, Status.NOT_CONVERGED, r["status"]).astype(np.int8)
    st.store(idx, r)


def _follow_continuation(grid, st, far, zz_far, warm_z, warm_ok, options, alternates, flood) -> int:
    """At coarse points where a fresh start found another equilibrium than the stored one: if the
    stored one came from the warm seed, re-solve the point's neighbourhood by continuation from the
    fresh one, as the cold compute's flood would have reached it; the warm solutions replaced there
    are kept as alternates.  Elsewhere the fresh one is an alternate, as in a cold compute."""
    moved = 0
    for i, zz in zip(far, zz_far):
        alternates.append({"flat": int(i), "z": zz.tolist()})
    # a warm-seeded point whose solution differs from every converged face neighbour's
    # continuation: re-solve it from its neighbours and keep the warm one as an alternate
    P = grid.P
    flat = np.arange(P)
    idx = np.unravel_index(flat, grid.shape)
    strides = [int(np.prod(grid.shape[d + 1:])) for d in range(len(grid.shape))]
    cand = flat[warm_ok & (st.status == ATTAINABLE)]
    if cand.size == 0:
        return 0
    best = np.full(cand.size, np.inf)
    for d, s in enumerate(strides):
        for step in (-1, 1):
            ok = (idx[d][cand] + step >= 0) & (idx[d][cand] + step < grid.shape[d])
            nb = np.where(ok, cand + step * s, 0)
            good = ok & (st.status[nb] == ATTAINABLE)
            dist = np.max(np.abs(st.z[cand] - st.z[nb]) / grid.range, axis=1)
            best = np.where(good, np.minimum(best, dist), best)
    # a jump far larger than the grid spacing moves anything: another branch (0.2 of the range)
    jumped = cand[np.isfinite(best) & (best > 0.2)]
    if jumped.size:
        seeds = []
        pts = []
        for i in jumped:
            for d, s in enumerate(strides):
                for step in (-1, 1):
                    j = i + step * s
                    if 0 <= idx[d][i] + step < grid.shape[d] and st.status[j] == ATTAINABLE and j not in jumped:
                        pts.append(i)
                        seeds.append(st.z[j])
                        break
                else:
                    continue
                break
        if pts:
            pts = np.array(pts)
            r = grid.solve(pts, np.array(seeds), options)
            for n_, i in enumerate(pts):
                if r["status"][n_] != ATTAINABLE:
                    continue
                dz = np.max(np.abs(r["z"][n_] - st.z[i]) / grid.range)
                if dz > 1e-4:
                    alternates.append({"flat": int(i), "z": st.z[i].tolist(), "source": "warm"})
                    st.store(np.array([i]), {k: v[n_:n_ + 1] for k, v in r.items()})
                    moved += 1
    return moved
