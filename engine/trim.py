"""Constrained trim, batched: Newton-Raphson on f(x, u) = 0, g(x, u) = y (paper eqs. 15-16).

Unknowns z = (x, u), n + m of them, for N points at once.  Each iteration evaluates the
residual at z and at z + h_j e_j for every unknown j in one vectorised call of
N (n + m + 1) rows: a forward-difference Jacobian.  Forward rather than central differences
because Newton only needs a Jacobian good enough to contract (relative error ~1e-8 costs
nothing in the number of iterations) and it halves the cost; the stored A and B are then
taken once, at the converged point, by central differences (``linearize``).

Steps are limited: the whole increment is scaled so that no |dz_i| exceeds ``max_step``
times that variable's range (its interval in X or U).  Convergence is judged on the
increments relative to each variable's range (``step_tol``) and confirmed on the residual
(``residual_tol``).  An iterate may wander past X or U by ``excursion`` of a range (the tables
extrapolate linearly); further out it is stopped and the variable that left is reported.
A converged point is attainable when x is strictly inside X and u strictly inside U;
otherwise the variable furthest outside (in fractions of its range) names the reason.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .aircraft import Aircraft
from .atmosphere import FlightCondition, stack_conditions, take_conditions
from .constraints import constraint_residual, validate_constraints, validate_names
from .equations import LOADS_STATES, Dynamics, System
from .errors import SpecError
from .stability import class_name
from .guesses import default_guess
from .newton import newton
from .status import (ATTAINABLE, CONTROL_SATURATED, NOT_CONVERGED, SINGULAR_JACOBIAN, STATE_OUTSIDE,  # noqa: F401
                     HARD_STOPS, STATUS_NAMES, Status, describe)  # STATUS_NAMES, CONTROL_SATURATED: re-exported
from .reuse import Jacobians
from .linearise import (KINK, KINK_CLASS_CHANGE, NONSMOOTH_NAMES, SMOOTH, empty_linearization,  # noqa: F401
                        fill_linearization, linearize, nonsmooth)
from .validity import check_options, check_trim_request

_EPS = np.finfo(float).eps


@dataclass(frozen=True)
class TrimOptions:
    """Newton options.  Ranges are those of X and U (see ``TrimProblem.lower/upper``)."""

    max_iterations: int = 30
    step_tol: float = 1e-10
    residual_tol: float = 1e-9
    max_step: float = 0.5
    excursion: float = 0.25
    fd_step: float = math.sqrt(_EPS)

    def __post_init__(self):
        check_options(self)  # every option range-checked, wherever it came from (CLI, spec file, API)

    def for_start(self) -> "TrimOptions":
        """The paper's start-point options: limited steps and more iterations."""
        return replace(self, max_step=min(self.max_step, 0.05), max_iterations=max(self.max_iterations, 300))

    def for_multistart(self) -> "TrimOptions":
        """Coarse multi-start from default guesses: limited steps, a bounded number of iterations
        (an island's points converge in tens of iterations; a guess that has not converged by
        then is left to the continuation)."""
        return replace(self, max_step=min(self.max_step, 0.1), max_iterations=max(self.max_iterations, 80))

    def as_dict(self) -> dict:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


@dataclass
class TrimBatch:
    """Results for N points.  x (N, n), u (N, m) hold the last iterate of every point (for an
    unattainable point: where Newton stopped); A (N, n, n), B (N, n, m), eigenvalues (N, n),
    eigenvectors (N, n, n; columns) are NaN unless attainable.  ``limit`` indexes
    ``states + controls`` (-1: none), ``limit_side`` is -1 (min) or +1 (max), ``limit_value``
    the value that variable had (SI).  ``converged``: Newton converged (inside X and U or not).
    ``nonsmooth``: 0 smooth, 1 on a table kink, 2 on a kink where the class differs by side."""

    system: System
    constraint_names: tuple[str, ...]
    y: np.ndarray
    x: np.ndarray
    u: np.ndarray
    status: np.ndarray
    limit: np.ndarray
    limit_side: np.ndarray
    limit_value: np.ndarray
    iterations: np.ndarray
    residual_norm: np.ndarray
    A: np.ndarray
    B: np.ndarray
    eigenvalues: np.ndarray
    eigenvectors: np.ndarray
    stability: np.ndarray
    converged: np.ndarray
    nonsmooth: np.ndarray
    problem: "TrimProblem | None" = None  # what was solved: dynamics for the point analyses
    jacobian_inverse: np.ndarray | None = None  # (N, k, k) the last inverse Jacobians, when kept (engine/reuse.py)
    final_residual: np.ndarray | None = None  # (N, k) the residual at x, u as Newton's last evaluation gave it
    residual_deferred: np.ndarray | None = None  # (N,) residual_norm left NaN, to evaluate (solve's failed_residuals)

    @property
    def attainable(self) -> np.ndarray:
        return self.status == ATTAINABLE

    def reason(self, i: int) -> str:
        names = self.system.states + self.system.controls
        k, side = int(self.limit[i]), int(self.limit_side[i])
        extra = {}
        if self.problem is not None and k >= 0:
            bounds = self.problem.upper if side > 0 else self.problem.lower
            extra = dict(bound=float((bounds if bounds.ndim == 1 else bounds[i])[k]),
                         converged=bool(self.converged[i]),
                         hard=_finite((self.problem.hard_upper if side > 0 else self.problem.hard_lower)[k]))
        if self.problem is not None and k >= 0:
            extra["si_unit"] = self.problem.aircraft.units_of([names[k]])[0]   # a normalised surface: no degrees
        return describe(names, int(self.status[i]), k, side, float(self.limit_value[i]), int(self.stability[i]),
                        **extra)

    def point(self, i: int) -> "TrimResult":
        return TrimResult(batch=self, index=i)


@dataclass(frozen=True)
class TrimResult:
    """One point of a TrimBatch, with the same fields as scalars; never None."""

    batch: TrimBatch
    index: int

    def __getattr__(self, name):
        if name in ("x", "u", "A", "B", "eigenvalues", "eigenvectors", "y"):
            return getattr(self.batch, name)[self.index]
        raise AttributeError(name)

    @property
    def status(self) -> str:
        return Status(int(self.batch.status[self.index])).key

    @property
    def attainable(self) -> bool:
        return bool(self.batch.status[self.index] == ATTAINABLE)

    @property
    def reason(self) -> str:
        return self.batch.reason(self.index)

    @property
    def iterations(self) -> int:
        return int(self.batch.iterations[self.index])

    @property
    def residual_norm(self) -> float:
        return float(self.batch.residual_norm[self.index])

    @property
    def stability_class(self) -> str:
        return class_name(int(self.batch.stability[self.index]))

    @property
    def nonsmooth(self) -> str:
        return NONSMOOTH_NAMES[int(self.batch.nonsmooth[self.index])]

    @property
    def limit(self) -> str | None:
        k = int(self.batch.limit[self.index])
        return None if k < 0 else (self.batch.system.states + self.batch.system.controls)[k]

    @property
    def state(self) -> dict[str, float]:
        return dict(zip(self.batch.system.states, map(float, self.x)))

    @property
    def controls(self) -> dict[str, float]:
        return dict(zip(self.batch.system.controls, map(float, self.u)))

    def linear_model(self, outputs=None):
        """A, B, C, D with names and units (``aeset.engine.linear``); attainable points only."""
        from .point import require_attainable
        from .linear import linear_model

        require_attainable(self)
        return linear_model(self.batch.problem.point_problem(self.index), self.x, self.u, self.A, self.B,
                            outputs=outputs)


class TrimProblem:
    """A constrained trim problem: aircraft, flight condition, system, constraint names.

    For the reduced system V is the flight condition's speed; for the full system the
    flight condition fixes altitude (density, speed of sound) and V is a state.
    """

    points: int | None = None   # over several flight conditions: how many (one per point)
    glide = False               # a thrustless aircraft's full system: throttle held, gamma free
    free: tuple[str, ...] = ()

    def __init__(self, aircraft: Aircraft, condition: FlightCondition, system: System | str,
                 constraint_names: tuple[str, ...] | list[str]):
        from .equations import SYSTEMS

        if isinstance(system, str):
            if system not in SYSTEMS:
                raise SpecError(f"unknown system {system!r}; known: {', '.join(SYSTEMS)}")
            system = SYSTEMS[system]
        self.system = system
        # an aircraft without thrust (a glider without airbrake): its throttle does nothing, so in the
        # full system it is held at 0 and the flight-path angle is what the glide gives, not a constraint
        self.glide = system.name == "full" and bool(getattr(aircraft, "thrustless", False))
        self.free = ("gamma",) if self.glide else ()
        self.constraint_names = validate_names(system, constraint_names, self.free, glide_note(aircraft))
        self.aircraft = aircraft
        self.condition = condition
        self.dyn = Dynamics(aircraft, condition, system)
        # over several flight conditions (``over``): the number of points, one condition each
        self.points = None if np.ndim(condition.altitude) == 0 else int(np.size(condition.altitude))
        n, m = system.n, system.m
        shape = () if self.points is None else (self.points,)
        lo = np.empty(shape + (n + m,))   # per point when V's interval follows the point's speed of sound
        hi = np.empty(shape + (n + m,))
        hard_lo = np.full(n + m, -np.inf)
        hard_hi = np.full(n + m, np.inf)
        bounds = {
            "p": (-aircraft.rate_max, aircraft.rate_max),
            "q": (-aircraft.rate_max, aircraft.rate_max),
            "r": (-aircraft.rate_max, aircraft.rate_max),
            "alpha": aircraft.alpha_range,
            "beta": aircraft.beta_range,
            "V": (aircraft.mach_range[0] * condition.air.a, aircraft.mach_range[1] * condition.air.a),
            "theta": (-math.pi / 2, math.pi / 2),
            "phi": (-math.pi, math.pi),
        }
        hard = HARD_STOPS  # where the equations themselves break down: never step past
        for i, s in enumerate(system.states):
            lo[..., i], hi[..., i] = bounds[s]
            if s in hard:
                hard_lo[i], hard_hi[i] = hard[s]
        lo[..., n:] = aircraft.control_min[:m]
        hi[..., n:] = aircraft.control_max[:m]
        if self.glide:   # the idle throttle held at 0: the middle of a nominal interval, never a limit
            lo[..., n + 3], hi[..., n + 3] = -1.0, 1.0
        self.lower, self.upper = lo, hi
        self.range = hi - lo
        self.hard_lower, self.hard_upper = hard_lo, hard_hi

    @classmethod
    def over(cls, aircraft: Aircraft, conditions, system: System | str, constraint_names) -> "TrimProblem":
        """One problem over several flight conditions: point i of ``solve`` flies in conditions[i]
        (its own altitude, air and gravity).  The points are solved in one batch, which is what
        makes a grid of many conditions fast (each Newton step is one vectorised evaluation)."""
        return cls(aircraft, stack_conditions(conditions), system, constraint_names)

    def at(self, rows: np.ndarray, bounds: bool = True) -> "TrimProblem":
        """The problem of points ``rows`` (indices into this problem's points, repeats allowed):
        itself when it has one flight condition, else a problem over those points' conditions.
        ``bounds`` False: for evaluating the residual only (a finite-difference batch's rows,
        each point repeated): X x U's per-point bounds are not gathered (None), which on such a
        batch cost more than its conditions."""
        if self.points is None:
            return self
        sub = object.__new__(TrimProblem)
        sub.__dict__.update(self.__dict__)
        sub.condition = take_conditions(self.condition, rows)
        sub.dyn = Dynamics(self.aircraft, sub.condition, self.system)
        sub.points = int(np.size(rows))
        sub.lower, sub.upper, sub.range = (self.lower[rows], self.upper[rows], self.range[rows]) if bounds else (None,) * 3
        return sub

    def point_problem(self, i: int) -> "TrimProblem":
        """The one-condition problem of point i."""
        if self.points is None:
            return self
        return TrimProblem(self.aircraft, take_conditions(self.condition, i), self.system, self.constraint_names)

    # -- the augmented system ------------------------------------------------------
    def residual(self, z: np.ndarray, y: np.ndarray, blocks=None) -> np.ndarray:
        """[f(x, u); g(x, u) - y], (N, n + m).  ``blocks``: see ``Dynamics.f_and_load``."""
        n = self.system.n
        return self.residual_from(z, y, *self.dyn.f_and_load(z[:, :n], z[:, n:], blocks))

    def residual_from(self, z: np.ndarray, y: np.ndarray, xdot: np.ndarray, load) -> np.ndarray:
        """``residual`` of rows z from their f_and_load (``linearise.state_matrix``'s extra rows)."""
        n = self.system.n
        g = [constraint_residual(self.system, self.constraint_names, z[:, :n], load, y)]
        if self.glide:
            g.append(z[:, n + 3:n + 4])   # throttle = 0
        return np.concatenate([xdot] + g, axis=1)

    def residual_jacobian(self, z: np.ndarray, y: np.ndarray, fd_step: float, extra=None):
        """Residual (N, k) and forward-difference Jacobian (N, k, k), one batched evaluation.
        ``extra`` (z_e, y_e) (one flight condition only): rows whose residual (E, k) the same
        evaluation gives as well, returned third (``engine/lockstep.py``)."""
        N, k = z.shape
        h = fd_step * np.maximum(np.abs(z), self.range)  # (N, k)
        zz = np.repeat(z[:, None, :], k + 1, axis=1)
        idx = np.arange(k)
        zz[:, idx + 1, idx] += h
        rows = self.at(np.repeat(np.arange(N), k + 1), bounds=False)
        args = (zz.reshape(N * (k + 1), k), np.repeat(y, k + 1, axis=0))
        tail = 0
        if extra is not None:
            if self.points is not None:
                raise ValueError("extra rows need a problem of one flight condition")
            args, tail = (np.concatenate([args[0], extra[0]]), np.concatenate([args[1], extra[1]])), extra[0].shape[0]
        if isinstance(rows.dyn, Dynamics) and type(self).residual is TrimProblem.residual:
            # theta's and phi's rows have the point's build-up inputs: their loads are copied (engine/blocks.py)
            free = [0] + [j + 1 for j, s in enumerate(self.system.states) if s not in LOADS_STATES]
            if len(free) > 1:
                args += ((k + 1, [free], tail),)
        R_all = rows.residual(*args)
        R = R_all[:N * (k + 1)].reshape(N, k + 1, k)
        F = R[:, 0, :]
        J = ((R[:, 1:, :] - F[:, None, :]) / h[:, :, None]).transpose(0, 2, 1)
        return (F, J) if extra is None else (F, J, R_all[N * (k + 1):])

    def default_guess(self, y: np.ndarray) -> np.ndarray:
        """A start guess for each row of y (N, k): level-ish flight at the given parameters
        (``engine/guesses.py``)."""
        return default_guess(self, y)

    # -- Newton ----------------------------------------------------------------------
    def solve(self, y: np.ndarray, z0: np.ndarray | None = None, options: TrimOptions = TrimOptions(),
              *, linearize_result: bool = True, jacobian_inverse: np.ndarray | None = None,
              record_jacobian: bool = False, failed_residuals: bool = True) -> TrimBatch:
        """Trim every row of y (N, k) from the guesses z0 (N, n + m); never raises on divergence.
        ``jacobian_inverse`` (N, k, k): inverse Jacobians to step with while they contract (seeds
        from a nearby solution, with the inverses found there; NaN rows: none), see
        ``engine/reuse.py``; with it or ``record_jacobian`` the batch carries the last inverses
        in ``jacobian_inverse``.  Over several flight conditions (``over``)
        row i of y flies in condition i."""
        y = np.atleast_2d(np.asarray(y, dtype=float))
        N, kc = y.shape
        n, m = self.system.n, self.system.m
        k = n + m
        if kc != len(self.constraint_names):
            raise SpecError(f"expected {len(self.constraint_names)} constraint values per point, got {kc}")
        if self.points is not None and N != self.points:
            raise SpecError(f"{N} points for a problem over {self.points} flight conditions")
        z = self.default_guess(y) if z0 is None else np.array(np.atleast_2d(z0), dtype=float)
        if z.shape != (N, k):
            raise SpecError(f"guess has shape {z.shape}, expected {(N, k)}")
        jac = Jacobians(N, k, jacobian_inverse, record_jacobian)
        r = newton(self, y, z, options, jac, failed_residuals)
        x, u = z[:, :n].copy(), z[:, n:].copy()
        lin = empty_linearization(N, n, m)
        att = np.flatnonzero(r["status"] == ATTAINABLE)
        if linearize_result and att.size:
            fill_linearization(lin, att, self.at(att), x[att], u[att], modes=False)   # the batch keeps no mode names
        return TrimBatch(self.system, self.constraint_names, y, x, u, r["status"], r["limit"], r["limit_side"],
                         r["limit_value"], r["iterations"], r["residual_norm"], lin["A"], lin["B"],
                         lin["eigenvalues"], lin["eigenvectors"], lin["stability"], r["converged"], lin["nonsmooth"],
                         problem=self, jacobian_inverse=jac.H, final_residual=r["final_residual"],
                         residual_deferred=r["residual_deferred"])


def glide_note(aircraft) -> str:
    return (f"{aircraft.name} has no thrust: in the full system its throttle is held at 0 and the flight-path "
            "angle gamma is the glide's result; give V, turn_rate or radius, and beta or phi")


def _finite(v) -> float | None:
    return float(v) if np.isfinite(v) else None


def trim(aircraft: Aircraft, condition: FlightCondition, system: System | str, constraints: dict[str, float],
         *, guess: np.ndarray | None = None, options: TrimOptions | None = None) -> TrimResult:
    """Trim one point: constraints by name (SI / radians), e.g. {"V": 153.0, "gamma": 0, ...}.

    Without a guess the start-point options (limited steps, more iterations) are used.
    """
    problem = TrimProblem(aircraft, condition, system, tuple(constraints))
    names, y = validate_constraints(problem.system, constraints, problem.free, glide_note(aircraft))
    check_trim_request(aircraft, condition, problem.system.name, constraints)
    opts = options if options is not None else TrimOptions().for_start()
    batch = problem.solve(y[None, :], None if guess is None else np.atleast_2d(guess), opts)
    return batch.point(0)
