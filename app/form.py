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
from aeset.engine.jsbsim.config import NAMES as CONFIG_NAMES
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


# Each variable's default range as an axis and its default fixed value (display units), so a
# switch of system or axis starts from numbers that make sense for that variable (V in m/s,
# a non-zero turn radius), not from the previous variable's degrees.
DEFAULT_RANGES = {
    "alpha": (-10.0, 45.0), "beta": (-20.0, 20.0), "omega_v": (-150.0, 150.0), "n_z": (-2.0, 8.0),
    "n_y": (-2.0, 2.0), "V": (80.0, 250.0), "gamma": (-30.0, 30.0), "turn_rate": (-15.0, 15.0),
    "radius": (300.0, 3000.0), "phi": (-80.0, 80.0), "altitude": (0.0, 12000.0), "mach": (0.15, 0.8),
}
DEFAULT_FIXED = {"radius": 800.0, "n_z": 1.0, "V": 150.0}  # others: 0


class FieldError(SpecError):
    """A bad value in one panel field: ``field`` names it (Panel shows the message there)."""

    def __init__(self, field: str, message: str):
        super().__init__(message)
        self.field = field


def parse_number(field: str, label: str, text, *, lo: float | None = None, hi: float | None = None) -> float:
    """A finite number from a text field, within [lo, hi]; FieldError (one line) otherwise."""
    raw = str(text).strip()
    try:
        v = float(raw)
    except ValueError:
        raise FieldError(field, f"{label}: {raw!r} is not a number") from None
    if not math.isfinite(v):
        raise FieldError(field, f"{label}: {raw!r} is not a finite number")
    if (lo is not None and v < lo) or (hi is not None and v > hi):
        raise FieldError(field, f"{label}: {v:g} is outside {lo:g} .. {hi:g}")
    return v


def parse_count(field: str, label: str, text, *, most: int) -> int:
    """A whole number of points >= 2 and <= ``most``; '7.5', '0', '1e308' are refused."""
    raw = str(text).strip()
    if not re.fullmatch(r"[+]?\d+", raw):
        raise FieldError(field, f"{label}: points must be a whole number from 2 to {most}, got {raw!r}")
    n = int(raw)
    if not 2 <= n <= most:
        raise FieldError(field, f"{label}: points must be a whole number from 2 to {most}, got {n}")
    return n


def parse_axis(field: str, label: str, text, *, most: int) -> tuple[float, float, int]:
    """'start : stop : points' (display units), as the CLI's --axis NAME=START:STOP:COUNT."""
    parts = [p.strip() for p in re.split(r"[:;]", str(text))]
    if len(parts) != 3:
        raise FieldError(field, f"{label}: write start : stop : points, e.g. -10 : 45 : 40, got {str(text)!r}")
    lo = parse_number(field, f"{label} start", parts[0])
    hi = parse_number(field, f"{label} stop", parts[1])
    n = parse_count(field, label, parts[2], most=most)
    if not lo < hi:
        raise FieldError(field, f"{label}: {'empty' if lo == hi else 'reversed'} range {lo:g} .. {hi:g} "
                                "(start must be below stop)")
    return lo, hi, n


def axis_text(lo: float, hi: float, n: int) -> str:
    return f"{lo:g} : {hi:g} : {int(n)}"


def default_axis(name: str, count: int = 40) -> tuple:
    lo, hi = DEFAULT_RANGES.get(name, (0.0, 1.0))
    return (name, lo, hi, count)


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
    interpolation: str = "linear"
    choices: dict = field(default_factory=dict)  # modelling choices (choices.json), non-default only
    # a JSBSim aircraft's configuration (flaps in deg, flaps_norm, speedbrake, spoilers, gear 0..1):
    # in the spec they ride with the fixed values (engine/jsbsim/config.py), in the panel they
    # have their own field
    config: dict = field(default_factory=dict)

    @classmethod
    def from_spec(cls, spec: SectionSpec) -> "Form":
        axes = [(a.name, a.start * factor(a.name), a.stop * factor(a.name), a.count) for a in spec.axes]
        return cls(aircraft=spec.aircraft, system=spec.system, constraints=tuple(spec.constraints),
                   altitude=spec.altitude, mach=spec.mach, axes=axes[:2] if len(axes) >= 2 else axes,
                   stack=axes[2] if len(axes) == 3 else None,
                   fixed={k: v * factor(k) for k, v in spec.fixed if k not in CONFIG_NAMES}, x_cg=spec.x_cg,
                   h_x=spec.h_x, title=spec.title, interpolation=spec.interpolation, choices=dict(spec.choices),
                   config={k: v * factor(k) for k, v in spec.fixed if k in CONFIG_NAMES})

    def fixed_text(self) -> str:
        return assignments_text(self.fixed)

    def config_text(self) -> str:
        return assignments_text(self.config)

    def set_fixed_text(self, text: str) -> None:
        """Parse 'omega_v = 0; beta = 5' (display units); raise SpecError with one line."""
        self.fixed = parse_assignments("fixed", "fixed", text, example="omega_v = 0; beta = 5")

    def set_config_text(self, text: str, offered: dict) -> None:
        """Parse 'flaps = 10; gear = 1' (flaps in deg, the others 0..1) against ``offered``
        ({name: (min, max)} in display units, ``configuration_menu``); FieldError 'config'."""
        out = parse_assignments("config", "configuration", text, example="flaps = 10; gear = 1")
        for k, v in out.items():
            if k not in offered:
                have = ", ".join(offered) or "none"
                raise FieldError("config", f"configuration: {self.aircraft} has no parameter {k!r}; it has: {have}")
            lo, hi = offered[k]
            if not lo - 1e-9 <= v <= hi + 1e-9:
                raise FieldError("config", f"configuration {k}: {v:g} is outside {lo:g} .. {hi:g}"
                                           f"{' deg' if k == 'flaps' else ''}")
        self.config = out

    def missing_fixed(self) -> list[str]:
        on_axes = {a[0] for a in self.all_axes()}
        return [k for k in self.constraints if k not in on_axes and k not in self.fixed
                and not (k == "V" and self.system == "full")]

    def all_axes(self) -> list:
        return list(self.axes) + ([self.stack] if self.stack else [])

    def refill_fixed(self) -> None:
        """Keep fixed values of the constraint set not on an axis; add the variable's default
        (DEFAULT_FIXED, else 0) for the missing ones
        (V of the full system stays free: it then follows Mach)."""
        on_axes = {a[0] for a in self.all_axes()}
        self.fixed = {k: self.fixed.get(k, DEFAULT_FIXED.get(k, 0.0)) for k in self.constraints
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
        fixed = tuple(sorted((k, float(v) / factor(k)) for k, v in (self.fixed | self.config).items()))
        return SectionSpec(aircraft=self.aircraft, system=self.system, constraints=tuple(self.constraints),
                           axes=specs, fixed=fixed, altitude=float(self.altitude), mach=float(self.mach),
                           x_cg=self.x_cg, h_x=self.h_x, title=self.title, interpolation=self.interpolation,
                           choices=tuple(sorted(self.choices.items())))


def assignments_text(values: dict) -> str:
    return "; ".join(f"{k} = {v:g}" for k, v in values.items())


def parse_assignments(field: str, what: str, text: str, *, example: str) -> dict[str, float]:
    """{name: number} from 'name = value; name = value' (also ',' or new lines between)."""
    out = {}
    for part in re.split(r"[;,\n]", text):
        if not part.strip():
            continue
        m = re.fullmatch(r"\s*([A-Za-z_]+)\s*=\s*(\S+)\s*", part)
        if not m:
            raise FieldError(field, f"cannot read {what} value {part.strip()!r}; write e.g. '{example}'")
        out[m.group(1)] = parse_number(field, f"{what} {m.group(1)}", m.group(2))
    return out


def configuration_menu(aircraft) -> dict[str, tuple[float, float]]:
    """A JSBSim aircraft's configuration parameters {name: (min, max)} in display units (flaps in
    deg), as ``engine/jsbsim/config.available`` offers them; {} for any other aircraft."""
    from aeset.engine.jsbsim.aircraft import JSBSimBuildup
    from aeset.engine.jsbsim.config import available

    if not isinstance(getattr(aircraft, "model", None), JSBSimBuildup):
        return {}
    return {k: (lo * factor(k), hi * factor(k)) for k, (lo, hi) in available(aircraft.model.m).items()}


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


def field_of(message: str, form: "Form") -> str | None:
    """The panel field an engine refusal is about: the field of the first variable it names
    (an axis, a fixed value, altitude, Mach, the aircraft), else None."""
    words = re.findall(r"[A-Za-z_]+", message)
    axes = {a[0]: f"axis{k}" for k, a in enumerate(list(form.axes) + ([form.stack] if form.stack else []))}
    if form.stack:
        axes[form.stack[0]] = "axis2"
    for w in words:
        if w in axes:
            return axes[w]
        if w in form.fixed or w == "radius" and "radius" in form.constraints:
            return "fixed"
        if w in form.config:
            return "config"
        if w in ("altitude", "mach", "Mach"):
            return "mach" if w.lower() == "mach" else "altitude"
    return None


def form_for_line(spec: SectionSpec) -> Form:
    """The panel's form for a line with no host section: the line's axis first, the second
    axis the first other maneuver parameter (its default range), the rest fixed as given."""
    form = Form.from_spec(spec)
    other = next((c for c in spec.constraints if c != spec.axes[0].name), "beta")
    form.fixed.pop(other, None)
    form.axes = list(form.axes[:1]) + [default_axis(other)]
    return form


def host_section(line_preset: str) -> str | None:
    """The first section preset whose plane holds the line preset's line: same aircraft,
    system, constraints and flight condition; the line's axis is one of its axes and each of
    the line's fixed values is the section's fixed value or inside its other axis."""
    from aeset.engine.presets import PRESETS

    line = PRESETS[line_preset].spec
    along = line.axes[0].name
    for name, p in PRESETS.items():
        s = p.spec
        if p.kind != "section" or len(s.axes) != 2 or (s.aircraft, s.system, tuple(s.constraints)) != \
                (line.aircraft, line.system, tuple(line.constraints)):
            continue
        if (s.altitude, s.mach, s.x_cg, s.h_x) != (line.altitude, line.mach, line.x_cg, line.h_x):
            continue
        names = [a.name for a in s.axes]
        if along not in names:
            continue
        other = s.axes[1 - names.index(along)]
        fixed = dict(s.fixed)
        ok = True
        for k, v in line.fixed:
            if k == other.name:
                ok &= min(other.start, other.stop) - 1e-12 <= v <= max(other.start, other.stop) + 1e-12
            else:
                ok &= k in fixed and abs(fixed[k] - v) < 1e-12
        if ok:
            return name
    return None


__all__ = ["host_section", "Form", "FieldError", "parse_number", "parse_count", "parse_axis", "axis_text", "default_axis",
           "DEFAULT_RANGES", "DEFAULT_FIXED", "field_of", "check_limits", "line_spec", "constraint_sets", "axis_choices", "MAX_PER_AXIS", "MAX_POINTS",
           "MAX_LAYERS", "LINE_COUNT", "PARAMETERS", "configuration_menu", "parse_assignments", "CONFIG_NAMES"]
