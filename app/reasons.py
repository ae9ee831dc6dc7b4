"""The point panel's words for the other equilibria found at a grid point.  Pure: Section ->
HTML.  (Why a point is unattainable, the limit beside what the trim needed or reached, is the
engine's one sentence: ``Section.reason``, ``aeset.engine.status.limit_phrase``.)"""
from __future__ import annotations

import html

import numpy as np

from aeset.engine.section import Section
from aeset.engine.stability import StabilityClass, mode_table
from aeset.engine.units import display_value

from .style import CLASS_STYLE


def _fmt_row(name: str, value: float) -> str:
    v, unit = display_value(name, float(value))
    if abs(v) < 1e-12:  # a trim's round-off reads as 0
        v = 0.0
    return f"<tr><td>{html.escape(name)}</td><td style='text-align:right'>{v:.4g}</td><td>{unit.strip()}</td></tr>"


def alternates_html(section: Section, index) -> str:
    """The other equilibria found at a grid point: each one's class, trim and eigenvalues, and
    where it came from; '' if none.  The grid keeps the one continuation reached: over the grid,
    or (a warm-started section, ``engine/warm.py``) from the section it was started from, whose
    solution then stays on the grid unless it jumped away from all its neighbours' (an
    alternate with ``"source": "warm"``)."""
    idx = tuple(int(i) for i in index)
    alts = [a for a in section.alternates if tuple(int(v) for v in a["index"]) == idx]
    if not alts:
        return ""
    shown = ("continued from the section it was warm-started from" if section.attrs.get("warm_start")
             else "reached by continuation")
    out = [f"<div style='font-size:12px;margin-top:4px'><b>{len(alts)} other equilibri"
           f"{'um' if len(alts) == 1 else 'a'} here</b> (the grid shows the one {shown})</div>"]
    for n, a in enumerate(alts, start=1):
        origin = ("the warm start's: the grid took its neighbours' branch" if a.get("source") == "warm"
                  else "from the multi-start")
        cls = StabilityClass(int(a["stability"]))
        st = CLASS_STYLE.get(cls.key)
        glyph = st.svg(12) if st is not None else ""
        rows = "".join(_fmt_row(k, v) for k, v in zip(section.states, a.get("x", [])))
        rows += "".join(_fmt_row(k, v) for k, v in zip(section.controls, a.get("u", [])))
        ev = np.array([complex(re_, im) for re_, im in a.get("eigenvalues", [])])
        red = " style='color:#d62728'"
        modes = "".join(f"<tr{red if m['unstable'] else ''}><td>{m['eigenvalue'].real:.4g}"
                        + (f" &plusmn; {abs(m['eigenvalue'].imag):.4g}j" if m["kind"] == "oscillatory" else "")
                        + f"</td><td>{m['natural_frequency']:.4g}</td><td>{m['damping_ratio']:.3g}</td></tr>"
                        for m in mode_table(ev)) if ev.size else ""
        out.append(f"<div style='font-size:12px'>{n}. {glyph} {html.escape(cls.label)} <small>({origin})</small></div>"
                   f"<table class='ae'><tr><th>trim</th><th>value</th><th></th></tr>{rows}</table>"
                   + (f"<table class='ae'><tr><th>eigenvalue (1/s)</th><th>&omega;n (rad/s)</th><th>&zeta;</th></tr>"
                      f"{modes}</table>" if modes else ""))
    return "".join(out)


__all__ = ["alternates_html"]
