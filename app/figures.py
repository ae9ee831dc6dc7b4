"""Figures: pure functions from engine results to plotly figures and panel text.

Nothing here touches a server; the tests build every figure from a computed Section.
Display units: degrees and deg/s (``aeset.engine.units.display_value``); eigenvalues in 1/s.
"""
from __future__ import annotations

import html

import numpy as np
import plotly.graph_objects as go
from plotly.subplots import make_subplots

from aeset.engine.section import Section
from aeset.engine.stability import StabilityClass, mode_table
from aeset.engine.status import Status
from aeset.engine.units import display_value

from .assets import style_tag
from .legend import boundary_kinds, class_counts, legend_html  # noqa: F401  (the panel's legend)
from .branch import add_branch_events, add_branch_traces, add_curves, add_stretch_legend
from .reasons import alternates_html
from .scene import axis_title
from .style import CLASS_STYLE, CURVE_STYLE, EVENT_STYLE, LIMIT_COLORS, UNATTAINABLE, rgb

_LAYOUT = dict(template="plotly_white", margin=dict(l=50, r=10, t=40, b=40), font=dict(size=11))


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
    fig = go.Figure()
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
        for m in mode_table(section["eigenvalues"][idx]):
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
    fig = go.Figure()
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


# -- a line ------------------------------------------------------------------------------

def _events_on(fig, events, name, row=None, col=None, *, labels: bool = True):
    """Each event as a dotted vertical line of its colour, labelled at the top ('Hopf',
    'real crossing', 'saturation', 'state limit') unless ``labels`` is False."""
    for e in events:
        color, _, word = EVENT_STYLE.get(e["type"], ("#000", "x", e.get("type", "")))
        kw = dict(row=row, col=col) if row is not None else {}
        if labels:
            kw.update(annotation_text=word, annotation_position="top right", annotation_textangle=-90,
                      annotation_font=dict(size=9, color=color))
        fig.add_vline(x=float(_disp(name, [e["value"]])[0]), line=dict(color=color, width=1, dash="dot"), **kw)


def control_limits(line: Section) -> dict[str, tuple[float, float]]:
    """Each control's (min, max) in radians (throttle 0..1) from the trim region the line was
    computed in (attrs region_lower/upper: states then controls); {} if not stored."""
    lo, hi = line.attrs.get("region_lower"), line.attrs.get("region_upper")
    n = len(line.states)
    if lo is None or hi is None or len(lo) != n + len(line.controls) or len(hi) != len(lo):
        return {}
    return {c: (float(lo[n + k]), float(hi[n + k])) for k, c in enumerate(line.controls)}


def line_controls_figure(line: Section, *, subtitle: str = "") -> go.Figure:
    """Trim controls against the line's parameter: one plot per display unit (the surfaces in
    deg; throttle, if any, below), each control a coloured line (the boundary colours of the
    scene) with its min and max limits as dashed horizontal lines of its colour, and the
    events as dotted vertical lines (Hopf red, real crossing blue, saturation orange).
    Narrow panels read it: one y title per plot, the controls named in a legend."""
    ax = line.axes[0]
    s = _disp(ax.name, ax.values)
    groups: dict[str, list[int]] = {}
    for c, name in enumerate(line.controls):
        groups.setdefault(display_value(name, 1.0, line.unit_of(name))[1].strip(), []).append(c)
    units = list(groups)
    rows = len(units)
    heights = [0.75, 0.25] if rows == 2 else None
    fig = make_subplots(rows=rows, cols=1, shared_xaxes=True, vertical_spacing=0.06, row_heights=heights)
    limits = control_limits(line)
    br = line.branch if line.branch is not None and len(line.branch.value) > 1 else None
    for r, unit in enumerate(units, start=1):
        for k, c in enumerate(groups[unit]):
            name = line.controls[c]
            color = _rgb(LIMIT_COLORS.get(name, (60, 60, 60)))
            # later ones thinner: coinciding controls (two zeros) stay visible
            width = max(3.0 - 0.8 * k, 1.2)
            if br is not None:  # the whole branch, around its folds: stable solid, unstable dashed
                shown = _disp(name, br.u[:, c], line.unit_of(name))
                add_branch_traces(fig, br, shown, name=name, color=color, width=width, row=r, col=1)
                add_branch_events(fig, br, [shown], row=r, col=1, legend=r == 1 and k == 0)
            else:
                fig.add_trace(go.Scatter(x=s, y=_disp(name, line["u"][:, c], line.unit_of(name)), mode="lines", name=name,
                                         line=dict(width=width, color=color),
                                         hovertemplate=f"{name} %{{y:.4g}}<br>{ax.name} %{{x:.4g}}<extra></extra>"),
                              row=r, col=1)
            if name in limits:
                for side, v in zip(("min", "max"), limits[name]):
                    fig.add_hline(y=float(_disp(name, [v], line.unit_of(name))[0]), line=dict(color=color, width=1, dash="dash"),
                                  opacity=0.7, name=f"{name} {side}", row=r, col=1)
        fig.update_yaxes(title_text=f"control ({unit})" if unit else ("control (normalised)" if len(groups[unit]) > 1
                                                                      else line.controls[groups[unit][0]]),
                         title_standoff=4, row=r, col=1)
        _events_on(fig, line.events, ax.name, row=r, col=1, labels=r == 1)
    if br is not None:
        add_stretch_legend(fig)
    fig.update_xaxes(title_text=axis_title(ax.name), row=rows, col=1)
    # above the plot: the legend, two entries a row, then the title and its subtitle lines.  plotly
    # anchors a title of several lines by its first line (the others hang below it), so the
    # first line sits the legend's rows plus the subtitle lines above the plot: nothing brushes
    # anything in a narrow panel (entries in the order added: no legend group stacked in a column)
    rows = -(-_legend_entries(fig) // 2)
    lift = 19 * rows + 20 * _title_lines(subtitle) + 6  # a subtitle line takes the title font's line height
    layout = dict(_LAYOUT, margin=dict(l=50, r=10, t=lift + 30, b=40))
    fig.update_layout(title=dict(_titled("Trim controls along the line", subtitle), y=1.0, yref="paper",
                                 yanchor="bottom", pad=dict(b=lift)),
                      showlegend=True,
                      legend=dict(orientation="h", x=-0.18, xanchor="left", y=1.0, yanchor="bottom", traceorder="normal",
                                  font=dict(size=10), itemwidth=30, entrywidth=84, entrywidthmode="pixels"),
                      **layout)
    return fig


def _legend_entries(fig) -> int:
    """How many entries the figure's legend shows (traces with a name and their legend on)."""
    return len({t.name for t in fig.data if t.name and t.showlegend is not False})


def _two_lines(title: str) -> str:
    """'omega_v (deg/s)' -> 'omega_v<br>(deg/s)': a colourbar title that fits a narrow panel."""
    return title.replace(" (", "<br>(", 1)


def eigen_locus_figure(line: Section, *, subtitle: str = "") -> go.Figure:
    """Eigenvalues of every attainable line point (coloured by the parameter), the unstable
    half-plane shaded, and the eigenvalues at the line points next to each event marked."""
    ax = line.axes[0]
    s = _disp(ax.name, ax.values)
    ev = line["eigenvalues"]
    att = line.attainable
    n = ev.shape[1]
    br = line.branch if line.branch is not None and len(line.branch.value) > 1 else None
    if br is not None:  # the whole branch: equilibria past a fold too; unstable ones as open circles
        bat = br.status == Status.ATTAINABLE
        xs, ys = br.eigenvalues[bat].real.ravel(), br.eigenvalues[bat].imag.ravel()
        ps = np.repeat(_disp(ax.name, br.value)[bat], n)
        stable = np.repeat(br.stability[bat] == StabilityClass.STABLE, n)
    else:
        xs = ev[att].real.ravel()
        ys = ev[att].imag.ravel()
        ps = np.repeat(s[att], n)
        stable = np.repeat(line["stability"][att] == StabilityClass.STABLE, n)
    fig = go.Figure()
    fig.add_trace(go.Scatter(x=xs, y=ys, mode="markers", name="locus", showlegend=False,
                             marker=dict(size=4, color=ps, colorscale="Viridis", showscale=True,
                                         symbol=np.where(stable, "circle", "circle-open").tolist(),
                                         colorbar=dict(title=dict(text=_two_lines(axis_title(ax.name)), side="top",
                                                                    font=dict(size=10)),
                                                         thickness=10, x=1.0, xpad=4, len=0.9)),
                             hovertemplate=f"%{{x:.4g}} + %{{y:.4g}}j<br>{ax.name} %{{marker.color:.4g}}<extra></extra>"))
    for e in line.events:
        color, symbol, _ = EVENT_STYLE.get(e["type"], ("#000", "x", ""))
        i0, i1 = e.get("between", [0, 0])
        k = i0 if att[i0] else i1
        if not att[k] or e["type"] not in ("hopf", "real_crossing"):
            continue
        w = ev[k]
        # the eigenvalue nearest the imaginary axis is the one crossing it
        pick = w[np.argsort(np.abs(w.real))[:2 if e["type"] == "hopf" else 1]]
        fig.add_trace(go.Scatter(x=pick.real, y=pick.imag, mode="markers", name=e["label"],
                                 marker=dict(size=12, color=color, symbol=symbol, line=dict(width=1, color="#000"))))
    from .depth import mode_branches

    mode_branches(fig, line, s, ax.name)
    if xs.size:
        xr = max(1.0, float(np.max(np.abs(xs[np.isfinite(xs)]))) * 1.1)
        yr = max(1.0, float(np.max(np.abs(ys[np.isfinite(ys)]))) * 1.1)
        fig.add_shape(type="rect", x0=0, x1=xr, y0=-yr, y1=yr, fillcolor="rgba(214,39,40,0.10)",
                      line=dict(width=0), layer="below")
    fig.add_vline(x=0, line=dict(color="#888", width=1))
    layout = dict(_LAYOUT, margin=dict(_LAYOUT["margin"], t=40 + 14 * _title_lines(subtitle)))
    fig.update_layout(title=_titled("Eigenvalue locus along the line", subtitle), xaxis_title="Re (1/s)",
                      yaxis_title="Im (rad/s)", legend=dict(orientation="h", y=-0.2), **layout)
    return fig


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


def events_html(line: Section) -> str:
    if not line.events:
        return "<div style='font-size:12px'>no Hopf, real-crossing or saturation point on this line</div>"
    rows = "".join(f"<li style='color:{EVENT_STYLE.get(e['type'], ('#000',))[0]}'>{html.escape(e['label'])}"
                   + (f" ({html.escape(str(e.get('variable')))} {e.get('side')})" if e.get("variable") else "")
                   + "</li>" for e in line.events)
    # a long list (a line across many table breakpoints) scrolls instead of pushing the figures away
    return f"<ul style='font-size:12px;margin:0;padding-left:18px;max-height:150px;overflow-y:auto'>{rows}</ul>"


__all__ = ["spectrum_figure", "point_html", "stability_map_figure", "legend_html", "class_counts",
           "line_controls_figure", "eigen_locus_figure", "events_html", "status_text", "section_title",
           "scene_title", "info_html"]
