"""The panel's choices in display units (degrees, deg/s, m, Mach) and their SectionSpec.

Pure: ``Form.from_spec`` and ``Form.to_spec`` convert between what the panel shows and the
engine's SI spec; ``check_limits`` refuses grids beyond the explorer's limits.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, replace

from aeset.engine.compute import CONDITION_AXES, AxisSpec, SectionSpec
from aeset.engine.constraints import PARAMETERS, PAPER_SETS
from aeset.engine.errors import SpecError
from aeset.engine.units import display_value

# Explorer limits.  Measured by bench/app_orbit.py (headless Chromium, software WebGL, real
# mouse drag): a section orbits at >= 15 fps up to about 55 x 55 (40 x 40: 28 fps; 70 x 70:
# 14-18 fps; 100 x 100: 9.5 fps).  The default, 40 x 40, is below that; larger grids up to
# MAX_POINTS are allowed (they compute and click fine, they only orbit more slowly); a stack
# has at most MAX_LAYERS slices so each layer stays readable.
MAX_PER_AXIS = 100
MAX_POINTS = 10_000
MAX_LAYERS = 12
LINE_COUNT = 121  # points on a line through a clicked point, as the paper's line presets
DEFAULT_COUNT = 40  # the paper's 40 x 40


def factor(name: str) -> float:
    """Display value per SI unit (1/DEG for angles and rates, 1 otherwise)."""
    return display_value(name, 1.0)[0]


def constraint_label(names) -> str:
    return ", ".join(names)


def constraint_sets(system: str) -> list[tuple[str, ...]]:
    return [tuple(s) for s in PAPER_SETS[system]]


def axis_choices(constraints) -> list[str]:
    return list(constraints) + [c for c in CONDITION_AXES if c not in constraints]


@dataclass
class Form:
    aircraft: str = "f16-sl"
    system: str = "reduced"
    constraints: tuple[str, ...] = ("alpha", "beta", "omega_v")
    altitude: float = 5000.0
    mach: float = 0.4
    # (name, start, stop, count), display units
    axes: list = field(default_factory=lambda: [("alpha", -10.0, 45.0, DEFAULT_COUNT), ("beta", -20.0, 20.0, DEFAULT_COUNT)])
    stack: tuple | None = None
    fixed: dict = field(default_factory=lambda: {"omega_v": 0.0})
    x_cg: float | None = None
    h_x: float | None = None
    title: str = ""

    @classmethod
    def from_spec(cls, spec: SectionSpec) -> "Form":
        axes = [(a.name, a.start * factor(a.name), a.stop * factor(a.name), a.count) for a in spec.axes]
        return cls(aircraft=spec.aircraft, system=spec.system, constraints=tuple(spec.constraints),
                   altitude=spec.altitude, mach=spec.mach, axes=axes[:2] if len(axes) >= 2 else axes,
                   stack=axes[2] if len(axes) == 3 else None,
                   fixed={k: v * factor(k) for k, v in spec.fixed}, x_cg=spec.x_cg, h_x=spec.h_x,
                   title=spec.title)

    def fixed_text(self) -> str:
        return "; ".join(f"{k} = {v:g}" for k, v in self.fixed.items())

    def set_fixed_text(self, text: str) -> None:
        """Parse 'omega_v = 0; beta = 5' (display units); raise SpecError with one line."""
        out = {}
        for part in re.split(r"[;,\n]", text):
            if not part.strip():
                continue
            m = re.fullmatch(r"\s*([A-Za-z_]+)\s*=\s*([-+0-9.eE]+)\s*", part)
            if not m:
                raise SpecError(f"cannot read fixed value {part.strip()!r}; write e.g. 'omega_v = 0; beta = 5'")
            try:
                out[m.group(1)] = float(m.group(2))
            except ValueError:
                raise SpecError(f"cannot read the number in {part.strip()!r}") from None
        self.fixed = out

    def missing_fixed(self) -> list[str]:
        on_axes = {a[0] for a in self.all_axes()}
        return [k for k in self.constraints if k not in on_axes and k not in self.fixed
                and not (k == "V" and self.system == "full")]

    def all_axes(self) -> list:
        return list(self.axes) + ([self.stack] if self.stack else [])

    def refill_fixed(self) -> None:
        """Keep fixed values of the constraint set not on an axis; add 0 for the missing ones
        (V of the full system stays free: it then follows Mach)."""
        on_axes = {a[0] for a in self.all_axes()}
        self.fixed = {k: self.fixed.get(k, 0.0) for k in self.constraints
                      if k not in on_axes and not (k == "V" and self.system == "full" and k not in self.fixed)}

    def to_spec(self) -> SectionSpec:
        """The SI spec; raise SpecError for the explorer's own limits (grid size)."""
        axes = self.all_axes()
        check_limits(axes)
        for name, lo, hi, n in axes:
            if not (math.isfinite(lo) and math.isfinite(hi)):
                raise SpecError(f"axis {name}: start and stop must be numbers")
        specs = tuple(AxisSpec(name, float(lo) / factor(name), float(hi) / factor(name), int(n))
                      for name, lo, hi, n in axes)
        fixed = tuple(sorted((k, float(v) / factor(k)) for k, v in self.fixed.items()))
        return SectionSpec(aircraft=self.aircraft, system=self.system, constraints=tuple(self.constraints),
                           axes=specs, fixed=fixed, altitude=float(self.altitude), mach=float(self.mach),
                           x_cg=self.x_cg, h_x=self.h_x, title=self.title)


def check_limits(axes) -> None:
    """Refuse (SpecError, one line) grids beyond the explorer's stated limits."""
    total = 1
    for name, lo, hi, n in axes:
        if int(n) != n or n < 2:
            raise SpecError(f"axis {name}: resolution must be a whole number >= 2, got {n:g}")
        if n > MAX_PER_AXIS:
            raise SpecError(f"axis {name}: resolution {int(n)} is beyond the explorer's limit of {MAX_PER_AXIS} per axis")
        total *= int(n)
    if len(axes) == 3 and axes[2][3] > MAX_LAYERS:
        raise SpecError(f"a stack has at most {MAX_LAYERS} layers, got {int(axes[2][3])}")
    if total > MAX_POINTS:
        dims = " x ".join(str(int(a[3])) for a in axes)
        raise SpecError(f"{dims} = {total} points is beyond the explorer's limit of {MAX_POINTS} points")


def line_spec(section_spec: dict | SectionSpec, coords: dict[str, float], along: str, start: float, stop: float,
              count: int = LINE_COUNT) -> SectionSpec:
    """The line through a point: ``along`` varies over [start, stop] (SI), every other axis of
    the section is fixed at the point's coordinate ``coords`` (SI)."""
    spec = section_spec if isinstance(section_spec, SectionSpec) else SectionSpec.from_dict(section_spec)
    fixed = dict(spec.fixed)
    alt, mach = spec.altitude, spec.mach
    for name, v in coords.items():
        if name == along:
            continue
        if name == "altitude":
            alt = v
        elif name == "mach":
            mach = v
        else:
            fixed[name] = v
    fixed.pop(along, None)
    title = f"line along {along} through " + ", ".join(
        f"{k} = {display_value(k, v)[0]:.4g}{display_value(k, v)[1]}" for k, v in coords.items() if k != along)
    return replace(spec, axes=(AxisSpec(along, float(start), float(stop), int(count)),),
                   fixed=tuple(sorted(fixed.items())), altitude=float(alt), mach=float(mach), title=title)


__all__ = ["Form", "check_limits", "line_spec", "constraint_sets", "axis_choices", "MAX_PER_AXIS", "MAX_POINTS",
           "MAX_LAYERS", "LINE_COUNT", "PARAMETERS"]
