"""Newton with kept Jacobians, for trims seeded from a nearby solution (a live section's step).

A forward-difference Jacobian costs k + 1 residual evaluations a point, and solving with it a
batched LU; a step with a kept inverse Jacobian costs one residual evaluation and a product.
When the seed is a solution of a slightly different problem (the same grid point a Mach step
earlier), the inverse Jacobian that solution was found with still contracts: the iteration is a
chord iteration, linear at a rate of about the Jacobian's relative change (a Mach step of 0.01
on the f16-sl section: about 0.1, so some 6 cheap steps instead of 3 Newton steps).  After each
kept step the inverse gets Broyden's good update from that step's secant (``broyden_update``,
``BROYDEN``), which makes the iteration superlinear where the kept inverse is off (an x_cg step:
``tests/test_reuse.py``), and the inverse handed on to the next drag step is the updated one.
``Jacobians`` holds one inverse per point and decides, point by point, when to take a fresh one:

- a point without a kept inverse (NaN) takes a fresh Jacobian, as plain Newton;
- a step with a kept inverse that would stop the point (singular, non-finite, past the excursion
  band), that would be damped (a seed next to its solution needs no long step) or that contracts
  poorly (its size above ``CONTRACTION`` times the previous step's) is not taken, nor the kept
  step before it: the point goes back to where that one started and takes a fresh Jacobian;
- after a fresh Jacobian the point keeps its inverse for its next steps, until ``REJECTIONS``
  of its kept steps were not taken: it goes on with plain Newton then (a point that has lost its
  equilibrium alternated fresh and failed kept steps to the iteration limit, out of reach of
  Newton's cycle check).

Without kept inverses (``given`` None) every step takes a fresh Jacobian: Newton as before; with
``record`` the inverses are still kept (the Newton step is then taken with the inverse, not an
LU solve), so that the result can seed the next step.
"""
from __future__ import annotations

import numpy as np

from .rowops import rows_finite

CONTRACTION = 0.3  # a kept inverse whose step is above this fraction of the previous is renewed
BROYDEN = True  # Broyden's update of the kept inverses after each kept step
REJECTIONS = 2  # a point whose kept steps were not taken this many times goes on with plain Newton


def inverses(J: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Inverses of a stack (A, k, k) and the singular ones (A,) (their rows NaN)."""
    singular = np.zeros(J.shape[0], dtype=bool)
    try:
        return np.linalg.inv(J), singular
    except np.linalg.LinAlgError:
        out = np.empty_like(J)
        for i in range(J.shape[0]):
            try:
                out[i] = np.linalg.inv(J[i])
            except np.linalg.LinAlgError:
                out[i] = np.nan
                singular[i] = True
        return out, singular


def broyden_update(H: np.ndarray, rows: np.ndarray, s: np.ndarray, dF: np.ndarray) -> None:
    """Broyden's good update of the inverse Jacobians H[rows] (R, k, k) in place, after steps s (R, k)
    changed the residuals by dF (R, k): H += (s - H dF) s^T H / (s^T H dF) (Sherman-Morrison form of
    the rank-one secant update of J, so that H dF = s).  Rows with a non-finite or zero denominator
    (the first step: s and dF NaN) keep their H."""
    Hy = np.einsum("eij,ej->ei", H[rows], dF)
    sH = np.einsum("ei,eij->ej", s, H[rows])
    den = np.einsum("ei,ei->e", s, Hy)
    u = np.flatnonzero(np.isfinite(den) & (den != 0.0) & rows_finite(sH))
    if u.size:
        H[rows[u]] += np.einsum("ei,ej->eij", (s[u] - Hy[u]) / den[u, None], sH[u])


class Jacobians:
    """Per-point inverse Jacobians (N, k, k) of one batched Newton solve (``TrimProblem.solve``)."""

    def __init__(self, N: int, k: int, given: np.ndarray | None, record: bool = False):
        self.keep = given is not None
        self.record = record or self.keep
        self.kept = np.zeros(N, dtype=bool)  # the current step uses a kept inverse
        if not self.record:
            self.H = None
            return
        self.H = np.full((N, k, k), np.nan) if given is None else np.array(given, dtype=float)
        if self.H.shape != (N, k, k):
            raise ValueError(f"inverse Jacobians of shape {self.H.shape}, expected {(N, k, k)}")
        self.fresh = ~rows_finite(self.H.reshape(N, -1))  # takes a fresh Jacobian at its next step
        self.last = np.full(N, np.inf)  # size of the point's previous step (relative to the ranges)
        self.back = np.full((N, k), np.nan)  # where the point's previous step started, if it was a kept one
        self.rejected = np.zeros(N, dtype=np.int8)  # kept steps not taken; at REJECTIONS: plain Newton
        self.z_prev = np.full((N, k), np.nan)  # the point's previous iterate and residual (Broyden's secant)
        self.F_prev = np.full((N, k), np.nan)

    def evaluate(self, problem, active: np.ndarray, z: np.ndarray, y: np.ndarray, fd_step: float):
        """Residual F (A, k) and Jacobian J (A, k, k) at the points ``active``: forward differences
        where a fresh one is taken, the identity elsewhere (their kept inverse is used); one residual
        evaluation.  ``problem``: the problem of those points (``TrimProblem.at(active)``: over
        several flight conditions its rows follow z's)."""
        if not self.keep:
            return problem.residual_jacobian(z, y, fd_step)
        fresh = self.fresh[active]
        self.kept[active] = ~fresh
        A, k = z.shape
        f = np.flatnonzero(fresh)
        rng = problem.range if np.ndim(problem.range) == 1 else problem.range[f]
        h = fd_step * np.maximum(np.abs(z[f]), rng)
        zz = np.repeat(z[f][:, None, :], k + 1, axis=1)
        zz[:, np.arange(k) + 1, np.arange(k)] += h
        rows = np.concatenate([z[~fresh], zz.reshape(-1, k)])
        ys = np.concatenate([y[~fresh], np.repeat(y[f], k + 1, axis=0)])
        order = np.concatenate([np.flatnonzero(~fresh), np.repeat(f, k + 1)])  # whose condition each row flies in
        R = problem.at(order).residual(rows, ys)
        F = np.empty((A, k))
        F[~fresh] = R[:A - f.size]
        Rf = R[A - f.size:].reshape(f.size, k + 1, k)
        F[f] = Rf[:, 0]
        J = np.repeat(np.eye(k)[None], A, axis=0)
        J[f] = ((Rf[:, 1:, :] - Rf[:, :1, :]) / h[:, :, None]).transpose(0, 2, 1)
        if BROYDEN:  # the kept inverses corrected by the last step's secant (Broyden's good update)
            kk = np.flatnonzero(~fresh & np.isfinite(self.z_prev[active, 0]))
            if kk.size:
                rows = active[kk]
                broyden_update(self.H, rows, z[kk] - self.z_prev[rows], F[kk] - self.F_prev[rows])
            self.z_prev[active], self.F_prev[active] = z, F
        return F, J

    def step(self, active: np.ndarray, J: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Solve J dz = b (A, k) for the points ``active``: with the kept inverse where the step
        keeps one, else with the inverse of J (kept then).  Returns dz and the singular ones."""
        kept = self.kept[active]
        f = np.flatnonzero(~kept)
        Hf, singular_f = inverses(J[f])
        self.H[active[f]] = Hf
        H = self.H[active]
        dz = np.einsum("aij,aj->ai", H, b)
        singular = np.zeros(active.size, dtype=bool)
        singular[f] = singular_f
        return dz, singular

    def judge(self, active: np.ndarray, z: np.ndarray, rel: np.ndarray, stops: np.ndarray):
        """After a step from z (A, k) of sizes ``rel`` (A,), relative to the ranges: the points
        whose step used a kept inverse and would stop them (``stops``) or contracts poorly retry
        with a fresh Jacobian.  Returns that mask and where they go back to (R, k): z, or where
        the kept step before started."""
        if not self.keep:
            return np.zeros(active.size, dtype=bool), z[:0]
        kept = self.kept[active]
        retry = kept & (stops | ~(rel <= CONTRACTION * self.last[active]))
        ok = ~retry
        back = self.back[active[retry]]
        target = np.where(np.isfinite(back), back, z[retry])
        self.last[active[ok]] = rel[ok]
        self.last[active[retry]] = np.inf
        self.back[active] = np.where((kept & ok)[:, None], z, np.nan)
        self.rejected[active[retry]] += 1
        self.fresh[active] = retry | (self.rejected[active] >= REJECTIONS)
        return retry, target


__all__ = ["CONTRACTION", "Jacobians", "inverses"]
