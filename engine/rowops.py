"""Reductions along the short last axis of (N, k) point arrays, as numpy's but faster.

``a.max(axis=1)`` of a C-ordered (N, k) array with k = 8 walks N short rows: on the 1,163 seeds of a
40 x 40 live drag step it takes 130 us (340 us with NaN rows), against 20 us for the same reduction
over the first axis of the transposed copy; a Newton step takes about ten of them.  The results are
the same values (max and all are exact; NaN propagates as in ``np.max``).
"""
from __future__ import annotations

import numpy as np


def row_max(a: np.ndarray) -> np.ndarray:
    """``np.max(a, axis=1)`` of a 2-D array."""
    return np.ascontiguousarray(a.T).max(axis=0)


def row_all(a: np.ndarray) -> np.ndarray:
    """``np.all(a, axis=1)`` of a 2-D array."""
    return np.ascontiguousarray(a.T).all(axis=0)


def rows_finite(a: np.ndarray) -> np.ndarray:
    """``np.all(np.isfinite(a), axis=1)`` of a 2-D array."""
    return row_all(np.isfinite(a))


__all__ = ["row_all", "row_max", "rows_finite"]
