"""One point in depth, for the panel and the scene: pure functions, no server.

- ``depth_html(report)``: the point's named modes, flight figures and handling-qualities levels
  (``aeset.engine.point.point_report``) as panel HTML;
- ``simulation_figure(sim)``: plotly time histories of a simulation from the point;
- ``flight_frames(sim, ...)``: the simulated flight for the scene, scaled into a box of its own
  (positions, z up, and glyph orientations as viser quaternions w, x, y, z);
- ``glyph_mesh()``: a simple aircraft glyph (body axes: x forward, y right wing, z down);
- ``PERTURBATIONS``: the panel's choices of what to simulate, as engine Perturbations.
"""
from __future__ import annotations

import html

import numpy as np
import plotly.graph_objects as go
from plotly.subplots import make_subplots

from aeset.engine.simulate import ControlInput, Perturbation
from aeset.engine.units import DEG, display_value

from .assets import style_tag
from .figures import white
from .style import HQ_COLORS, MODE_COLORS, rgb


# the panel's simulation choices: label -> (perturbation factory taking the system's states)
PERTURBATIONS = {
    "alpha +1 deg": lambda states: Perturbation(offsets=(("alpha", 1 * DEG),)),
    "beta +1 deg": lambda states: Perturbation(offsets=(("beta", 1 * DEG),)),
    "p +10 deg/s": lambda states: Perturbation(offsets=(("p", 10 * DEG),)),
    "Dutch roll, 1 deg": lambda states: Perturbation(mode="dutch-roll", amplitude=1 * DEG),
    "short period, 1 deg": lambda states: Perturbation(mode="short-period", amplitude=1 * DEG),
    "elevator doublet 2 deg": lambda states: Perturbation(inputs=(ControlInput("elevator", "doublet", 2 * DEG, 1.0, 0.5),)),
    "aileron pulse 5 deg": lambda states: Perturbation(inputs=(ControlInput("aileron", "pulse", 5 * DEG, 1.0, 1.0),)),
    "none (hold the trim)": lambda states: Perturbation(),
}


def _f(v, fmt=".3g", unit=""):
    return "-" if v is None or (isinstance(v, float) and not np.isfinite(v)) else f"{v:{fmt}}{unit}"


def _swatch(color) -> str:
    return f"<span style='color:{rgb(color)}'>&#9632;</span>"


def depth_html(report: dict) -> str:
    """The modes (name, eigenvalue, omega_n, zeta, period, time to half/double), flight figures
    and levels of ``point_report``, for the narrow panel."""
    rows = ""
    for m in report["modes"]:
        re_, im = m["eigenvalue"]
        lam = f"{re_:.3g}" + (f" &plusmn;{im:.3g}j" if m["kind"] == "oscillatory" else "")
        t = (f"&times;2 {_f(m['time_to_double'])} s" if m["unstable"] else f"&frac12; {_f(m['time_to_half'])} s")
        name = html.escape(m["name"])
        if m["key"] == "coupled":
            name += " (" + ", ".join(html.escape(d["state"]) for d in m["dominant_states"]) + ")"
        style = " style='color:#d62728'" if m["unstable"] else ""
        rows += (f"<tr{style}><td>{_swatch(MODE_COLORS.get(m['key'], (0, 0, 0)))} {name}</td><td>{lam}</td>"
                 f"<td>{_f(m['damping_ratio'])}</td><td>{_f(m['period'])}</td><td>{t}</td></tr>")
    parts = [style_tag("explorer"), "<table class='ae'><tr><th>mode</th><th>&lambda; (1/s)</th><th>&zeta;</th><th>T (s)</th>"
                   f"<th>half/double</th></tr>{rows}</table>"]
    f = report["flight"]
    items = []
    for k, label in (("n_z", "n_z"), ("n_y", "n_y"), ("bank", "bank"), ("gamma", "gamma"), ("turn_rate", "turn rate"),
                     ("radius", "radius"), ("V", "V"), ("mach", "Mach"), ("qbar", "qbar"), ("thrust", "thrust")):
        if k not in f or f[k] is None:
            continue
        if k == "bank":
            items.append(f"{label} {f[k] / DEG:.3g} deg")
        elif k in ("qbar", "thrust"):
            items.append(f"{label} {f[k] / 1000:.3g} {'kPa' if k == 'qbar' else 'kN'}")
        else:
            v, unit = display_value(k, f[k])
            items.append(f"{label} {v:.4g}{unit}")
    margins = ", ".join(f"{html.escape(c)} {display_value(c, m['margin'], m.get('unit'))[0]:.3g}"
                        f"{display_value(c, m['margin'], m.get('unit'))[1]}" for c, m in f["control_margins"].items())
    parts.append(f"<div style='font-size:12px'>{html.escape(', '.join(items))}<br>"
                 f"<span style='color:#555'>margin to limit: {margins}</span></div>")
    hq = report["handling_qualities"]
    lv = []
    for k, label in (("short_period", "short period"), ("dutch_roll", "Dutch roll"), ("roll", "roll"),
                     ("spiral", "spiral")):
        level = hq[k]["level"]
        extra = ""
        if k == "short_period" and hq[k]["cap"] is not None:
            extra = f" (CAP {hq[k]['cap']:.3g}, &zeta; {hq[k]['damping_ratio']:.3g})"
        elif k == "dutch_roll" and hq[k]["damping_ratio"] is not None:
            extra = f" (&zeta; {hq[k]['damping_ratio']:.3g}, &omega;n {hq[k]['natural_frequency']:.3g})"
        lv.append(f"{_swatch(HQ_COLORS[level])} {label}: {html.escape(hq[k]['level_name'])}{extra}")
    parts.append(f"<div style='font-size:12px'><b>Handling qualities</b> <span style='color:#777'>"
                 f"({html.escape(hq['source'])})</span><br>{'<br>'.join(lv)}</div>")
    return "".join(parts)


def level_legend_html(section, variable: str, layer: int | None = None) -> str:
    """The legend of a handling-qualities colouring: each level's colour and count."""
    from aeset.engine.handling import LEVEL_NAMES

    lv, att = section[variable], section.attainable
    if lv.ndim == 3 and layer is not None:
        lv, att = lv[:, :, layer], att[:, :, layer]
    what = "short period" if variable == "hq_short_period" else "Dutch roll"
    rows = "".join(f"<span style='display:inline-block;min-width:48%;font-size:12px'>{_swatch(HQ_COLORS[k])} "
                   f"{html.escape(name)} ({int(((lv == k) & att).sum())})</span>" for k, name in enumerate(LEVEL_NAMES))
    return (f"<div><div style='font-size:12px'><b>{what}</b>, MIL-F-8785C Class IV, Category A, bare airframe</div>"
            f"{rows}</div>")


def simulation_figure(sim, *, subtitle: str = "") -> go.Figure:
    """Time histories of run 0: angles (deg), rates (deg/s), V (m/s, full system) and controls."""
    groups = [("angles (deg)", [s for s in ("alpha", "beta", "theta", "phi") if s in sim.states]),
              ("rates (deg/s)", ["p", "q", "r"])]
    if "V" in sim.states:
        groups.append(("V (m/s)", ["V"]))
    fig = white(make_subplots(rows=len(groups) + 1, cols=1, shared_xaxes=True, vertical_spacing=0.04))
    for row, (title, names) in enumerate(groups, start=1):
        for s in names:
            y = display_value(s, 1.0)[0] * sim.state(s)
            fig.add_trace(go.Scatter(x=sim.t, y=y, mode="lines", name=s, legendgroup=title,
                                     hovertemplate=f"{s} %{{y:.4g}}<br>t %{{x:.3g}} s<extra></extra>"), row=row, col=1)
        fig.update_yaxes(title_text=title, title_font=dict(size=10), row=row, col=1)
    row = len(groups) + 1
    for j, c in enumerate(sim.controls):
        y = display_value(c, 1.0)[0] * sim.u[0, :, j]
        fig.add_trace(go.Scatter(x=sim.t, y=y, mode="lines", name=c, line=dict(dash="dot"),
                                 hovertemplate=f"{c} %{{y:.4g}}<br>t %{{x:.3g}} s<extra></extra>"), row=row, col=1)
    fig.update_yaxes(title_text="controls", title_font=dict(size=10), row=row, col=1)
    fig.update_xaxes(title_text="t (s)", row=row, col=1)
    head = "Simulation from the point"
    if sim.departed[0]:
        head += f" (departed: {sim.departure_variable[0]} at {sim.departure_time[0]:.1f} s)"
    title = head + (f"<br><span style='font-size:10px;color:#666'>{html.escape(subtitle)}</span>" if subtitle else "")
    fig.update_layout(title=dict(text=title, x=0.02, font=dict(size=12)),
                      margin=dict(l=50, r=10, t=56, b=40), font=dict(size=10), height=520,
                      legend=dict(orientation="h", y=-0.12, font=dict(size=9)))
    return fig


def mode_branches(fig, line: Section, s, axis: str) -> None:
    """One trace per mode name along the line (legend group 'mode'): the locus's branches, each
    eigenvalue ringed in its mode's colour (engine/modes.py names them from the eigenvectors)."""
    from aeset.engine.modes import MODE_KEYS, MODE_NAMES

    if "mode_name" not in line.data:
        return
    ev, codes, att = line["eigenvalues"], line["mode_name"], line.attainable
    for code, key in enumerate(MODE_KEYS):
        i, k = np.nonzero((codes == code) & att[:, None])
        if i.size == 0:
            continue
        w = ev[i, k]
        fig.add_trace(go.Scatter(x=w.real, y=w.imag, mode="markers", name=MODE_NAMES[code], legendgroup="mode",
                                 customdata=s[i], marker=dict(size=7, symbol="circle-open", line=dict(width=1.2),
                                                              color=rgb(MODE_COLORS[key])),
                                 hovertemplate=f"{MODE_NAMES[code]}<br>%{{x:.4g}} + %{{y:.4g}}j<br>{axis} "
                                               "%{customdata:.4g}<extra></extra>"))


# north-east-down to the scene (x east, y north, z up): a proper rotation
_NED_TO_SCENE = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])


def flight_frames(sim, *, origin=(0.0, 0.0, 0.0), box: float = 8.0, run: int = 0):
    """(positions (T, 3), wxyz (T, 4), scale) of run ``run`` in the scene: the path scaled to fit
    a cube of side ``box`` around ``origin`` (scale: scene units per metre), z up."""
    from scipy.spatial.transform import Rotation

    d = sim.drawing
    ned = np.stack([d["north"][run], d["east"][run], -d["height"][run]], axis=1)
    pos = ned @ _NED_TO_SCENE.T
    lo, hi = pos.min(axis=0), pos.max(axis=0)
    span = float(np.max(hi - lo))
    scale = box / span if span > 0 else 1.0
    centre = 0.5 * (lo + hi)
    pos = (pos - centre) * scale + np.asarray(origin, dtype=float)
    q = d["quaternion"][run]  # w, x, y, z; body to NED
    rot = Rotation.from_matrix(_NED_TO_SCENE) * Rotation.from_quat(np.concatenate([q[:, 1:], q[:, :1]], axis=1))
    xyzw = rot.as_quat()
    return pos, np.concatenate([xyzw[:, 3:], xyzw[:, :3]], axis=1), scale


def glyph_mesh(length: float = 1.0):
    """A flat aircraft glyph in body axes (x forward, y right, z down): fuselage, wing, tailplane and
    a fin (z up is -z body), ``length`` long.  (vertices (V, 3) float32, faces (F, 3) uint32)."""
    L = length
    v = [  # fuselage: a thin diamond in the xz plane and the xy plane
        (0.5 * L, 0, 0), (-0.5 * L, 0, 0), (0, 0.04 * L, 0), (0, -0.04 * L, 0), (0, 0, 0.04 * L), (0, 0, -0.04 * L),
        # wing
        (0.1 * L, 0, 0), (-0.15 * L, 0.45 * L, 0), (-0.25 * L, 0.45 * L, 0), (-0.15 * L, -0.45 * L, 0),
        (-0.25 * L, -0.45 * L, 0), (-0.2 * L, 0, 0),
        # tailplane
        (-0.35 * L, 0, 0), (-0.48 * L, 0.18 * L, 0), (-0.5 * L, 0.18 * L, 0), (-0.48 * L, -0.18 * L, 0),
        (-0.5 * L, -0.18 * L, 0),
        # fin (up is -z in body axes)
        (-0.3 * L, 0, 0), (-0.48 * L, 0, -0.2 * L), (-0.5 * L, 0, -0.2 * L), (-0.5 * L, 0, 0),
    ]
    f = [(0, 2, 1), (0, 1, 3), (0, 4, 1), (0, 1, 5),
         (6, 7, 8), (6, 8, 11), (6, 9, 10), (6, 10, 11),
         (12, 13, 14), (12, 15, 16), (12, 14, 16),
         (17, 18, 19), (17, 19, 20)]
    return np.asarray(v, dtype=np.float32), np.asarray(f, dtype=np.uint32)


__all__ = ["mode_branches", "level_legend_html", "depth_html", "simulation_figure", "flight_frames", "glyph_mesh", "PERTURBATIONS"]
