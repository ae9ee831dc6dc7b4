"""Trilinear table lookup with linear extrapolation beyond the ends (as ``tables.Table2D``).

Kept apart from ``tables.py`` so the shared module stays untouched; used by the full-range
F-16 (NASA TP-1538 tables in elevator x beta x alpha).
"""
from __future__ import annotations

import numpy as np

from .tables import _locate


class Table3D:
    """data[i, j, k] at (bp0[i], bp1[j], bp2[k]); called as table(x0, x1, x2)."""

    def __init__(self, bp0, bp1, bp2, data):
        self.bp0 = np.asarray(bp0, dtype=float)
        self.bp1 = np.asarray(bp1, dtype=float)
        self.bp2 = np.asarray(bp2, dtype=float)
        self.data = np.asarray(data, dtype=float)

    def __call__(self, x0, x1, x2):
        x0, x1, x2 = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (x0, x1, x2)))
        i, s = _locate(self.bp0, x0)
        j, t = _locate(self.bp1, x1)
        k, u = _locate(self.bp2, x2)
        d = self.data

        def plane(ii):
            a = d[ii, j, k] + u * (d[ii, j, k + 1] - d[ii, j, k])
            b = d[ii, j + 1, k] + u * (d[ii, j + 1, k + 1] - d[ii, j + 1, k])
            return a + t * (b - a)

        lo = plane(i)
        hi = plane(i + 1)
        return lo + s * (hi - lo)
