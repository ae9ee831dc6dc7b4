"""JSBSim XML read into a small tree that remembers file and line of every element.

``file=`` includes (``<aerodynamics file=...>``, ``<system file=...>``, engines and thrusters)
are resolved the way JSBSim looks for them (JSBSim-Team/jsbsim, src/FGFDMExec.cpp and
src/models/FGPropulsion.cpp): next to the aircraft file, in its ``Systems``/``Engines``
folder, then in the package's top-level ``systems``/``engine`` folder.
Every error names file, element and line in one line (``JSBSimError``).
"""
from __future__ import annotations

import math
import xml.parsers.expat
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import AircraftDataError


class JSBSimError(AircraftDataError):
    """A JSBSim file aeset cannot read or does not support; the message names file, element, line."""


@dataclass
class Node:
    tag: str
    attrs: dict
    file: Path
    line: int
    children: list = field(default_factory=list)
    text: str = ""

    # -- navigation ---------------------------------------------------------------
    def all(self, tag: str) -> list["Node"]:
        return [c for c in self.children if c.tag == tag]

    def first(self, tag: str) -> "Node | None":
        for c in self.children:
            if c.tag == tag:
                return c
        return None

    def need(self, tag: str) -> "Node":
        c = self.first(tag)
        if c is None:
            raise self.fail(f"missing <{tag}>")
        return c

    def fail(self, problem: str) -> JSBSimError:
        return JSBSimError(f"{self.file}: <{self.tag}> at line {self.line}: {problem}")

    # -- values -------------------------------------------------------------------
    def number(self, to: str | None = None) -> float:
        """The element's text as a number, converted from its ``unit`` attribute to ``to``."""
        try:
            v = float(self.text.split()[0]) if self.text.split() else float("nan")
        except ValueError:
            raise self.fail(f"expected a number, got {self.text.strip()!r}") from None
        if not math.isfinite(v):
            raise self.fail(f"expected a number, got {self.text.strip()!r}")
        return convert(self, v, self.attrs.get("unit"), to)

    def child_number(self, tag: str, to: str | None = None, default: float | None = None) -> float:
        c = self.first(tag)
        if c is None:
            if default is None:
                raise self.fail(f"missing <{tag}>")
            return default
        return c.number(to)

    def triplet(self, to: str, names=("x", "y", "z")) -> tuple[float, float, float]:
        """``<x>, <y>, <z>`` children (missing ones are 0, as in JSBSim), unit from this element."""
        unit = self.attrs.get("unit")
        out = []
        for n in names:
            c = self.first(n)
            out.append(0.0 if c is None else convert(c, float(c.text), c.attrs.get("unit", unit), to))
        return tuple(out)


# Units by their size in SI (lengths m, areas m^2, masses kg, inertias kg m^2, angles rad); a value
# converts by the ratio.  JSBSim's own table (src/input_output/FGXMLElement.cpp) holds the same
# definitions rounded to about 6 digits; the mass and inertia test shows which one JSBSim used.
_SI = {
    "M": 1.0, "KM": 1000.0, "FT": 0.3048, "IN": 0.0254, "MM": 0.001,
    "M2": 1.0, "FT2": 0.09290304, "IN2": 0.00064516,
    "KG": 1.0, "LBS": 0.45359237, "SLUG": 14.593902937206364,
    "KG*M2": 1.0, "SLUG*FT2": 14.593902937206364 * 0.09290304,
    "RAD": 1.0, "DEG": math.pi / 180.0,
    "LBS/SEC": 0.45359237, "KG/SEC": 1.0, "N": 1.0, "LBF": 4.4482216152605,
    "PA": 1.0, "INHG": 3386.38, "PSI": 6894.757, "IN3": 1.638706e-5, "FT3": 0.028316846592, "HP": 745.7,
    "WATTS": 1.0, "FT*LB": 1.3558179483314, "N*M": 1.0,
}


def convert(node: "Node", v: float, unit: str | None, to: str | None) -> float:
    if to is None or unit is None or unit == to:
        return v
    if unit not in _SI or to not in _SI:
        raise node.fail(f"unit {unit!r} cannot be converted to {to}")
    return v * _SI[unit] / _SI[to]


def parse(path: Path) -> Node:
    """Parse one XML file into a ``Node`` tree (comments dropped, text stripped of nothing)."""
    path = Path(path)
    parser = xml.parsers.expat.ParserCreate()
    stack: list[Node] = []
    root: list[Node] = []

    def start(tag, attrs):
        n = Node(tag, dict(attrs), path, parser.CurrentLineNumber)
        if stack:
            stack[-1].children.append(n)
        else:
            root.append(n)
        stack.append(n)

    def end(tag):
        stack.pop()

    def chars(data):
        if stack:
            stack[-1].text += data

    parser.StartElementHandler = start
    parser.EndElementHandler = end
    parser.CharacterDataHandler = chars
    try:
        parser.Parse(path.read_bytes(), True)
    except xml.parsers.expat.ExpatError as e:
        raise JSBSimError(f"{path}: not valid XML ({xml.parsers.expat.ErrorString(e.code)} at line {e.lineno})") from None
    except OSError as e:
        raise JSBSimError(f"{path}: cannot be read ({e.strerror})") from None
    return root[0]


def include(node: Node, folders: list[Path], suffix: str = ".xml") -> Node:
    """The element itself, or the root of the file its ``file=`` attribute names."""
    name = node.attrs.get("file")
    if not name:
        return node
    for d in folders:
        for cand in (d / name, d / (name + suffix)):
            if cand.is_file():
                return parse(cand)
    raise node.fail(f"file {name!r} not found in {', '.join(str(d) for d in folders)}")
