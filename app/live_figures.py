"""The clicked point's spectrum during a live drag, without plotly in the loop.

Making a plotly figure costs tens of milliseconds (every trace, shape and annotation property
is validated: ``spectrum_figure`` takes about 50 ms here), more than a live step's whole budget.  During a drag the point's spectrum keeps
the figure ``figures.spectrum_figure`` made once (as JSON) and only its data-dependent parts
are refilled here: the eigenvalues, their colours and hover text, the shaded half-plane, the
axis ranges and the title.  ``tests/test_live_app.py`` checks it against ``spectrum_figure``.
"""
from __future__ import annotations

import json

import numpy as np

from . import figures


def spectrum_base(title: str = "Eigenvalues at the point") -> dict:
    """The spectrum figure's JSON (a dict) to refill: made by ``figures.spectrum_figure`` once."""
    return json.loads(figures.spectrum_figure(np.array([-1.0 + 1.0j, -1.0 - 1.0j]), title=title).to_json())


def spectrum_dict(base: dict, eigenvalues, title: str, subtitle: str) -> dict:
    """``base`` with the data of ``figures.spectrum_figure(eigenvalues, title=title, subtitle=subtitle)``."""
    ev, hover, colours, xr, span = figures.spectrum_parts(eigenvalues)
    trace = dict(base["data"][0], x=ev.real.tolist(), y=ev.imag.tolist(), hovertext=hover)
    trace["marker"] = dict(trace["marker"], color=colours)
    lay = dict(base["layout"])
    lay["shapes"] = [dict(lay["shapes"][0], x1=xr, y0=-span, y1=span)] + list(lay["shapes"][1:])
    lay["annotations"] = [dict(lay["annotations"][0], x=xr, y=span)] + list(lay["annotations"][1:])
    lay["title"] = figures._titled(title, subtitle)
    lay["margin"] = dict(lay["margin"], t=40 + 14 * figures._title_lines(subtitle))
    lay["xaxis"] = dict(lay["xaxis"], range=[-xr, xr])
    lay["yaxis"] = dict(lay["yaxis"], range=[-span, span])
    return dict(base, data=[trace] + list(base["data"][1:]), layout=lay)


def show_spectrum(handle, base: dict, eigenvalues, title: str, subtitle: str) -> None:
    """Send the refilled spectrum to a viser plotly handle (what its ``figure`` setter sends)."""
    handle._plotly_json_str = json.dumps(spectrum_dict(base, eigenvalues, title, subtitle))


__all__ = ["spectrum_base", "spectrum_dict", "show_spectrum"]
