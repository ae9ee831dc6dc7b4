"""Figures: pure functions from engine results to plotly figures and panel text.

Nothing here touches a server; the tests build every figure from a computed Section.
Display units: degrees and deg/s (``aeset.engine.units.display_value``); eigenvalues in 1/s.
"""
from __future__ import annotations

import html

import numpy as np
import plotly.graph_objects as go
import plotly.io as pio

from aeset.engine.section import Section
from aeset.engine.stability import StabilityClass, mode_table
from aeset.engine.status import Status
from aeset.engine.units import display_value

from .assets import style_tag
from .legend import boundary_kinds, class_counts, legend_html  # noqa: F401  (the panel's legend)
from .branch import add_curves
from .reasons import alternates_html
from .scene import axis_title
from .style import CLASS_STYLE, UNATTAINABLE, rgb

_LAYOUT = dict(margin=dict(l=50, r=10, t=40, b=40), font=dict(size=11))


def white(fig: go.Figure) -> go.Figure:
    """``fig`` drawn in plotly's ``plotly_white`` template.

    ``update_layout(template="plotly_white")`` validates the template's hundreds of properties
    again for every figure: 65-135 ms a figure on this machine, more than the rest of a clicked
    point's spectrum.  The template is plotly's own and valid, so it is set the way plotly sets
    its default template, without that pass; the figure's JSON is the same
    (``tests/test_figures.py``)."""
    lay = fig.layout
    was, lay._validate = lay._validate, False
    try:
        lay.template = pio.templates["plotly_white"]
    finally:
        lay._validate = was
    return fig


_rgb = rgb


def status_text(section: Section, index: tuple[int, ...]) -> str:
    """One line: the class of an attainable point or why a point is unattainable."""
    return section.reason(index)


def _disp(name: str, values, si_unit: str | None = None) -> np.ndarray:
    factor = display_value(name, 1.0, si_unit)[0]
    return np.asarray(values, dtype=float) * factor


# -- a point -----------------------------------------------------------------------------

def _titled(title: str, subtitle: str) -> dict:
    """A plotly title with the identity it was made for (aircraft | condition | point) below."""
    if not subtitle:
        return dict(text=title, x=0.02)
    lines = [html.escape(part) for part in _subtitle_lines(subtitle)]
    return dict(text=title + "".join(f"<br><span style='font-size:10px;color:#666'>{t}</span>" for t in lines), x=0.02)


def _subtitle_lines(subtitle: str, width: int = 52) -> list[str]:
    """'aircraft | condition | point' in lines of at most ``width`` characters, broken at the
    ' | ' between parts (a part longer than a line is wrapped at its spaces)."""
    lines, cur = [], ""
    for part in subtitle.split(" | "):
        if cur and len(cur) + 3 + len(part) > width:
            lines.append(cur)
            cur = ""
        cur = f"{cur} | {part}" if cur else part
    lines.append(cur)
    return [x for line in lines for x in _wrap(line, width).split("<br>")]


def _title_lines(subtitle: str) -> int:
    return len(_subtitle_lines(subtitle)) if subtitle else 0


def spectrum_parts(eigenvalues):
    """The data-dependent parts of the spectrum figure: the finite eigenvalues, their hover texts
    (natural frequency, damping ratio) and colours (unstable red), and the axis half-ranges
    (real, imaginary) that frame them."""
    ev = np.asarray(eigenvalues, dtype=complex).ravel()
    ev = ev[np.isfinite(ev)]
    hover = []
    for lam in ev:
        wn = abs(lam)
        zeta = -lam.real / wn if wn > 0 else float("nan")
        hover.append(f"{lam.real:.4g} {'+' if lam.imag >= 0 else '-'} {abs(lam.imag):.4g}j<br>"
                     f"wn = {wn:.4g} rad/s, zeta = {zeta:.3g}")
    colours = np.where(ev.real > 1e-9, "#d62728", "#1f77b4").tolist()
    span = max(1.0, float(np.max(np.abs(ev))) * 1.15) if ev.size else 1.0
    xr = max(1.0, float(np.max(np.abs(ev.real))) * 1.2) if ev.size else 1.0
    return ev, hover, colours, xr, span


def spectrum_figure(eigenvalues, *, title: str = "Eigenvalues", subtitle: str = "") -> go.Figure:
    """Eigenvalues in the complex plane with the unstable half-plane shaded.

    Trace 0 holds exactly ``eigenvalues`` (x real, y imaginary, 1/s), in their order; the
    hover text gives each mode's natural frequency and damping ratio.  ``subtitle`` names
    what it was made for (aircraft, condition, point)."""
    ev, hover, colours, xr, span = spectrum_parts(eigenvalues)
    fig = white(go.Figure())
    fig.add_trace(go.Scatter(x=ev.real, y=ev.imag, mode="markers", name="eigenvalues", hovertext=hover,
                             hoverinfo="text",
                             marker=dict(symbol="x", size=11, line=dict(width=2),
                                         color=colours)))
    fig.add_shape(type="rect", x0=0, x1=xr, y0=-span, y1=span, fillcolor="rgba(214,39,40,0.10)",
                  line=dict(width=0), layer="below")
    fig.add_vline(x=0, line=dict(color="#888", width=1))
    fig.add_annotation(x=xr, y=span, text="unstable", showarrow=False, xanchor="right", yanchor="top",
                       font=dict(color="#d62728"))
    layout = dict(_LAYOUT, margin=dict(_LAYOUT["margin"], t=40 + 14 * _title_lines(subtitle)))
    fig.update_layout(title=_titled(title, subtitle), xaxis_title="Re (1/s)", yaxis_title="Im (rad/s)",
                      showlegend=False, **layout)
    fig.update_xaxes(range=[-xr, xr], zeroline=False)
    fig.update_yaxes(range=[-span, span], zeroline=False)
    return fig


def _fmt_row(name: str, value: float, si_unit: str | None = None) -> str:
    v, unit = display_value(name, float(value), si_unit)
    if abs(v) < 1e-12:  # a trim's round-off (beta -1.9e-32 deg) reads as 0
        v = 0.0
    return f"<tr><td>{html.escape(name)}</td><td style='text-align:right'>{v:.4g}</td><td>{unit.strip()}</td></tr>"


def point_html(section: Section, index: tuple[int, ...]) -> str:
    """HTML tables of one grid point: coordinates, status, state and trim controls (degrees,
    deg/s), and each mode's frequency and damping."""
    idx = tuple(int(i) for i in index)
    coord = ", ".join(f"{a.name} = {display_value(a.name, a.values[i])[0]:.4g}{display_value(a.name, 1)[1]}"
                      for a, i in zip(section.axes, idx))
    parts = [style_tag("explorer"), f"<div style='font-size:12px'><b>{html.escape(coord)}</b><br>"
                  f"{html.escape(status_text(section, idx))}</div>"]
    if section.attainable[idx]:
        rows = "".join(_fmt_row(n, v) for n, v in zip(section.states, section["x"][idx]))
        rows += "".join(_fmt_row(n, v, section.unit_of(n)) for n, v in zip(section.controls, section["u"][idx]))
        parts.append(f"<table class='ae'><tr><th>trim</th><th>value</th><th></th></tr>{rows}</table>")
        mrows = ""
        for m in mode_table(section.eigenvalues_at(idx)):
            lam = m["eigenvalue"]
            txt = f"{lam.real:.4g}" + (f" &plusmn; {abs(lam.imag):.4g}j" if m["kind"] == "oscillatory" else "")
            style = " style='color:#d62728'" if m["unstable"] else ""
            mrows += (f"<tr{style}><td>{txt}</td><td>{m['natural_frequency']:.4g}</td>"
                      f"<td>{m['damping_ratio']:.3g}</td></tr>")
        parts.append("<table class='ae'><tr><th>eigenvalue (1/s)</th><th>&omega;n (rad/s)</th>"
                     f"<th>&zeta;</th></tr>{mrows}</table>")
    kink = int(section.data["nonsmooth"][idx]) if "nonsmooth" in section.data else 0
    if kink:
        more = (" and the two one-sided Jacobians give different stability classes: the class shown is "
                "that of their mean") if kink == 2 else ""
        parts.append("<div style='font-size:12px;color:#a15c00'>On a table breakpoint: A is the mean of the "
                     f"one-sided Jacobians{more}.</div>")
    parts.append(alternates_html(section, idx))
    return "".join(parts)


# -- a section ---------------------------------------------------------------------------

def stability_map_figure(section: Section, layer: int = 0, *, legend: bool = True) -> go.Figure:
    """The section as a 2-D plotly map: one trace per stability class present (legendgroup
    'class', the paper's Fig. 2 symbols), then one for unattainable points if any.  Hover
    shows each point's class.  ``legend=False`` for the panel, which has its own legend."""
    ax0, ax1 = section.axes[0], section.axes[1]
    cls = section["stability"]
    st = section["status"]
    if cls.ndim == 3:
        cls, st = cls[:, :, layer], st[:, :, layer]
    X = _disp(ax0.name, ax0.values)
    Y = _disp(ax1.name, ax1.values)
    fig = white(go.Figure())
    for c in StabilityClass.classes():
        key = c.key
        i, j = np.nonzero(cls == c)
        if i.size == 0:
            continue
        fig.add_trace(go.Scatter(x=X[i], y=Y[j], mode="markers", name=c.label, legendgroup="class",
                                 hovertemplate=f"{c.label}<br>{ax0.name} %{{x:.4g}}<br>{ax1.name} %{{y:.4g}}<extra></extra>",
                                 marker=dict(symbol=CLASS_STYLE[key].plotly_symbol, size=7,
                                             color=_rgb(CLASS_STYLE[key].color),
                                             line=dict(width=1.5, color=_rgb(CLASS_STYLE[key].color)))))
    i, j = np.nonzero(st != Status.ATTAINABLE)
    if i.size:
        fig.add_trace(go.Scatter(x=X[i], y=Y[j], mode="markers", name="unattainable", legendgroup="unattainable",
                                 hovertemplate=f"unattainable<br>{ax0.name} %{{x:.4g}}<br>{ax1.name} %{{y:.4g}}<extra></extra>",
                                 marker=dict(symbol=UNATTAINABLE.plotly_symbol, size=3, color=_rgb(UNATTAINABLE.color))))
    add_curves(fig, section, legend=legend)
    title = section.attrs.get("title") or " x ".join(a.name for a in section.axes[:2])
    if len(section.axes) == 3:
        a2 = section.axes[2]
        v, u = display_value(a2.name, a2.values[layer])
        title += f" [{a2.name} = {v:.4g}{u}]"
    layout = dict(_LAYOUT)
    if not legend:  # the narrow panel: the title wrapped, not cut at the right edge
        title = _wrap(title, 44)
        layout["margin"] = dict(_LAYOUT["margin"], t=24 + 15 * (title.count("<br>") + 1))
    if legend:  # a file: the legend in a column right of the map, never cut off below it
        layout["margin"] = dict(layout["margin"], r=150)
    fig.update_layout(title=dict(text=title, x=0.02, font=dict(size=12)), xaxis_title=axis_title(ax0.name),
                      yaxis_title=axis_title(ax1.name),
                      legend=dict(orientation="v", x=1.02, xanchor="left", y=1.0, yanchor="top", font=dict(size=10)),
                      showlegend=legend, **layout)
    return fig


def _wrap(text: str, width: int) -> str:
    """Break ``text`` into lines of at most ``width`` characters at spaces (plotly's <br>)."""
    lines, cur = [], ""
    for word in str(text).split(" "):
        if cur and len(cur) + 1 + len(word) > width:
            lines.append(cur)
            cur = word
        else:
            cur = f"{cur} {word}" if cur else word
    lines.append(cur)
    return "<br>".join(lines)


def section_title(sec: Section) -> str:
    """The section's title, or one made from its axes and fixed values."""
    if sec.attrs.get("title"):
        return str(sec.attrs["title"])
    fixed = ", ".join(f"{k} = {display_value(k, v)[0]:.4g}{display_value(k, v)[1]}"
                      for k, v in (sec.attrs.get("fixed") or {}).items())
    from .chain import condition_text

    return (f"{sec.attrs.get('aircraft', '')}: {' x '.join(a.name for a in sec.axes)}"
            + (f", {fixed}" if fixed else "") + f", {condition_text(sec)}")


def scene_title(sec: Section, width: int = 70) -> str:
    """The scene's title: the section title, wrapped to lines of ``width`` characters."""
    return _wrap(section_title(sec), width).replace("<br>", "\n")


def info_html(sec: Section, condition: str) -> str:
    """What is shown: aircraft, system, grid, fixed values, the condition, the data caveat."""
    fixed = ", ".join(f"{k} = {display_value(k, v)[0]:.4g}{display_value(k, v)[1]}"
                      for k, v in (sec.attrs.get("fixed") or {}).items())
    dims = " x ".join(f"{a.name} {a.values.size}" for a in sec.axes)
    cond = condition.replace(" ", "&nbsp;").replace(",&nbsp;", ", ")
    spec = sec.attrs.get("spec") or {}
    model = ", ".join([f"{spec.get('interpolation', 'linear')} tables"]
                      + [f"{k}={v}" for k, v in (spec.get("choices") or {}).items()])
    return (f"<div style='font-size:12px'><b>{html.escape(str(sec.attrs.get('aircraft_label', sec.attrs.get('aircraft', ''))))}</b>, "
            f"{html.escape(str(sec.attrs.get('system', '')))} system<br>{html.escape(dims)}"
            f"{'; ' + html.escape(fixed) if fixed else ''}{'; ' + cond if cond else ''}; {html.escape(model)}<br>"
            f"<span style='color:#888'>{html.escape(str(sec.attrs.get('aircraft_caveat', '')))}</span></div>")


__all__ = ["spectrum_figure", "point_html", "stability_map_figure", "legend_html", "class_counts",
           "status_text", "section_title", "scene_title", "info_html"]
