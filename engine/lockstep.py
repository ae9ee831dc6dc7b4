"""Several batched Newton solves advanced together, so that they share model calls.

A model evaluation has a fixed cost (Python and numpy calls, a few ms for a JSBSim aircraft)
besides its cost per row, so many small evaluations cost more than one large one.  Solves that do
not depend on each other (a section's start point and its coarse multi-start,
``flood.solve_together``; the flood's own batches call ``Grid.solve`` one after the other) are each
an ``engine/newton.Newton``; a
``Lockstep`` takes, per round, one model call per trim problem: the residuals and Jacobians of
the iterating points of all its solves, and with them the final residuals of the solves that
stopped iterating in the round before (``TrimProblem.residual_jacobian``'s extra rows).  Every row is evaluated as it would be alone (the evaluation is
row by row), so each solve's result is the one ``newton`` gives it.  Problems over several flight
conditions (``TrimProblem.over``) are not taken: their rows need ``TrimProblem.at``.
"""
from __future__ import annotations

import numpy as np

from .newton import Newton


class Lockstep:
    def __init__(self):
        self.running: list[tuple] = []   # (problem, Newton, fd_step, done)

    def __bool__(self) -> bool:
        return bool(self.running)

    def add(self, problem, y: np.ndarray, z: np.ndarray, options, done, jac=None) -> Newton:
        """Start solving rows y (N, m) from z (N, k) (updated in place); ``done(rows, result)`` gets
        ``newton``'s dict of the points rows (positions in y) as soon as their results are final.
        ``jac``: the solve's ``reuse.Jacobians`` (recording ones keep the inverses; none kept given:
        each step takes a fresh Jacobian).  Returns the solve's ``Newton``."""
        if problem.points is not None:
            raise ValueError("a lockstep solve needs a problem of one flight condition")
        it = Newton(problem, y, z, options, jac)
        self.running.append((problem, it, options.fd_step, done))
        return it

    def round(self) -> None:
        """One model call per problem: an iteration of every iterating solve, and the final
        residuals of the points that stopped in the round before."""
        by_problem: dict = {}
        for s in self.running:
            by_problem.setdefault(id(s[0]), []).append((s, s[1].due()))
        for solves in by_problem.values():
            prob = solves[0][0][0]
            due = [(s, r) for s, r in solves if r.size]
            z_e = np.concatenate([s[1].z[r] for s, r in due]) if due else None
            y_e = np.concatenate([s[1].y[r] for s, r in due]) if due else None
            R = None
            with np.errstate(all="ignore"):  # a wild iterate is caught in Newton.step, not warned about
                for fd in dict.fromkeys(s[2] for s, _ in solves if s[1].iterating):
                    it = [s for s, _ in solves if s[1].iterating and s[2] == fd]
                    req = [s[1].request() for s in it]
                    extra = (z_e, y_e) if due and R is None else None
                    out = prob.residual_jacobian(np.concatenate([q[0] for q in req]),
                                                 np.concatenate([q[1] for q in req]), fd, extra=extra)
                    if extra is not None:
                        R = out[2]
                    for s, (a, b) in zip(it, _bounds([q[0].shape[0] for q in req])):
                        s[1].step(out[0][a:b], out[1][a:b])
                if due and R is None:
                    R = prob.residual(z_e, y_e)
            for (s, rows), (a, b) in zip(due, _bounds([r.size for _, r in due])):
                s[1].settle(rows, R[a:b])
                s[3](rows, s[1].result(rows))
        self.running = [s for s in self.running if not s[1].finished]

    def run(self) -> None:
        while self.running:
            self.round()


def _bounds(sizes):
    ends = np.cumsum(sizes)
    return list(zip(ends - np.asarray(sizes), ends))
