"""One equilibrium in depth: its named modes, flight figures and handling-qualities levels,
as one JSON-ready dict (``aeset trim --json``, the explorer's point panel)."""
from __future__ import annotations

import numpy as np

from .errors import SpecError
from .handling import flight_figures, handling_qualities
from .modes import mode_table


def require_attainable(result) -> None:
    """Raise a one-line SpecError unless the trim result is an attainable point."""
    if not result.attainable:
        raise SpecError(f"the point is not attainable ({result.reason}): it has no linear model")


def point_report(problem, x: np.ndarray, u: np.ndarray, eigenvalues: np.ndarray, eigenvectors: np.ndarray,
                 *, category: str = "A") -> dict:
    """Modes (``modes.mode_table``), flight figures and handling-qualities levels of one attainable
    equilibrium; SI and radians."""
    return {
        "modes": mode_table(eigenvalues, eigenvectors, problem.system.states,
                            float(np.asarray(x)[problem.system.states.index("alpha")])),
        "flight": flight_figures(problem, np.asarray(x, dtype=float), np.asarray(u, dtype=float)),
        "handling_qualities": handling_qualities(problem, np.asarray(x, dtype=float), np.asarray(u, dtype=float),
                                                 eigenvalues, eigenvectors, category=category),
    }


def result_report(result, *, category: str = "A") -> dict:
    """``point_report`` of a TrimResult (attainable)."""
    require_attainable(result)
    return point_report(result.batch.problem, result.x, result.u, result.eigenvalues, result.eigenvectors,
                        category=category)


def section_problem(sec, index, *, extra_dirs=()):
    """The TrimProblem of grid point ``index`` of a computed section (its aircraft with the spec's
    x_cg, rotor, mass, tables and choices; its flight condition, from the axes where they vary),
    as ``compute`` built it."""
    from .atmosphere import FlightCondition
    from .compute import SectionSpec, resolve_aircraft
    from .trim import TrimProblem

    if not isinstance(sec.attrs.get("spec"), dict):
        raise SpecError("this section has no stored spec: its point cannot be analysed")
    spec = SectionSpec.from_dict(sec.attrs["spec"])
    coords = {a.name: float(a.values[int(i)]) for a, i in zip(sec.axes, index)}
    ac = resolve_aircraft(spec, extra_dirs)
    mach = coords.get("mach", spec.mach) if spec.system == "reduced" else spec.mach
    fc = FlightCondition.from_mach(coords.get("altitude", spec.altitude), mach, spec.atmosphere)
    return TrimProblem(ac, fc, spec.system, spec.constraints)


def section_point(sec, index, *, extra_dirs=()):
    """(problem, x, u, A, B, eigenvalues, eigenvectors) of an attainable grid point."""
    idx = tuple(int(i) for i in index)
    if not bool(sec.attainable[idx]):
        raise SpecError(f"the point is not attainable ({sec.reason(idx)})")
    d = sec.data
    problem = section_problem(sec, idx, extra_dirs=extra_dirs)
    if sec.attrs.get("point_analysis", 1) == 0:  # a live drag step's section: no B, no eigenvectors stored
        from .linearise import linearize

        A, B = linearize(problem, d["x"][idx][None], d["u"][idx][None])
        w, v = np.linalg.eig(A[0])
        return problem, d["x"][idx], d["u"][idx], A[0], B[0], w, v
    return problem, d["x"][idx], d["u"][idx], d["A"][idx], d["B"][idx], d["eigenvalues"][idx], d["eigenvectors"][idx]


def section_report(sec, index, *, category: str = "A", extra_dirs=()) -> dict:
    """``point_report`` of an attainable grid point of a section."""
    problem, x, u, _, _, w, v = section_point(sec, index, extra_dirs=extra_dirs)
    return point_report(problem, x, u, w, v, category=category)


__all__ = ["point_report", "result_report", "require_attainable", "section_problem", "section_point",
           "section_report"]
