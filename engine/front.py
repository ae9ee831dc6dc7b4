"""The front of a drag step: unattainable points next to converged ones that keep failing.

A live drag step (``warm.warm_fill(..., step=True)``) floods from its converged points into the
points its warm start left unconverged.  On a section like the 40 x 40 reduced f16-sl one, about
130 such front points are tried at every step and fail again (most at their first Newton
iteration): each try takes a fresh Jacobian and the flood's waves, a fifth to a third of a drag
step.  A front point is left out of a step's flood (``unchanged``) while

- none of its neighbours has converged since its last try that had not converged then,
- no neighbour's solution has moved by more than ``MOVE`` of a range since then, and
- it has been left out fewer than ``SKIPS`` steps in a row;

it then keeps the reason its warm start gave it.  ``record`` notes, at the end of a step, each
failed front point's neighbour solutions at its last try (``Section.front_tries``, in memory
only).  The exact step on release floods everything, as a cold compute does.
"""
from __future__ import annotations

import numpy as np

from .flood import neighbours

MOVE = 0.05  # a neighbour's solution moved more than this fraction of a range: tried again
SKIPS = 3    # left out at most this many steps in a row


def neighbour_solutions(grid, st, pts: np.ndarray) -> np.ndarray:
    """(F, D, k): the converged solution of each neighbour (all D directions) of points ``pts``,
    NaN where the neighbour is off the grid or did not converge."""
    out = np.full((pts.size, 3 ** len(grid.shape) - 1, grid.k), np.nan)
    for j, (off, ok, _) in enumerate(neighbours(grid.shape)):
        nb = np.where(ok[pts], pts + off, 0)
        good = ok[pts] & st.converged[nb]
        out[good, j] = st.z[nb[good]]
    return out


def unchanged(grid, st, tries: dict | None) -> np.ndarray:
    """Flat indices of the front points of ``tries`` (the warm start's ``front_tries``) that this
    step leaves out (see the module docstring), given the state after the seeds were solved."""
    if tries is None or tries["seeds"].shape[1:] != (3 ** len(grid.shape) - 1, grid.k):
        return np.zeros(0, dtype=int)
    pts, then = tries["points"], tries["seeds"]
    now = neighbour_solutions(grid, st, pts)
    new = np.any(np.isfinite(now[..., 0]) & ~np.isfinite(then[..., 0]), axis=1)
    with np.errstate(invalid="ignore"):
        step = np.abs(now - then) / grid.range
    moved = np.any(step > MOVE, axis=(1, 2))  # NaN (a neighbour lost) compares False
    return pts[~st.converged[pts] & ~new & ~moved & (tries["skipped"] < SKIPS)]


def record(grid, st, tries: dict | None, skipped: np.ndarray) -> dict | None:
    """At the end of a drag step: its failed front points (unconverged, a converged neighbour),
    their neighbours' solutions at their last try and how many steps in a row each was left out
    (``skipped``: the ones this step left out, which keep the solutions of their last try)."""
    failed = np.flatnonzero(~st.converged)
    seeds = neighbour_solutions(grid, st, failed)
    front = np.any(np.isfinite(seeds[..., 0]), axis=1)
    failed, seeds = failed[front], seeds[front]
    count = np.zeros(failed.size, dtype=np.int16)
    if tries is not None and skipped.size:
        # the failed points left out this step (``unchanged`` takes them from ``tries``, whose
        # points are sorted): their entries there
        n = np.flatnonzero(np.isin(failed, skipped))
        i = np.searchsorted(tries["points"], failed[n])
        seeds[n], count[n] = tries["seeds"][i], tries["skipped"][i] + 1
    return {"points": failed, "seeds": seeds, "skipped": count} if failed.size else None


__all__ = ["MOVE", "SKIPS", "neighbour_solutions", "record", "unchanged"]
