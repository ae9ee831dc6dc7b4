"""Stability classes of an equilibrium from the eigenvalues of A (paper, Fig. 2).

Counted are the eigenvalues with positive real part: real ones, and complex conjugate
pairs.  An eigenvalue counts as unstable when Re > ``unstable_tol`` (1e-9 1/s: the stored A
is a central difference good to about 1e-10 relative, so a real part closer to zero than
that is numerically neutral and is not called unstable).  It counts as complex when
|Im| > ``complex_tol`` max(1, |lambda|).
"""
from __future__ import annotations

import numpy as np

STABLE, SADDLE, UNSTABLE_FOCUS, UNSTABLE_NODE, SADDLE_FOCUS, SADDLE_NODE, OTHER = range(7)
NOT_CLASSIFIED = -1
CLASS_NAMES = ("stable", "saddle", "unstable focus", "unstable node", "saddle-focus", "saddle-node", "other unstable")
CLASS_KEYS = ("stable", "saddle", "unstable_focus", "unstable_node", "saddle_focus", "saddle_node", "other")
CLASS_DESCRIPTIONS = (
    "no eigenvalue with positive real part",
    "one real unstable eigenvalue",
    "one unstable complex pair",
    "two real unstable eigenvalues",
    "one real unstable eigenvalue and one unstable complex pair",
    "three real unstable eigenvalues (the paper's saddle-node)",
    "any other count of unstable eigenvalues",
)

UNSTABLE_TOL = 1e-9
COMPLEX_TOL = 1e-9

_TABLE = {(0, 0): STABLE, (1, 0): SADDLE, (0, 1): UNSTABLE_FOCUS, (2, 0): UNSTABLE_NODE,
          (1, 1): SADDLE_FOCUS, (3, 0): SADDLE_NODE}


def unstable_counts(eigenvalues: np.ndarray, *, unstable_tol: float = UNSTABLE_TOL,
                    complex_tol: float = COMPLEX_TOL) -> tuple[np.ndarray, np.ndarray]:
    """(real unstable count, unstable complex pair count) for eigenvalues (..., n)."""
    ev = np.asarray(eigenvalues)
    unstable = ev.real > unstable_tol
    cplx = np.abs(ev.imag) > complex_tol * np.maximum(1.0, np.abs(ev))
    n_real = np.sum(unstable & ~cplx, axis=-1)
    n_cplx = np.sum(unstable & cplx, axis=-1)
    return n_real, n_cplx // 2 + n_cplx % 2  # a lone member of a pair still counts as one pair


def classify(eigenvalues: np.ndarray, **tols) -> np.ndarray:
    """Class code for each row of eigenvalues (..., n); NaN rows give NOT_CLASSIFIED."""
    ev = np.asarray(eigenvalues)
    n_real, n_pair = unstable_counts(ev, **tols)
    out = np.full(n_real.shape, OTHER, dtype=np.int8)
    for (nr, npair), code in _TABLE.items():
        out[(n_real == nr) & (n_pair == npair)] = code
    out[np.any(~np.isfinite(ev), axis=-1)] = NOT_CLASSIFIED
    return out


def class_name(code: int) -> str:
    return "not classified" if code == NOT_CLASSIFIED else CLASS_NAMES[int(code)]


def mode_table(eigenvalues: np.ndarray) -> list[dict]:
    """Frequency and damping of each mode: one entry per real eigenvalue or complex pair."""
    rows = []
    for lam in np.asarray(eigenvalues):
        if lam.imag < -COMPLEX_TOL * max(1.0, abs(lam)):
            continue  # the conjugate is listed
        wn = abs(lam)
        rows.append({
            "eigenvalue": complex(lam),
            "kind": "oscillatory" if abs(lam.imag) > COMPLEX_TOL * max(1.0, wn) else "real",
            "natural_frequency": wn,
            "damping_ratio": (-lam.real / wn) if wn > 0 else float("nan"),
            "time_constant": (-1.0 / lam.real) if lam.real != 0 else float("inf"),
            "unstable": bool(lam.real > UNSTABLE_TOL),
        })
    return rows
