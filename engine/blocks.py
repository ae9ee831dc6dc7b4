"""The row structure of a finite-difference batch: rows whose build-up inputs are equal.

A Jacobian's batch holds, for each of N points, B rows in a row: the point and its copies
with one variable perturbed (``trim.TrimProblem.residual_jacobian``, ``linearise.linearize``),
point-major.  The build-up reads every state but theta and phi (``equations.LOADS_STATES``;
they enter through gravity only), so the rows that perturb theta or phi have the loads of
the point itself (or of each other): ``equations.Dynamics`` evaluates the build-up without
them and copies the loads.  No number changes: the copied loads are those the same inputs give.
"""
from __future__ import annotations

import numpy as np


def same_blocks(B: int, equal: list[list[int]]) -> tuple[np.ndarray, np.ndarray]:
    """(blocks to evaluate, column of each of the B blocks among them): each group of ``equal``
    blocks is evaluated once, at its first block."""
    col = np.arange(B)
    drop = set()
    for group in equal:
        for b in group[1:]:
            col[b] = group[0]
            drop.add(b)
    keep = np.array([b for b in range(B) if b not in drop])
    pos = np.empty(B, dtype=int)
    pos[keep] = np.arange(keep.size)
    return keep, pos[col]


def loads_blocks(forces, x: np.ndarray, u: np.ndarray, B: int, equal: list[list[int]], tail: int = 0):
    """``forces(x, u, rows)`` evaluated on the rows of the blocks kept by ``same_blocks`` and
    spread back to every row: a tuple of (N B + tail,) arrays.  The last ``tail`` rows are no
    block's (rows riding along, ``engine/lockstep.py``): evaluated as they are."""
    keep, col = same_blocks(B, equal)
    n = x.shape[0] - tail
    rows = np.arange(n).reshape(-1, B)[:, keep].ravel()
    if tail:
        rows = np.concatenate([rows, np.arange(n, n + tail)])
    parts = forces(x[rows], u[rows], rows)
    m = rows.size - tail
    out = tuple(np.broadcast_to(p, rows.shape)[:m].reshape(-1, keep.size)[:, col].ravel() for p in parts)
    if not tail:
        return out
    return tuple(np.concatenate([o, np.broadcast_to(p, rows.shape)[m:]]) for o, p in zip(out, parts))
