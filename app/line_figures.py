"""Figures of a line through a section: its trim controls and its eigenvalue locus against
the line's parameter, with the line's events (Hopf, real crossing, saturation, state limit).

Pure functions from an engine ``Section`` (a 1-D line) to plotly figures and panel text, as in
``figures``; display units: degrees and deg/s, eigenvalues in 1/s.
"""
from __future__ import annotations

import html

import numpy as np
import plotly.graph_objects as go
from plotly.subplots import make_subplots

from aeset.engine.section import Section
from aeset.engine.stability import StabilityClass
from aeset.engine.status import Status
from aeset.engine.units import display_value

from .branch import add_branch_events, add_branch_traces, add_stretch_legend
from .figures import _LAYOUT, _disp, _title_lines, _titled, white
from .scene import axis_title
from .style import EVENT_STYLE, LIMIT_COLORS, rgb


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
    fig = white(make_subplots(rows=rows, cols=1, shared_xaxes=True, vertical_spacing=0.06, row_heights=heights))
    limits = control_limits(line)
    br = line.branch if line.branch is not None and len(line.branch.value) > 1 else None
    for r, unit in enumerate(units, start=1):
        for k, c in enumerate(groups[unit]):
            name = line.controls[c]
            color = rgb(LIMIT_COLORS.get(name, (60, 60, 60)))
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
    fig = white(go.Figure())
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


def events_html(line: Section) -> str:
    if not line.events:
        return "<div style='font-size:12px'>no Hopf, real-crossing or saturation point on this line</div>"
    rows = "".join(f"<li style='color:{EVENT_STYLE.get(e['type'], ('#000',))[0]}'>{html.escape(e['label'])}"
                   + (f" ({html.escape(str(e.get('variable')))} {e.get('side')})" if e.get("variable") else "")
                   + "</li>" for e in line.events)
    # a long list (a line across many table breakpoints) scrolls instead of pushing the figures away
    return f"<ul style='font-size:12px;margin:0;padding-left:18px;max-height:150px;overflow-y:auto'>{rows}</ul>"


__all__ = ["line_controls_figure", "eigen_locus_figure", "events_html", "control_limits"]
