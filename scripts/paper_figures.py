"""The pictures of docs/paper-comparison.md: the explorer's own figures (``aeset.app.figures``),
so the docs and the explorer draw a section with one colour and marker table (``aeset.app.style``).
A section's map also shows its boundary points, coloured by the variable that stopped the trim (the
explorer's "Limit boundary" layer, in the style table's limit colours); a line gets the explorer's
trim-controls and eigenvalue-locus figures.

    from paper_figures import figure_jobs, line_images   # scripts/ on the path
"""
from __future__ import annotations

import html

import numpy as np
import plotly.graph_objects as go

from aeset.app import figures, line_figures
from aeset.app.style import CLASS_STYLE, LIMIT_COLORS, rgb
from aeset.engine import analysis as an
from aeset.engine.presets import PRESETS
from aeset.engine.section import Section
from aeset.engine.stability import StabilityClass
from aeset.engine.units import display_value

SECTION_SIZE = (900, 700)
LINE_SIZE = (800, 600)
LINE_VIEWS = ("controls", "locus")


def _subtitle(sec: Section) -> str:
    lab = str(sec.attrs.get("aircraft_label", ""))
    return lab if len(lab) < 110 else lab[:107] + "..."


def section_figure(sec: Section, title: str) -> go.Figure:
    """The explorer's stability map with the boundary points under the class markers."""
    fig = figures.stability_map_figure(sec)
    x = display_value(sec.axes[0].name, sec.axes[0].values)[0]
    y = display_value(sec.axes[1].name, sec.axes[1].values)[0]
    X, Y = np.meshgrid(x, y, indexing="ij")
    bm, groups = an.boundary_mask(sec), an.limit_groups(sec)
    n = len(fig.data)
    for g in an.CONTROLS + ("state",):
        m = bm & (groups == g)
        if m.any():
            fig.add_trace(go.Scatter(x=X[m], y=Y[m], mode="markers", name=f"{g} limit", legendgroup="boundary",
                                     marker=dict(symbol="square", size=9, color=rgb(LIMIT_COLORS[g]), opacity=0.45)))
    fig.data = fig.data[n:] + fig.data[:n]  # drawn first: under the class markers and the curves
    fig.update_layout(title=dict(text=f"{html.escape(title)}<br><sup>{html.escape(_subtitle(sec))}</sup>"),
                      width=SECTION_SIZE[0], height=SECTION_SIZE[1], margin=dict(t=80))
    return fig


def line_figure(sec: Section, view: str) -> go.Figure:
    fig = (line_figures.line_controls_figure if view == "controls" else line_figures.eigen_locus_figure)(
        sec, subtitle=_subtitle(sec))
    fig.update_layout(width=LINE_SIZE[0], height=LINE_SIZE[1])
    return fig


def line_images(name: str) -> list[str]:
    """The picture file names of a preset, in the order they are shown."""
    return [f"{name}-{v}.png" for v in LINE_VIEWS] if PRESETS[name].kind == "line" else [f"{name}.png"]


def figure_jobs(load, folder, names) -> list[dict]:
    """kaleido jobs for the pictures of the presets ``names`` (``load(name)`` gives its section)."""
    jobs = []
    for name in names:
        p, s = PRESETS[name], load(name)
        if p.kind == "line":
            for view, file in zip(LINE_VIEWS, line_images(name)):
                jobs.append({"fig": line_figure(s, view), "path": str(folder / file),
                             "opts": {"format": "png", "width": LINE_SIZE[0], "height": LINE_SIZE[1], "scale": 1}})
        else:
            title = str(s.attrs.get("title") or f"{p.figure}: {p.description}")
            jobs.append({"fig": section_figure(s, title), "path": str(folder / f"{name}.png"),
                         "opts": {"format": "png", "width": SECTION_SIZE[0], "height": SECTION_SIZE[1], "scale": 1}})
    return jobs


def marker_legend() -> str:
    """The class markers in words, from the style table the explorer draws with."""
    def words(symbol: str) -> str:  # plotly's 'x-thin-open' -> 'thin open x', 'diamond' -> 'filled diamond'
        base, *mods = symbol.split("-")
        mods = [m for m in mods if m not in ("up",)]
        return " ".join(mods + [base]) if "open" in mods or base == "x" else f"filled {base}"
    return ", ".join(f"{c.label} {words(CLASS_STYLE[c.key].plotly_symbol)}" for c in StabilityClass.classes())
