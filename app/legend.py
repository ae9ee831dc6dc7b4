"""The panel's legend for the shown section: each stability class's glyph and colour with its
count, the unattainable dots, the limit-boundary dots, the boundary curves (a section) or
surfaces (a stack), the attainability surface's colours by limiting variable, and the marks of
other equilibria.  Pure: counts and names -> HTML."""
from __future__ import annotations

import numpy as np

from aeset.engine import analysis
from aeset.engine.section import Section
from aeset.engine.stability import StabilityClass

from .style import CLASS_STYLE, CURVE_STYLE, LIMIT_COLORS, UNATTAINABLE, rgb

_SMALL = "font-size:12px;margin-top:2px"


def boundary_kinds(sec: Section) -> tuple[str, ...]:
    """The kinds of boundary curve (section) or surface (stack) ``sec`` holds, in CURVE_STYLE order."""
    have = {c.kind for c in sec.curves} | {s["kind"] for s in sec.surfaces}
    return tuple(k for k in CURVE_STYLE if k in have)


def legend_html(present: dict[str, int] | None = None, *, boundary: bool = False, curves=(), alternates: int = 0,
                limits=(), detail: str = "fine") -> str:
    """The marker legend as inline SVG (class -> shape and colour), with counts if given, the
    boundary curves' or surfaces' colours for the ``curves`` kinds shown and, for a stack's
    attainability surface, the colour of each limiting variable in ``limits`` (the groups its
    surface is split into, ``surfaces.surface_groups``).  ``detail`` 'coarse' (a dense grid,
    ``scene.Layout.detail``) says how the scene's coarse glyphs differ from the shapes shown."""
    rows = []
    for c in StabilityClass.classes():
        n = "" if present is None else f" ({present.get(c.key, 0)})"
        rows.append(f"<span style='display:inline-block;min-width:48%;font-size:12px'>"
                    f"{CLASS_STYLE[c.key].svg()} {c.label}{n}</span>")
    n = "" if present is None else f" ({present.get('unattainable', 0)})"
    rows.append(f"<span style='display:inline-block;min-width:48%;font-size:12px'>"
                f"{UNATTAINABLE.svg()} unattainable{n}</span>")
    if detail == "coarse":
        rows.append(f"<div style='{_SMALL}'>dense grid: in the scene a ring is drawn as a hexagonal ring, and discs, "
                    f"diamonds and squares as flat sprites that face the viewer</div>")
    if boundary:
        rows.append("<div style='font-size:12px;margin-top:2px'>boundary, limited by: " + " ".join(
            f"<span style='color:{rgb(c)}'>&#9632; {k}</span>" for k, c in LIMIT_COLORS.items()) + "</div>")
    if curves:
        rows.append("<div style='font-size:12px;margin-top:2px'>" + " ".join(
            f"<span style='color:{rgb(CURVE_STYLE[k][0])};white-space:nowrap'>&#9473;&#9473; {CURVE_STYLE[k][2]}</span>"
            for k in curves) + "</div>")
    if limits:
        rows.append(f"<div style='{_SMALL}'>attainability surface, where the trim is limited by: " + " ".join(
            f"<span style='color:{rgb(LIMIT_COLORS.get(g, UNATTAINABLE.color))};white-space:nowrap'>&#9632; "
            f"{g if g in LIMIT_COLORS else 'no limit known (not converged)'}</span>" for g in limits) + "</div>")
    if alternates:
        rows.append(f"<div style='font-size:12px;margin-top:2px'><svg width='14' height='14' style='vertical-align:middle'>"
                    f"<rect x='1' y='1' width='12' height='12' fill='black'/><circle cx='7' cy='7' r='4' fill='white'/>"
                    f"</svg> another equilibrium found at the point ({alternates}): click it</div>")
    return "<div>" + "".join(rows) + "</div>"


def class_counts(section: Section, layer: int | None = None) -> dict[str, int]:
    """{class key: attainable points of that class, 'unattainable': the other points} of the
    section or of a stack's layer, counted by the engine's analysis (``analysis.class_counts``)."""
    mask = analysis.axis_index_mask(section, 2, layer) if layer is not None and len(section.shape) == 3 else None
    by_label = analysis.class_counts(section, mask)
    out = {c.key: by_label.get(c.label, 0) for c in StabilityClass.classes()}
    points = section["status"].size if mask is None else int(np.sum(mask))
    out["unattainable"] = points - analysis.count_attainable(section, mask)
    return out


__all__ = ["legend_html", "boundary_kinds", "class_counts"]
