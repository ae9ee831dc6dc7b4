"""Files the panel sends: sections and lines as HDF5, a line as CSV, figures as HTML or PNG.

Pure functions from engine results (and plotly figures) to bytes; the session names the
files after the identity they were made for and sends them.
"""
from __future__ import annotations

import csv
import io
import logging
import tempfile
from pathlib import Path

import numpy as np

from aeset.engine.errors import SpecError
from aeset.engine.section import Section
from aeset.engine.stability import StabilityClass
from aeset.engine.status import Status
from aeset.engine.units import display_value

log = logging.getLogger("aeset.app")


def h5_bytes(sec: Section) -> bytes:
    """The section (or line) as the HDF5 file ``Section.save`` writes."""
    with tempfile.TemporaryDirectory() as d:
        return sec.save(Path(d) / "section.h5").read_bytes()


def _unit(name: str, si_unit: str | None = None) -> str:
    u = display_value(name, 1.0, si_unit)[1].strip()
    return f"{name}_{u.replace('/', 'p')}" if u else name


def line_csv(line: Section) -> bytes:
    """One row per line point: the parameter, status, class, state and controls (display
    units, the unit in each column name: alpha_deg, omega_v_degps), then each eigenvalue's
    real and imaginary parts (1/s).  Unattainable points have empty state and control cells."""
    if len(line.shape) != 1:
        raise SpecError("CSV export is for a line (one axis)")
    ax = line.axes[0]
    ev = np.asarray(line["eigenvalues"])
    n_ev = ev.shape[1] if ev.ndim == 2 else 0
    head = ([_unit(ax.name), "status", "stability"] + [_unit(s) for s in line.states]
            + [_unit(c, line.unit_of(c)) for c in line.controls]
            + [f"eig{k}_{part}" for k in range(n_ev) for part in ("re", "im")])
    out = io.StringIO()
    w = csv.writer(out)
    w.writerow(head)
    for i, v in enumerate(ax.values):
        st = Status(int(line["status"][i]))
        cl = StabilityClass(int(line["stability"][i]))
        row = [f"{display_value(ax.name, float(v))[0]:.10g}", st.key,
               "" if cl is StabilityClass.NOT_CLASSIFIED else cl.key]
        for names, arr in ((line.states, line["x"][i]), (line.controls, line["u"][i])):
            row += ["" if not np.isfinite(x) else f"{display_value(n, float(x), line.unit_of(n))[0]:.10g}"
                    for n, x in zip(names, arr)]
        for k in range(n_ev):
            lam = ev[i, k]
            row += ["", ""] if not np.isfinite(lam) else [f"{lam.real:.10g}", f"{lam.imag:.10g}"]
        w.writerow(row)
    return out.getvalue().encode()


def curves_csv(sec: Section) -> bytes:
    """One row per boundary-curve vertex of a 2-D section: curve number, kind, level, label, the
    two coordinates (display units, unit in the column name), on a table breakpoint (0/1), the
    vertex's error (grid steps) and, on the attainability boundary, the variable at its limit."""
    if len(sec.shape) != 2:
        raise SpecError("curves are located on 2-D sections; a stack has surfaces (in its HDF5 file)")
    if not sec.curves:
        raise SpecError("this section has no boundary curves")
    a0, a1 = (a.name for a in sec.axes)
    out = io.StringIO()
    w = csv.writer(out)
    w.writerow(["curve", "kind", "level", "label", _unit(a0), _unit(a1), "kink", "error_steps", "variable"])
    for n, c in enumerate(sec.curves):
        for p, k, e, v in zip(c.points, c.kink, c.error, c.variable):
            w.writerow([n, c.kind, c.level, c.label, f"{display_value(a0, float(p[0]))[0]:.10g}",
                        f"{display_value(a1, float(p[1]))[0]:.10g}", int(k), f"{e:.3g}", v])
    return out.getvalue().encode()


def figure_bytes(fig, fmt: str, *, width: int = 900, height: int = 700) -> bytes:
    if fmt == "html":
        return fig.to_html(include_plotlyjs=True, full_html=True).encode()
    if fmt == "png":
        try:
            return fig.to_image(format="png", width=width, height=height, scale=1)
        except Exception as e:  # noqa: BLE001 - kaleido needs a local chromium
            log.warning("PNG export failed: %s", e)
            raise SpecError(f"PNG export failed ({type(e).__name__}); it needs chromium (apt-get install chromium); "
                            "HTML export works without it") from None
    raise SpecError(f"unknown figure format {fmt!r}; use png or html")


__all__ = ["h5_bytes", "line_csv", "figure_bytes"]
