"""The state chain of one tab: section -> point -> line, and the figures made from them.

What the tab shows is one chain of levels, each made from the one above it:

    section   the Section in the scene (from a preset, the cache or a computation)
    point     a grid index of that section (a click)
    line      a 1-axis Section through that point, or a line preset over its host section

Setting a level clears every level below it (a new section has no point and no line; a new
point has no line); a live step (``step_section``: the same grid at another condition) keeps
the point and drops the line.  Every figure is stored with the ``Identity`` it was made for (which
section, which point, which line, and in words: aircraft, flight condition, point), and
``figure(name)`` gives it back only while that identity is still the chain's, so a figure
can never be shown or exported against another selection.

Pure: no viser.  The session holds the chain under its lock; the view and panel draw what
the chain says.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

from aeset.engine.section import Section
from aeset.engine.units import display_value

# figure names (also the Export dropdown's choices), with the chain level each depends on
FIGURE_LEVELS = {"stability map": "section", "spectrum": "point", "simulation": "point",
                 "line: trim controls": "line", "line: eigenvalue locus": "line"}
FIGURES = tuple(FIGURE_LEVELS)


class Later:
    """A figure made when first asked for (``Chain.figure``): the stability map of a live step's
    exact section costs more to make than the step, and is only needed for an export."""

    def __init__(self, make):
        self.make = make


def _fmt(name: str, v: float) -> str:
    shown, unit = display_value(name, float(v))
    return f"{name} {shown:.4g}{unit}"


def condition_text(sec: Section) -> str:
    """The flight condition a section was computed at, without what varies along its axes
    ('H 5000 m, M 0.4'; 'H 5000 m' when Mach is an axis or V is an axis of the full system)."""
    cond = sec.attrs.get("condition") or {}
    on_axes = {a.name for a in sec.axes}
    parts = []
    if "altitude" not in on_axes:
        parts.append(f"H {cond.get('altitude', 0):g} m")
    if "mach" not in on_axes and "V" not in on_axes:
        parts.append(f"M {cond.get('mach', 0):g}")
    return ", ".join(parts)


def point_text(sec: Section, index) -> str:
    """'alpha 19.5 deg, beta -3.85 deg' (and the stack axis) of a grid index."""
    return ", ".join(_fmt(a.name, a.values[int(i)]) for a, i in zip(sec.axes, index))


@dataclass(frozen=True)
class Identity:
    """What a figure was made for: generations (exact) and words (for titles and files)."""

    section: int  # the chain's section generation
    point: tuple | None = None
    line: int | None = None
    aircraft: str = ""
    condition: str = ""
    where: str = ""  # the point's coordinates, or the line's title

    def label(self) -> str:
        return " | ".join(p for p in (self.aircraft, self.condition, self.where) if p)

    def stem(self) -> str:
        """A file-name part: 'f16-sl_alpha19.5_beta-3.85'."""
        keep = "".join(c if c.isalnum() or c in "-." else "_" for c in f"{self.aircraft} {self.where}")
        return "_".join(p for p in keep.split("_") if p)[:80] or "figure"


@dataclass
class Chain:
    section: Section | None = None
    source: str = ""
    point: tuple | None = None
    line: Section | None = None
    generation: int = 0  # bumped for every new section
    line_generation: int = 0
    _figures: dict = field(default_factory=dict)

    # levels --------------------------------------------------------------------------
    def set_section(self, section: Section, source: str) -> None:
        self.section, self.source = section, source
        self.generation += 1
        self.point = None
        self.line = None
        self._figures.clear()

    def step_section(self, section: Section, source: str) -> None:
        """The section at another flight condition or fixed value on the same grid (a live drag
        step, or its exact section on release): a new generation, so every figure of the old
        one is stale, and the line is dropped; the point is kept (the same grid index), so a
        clicked point follows the drag.  The caller makes its figures again."""
        point = self.point
        self.set_section(section, source)
        if point is not None and len(point) == len(section.shape) and \
                all(0 <= i < n for i, n in zip(point, section.shape)):
            self.point = point

    def clear_section(self, source: str = "") -> None:
        """No section (a line preset whose plane no section preset holds)."""
        self.section, self.source = None, source
        self.generation += 1
        self.point = self.line = None
        self._figures.clear()

    def set_point(self, index: tuple) -> None:
        self.point = tuple(int(i) for i in index)
        self.line = None
        self._drop(("point", "line"))

    def clear_point(self) -> None:
        self.point = self.line = None
        self._drop(("point", "line"))

    def set_line(self, line: Section) -> None:
        self.line = line
        self.line_generation += 1
        self._drop(("line",))

    def clear_line(self) -> None:
        self.line = None
        self._drop(("line",))

    def _drop(self, levels) -> None:
        for name in [n for n in self._figures if FIGURE_LEVELS.get(n) in levels]:
            del self._figures[name]

    # identities ------------------------------------------------------------------------
    def identity(self, level: str = "section") -> Identity:
        """The chain's identity at ``level`` ('section', 'point' or 'line')."""
        sec = self.section
        base = Identity(self.generation)
        if sec is not None:
            base = replace(base, aircraft=str(sec.attrs.get("aircraft", "")), condition=condition_text(sec),
                           where=" x ".join(a.name for a in sec.axes))
        if level == "section":
            return base
        if level == "point":
            if self.point is None or sec is None:
                return replace(base, point=())
            return replace(base, point=self.point, where=point_text(sec, self.point))
        line = self.line
        got = replace(base, point=self.point, line=self.line_generation)
        if line is not None:
            got = replace(got, aircraft=str(line.attrs.get("aircraft", got.aircraft)),
                          condition=condition_text(line), where=str(line.attrs.get("title", "")))
        return got

    def current(self, ident: Identity) -> bool:
        """True while ``ident`` is still what the chain shows at its level."""
        if ident.line is not None:
            return self.line is not None and ident == self.identity("line")
        if ident.point is not None:
            return self.point is not None and ident == self.identity("point")
        return ident == self.identity("section")

    # figures -------------------------------------------------------------------------
    def put_figure(self, name: str, ident: Identity, fig: Any) -> None:
        if name not in FIGURE_LEVELS:
            raise KeyError(name)
        self._figures[name] = (ident, fig)

    def figure(self, name: str):
        """(identity, figure) for ``name`` if it belongs to the chain as it is now, else None."""
        got = self._figures.get(name)
        if got is None or not self.current(got[0]):
            return None
        if isinstance(got[1], Later):
            got = self._figures[name] = (got[0], got[1].make())
        return got


__all__ = ["Chain", "Identity", "Later", "FIGURES", "FIGURE_LEVELS", "condition_text", "point_text"]
