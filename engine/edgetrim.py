"""Trims at points along the edges of a section's grid, for locating its boundary curves.

A trial point lies a fraction of a grid step from a known solution, so it is solved by
quasi-Newton iterations from the inverse Jacobian of that nearby solution: one residual evaluation
per iteration instead of k + 1, the inverse corrected after each step by Broyden's ("good") update,
which turns the chord iteration's linear convergence superlinear (on the 40 x 40 sections of the
f16 and jsbsim:f16: 7-8 evaluations a refinement step instead of the 12 allowed and a Newton
fallback), falling back to Newton only where that does not converge.  Side
decisions need the eigenvalues of A at the trial: a forward-difference A (n + 1 evaluations)
would do off the table breakpoints, but on them it is one-sided where the stored A is the mean of
both sides: so the state columns of ``trim.linearize``'s central differences (2 n evaluations).
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from .linearise import state_matrix
from .reuse import broyden_update
from .trim import TrimOptions, linearize

TRIAL_ITERATIONS, TRIAL_STEP_TOL = 6, 1e-8
CHORD_ITERATIONS, CHORD_TOL = 12, 1e-8


class Trimmer:
    """Trims at arbitrary section coordinates: ``problem`` (a TrimProblem), the constraint values
    ``y_base`` (k,) of the fixed parameters and ``cols``, the constraint columns of the two axes
    (None for an axis that is not a maneuver parameter: no refinement then)."""

    def __init__(self, problem, y_base: np.ndarray, cols, options: TrimOptions = TrimOptions()):
        self.problem, self.y_base, self.cols, self.options = problem, np.asarray(y_base, float), cols, options
        self.names = problem.system.states + problem.system.controls
        # a trial is seeded a fraction of a grid step from a solution: a few Newton steps; one that
        # needs more (crossing a table kink back and forth) is left unconverged
        self.trial_options = replace(options, max_iterations=min(options.max_iterations, TRIAL_ITERATIONS),
                                     step_tol=max(options.step_tol, TRIAL_STEP_TOL))

    @property
    def can_refine(self) -> bool:
        return all(c is not None for c in self.cols)

    def y(self, coords: np.ndarray) -> np.ndarray:
        y = np.repeat(self.y_base[None, :], coords.shape[0], axis=0)
        for d, c in enumerate(self.cols):
            y[:, c] = coords[:, d]
        return y

    def jacobian_inverse(self, coords: np.ndarray, z: np.ndarray) -> np.ndarray:
        """Inverses of the trim Jacobians at solutions z (E, k) of coords, (E, k, k) (NaN if singular)."""
        with np.errstate(all="ignore"):
            _, J = self.problem.residual_jacobian(z, self.y(coords), self.options.fd_step)
        J = np.where(np.all(np.isfinite(J), axis=(1, 2))[:, None, None], J, np.eye(J.shape[1]))
        out = np.full_like(J, np.nan)
        ok = np.linalg.cond(J) < 1e12
        if ok.any():
            out[ok] = np.linalg.inv(J[ok])
        return out

    def solve(self, coords: np.ndarray, seeds: np.ndarray, J_inv: np.ndarray, patient=None):
        """Trim (E,) points from seeds by quasi-Newton iterations from the given inverse Jacobians
        (E, k, k) of nearby solutions (one residual evaluation per iteration instead of k + 1;
        ``broyden_update`` after each step) to
        ``CHORD_TOL`` of each range (ample to tell the side of a crossing), falling back to
        Newton where that does not converge (with the section's own options where ``patient``
        (E,), e.g. next to a fold, else with few iterations).  Returns z (E, k), converged (E,)."""
        p = self.problem
        y = self.y(coords)
        z = np.array(seeds, dtype=float)
        conv = np.zeros(len(z), dtype=bool)
        act = np.flatnonzero(np.all(np.isfinite(J_inv), axis=(1, 2)))
        H = np.array(J_inv, dtype=float)
        F_last, step = np.full(z.shape, np.nan), np.full(z.shape, np.nan)
        for _ in range(CHORD_ITERATIONS):
            if act.size == 0:
                break
            with np.errstate(all="ignore"):
                F = p.residual(z[act], y[act])
                broyden_update(H, act, step[act], F - F_last[act])
                dz = -np.einsum("eij,ej->ei", H[act], F)
            F_last[act], step[act] = F, dz
            z[act] += dz
            rel = np.max(np.abs(dz) / p.range, axis=1)
            done = rel < CHORD_TOL
            conv[act[done]] = True
            act = act[~(done | ~np.isfinite(rel) | (rel > 0.5))]
        patient = np.zeros(len(z), bool) if patient is None else patient
        for sel, opts in ((~conv & ~patient, self.trial_options), (~conv & patient, self.options)):
            rest = np.flatnonzero(sel)
            if rest.size:
                b = p.solve(y[rest], seeds[rest], opts, linearize_result=False)
                z[rest] = np.concatenate([b.x, b.u], axis=1)
                conv[rest] = b.converged
        return z, conv

    def __call__(self, coords: np.ndarray, seeds: np.ndarray, need_eig: np.ndarray, J_inv: np.ndarray,
                 patient=None):
        """``solve``, then: z (E, k), converged (E,), attainable (E,), and the eigenvalues (E, n)
        of A (``state_matrix``) where asked (NaN elsewhere or unconverged)."""
        p = self.problem
        n = p.system.n
        z, conv = self.solve(coords, seeds, J_inv, patient)
        att = conv & np.all((z > p.lower) & (z < p.upper), axis=1)
        ev = np.full((coords.shape[0], n), np.nan + 0j)
        e = np.flatnonzero(need_eig & conv)
        if e.size:
            ev[e] = np.linalg.eigvals(state_matrix(p, z[e, :n], z[e, n:]))
        return z, conv, att, ev

    def one_sided(self, coords: np.ndarray, seeds: np.ndarray, J_inv: np.ndarray):
        """Eigenvalues of the forward- and backward-difference state matrices at the trims of
        coords (E, n) each (NaN where not converged): they differ at a table breakpoint."""
        p = self.problem
        z, conv = self.solve(coords, seeds, J_inv)
        n = p.system.n
        ev_p = np.full((coords.shape[0], n), np.nan + 0j)
        ev_m = ev_p.copy()
        c = np.flatnonzero(conv)
        if c.size:
            _, _, Ap, Am = linearize(p, z[c, :n], z[c, n:], sides=True)
            ev_p[c], ev_m[c] = np.linalg.eigvals(Ap), np.linalg.eigvals(Am)
        return ev_p, ev_m
