"""Linearisation of equilibria: A = f_x and B = f_u by batched central differences, the
eigen-decomposition and class, and the table-breakpoint flag (``nonsmooth``: the one-sided
Jacobians differ at a kink of the piecewise-linear tables).  ``problem`` is a ``trim.TrimProblem``."""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .equations import LOADS_STATES, Dynamics
from .handling import empty_point_arrays, point_arrays
from .inertia import classes
from .stability import NOT_CLASSIFIED, classify

if TYPE_CHECKING:
    from .trim import TrimProblem

_EPS = np.finfo(float).eps


def linearize(problem: "TrimProblem", x: np.ndarray, u: np.ndarray, *, rel_step: float | None = None,
              sides: bool = False):
    """A = f_x (N, n, n) and B = f_u (N, n, m) by central differences, one batched call.

    Step h_j = rel_step * max(|z_j|, range_j), rel_step = eps^(1/3) by default (the
    optimum for a central difference: truncation ~h^2, rounding ~eps/h).  With ``sides``
    also the one-sided state matrices (A_plus, A_minus) from the same evaluations: the
    coefficient tables are piecewise linear, so at a breakpoint (alpha = 10 deg exactly, say)
    f has a kink, A is the mean of the two one-sided Jacobians, and A_plus, A_minus show how
    far apart they are (see ``nonsmooth``).
    """
    n, m = problem.system.n, problem.system.m
    k = n + m
    z = np.concatenate([x, u], axis=1)
    N = z.shape[0]
    step = _EPS ** (1.0 / 3.0) if rel_step is None else rel_step
    h = step * np.maximum(np.abs(z), problem.range)
    idx = np.arange(k)
    zp = np.repeat(z[:, None, :], k, axis=1)
    zm = zp.copy()
    zp[:, idx, idx] += h
    zm[:, idx, idx] -= h
    rows = [zp, zm] + ([z[:, None, :]] if sides else [])
    both = np.concatenate(rows, axis=1).reshape(-1, k)
    B = both.shape[0] // N
    dyn = problem.at(np.repeat(np.arange(N), B), bounds=False).dyn   # each row in its point's condition
    # the +-h rows of theta and phi (and the point itself) have equal build-up inputs (engine/blocks.py)
    free = [j for j, s in enumerate(problem.system.states) if s not in LOADS_STATES]
    group = [b for j in free for b in (j, k + j)] + ([2 * k] if sides else [])
    blocks = ((B, [group] if len(group) > 1 else []),) if isinstance(dyn, Dynamics) else ()
    F = dyn.f(both[:, :n], both[:, n:], *blocks).reshape(N, -1, n)
    Fp, Fm = F[:, :k], F[:, k:2 * k]
    D = ((Fp - Fm) / (2.0 * h[:, :, None])).transpose(0, 2, 1)  # (N, n, k)
    if not sides:
        return D[:, :, :n], D[:, :, n:]
    F0 = F[:, 2 * k:2 * k + 1]
    A_plus = ((Fp - F0) / h[:, :, None]).transpose(0, 2, 1)[:, :, :n]
    A_minus = ((F0 - Fm) / h[:, :, None]).transpose(0, 2, 1)[:, :, :n]
    return D[:, :, :n], D[:, :, n:], A_plus, A_minus


# a drag step's state matrix takes the columns of these states by forward differences (one row
# each instead of two): the loads of the models of engine/models are affine in the rates (damping
# derivatives times p b / 2V, ...) and the rigid-body terms quadratic, so f has no kink along them
# and a forward difference with the step sqrt(eps) max(|x|, range) is off by about 1e-8 of a column;
# the columns of alpha and beta, where the tables have their breakpoints, stay central.  A drag
# step's A serves its classes only (the exact step takes the central one).  On bench/live.py's two
# sweeps: model rows a step 10,310 -> 8,774 (Mach), 11,339 -> 9,827 (x_cg), the labels against cold
# the same (100 %, 99.981 %); drag steps of the f18-harv, f14, f16 and jsbsim:A4: every class that
# of the central A, the columns within 1.1e-8 of it.  Their base row f(x, u) is the one Newton's
# final residual evaluated at the stored point (``state_matrix``'s ``f0``): 7 rows a point, not 8
# (model rows a step 8,774 -> 8,006 and 9,827 -> 9,071, the same A bit for bit)
DRAG_FORWARD = ("p", "q", "r")


def state_matrix(problem, x: np.ndarray, u: np.ndarray, forward: tuple[str, ...] = (),
                 f0: np.ndarray | None = None, extra=None):
    """A = f_x (E, n, n) by central differences over the states only (2 n rows a point), with the
    steps of ``trim.linearize``, so that it is the stored A exactly: on a table breakpoint both are
    the mean of the one-sided Jacobians, and a trial there is classified as the grid points are.
    ``forward``: states whose columns are forward differences instead, from the point's own row and
    one row each (a drag step's rates, ``DRAG_FORWARD``), with the step sqrt(eps) max(|x_j|, range_j).
    ``f0`` (E, n): f(x, u) of the points, as Newton's final residual evaluated it at exactly these x, u
    (``newton.Newton.result``'s ``final_residual``): the forward columns' base row is then not
    evaluated again (the evaluation is row by row, so the same row bit for bit).  ``extra`` (z_e, y_e)
    (a problem of one flight condition): points whose residual (R, k) the same model call evaluates
    too, returned with A (a drag step's failed points, ``newton``'s failed_residuals)."""
    E, n = x.shape
    states = problem.system.states
    fw = [j for j in range(n) if states[j] in forward]
    ce = [j for j in range(n) if states[j] not in forward]
    scale = np.maximum(np.abs(x), problem.range[..., :n])  # over conditions: per point
    h = np.finfo(float).eps ** (1.0 / 3.0) * scale[:, ce]
    hf = np.finfo(float).eps ** 0.5 * scale[:, fw]
    given = fw and f0 is not None
    c, own = len(ce), (1 if fw and not given else 0)  # a point's rows: +h, -h (central), itself, +h (forward)
    B = 2 * c + own + len(fw)
    xx = np.repeat(x[:, None, :], B, axis=1)
    xx[:, np.arange(c), ce] += h
    xx[:, c + np.arange(c), ce] -= h
    xx[:, 2 * c + own + np.arange(len(fw)), fw] += hf
    uu = np.repeat(u[:, None, :], B, axis=1)
    if extra is None:
        dyn = problem.at(np.repeat(np.arange(E), B)).dyn  # each row in its point's condition
        F = dyn.f(xx.reshape(-1, n), uu.reshape(E * B, -1)).reshape(E, B, n)
    else:
        if problem.points is not None:
            raise ValueError("extra rows need a problem of one flight condition")
        z_e, y_e = extra
        xdot, load = problem.dyn.f_and_load(np.concatenate([xx.reshape(-1, n), z_e[:, :n]]),
                                            np.concatenate([uu.reshape(E * B, -1), z_e[:, n:]]))
        F = xdot[:E * B].reshape(E, B, n)
        extra = problem.residual_from(z_e, y_e, xdot[E * B:], tuple(v[E * B:] for v in load))
    A = np.empty((E, n, n))
    A[:, :, ce] = ((F[:, :c, :] - F[:, c:2 * c, :]) / (2.0 * h[:, :, None])).transpose(0, 2, 1)
    if fw:
        base = f0[:, None, :] if given else F[:, 2 * c:2 * c + 1, :]
        A[:, :, fw] = ((F[:, 2 * c + own:, :] - base) / hf[:, :, None]).transpose(0, 2, 1)
    return A if extra is None else (A, extra)


def empty_linearization(N: int, n: int, m: int) -> dict[str, np.ndarray]:
    """NaN / unclassified arrays for N points: A, B, eigenvalues, eigenvectors, stability, nonsmooth."""
    return {"A": np.full((N, n, n), np.nan), "B": np.full((N, n, m), np.nan),
            "eigenvalues": np.full((N, n), np.nan + 0j), "eigenvectors": np.full((N, n, n), np.nan + 0j),
            "stability": np.full(N, NOT_CLASSIFIED, dtype=np.int8), "nonsmooth": np.zeros(N, dtype=np.int8),
            **empty_point_arrays(N, n)}  # mode names, participation, levels (engine/handling.py)


def fill_linearization(out: dict, idx: np.ndarray, problem: "TrimProblem", x: np.ndarray, u: np.ndarray,
                       *, point_analysis: bool = True, modes: bool = True, drag: bool = False,
                       f0: np.ndarray | None = None, extra=None):
    """Linearise the equilibria (x, u) and write A, B, eigen-decomposition, class and the
    breakpoint flag into rows idx of ``out`` (from ``empty_linearization``).  Without
    ``point_analysis`` only A (``state_matrix``: the same central differences over the states
    alone) and the class (a live drag step, which shows the class), with the eigenvalues only of the
    points whose class needed them (``inertia.classes``; ``Section["eigenvalues"]`` computes the
    rest when read): B, the eigenvectors, mode names, participation, levels and breakpoint flag
    stay unset.  Without
    ``modes`` the mode names, participation factors and levels stay unset (a ``TrimBatch``
    keeps none of them).  ``drag``: a drag step's A (``DRAG_FORWARD``), ``f0`` its points' f(x, u)
    from their final residuals (``state_matrix``), ``extra`` (z_e, y_e): points whose residuals (R, k)
    its model call evaluates too and this returns (``state_matrix``; without point_analysis only)."""
    if not point_analysis:   # the class certified where it can be (engine/inertia.py), else eigvals
        A = state_matrix(problem, x, u, DRAG_FORWARD if drag else (), f0 if drag else None, extra)
        A, R = (A, None) if extra is None else A
        out["A"][idx], (out["stability"][idx], out["eigenvalues"][idx], _) = A, classes(A)
        return R
    A, B, Ap, Am = linearize(problem, x, u, sides=True)
    w, v = np.linalg.eig(A)
    out["A"][idx], out["B"][idx], out["eigenvalues"][idx], out["eigenvectors"][idx] = A, B, w, v
    out["stability"][idx] = classify(w)
    if modes:
        for key, arr in point_arrays(problem, x, u, w, v).items():
            out[key][idx] = arr
    flag = nonsmooth(A, Ap, Am)
    k = np.flatnonzero(flag)
    if k.size:
        # a kink keeps its jump as the step shrinks; the curvature of a smooth table (within the
        # step of a one-sided difference) gives a jump that shrinks with it: not a kink
        _, _, Ap8, Am8 = linearize(problem.at(k), x[k], u[k], rel_step=_EPS ** (1.0 / 3.0) / 8.0, sides=True)
        flag[k[_jump(A[k], Ap8, Am8) < 0.5 * _jump(A[k], Ap[k], Am[k])]] = SMOOTH
    out["nonsmooth"][idx] = flag


SMOOTH, KINK, KINK_CLASS_CHANGE = 0, 1, 2
NONSMOOTH_NAMES = ("smooth", "kink", "kink, class differs on the two sides")


def nonsmooth(A: np.ndarray, A_plus: np.ndarray, A_minus: np.ndarray, *, jump_tol: float = 1e-3) -> np.ndarray:
    """0 where f is smooth at the point, 1 at a kink of the tables (one-sided Jacobians differ by
    more than ``jump_tol`` of each column's size; a one-sided difference alone is good to ~1e-5 of
    it), 2 where the stability class also differs between the two one-sided Jacobians."""
    out = np.where(_jump(A, A_plus, A_minus) > jump_tol, KINK, SMOOTH).astype(np.int8)
    k = np.flatnonzero(out == KINK)
    if k.size:
        cp = classify(np.linalg.eigvals(A_plus[k]))
        cm = classify(np.linalg.eigvals(A_minus[k]))
        out[k[cp != cm]] = KINK_CLASS_CHANGE
    return out


def _jump(A, A_plus, A_minus):
    """Largest difference of the one-sided Jacobians, relative to each column's size."""
    scale = np.maximum(np.abs(A).max(axis=1, keepdims=True), 1e-6)
    return np.max(np.abs(A_plus - A_minus) / scale, axis=(1, 2))
