"""The checks of a section spec against its aircraft, before anything is computed: one line of
``SpecError`` for the first fault (``compute.validate_spec`` names it for every entry point: the
CLI, the explorer's form, atlases)."""
from __future__ import annotations

import math
from typing import TYPE_CHECKING

from .atmosphere import ATMOSPHERES
from .constraints import validate_names
from .equations import SYSTEMS
from .errors import SpecError
from .jsbsim.config import NAMES as CONFIG_NAMES
from .units import display_value
from .validity import check_grid_size, check_spans

if TYPE_CHECKING:
    from .aircraft import Aircraft
    from .compute import SectionSpec

CONDITION_AXES = ("altitude", "mach")
MAX_POINTS = 200_000


def _fmt(name: str, value: float) -> str:
    v, unit = display_value(name, value)
    return f"{v:g}{unit}"



def validate_spec(spec: "SectionSpec", aircraft: "Aircraft") -> None:
    """Raise SpecError with one line for the first fault found."""
    if spec.system not in SYSTEMS:
        raise SpecError(f"unknown system {spec.system!r}; known: {', '.join(SYSTEMS)}")
    system = SYSTEMS[spec.system]
    names = validate_names(system, spec.constraints)
    if spec.atmosphere not in ATMOSPHERES:
        raise SpecError(f"unknown atmosphere {spec.atmosphere!r}; known: {', '.join(ATMOSPHERES)}")
    if not 1 <= len(spec.axes) <= 3:
        raise SpecError(f"a section has 1 (line), 2 (section) or 3 (stack) axes, got {len(spec.axes)}")
    seen = set()
    for a in spec.axes:
        if a.name not in names and a.name not in CONDITION_AXES:
            allowed = ", ".join(list(names) + list(CONDITION_AXES))
            raise SpecError(f"axis {a.name!r} is neither a maneuver parameter of the constraint set "
                            f"({', '.join(names)}) nor a flight-condition parameter; allowed: {allowed}")
        if a.name in seen:
            raise SpecError(f"axis {a.name!r} appears twice")
        seen.add(a.name)
        if not (isinstance(a.count, int) and a.count >= 2):
            raise SpecError(f"axis {a.name}: count must be an integer >= 2, got {a.count!r}")
        if not (math.isfinite(a.start) and math.isfinite(a.stop)):
            raise SpecError(f"axis {a.name}: start and stop must be finite")
        if not a.start < a.stop:
            word = "empty" if a.start == a.stop else "reversed"
            raise SpecError(f"axis {a.name}: {word} range {_fmt(a.name, a.start)} .. {_fmt(a.name, a.stop)}")
    npts = math.prod(a.count for a in spec.axes)
    check_grid_size(spec.system, npts, MAX_POINTS)
    fixed = spec.fixed_dict
    for k, v in fixed.items():
        if k not in names and k not in CONFIG_NAMES:
            raise SpecError(f"fixed parameter {k!r} is not in the constraint set ({', '.join(names)})")
        if k in seen:
            raise SpecError(f"{k!r} is both an axis and fixed")
        if not math.isfinite(v):
            raise SpecError(f"fixed parameter {k} must be finite")
    for k in names:
        if k not in seen and k not in fixed and not (k == "V" and system.name == "full"):
            raise SpecError(f"maneuver parameter {k!r} needs a fixed value or an axis")
    # values outside the aircraft's data validity or physical bounds: one check for every entry point
    spans = {a.name: (a.start, a.stop) for a in spec.axes}
    for k, v in fixed.items():
        spans.setdefault(k, (v, v))
    spans.setdefault("mach", (spec.mach, spec.mach))
    spans.setdefault("altitude", (spec.altitude, spec.altitude))
    check_spans(aircraft, system.name, spans, spec.atmosphere)


__all__ = ["CONDITION_AXES", "MAX_POINTS", "validate_spec"]
