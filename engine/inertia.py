"""How many eigenvalues of a state matrix lie right of Re = ``UNSTABLE_TOL``, certified without
computing them: the class of a live drag step's points, most of which are stable or saddles.

``np.linalg.eigvals`` costs about 11 us a 5 x 5 matrix (LAPACK's dgeev one matrix at a time), 8 ms
of a 40 x 40 section's drag step.  The class only needs, per point, the number U of eigenvalues
with Re > UNSTABLE_TOL (and for U >= 2 which of them are real): U = 0 is stable, U = 1 a saddle (a
lone unstable eigenvalue of a real matrix is real: a complex one has its conjugate, with the same
real part, beside it).  U is the number of sign changes in the first column of the Routh array of
the characteristic polynomial of A - UNSTABLE_TOL I (Routh's criterion, e.g. Gantmacher, The Theory
of Matrices, vol. 2, ch. XV), computed here for all points at once:

- the coefficients by the Faddeev-LeVerrier recursion (n - 1 batched matrix products), with a
  bound on their rounding errors carried along in Frobenius norms (|fl(XY) - XY| <= gamma |X||Y|,
  Higham, Accuracy and Stability of Numerical Algorithms, 2nd ed., sec. 3.5);
- widened by how far the coefficients can move when A moves by rho = BACKWARD n eps ||A||_F: the
  eigenvalues ``eigvals`` returns are exact for some A + E with ||E|| of order n eps ||A|| (LAPACK
  Users' Guide, 3rd ed., sec. 4.8), and a coefficient, a sum of binom(n, k) principal minors of
  order k, moves by at most binom(n, k) ((s + rho)^k - s^k), s >= ||A||_2 (each minor is
  multilinear in its columns; Hadamard's inequality bounds every term);
- the Routh array in midpoint-radius interval arithmetic.

A point is decided when every first-column entry's interval excludes zero: then every matrix within
rho of A, the one ``eigvals`` effectively works on among them, has the same U.  Points with U <= 1
get their class from U; the others (U >= 2, whose class also needs which unstable eigenvalues are
real) and the undecided ones get ``eigvals``.  So the class is the one ``classify(eigvals(A))``
gives, never a guess.  On ``bench/live.py``'s two sweeps (30,500 state matrices) every point was
decided and 93 % had U <= 1; the certificate costs about a quarter of ``eigvals``.
"""
from __future__ import annotations

from math import comb

import numpy as np

from .stability import SADDLE, STABLE, UNSTABLE_TOL, classify

_EPS = np.finfo(float).eps
BACKWARD = 1e3  # rho = BACKWARD n eps ||A||_F: a generous multiple of dgeev's backward error
# larger state matrices (the full system's 8 x 8) go to eigvals directly: their entries span many
# orders of magnitude (V in m/s beside angles), the norm-wise bound then decided none of two full
# drag steps' points (a review's measurement), and the certificate's cost would come on top
CERTIFIED_MAX_N = 6


def _gamma(m: int) -> float:
    """Higham's gamma_m = m eps / (1 - m eps): the relative error bound of an m-term dot product."""
    return m * _EPS / (1.0 - m * _EPS)


def characteristic(B: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Coefficients c (E, n + 1) of det(s I - B) = sum_k c_k s^(n - k), c_0 = 1, by Faddeev-LeVerrier
    (M_1 = I, M_k = B M_(k-1) + c_(k-1) I, c_k = -tr(B M_k) / k), bounds (E, n + 1) of their
    rounding errors, and an upper bound (E,) of ||B||_F."""
    E, n, _ = B.shape
    g_mat, g_tr = _gamma(n + 2), _gamma(n * n + 2)
    grow = 1.0 + (n * n + 2) * _EPS   # a computed Frobenius norm's relative error
    s = np.sqrt(np.einsum("eij,eij->e", B, B)) * grow
    c = np.ones((E, n + 1))
    err = np.zeros((E, n + 1))
    diag = np.arange(n)
    M = np.broadcast_to(np.eye(n), B.shape)
    d = np.zeros(E)                  # ||M_k computed - M_k||_F
    m = np.full(E, np.sqrt(n))       # ||M_k computed||_F
    for k in range(1, n + 1):
        if k > 1:
            M = B @ M
            M[:, diag, diag] += c[:, k - 1, None]
            m_new = np.sqrt(np.einsum("eij,eij->e", M, M)) * grow
            d = s * d + g_mat * s * m + err[:, k - 1] * np.sqrt(n) + _EPS * m_new
            m = m_new
        c[:, k] = -np.einsum("eij,eji->e", B, M) / k
        err[:, k] = (s * d + g_tr * s * m) / k + 2.0 * _EPS * np.abs(c[:, k])
    return c, err, s


def _mul(x, y):
    (a, ra), (b, rb) = x, y
    p = a * b
    return p, np.abs(a) * rb + np.abs(b) * ra + ra * rb + 2.0 * _EPS * np.abs(p)


def _sub(x, y):
    (a, ra), (b, rb) = x, y
    p = a - b
    return p, ra + rb + 2.0 * _EPS * np.abs(p)


def _div(x, y):
    (a, ra), (b, rb) = x, y
    with np.errstate(all="ignore"):
        q = a / b
        r = np.where(np.abs(b) > rb, (ra + np.abs(q) * rb) / (np.abs(b) - rb), np.inf)
    return q, r + 2.0 * _EPS * np.abs(q)


def routh_count(c: np.ndarray, err: np.ndarray) -> np.ndarray:
    """Roots with positive real part of sum_k c_k s^(n - k) (c_0 > 0) for every coefficient vector
    within ``err`` of c: the sign changes of the Routh array's first column, or -1 where an entry
    of it is not certainly nonzero."""
    with np.errstate(all="ignore"):   # an undecided entry's inf radius: NaN further down, undecided
        return _routh_count(c, err)


def _routh_count(c, err):
    E, n1 = c.shape
    zero = (np.zeros(E), np.zeros(E))
    entry = [(c[:, i], err[:, i]) for i in range(n1)]
    rows = [entry[0::2], entry[1::2]]
    while len(rows) < n1:
        up, low = rows[-2], rows[-1]
        width = len(up) - 1
        nxt = []
        for j in range(width):
            a = low[j + 1] if j + 1 < len(low) else zero
            nxt.append(_div(_sub(_mul(low[0], up[j + 1]), _mul(up[0], a)), low[0]))
        rows.append(nxt if nxt else [zero])
    first = [r[0] for r in rows]
    decided = np.ones(E, dtype=bool)
    for v, r in first:
        with np.errstate(invalid="ignore"):   # inf * 0 of an undecided division: NaN, undecided
            decided &= np.isfinite(v) & np.isfinite(r) & (np.abs(v) > r)
    signs = np.stack([np.sign(v) for v, _ in first], axis=1)
    return np.where(decided, np.sum(signs[:, 1:] != signs[:, :-1], axis=1), -1)


def unstable_count(A: np.ndarray) -> np.ndarray:
    """For each state matrix (E, n, n): the number of its eigenvalues with Re > UNSTABLE_TOL that
    ``np.linalg.eigvals`` finds, certified (see the module docstring); -1 where undecided."""
    E, n, _ = A.shape
    B = A.copy()
    diag = np.arange(n)
    B[:, diag, diag] -= UNSTABLE_TOL
    c, err, s = characteristic(B)
    # dgeev's backward error is relative to ||A|| (of its balanced copy, whose Frobenius norm is at
    # most ||A||_F), not to ||A - tol I||: S bounds both norms in either coordinates, so a matrix
    # near tol I (||B|| far below ||A||) is widened enough to come out undecided
    a = np.sqrt(np.einsum("eij,eij->e", A, A)) * (1.0 + (n * n + 2) * _EPS)
    S = np.maximum(s, a) + (1.0 + np.sqrt(n)) * abs(UNSTABLE_TOL)
    with np.errstate(all="ignore"):
        rho = (BACKWARD * n + 2.0) * _EPS * S   # dgeev's backward error, and the shift's rounding
        x = rho / S
        for k in range(1, n + 1):   # binom(n, k) ((S + rho)^k - S^k), without the cancellation
            err[:, k] += 1.01 * comb(n, k) * S ** k * np.expm1(k * np.log1p(x))
    return routh_count(c, err)


def classes(A: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Stability class codes (E,) of state matrices (E, n, n), equal to ``classify(eigvals(A))``;
    the eigenvalues (E, n) where they were computed (U >= 2 or undecided), NaN elsewhere; and the
    mask of those computed."""
    if A.shape[-1] > CERTIFIED_MAX_N:   # the full system: eigvals for all (see CERTIFIED_MAX_N)
        w = np.linalg.eigvals(A)
        return classify(w).astype(np.int8), w, np.ones(A.shape[0], dtype=bool)
    U = unstable_count(A)
    out = np.where(U == 0, STABLE, SADDLE).astype(np.int8)
    need = ~((U == 0) | (U == 1))
    w = np.full(A.shape[:2], np.nan + 0j)
    if np.any(need):
        w[need] = np.linalg.eigvals(A[need])
        out[need] = classify(w[need])
    return out, w, need


__all__ = ["BACKWARD", "CERTIFIED_MAX_N", "characteristic", "classes", "routh_count", "unstable_count"]
