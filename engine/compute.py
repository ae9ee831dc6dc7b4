"""Sections, stacks and lines: grids of constrained trims with continuation.

Algorithm (2-D; a line is the 1-D case):
1. Start: the grid point nearest the centre is trimmed from a default guess with the
   paper's start options (limited steps, more iterations).
2. Flood: in waves, every unsolved point next to (or diagonal to) a converged point is seeded from that
   neighbour's solution; a whole wave is one batched Newton solve.  Converged points
   outside X or U (a saturated control) seed their neighbours too, so the flood crosses
   saturated bands and reaches regions beyond them.  A point that fails from one
   neighbour is retried from each of its other converged neighbours before it is called
   unattainable.  Waves rather than rows: a wave is as wide as the front (tens to hundreds
   of points, so numpy's per-call cost is spread), and every point is seeded from an
   adjacent solution, which a row-by-row sweep cannot give to points whose row-neighbour
   failed.
3. Multi-start: a coarse sub-grid (every ~1/6 of each axis) is trimmed from default
   guesses.  Points the flood did not reach seed a new flood (islands not connected to the
   start).  Where a coarse point converges to a different attainable equilibrium from the
   one the flood found, it is kept in ``Section.alternates``: the stored grid shows the
   flood's (continuation) solution, and the explorer and ``aeset info`` list the others.
A stack solves each slice first from the previous slice's solution at the same grid point,
then floods and multi-starts within the slice.
"""
from __future__ import annotations

import hashlib
import json
import math
import time
from dataclasses import dataclass, field, replace
from datetime import datetime, timezone

import numpy as np

from .aircraft import Aircraft, load_aircraft
from .atmosphere import FlightCondition
from .constraints import validate_names
from .equations import SYSTEMS, UNITS
from .errors import SpecError
from .jsbsim.config import NAMES as CONFIG_NAMES
from .flood import Background, Cancelled, Overlap, Progress, State, coarse_points, fill, fields, flood  # noqa: F401 (Cancelled: public here)
from .section import Axis, Section
from .stability import classify
from .status import ATTAINABLE
from .trim import TrimOptions, TrimProblem, empty_linearization, linearize
from .spec_checks import CONDITION_AXES, MAX_POINTS, validate_spec  # noqa: F401 (public here)
from .rowops import row_max
from .warm import DEFER_FAILED_RESIDUALS, drag_options, linearise_points, solve_over, warm_fill, warm_section



@dataclass(frozen=True)
class AxisSpec:
    """One grid axis: a maneuver parameter or altitude/mach, SI values, ``count`` points."""

    name: str
    start: float
    stop: float
    count: int

    def values(self) -> np.ndarray:
        return np.linspace(self.start, self.stop, self.count)


@dataclass(frozen=True)
class SectionSpec:
    """What to compute.  All values SI and radians.

    ``constraints`` is the constraint set (names of the system's maneuver parameters, one per
    control); each is either on an axis or in ``fixed``.  For the full system ``V`` may be
    left out of both: it is then the flight condition's speed (Mach times the speed of sound,
    point by point when mach or altitude is an axis).
    """

    aircraft: str
    system: str
    constraints: tuple[str, ...]
    axes: tuple[AxisSpec, ...]
    fixed: tuple[tuple[str, float], ...] = ()
    altitude: float = 5000.0
    mach: float = 0.4
    atmosphere: str = "isa"
    x_cg: float | None = None
    h_x: float | None = None
    mass: float | None = None
    options: TrimOptions = field(default_factory=TrimOptions)
    title: str = ""
    interpolation: str = "linear"
    choices: tuple[tuple[str, str], ...] = ()  # (choice, option) of the aircraft's choices.json, sorted

    @property
    def fixed_dict(self) -> dict[str, float]:
        return dict(self.fixed)

    def to_dict(self) -> dict:
        return {
            "aircraft": self.aircraft, "system": self.system, "constraints": list(self.constraints),
            "axes": [[a.name, a.start, a.stop, a.count] for a in self.axes],
            "fixed": {k: v for k, v in self.fixed}, "altitude": self.altitude, "mach": self.mach,
            "atmosphere": self.atmosphere, "x_cg": self.x_cg, "h_x": self.h_x,
            "mass": self.mass, "options": self.options.as_dict(), "title": self.title,
        } | self._model_options()

    def _model_options(self) -> dict:
        # left out at their defaults, so that a linear, default-choice spec (and its cache key and
        # the bundled sections' stored spec) reads exactly as before these options existed
        out: dict = {}
        if self.interpolation != "linear":
            out["interpolation"] = self.interpolation
        if self.choices:
            out["choices"] = dict(self.choices)
        return out

    @classmethod
    def from_dict(cls, d: dict) -> "SectionSpec":
        try:
            return cls(
                aircraft=d["aircraft"], system=d["system"], constraints=tuple(d["constraints"]),
                axes=tuple(AxisSpec(str(a[0]), float(a[1]), float(a[2]), int(a[3])) for a in d["axes"]),
                fixed=tuple(sorted((str(k), float(v)) for k, v in d.get("fixed", {}).items())),
                altitude=float(d.get("altitude", 5000.0)), mach=float(d.get("mach", 0.4)),
                atmosphere=d.get("atmosphere", "isa"), x_cg=d.get("x_cg"), h_x=d.get("h_x"),
                mass=d.get("mass"), options=TrimOptions(**d.get("options", {})), title=d.get("title", ""),
                interpolation=str(d.get("interpolation", "linear")),
                choices=tuple(sorted((str(k), str(v)) for k, v in d.get("choices", {}).items())))
        except (KeyError, TypeError, ValueError, IndexError) as e:
            raise SpecError(f"malformed section spec ({type(e).__name__}: {e})") from None

    def with_axes(self, *axes: AxisSpec) -> "SectionSpec":
        return replace(self, axes=tuple(axes))


def engine_version() -> str:
    from . import __version__

    return __version__


def spec_key(spec: SectionSpec, aircraft: Aircraft) -> str:
    """Cache key: aircraft fingerprint, the spec with its options, and the engine version."""
    blob = json.dumps({"fingerprint": aircraft.fingerprint, "spec": spec.to_dict(),
                       "engine": engine_version()}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:24]


def resolve_aircraft(spec: SectionSpec, extra_dirs=(), *, loaded: Aircraft | None = None) -> Aircraft:
    """The aircraft of ``spec`` with its x_cg, rotor momentum, mass and configuration; ``loaded``:
    its data already loaded (``load_aircraft`` for the spec's aircraft, interpolation, choices)."""
    ac = loaded if loaded is not None else load_aircraft(spec.aircraft, extra_dirs=extra_dirs,
                                                         interpolation=spec.interpolation, choices=dict(spec.choices))
    if spec.x_cg is not None:
        ac = ac.with_x_cg(spec.x_cg)
    if spec.h_x is not None:
        ac = ac.with_rotor_momentum(spec.h_x)
    if spec.mass is not None:
        ac = ac.with_mass(spec.mass)
    config = {k: v for k, v in spec.fixed if k in CONFIG_NAMES}
    if config:   # flaps, speedbrake, spoilers, gear of a JSBSim aircraft (engine/jsbsim/config.py)
        from .jsbsim.config import configure

        ac = configure(ac, config)
    return ac


class Grid:
    """The grid points of a spec, flat (P = prod(shape), C order), and their trim problems.

    ``y`` (P, m): each point's constraint values in ``names`` order (SI); ``problems``: one
    TrimProblem per flight condition, point i's being ``problems[group[i]]``; ``lower``, ``upper``
    (n + m,): the region X x U (the union over the flight conditions).  ``warm``: a warm start's grid
    (``engine/warm.py``): solves keep their inverse Jacobians and batch all flight conditions."""

    def __init__(self, spec: SectionSpec, aircraft: Aircraft, *, warm: bool = False):
        self.spec = spec
        self.aircraft = aircraft
        self.system = SYSTEMS[spec.system]
        self.names = validate_names(self.system, spec.constraints)
        self.axes = [a.values() for a in spec.axes]
        self.shape = tuple(a.count for a in spec.axes)
        self.P = math.prod(self.shape)
        mesh = np.meshgrid(*self.axes, indexing="ij")
        coords = {a.name: m.ravel() for a, m in zip(spec.axes, mesh)}
        alt = coords.get("altitude", np.full(self.P, spec.altitude))
        mach = coords.get("mach", np.full(self.P, spec.mach))
        fixed = spec.fixed_dict
        # a trim problem per flight condition; for the full system Mach only sets V
        cond_mach = mach if self.system.name == "reduced" else np.zeros(self.P)
        keys = np.stack([alt, cond_mach], axis=1)
        if "altitude" in coords or "mach" in coords:
            uniq, group = np.unique(keys, axis=0, return_inverse=True)
        else:  # one condition (np.unique's sort over the rows: 2 ms of a 40 x 40 live drag step)
            uniq, group = keys[:1], np.zeros(self.P, dtype=np.intp)
        self.group = group.ravel()
        self.problems = [TrimProblem(aircraft, FlightCondition.from_mach(float(a_), float(m_) if m_ > 0 else spec.mach,
                                                                         spec.atmosphere), self.system, self.names)
                         for a_, m_ in uniq]
        y = np.empty((self.P, len(self.names)))
        for j, name in enumerate(self.names):
            if name in coords:
                y[:, j] = coords[name]
            elif name in fixed:
                y[:, j] = fixed[name]
            else:  # V of the full system from the flight condition
                a_sound = np.array([p.condition.air.a for p in self.problems])[self.group]
                y[:, j] = mach * a_sound
        self.y = y
        self.k = k = self.system.n + self.system.m
        # the region X x U: V's interval depends on the speed of sound, so over several flight
        # conditions this is the union (each point is judged against its own condition's region)
        self.lower = np.min([p.lower for p in self.problems], axis=0)
        self.upper = np.max([p.upper for p in self.problems], axis=0)
        self.range = self.problems[0].range
        self.warm = warm
        self.overlap = None  # background solves (flood.Overlap), once started
        self.cancel = None  # compute's cancel: the overlapped solves check it each round
        # False (a drag step): failed points' final residuals are left to _assemble (newton's failed_residuals)
        self.failed_residuals = True

    def solve(self, idx: np.ndarray, z0: np.ndarray | None, options: TrimOptions, jacobian_inverse=None):
        """Trim grid points idx from seeds z0 (or default guesses), stepping with the inverse
        Jacobians ``jacobian_inverse`` while they contract (``engine/reuse.py``); returns a dict of arrays."""
        if self.warm and np.unique(self.group[idx]).size > 1:
            return solve_over(self, idx, z0, options, jacobian_inverse)
        if self.overlap is not None and jacobian_inverse is None:
            return self.overlap.solve(idx, z0, options)  # with the background solves (flood.Overlap)
        out = None
        for g in np.unique(self.group[idx]):
            sel = np.flatnonzero(self.group[idx] == g)
            prob = self.problems[g]
            seeds = None if z0 is None else z0[sel]
            b = prob.solve(self.y[idx[sel]], seeds, options, linearize_result=False,
                           jacobian_inverse=None if jacobian_inverse is None else jacobian_inverse[sel],
                           record_jacobian=self.warm, failed_residuals=self.failed_residuals)
            if out is None:
                out = {k: np.empty((idx.size,) + v.shape[1:], v.dtype) for k, v in fields(b).items()}
            for k, v in fields(b).items():
                out[k][sel] = v
        return out

    def background(self, idx: np.ndarray, options: TrimOptions):
        """Start solving points idx from default guesses in the background of the grid's next solves
        (``flood.Overlap``: a warm grid of one flight condition; else solved at once); the handle's
        ``finish()`` gives ``solve``'s dict."""
        if self.warm and len(self.problems) == 1 and idx.size:
            self.overlap = self.overlap or Overlap(self)
            return self.overlap.start(idx, options)
        r = self.solve(idx, None, options)
        return Background(lambda: r)

    def default_guess(self, idx):
        z = np.empty((idx.size, self.k))
        for g in np.unique(self.group[idx]):
            sel = np.flatnonzero(self.group[idx] == g)
            z[sel] = self.problems[g].default_guess(self.y[idx[sel]])
        return z


def compute(spec: SectionSpec, *, aircraft: Aircraft | None = None, extra_dirs=(), progress=None,
            cancel=None, boundaries: bool | str = True, warm_start: Section | None = None,
            multistart: bool = True, point_analysis: bool = True) -> Section:
    """Compute a line (1 axis), section (2) or stack (3).  ``progress(fraction, message)`` is
    called as points converge; ``cancel.is_set()`` stops the work (raises Cancelled).  With
    ``boundaries`` a section gets its located curves (``Section.curves``; True: the quick pass,
    "full": every vertex refined to the tolerance) and a stack its level surfaces
    (``Section.surfaces``), see ``aeset.engine.curves``.  ``warm_start``: a section on the same grid
    (shape, system) whose solutions seed this one (``aeset.engine.warm``); the result is the set a
    cold compute gives, in a fraction of the time when the two are near.  ``multistart=False`` (warm
    starts only) leaves out the coarse multi-start, which finds islands the seeds do not reach: the
    explorer's live drag uses it between the steps, with looser Newton tolerances
    (``warm.drag_options``), and computes the exact set on release; with ``point_analysis=False``:
    A, eigenvalues and classes only, no B, eigenvectors, mode names, levels or breakpoint flags
    (``attrs["point_analysis"]`` 0)."""
    t0 = time.perf_counter()
    ac = aircraft if aircraft is not None else resolve_aircraft(spec, extra_dirs)
    validate_spec(spec, ac)
    grid = Grid(spec, ac, warm=warm_start is not None)
    grid.cancel = cancel
    grid.failed_residuals = warm_start is None or multistart or not DEFER_FAILED_RESIDUALS
    st = State(grid.P, grid.k)
    prog = Progress(progress, cancel, grid.P)
    options = spec.options if warm_start is None or multistart else drag_options(spec.options)
    alternates: list = []
    prog(0, "start")
    if warm_start is not None:
        moved, tries = warm_fill(grid, st, warm_start, options, prog, alternates, flood,
                          coarse_points(grid.shape) if multistart else np.zeros(0, dtype=int), step=not multistart)
    elif len(grid.shape) < 3:
        fill(grid, st, np.arange(grid.P), None, options, prog, 0, alternates, seed_first=False)
    else:
        n0, n1, n2 = grid.shape
        flat = np.arange(grid.P).reshape(grid.shape)
        for j in range(n2):
            pts = flat[:, :, j].ravel()
            seeded = False
            if j > 0:
                prev = flat[:, :, j - 1].ravel()
                ok = st.converged[prev]
                if np.any(ok):
                    r = grid.solve(pts[ok], st.z[prev[ok]], options)
                    st.store(pts[ok], r)
                    seeded = bool(np.any(r["converged"]))
            fill(grid, st, pts, (0, 1), options, prog, n0 * n1 * j, alternates, seed_first=seeded)
            prog(n0 * n1 * (j + 1), f"slice {j + 1}/{n2}")
    prog(grid.P, "linearising")
    sec = _assemble(grid, st, ac, spec, alternates, time.perf_counter() - t0, point_analysis,
                    drag=warm_start is not None and not multistart)
    if warm_start is not None:
        warm_section(sec, grid, warm_start, options, moved, tries)
    if boundaries and len(grid.shape) >= 2:
        from .curves import add_boundaries

        prog(grid.P, "boundaries")
        add_boundaries(sec, grid, boundaries)
    if progress is not None:
        progress(1.0, "done")
    return sec


def _assemble(grid: Grid, st: State, ac: Aircraft, spec: SectionSpec, alternates, seconds,
              point_analysis: bool = True, drag: bool = False) -> Section:
    system = grid.system
    n, m = system.n, system.m
    P = grid.P
    x = np.full((P, n), np.nan)
    u = np.full((P, m), np.nan)
    lin = empty_linearization(P, n, m)
    att = np.flatnonzero(st.status == ATTAINABLE)
    x[att], u[att] = st.z[att, :n], st.z[att, n:]
    due = np.flatnonzero(st.deferred)  # failed points whose final residual Newton left (a drag step)
    R = linearise_points(grid, lin, att, x, u, point_analysis, drag, st.final_residual[:, :n] if drag else None,
                         (due, st.z[due]))
    if due.size:
        st.residual_norm[due] = row_max(np.abs(R))  # as Newton.settle takes it
    shape = grid.shape
    data = {
        "x": x.reshape(shape + (n,)), "u": u.reshape(shape + (m,)),
        **{k: v.reshape(shape + v.shape[1:]) for k, v in lin.items()},
        "status": st.status.reshape(shape), "limit": st.limit.reshape(shape),
        "limit_side": st.limit_side.reshape(shape), "limit_value": st.limit_value.reshape(shape),
        "iterations": st.iterations.reshape(shape), "residual_norm": st.residual_norm.reshape(shape),
    }
    alts = []
    for a in alternates:
        zz = np.array(a["z"])
        g = grid.group[a["flat"]]
        Ai, _ = linearize(grid.problems[g], zz[None, :n], zz[None, n:])
        w = np.linalg.eigvals(Ai)
        alts.append({"index": [int(i) for i in np.unravel_index(a["flat"], shape)], "x": zz[:n].tolist(),
                     "u": zz[n:].tolist(), "stability": int(classify(w)[0]),
                     "eigenvalues": [[float(l.real), float(l.imag)] for l in w[0]],
                     **({"source": a["source"]} if "source" in a else {})})
    attrs = {
        "aircraft": ac.name, "aircraft_label": ac.label, "aircraft_caveat": ac.caveat,
        "fingerprint": ac.fingerprint, "system": system.name, "constraints": list(grid.names),
        "fixed": dict(spec.fixed), "condition": {"altitude": spec.altitude, "mach": spec.mach,
                                                 "atmosphere": spec.atmosphere},
        "x_cg": ac.x_cg, "h_x": ac.h_x, "mass": ac.mass, "options": spec.options.as_dict(), "spec": spec.to_dict(),
        "engine_version": engine_version(), "created": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "compute_seconds": round(seconds, 4), "title": spec.title,
        "region_lower": grid.lower.tolist(), "region_upper": grid.upper.tolist(),
        "state_units": [UNITS[s] for s in system.states], "control_units": ac.units_of(system.controls),
    }
    if not point_analysis:
        attrs["point_analysis"] = 0
    axes = [Axis(a.name, v, UNITS[a.name]) for a, v in zip(spec.axes, grid.axes)]
    seeds = np.where(st.converged[:, None], st.z, np.nan)
    jac = None if st.jacobian_inverse is None else np.where(st.converged[:, None, None], st.jacobian_inverse, np.nan)
    return Section(axes=axes, states=system.states, controls=system.controls, data=data, attrs=attrs,
                   alternates=alts, seeds=seeds, jacobian_inverses=jac)
