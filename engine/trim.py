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
from .atmosphere import FlightCondition
from .constraints import constraint_residual, validate_constraints, validate_names
from .equations import REDUCED, Dynamics, System
from .errors import SpecError
from .stability import class_name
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

    @property
    def attainable(self) -> np.ndarray:
        return self.status == ATTAINABLE

    def reason(self, i: int) -> str:
        names = self.system.states + self.system.controls
        k, side = int(self.limit[i]), int(self.limit_side[i])
        extra = {}
        if self.problem is not None and k >= 0:
            extra = dict(bound=float((self.problem.upper if side > 0 else self.problem.lower)[k]),
                         converged=bool(self.converged[i]),
                         hard=_finite((self.problem.hard_upper if side > 0 else self.problem.hard_lower)[k]))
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
        return linear_model(self.batch.problem, self.x, self.u, self.A, self.B, outputs=outputs)


class TrimProblem:
    """A constrained trim problem: aircraft, flight condition, system, constraint names.

    For the reduced system V is the flight condition's speed; for the full system the
    flight condition fixes altitude (density, speed of sound) and V is a state.
    """

    def __init__(self, aircraft: Aircraft, condition: FlightCondition, system: System | str,
                 constraint_names: tuple[str, ...] | list[str]):
        from .equations import SYSTEMS

        if isinstance(system, str):
            if system not in SYSTEMS:
                raise SpecError(f"unknown system {system!r}; known: {', '.join(SYSTEMS)}")
            system = SYSTEMS[system]
        self.system = system
        self.constraint_names = validate_names(system, constraint_names)
        self.aircraft = aircraft
        self.condition = condition
        self.dyn = Dynamics(aircraft, condition, system)
        n, m = system.n, system.m
        lo = np.empty(n + m)
        hi = np.empty(n + m)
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
            lo[i], hi[i] = bounds[s]
            if s in hard:
                hard_lo[i], hard_hi[i] = hard[s]
        lo[n:] = aircraft.control_min[:m]
        hi[n:] = aircraft.control_max[:m]
        self.lower, self.upper = lo, hi
        self.range = hi - lo
        self.hard_lower, self.hard_upper = hard_lo, hard_hi

    # -- the augmented system ------------------------------------------------------
    def residual(self, z: np.ndarray, y: np.ndarray) -> np.ndarray:
        """[f(x, u); g(x, u) - y], (N, n + m)."""
        n = self.system.n
        x, u = z[:, :n], z[:, n:]
        xdot, load = self.dyn.f_and_load(x, u)
        return np.concatenate([xdot, constraint_residual(self.system, self.constraint_names, x, load, y)], axis=1)

    def residual_jacobian(self, z: np.ndarray, y: np.ndarray, fd_step: float):
        """Residual (N, k) and forward-difference Jacobian (N, k, k), one batched evaluation."""
        N, k = z.shape
        h = fd_step * np.maximum(np.abs(z), self.range)  # (N, k)
        zz = np.repeat(z[:, None, :], k + 1, axis=1)
        idx = np.arange(k)
        zz[:, idx + 1, idx] += h
        R = self.residual(zz.reshape(N * (k + 1), k), np.repeat(y, k + 1, axis=0)).reshape(N, k + 1, k)
        F = R[:, 0, :]
        J = ((R[:, 1:, :] - F[:, None, :]) / h[:, :, None]).transpose(0, 2, 1)
        return F, J

    def default_guess(self, y: np.ndarray) -> np.ndarray:
        """A start guess for each row of y (N, k): level-ish flight at the given parameters."""
        y = np.atleast_2d(y)
        N = y.shape[0]
        c = dict(zip(self.constraint_names, y.T))
        n = self.system.n
        z = np.zeros((N, n + self.system.m))
        alpha = c.get("alpha", np.full(N, 5.0 * math.pi / 180))
        beta = c.get("beta", np.zeros(N))
        z[:, 3], z[:, 4] = alpha, beta
        if self.system is REDUCED:
            w = c.get("omega_v", np.zeros(N))
            z[:, 0] = w * np.cos(alpha) * np.cos(beta)
            z[:, 1] = w * np.sin(beta)
            z[:, 2] = w * np.sin(alpha) * np.cos(beta)
            return z
        V = c.get("V", np.full(N, self.condition.V))
        gamma = c.get("gamma", np.zeros(N))
        if "turn_rate" in c:
            omega = c["turn_rate"]
        elif "radius" in c:
            omega = V * np.cos(gamma) / c["radius"]
        else:
            omega = np.zeros(N)
        g = self.condition.air.g
        phi = c.get("phi", np.arctan(V * omega / g))
        theta = gamma + alpha * np.cos(phi)
        z[:, 5], z[:, 6], z[:, 7] = V, theta, phi
        z[:, 0] = -omega * np.sin(theta)
        z[:, 1] = omega * np.sin(phi) * np.cos(theta)
        z[:, 2] = omega * np.cos(phi) * np.cos(theta)
        z[:, n + 3] = 0.5  # throttle
        return z

    # -- Newton ----------------------------------------------------------------------
    def solve(self, y: np.ndarray, z0: np.ndarray | None = None, options: TrimOptions = TrimOptions(),
              *, linearize_result: bool = True, jacobian_inverse: np.ndarray | None = None,
              record_jacobian: bool = False) -> TrimBatch:
        """Trim every row of y (N, k) from the guesses z0 (N, n + m); never raises on divergence.
        ``jacobian_inverse`` (N, k, k): inverse Jacobians to step with while they contract (seeds
        from a nearby solution, with the inverses found there; NaN rows: none), see
        ``engine/reuse.py``; with it or ``record_jacobian`` the batch carries the last inverses
        in ``jacobian_inverse``."""
        y = np.atleast_2d(np.asarray(y, dtype=float))
        N, kc = y.shape
        n, m = self.system.n, self.system.m
        k = n + m
        if kc != m:
            raise SpecError(f"expected {m} constraint values per point, got {kc}")
        z = self.default_guess(y) if z0 is None else np.array(np.atleast_2d(z0), dtype=float)
        if z.shape != (N, k):
            raise SpecError(f"guess has shape {z.shape}, expected {(N, k)}")
        status = np.full(N, NOT_CONVERGED, dtype=np.int8)
        limit = np.full(N, -1, dtype=np.int8)
        side = np.zeros(N, dtype=np.int8)
        limit_value = np.full(N, np.nan)
        iterations = np.zeros(N, dtype=np.int16)
        residual_norm = np.full(N, np.nan)
        active = np.arange(N)
        rng = self.range
        soft_lo = self.lower - options.excursion * rng
        soft_hi = self.upper + options.excursion * rng
        stop_lo = np.maximum(soft_lo, self.hard_lower)
        stop_hi = np.minimum(soft_hi, self.hard_upper)
        converged_idx = []
        jac = Jacobians(N, k, jacobian_inverse, record_jacobian)
        for _ in range(options.max_iterations):
            if active.size == 0:
                break
            za, ya = z[active], y[active]
            with np.errstate(all="ignore"):  # a wild iterate is caught below, not warned about
                F, J = jac.evaluate(self, active, za, ya, options.fd_step)
            lost = ~np.all(np.isfinite(F), axis=1)  # the equations themselves broke down
            J[lost] = np.eye(k)
            F[lost] = 0.0
            dz, singular = jac.step(active, J, -F) if jac.record else _solve(J, -F)
            bad = singular | ~np.all(np.isfinite(dz), axis=1) | lost
            rel = np.max(np.abs(dz) / rng, axis=1)
            factor = np.minimum(1.0, options.max_step / np.where(bad, 1.0, np.maximum(rel, 1e-300)))
            zn = za + np.where(bad[:, None], 0.0, factor[:, None] * dz)
            over = np.maximum((zn - stop_hi) / rng, (stop_lo - zn) / rng)
            out = (np.max(over, axis=1) > 0) & ~bad
            retry, back = jac.judge(active, za, rel, (bad & ~lost) | out | (factor < 1.0))
            if np.any(retry):  # a kept inverse's step not taken (engine/reuse.py)
                zn[retry], bad, out = back, bad & ~retry, out & ~retry
            za = zn
            z[active] = za
            iterations[active] += 1
            # stopped: singular Jacobian, non-finite equations, or an iterate past the excursion band
            status[active[bad]] = SINGULAR_JACOBIAN
            status[active[lost]] = NOT_CONVERGED
            if np.any(out):
                _mark_limit(self.system, active[out], za[out], over[out], za[out] > self.lower + 0.5 * rng,
                            status, limit, side, limit_value)
            done = (factor >= 1.0) & (rel < options.step_tol) & ~bad & ~out & ~retry
            converged_idx.append(active[done])
            active = active[~(bad | out | done)]
        conv = np.concatenate(converged_idx) if converged_idx else np.zeros(0, dtype=int)
        if conv.size:
            F = self.residual(z[conv], y[conv])
            rn = np.max(np.abs(F), axis=1)
            residual_norm[conv] = rn
            ok = np.isfinite(rn) & (rn <= options.residual_tol)
            zc = z[conv]
            excess = np.maximum((zc - self.upper) / rng, (self.lower - zc) / rng)
            inside = np.all(excess < 0, axis=1)
            status[conv[ok & inside]] = ATTAINABLE
            sat = ok & ~inside
            if np.any(sat):
                _mark_limit(self.system, conv[sat], zc[sat], excess[sat], zc[sat] > self.lower + 0.5 * rng,
                            status, limit, side, limit_value)
        stopped = np.setdiff1d(np.arange(N), conv)
        if stopped.size:
            with np.errstate(all="ignore"):
                F = self.residual(z[stopped], y[stopped])
            residual_norm[stopped] = np.max(np.abs(F), axis=1)
        x, u = z[:, :n].copy(), z[:, n:].copy()
        lin = empty_linearization(N, n, m)
        att = np.flatnonzero(status == ATTAINABLE)
        if linearize_result and att.size:
            fill_linearization(lin, att, self, x[att], u[att])
        converged = np.zeros(N, dtype=bool)
        converged[conv] = np.isfinite(residual_norm[conv]) & (residual_norm[conv] <= options.residual_tol)
        return TrimBatch(self.system, self.constraint_names, y, x, u, status, limit, side, limit_value,
                         iterations, residual_norm, lin["A"], lin["B"], lin["eigenvalues"], lin["eigenvectors"],
                         lin["stability"], converged, lin["nonsmooth"], problem=self,
                         jacobian_inverse=jac.H)


def _finite(v) -> float | None:
    return float(v) if np.isfinite(v) else None


def _mark_limit(system, idx, z, excess, above, status, limit, side, limit_value):
    """Record the variable furthest outside its interval for each point of idx.  ``above``:
    each variable is on the max side of its interval (above its middle; a value exactly on its
    max is there too, which ``z > upper`` missed)."""
    j = np.argmax(excess, axis=1)
    rows = np.arange(idx.size)
    n = system.n
    status[idx] = np.where(j >= n, CONTROL_SATURATED, STATE_OUTSIDE)
    limit[idx] = j
    side[idx] = np.where(above[rows, j], 1, -1)
    limit_value[idx] = z[rows, j]


def _solve(J: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Solve J dz = b for a stack; singular systems give NaN rows and a True flag."""
    singular = np.zeros(J.shape[0], dtype=bool)
    try:
        dz = np.linalg.solve(J, b[..., None])[..., 0]
    except np.linalg.LinAlgError:
        dz = np.empty_like(b)
        for i in range(J.shape[0]):
            try:
                dz[i] = np.linalg.solve(J[i], b[i])
            except np.linalg.LinAlgError:
                dz[i] = np.nan
                singular[i] = True
    return dz, singular


def trim(aircraft: Aircraft, condition: FlightCondition, system: System | str, constraints: dict[str, float],
         *, guess: np.ndarray | None = None, options: TrimOptions | None = None) -> TrimResult:
    """Trim one point: constraints by name (SI / radians), e.g. {"V": 153.0, "gamma": 0, ...}.

    Without a guess the start-point options (limited steps, more iterations) are used.
    """
    problem = TrimProblem(aircraft, condition, system, tuple(constraints))
    names, y = validate_constraints(problem.system, constraints)
    check_trim_request(aircraft, condition, problem.system.name, constraints)
    opts = options if options is not None else TrimOptions().for_start()
    batch = problem.solve(y[None, :], None if guess is None else np.atleast_2d(guess), opts)
    return batch.point(0)
