"""Boundaries of computed sections: located curves on 2-D sections, level surfaces in stacks, their
storage in the section file and their one-line descriptions (``aeset info``).

Curves: see ``boundaries``.  Surfaces (stacks): marching tetrahedra (``contours.isosurface``) on
grid fields, interpolated linearly between grid points (not refined):
- ``hopf``: the largest real part among the complex eigenvalues (zero where a pair crosses);
- ``real_crossing``: the largest real eigenvalue;
- ``attainability``: the attainability margin (positive inside X x U; at a saturated point the
  value the limiting variable needed gives it; where no trim converged it is taken as
  ``UNKNOWN_MARGIN``, just outside, so that the surface closes around the attainable set).
"""
from __future__ import annotations

import json
import time

import numpy as np

from .boundaries import KINDS, MAX_STEPS, TOL, Curve, Sampled, Trimmer, hopf_function, locate, margins, real_function
from .trim import ATTAINABLE

UNKNOWN_MARGIN = -0.01
# the refinement steps of the pass ``compute`` makes, within its benchmark budget (bench/section.py):
# a smooth crossing reaches TOL in two or three; a kink, which bisects, stays at 1/8 of a grid step
QUICK_STEPS = 3
SURFACE_KINDS = ("hopf", "real_crossing", "attainability")


def grid_margin(sec, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """The attainability margin at every grid point (section shape), NaN where no trim converged
    to a value of the limiting variable (not converged, singular)."""
    z = np.concatenate([sec["x"], sec["u"]], axis=-1)
    m = np.min(margins(z, lower, upper), axis=-1)
    lim = sec["limit"].astype(int)
    rng = upper - lower
    j = np.clip(lim, 0, None)
    v = sec["limit_value"]
    outside = np.where(sec["limit_side"] > 0, (v - upper[j]) / rng[j], (lower[j] - v) / rng[j])
    unatt = sec["status"] != ATTAINABLE
    return np.where(unatt, np.where((lim >= 0) & np.isfinite(outside), -np.abs(outside), np.nan), m)


def trimmer_for(sec, grid=None, aircraft=None) -> Trimmer:
    """A Trimmer at the section's flight condition and fixed parameters (from its stored spec)."""
    from .compute import SectionSpec, Grid, resolve_aircraft

    if grid is None:
        spec = SectionSpec.from_dict(sec.attrs["spec"])
        grid = Grid(spec, aircraft if aircraft is not None else resolve_aircraft(spec))
    cols = [grid.names.index(a.name) if a.name in grid.names else None for a in grid.spec.axes]
    single = len(grid.problems) == 1
    return Trimmer(grid.problems[0], grid.y[0], cols if single else [None] * len(cols), grid.spec.options)


def section_curves(sec, *, grid=None, aircraft=None, kinds=KINDS, tol: float = TOL,
                   max_steps: int = MAX_STEPS) -> list[Curve]:
    """Located curves of a 2-D section (``sec.shape`` of length 2): brackets refined until
    narrower than ``tol`` of the grid step or after ``max_steps`` (``QUICK_STEPS``: the cheap pass
    that ``compute`` makes; each vertex keeps its error)."""
    if len(sec.shape) != 2:
        raise ValueError("curves are located on 2-D sections")
    tr = trimmer_for(sec, grid, aircraft)
    P = int(np.prod(sec.shape))
    z = np.concatenate([sec["x"], sec["u"]], axis=-1).reshape(P, -1)
    sampled = Sampled((sec.axes[0].values, sec.axes[1].values), sec["status"].ravel(), z,
                      sec["eigenvalues"].reshape(P, -1),
                      grid_margin(sec, tr.problem.lower, tr.problem.upper).ravel())
    return locate(sampled, tr, kinds=kinds, tol=tol, max_steps=max_steps)


def stack_fields(sec, lower, upper) -> dict[str, np.ndarray]:
    ev = sec["eigenvalues"]
    att = sec["status"] == ATTAINABLE
    marg = grid_margin(sec, lower, upper)
    return {"hopf": np.where(att, hopf_function(ev, 1), np.nan),
            "real_crossing": np.where(att, real_function(ev, 1), np.nan),
            "attainability": np.where(np.isfinite(marg), marg, UNKNOWN_MARGIN)}


def stack_surfaces(sec) -> list[dict]:
    """Level surfaces of a stack: dicts with kind, label, vertices (V, 3) SI in axis order, faces (F, 3)."""
    from .contours import isosurface

    lower, upper = np.array(sec.attrs["region_lower"]), np.array(sec.attrs["region_upper"])
    labels = {"hopf": "Hopf surface", "real_crossing": "real-crossing surface",
              "attainability": "attainability boundary"}
    out = []
    for kind, field in stack_fields(sec, lower, upper).items():
        v, f = isosurface(field, tuple(a.values for a in sec.axes))
        if len(f):
            out.append({"kind": kind, "label": labels[kind], "vertices": v, "faces": f})
    return out


def describe(sec) -> list[str]:
    """One line per curve and surface, for ``aeset info``."""
    from .units import display_value

    lines = []
    names = sec.axis_names
    for c in sec.curves:
        p = c.points
        span = []
        for d, name in enumerate(names[:2]):
            lo, unit = display_value(name, float(np.min(p[:, d])))
            hi, _ = display_value(name, float(np.max(p[:, d])))
            span.append(f"{name} {lo:.4g}..{hi:.4g}{unit}")
        extra = f", {int(c.kink.sum())} on a table kink" if c.kink.any() else ""
        extra += f", {int((~c.refined).sum())} not refined" if (~c.refined).any() else ""
        lines.append(f"curve: {c.label}: {len(p)} points{' (closed)' if c.closed else ''}, {', '.join(span)}{extra}")
    for s in sec.surfaces:
        lines.append(f"surface: {s['label']}: {len(s['faces'])} triangles")
    br = sec.branch
    if br is not None:
        lo, unit = display_value(br.parameter, float(br.value.min()))
        hi, _ = display_value(br.parameter, float(br.value.max()))
        lines.append(f"branch (continuation): {br.value.size} points, {br.parameter} {lo:.4g}..{hi:.4g}{unit}")
        lines += [f"branch event: {e['label']}" for e in br.events]
    return lines


def boundary_summary(sec) -> dict:
    """Curves, surfaces and branch of a section for ``aeset info --json`` (SI, radians)."""
    out = {"curves": [{"kind": c.kind, "level": c.level, "label": c.label, "closed": c.closed,
                       "points": c.points.tolist(), "kink": c.kink.astype(int).tolist(),
                       "error_steps": c.error.tolist(), "variable": c.variable} for c in sec.curves],
           "surfaces": [{"kind": s["kind"], "label": s["label"], "triangles": int(len(s["faces"]))}
                        for s in sec.surfaces]}
    if sec.branch is not None:
        out["branch"] = {"parameter": sec.branch.parameter, "points": int(sec.branch.value.size),
                         "events": sec.branch.events}
    return out


# -- storage ------------------------------------------------------------------------------------

def h5py_str():
    import h5py

    return h5py.string_dtype()


def write(f, sec) -> None:
    """Curves under /curves/<nnn>, surfaces under /surfaces/<kind>, a line's branch under /branch of
    an open h5py file (groups: a netCDF reader of the root, xarray's, does not see them)."""
    from .continuation import write as write_branch

    if sec.curves:
        g = f.create_group("curves")
        g.attrs["description"] = ("located boundary curves: points (N, 2) in the axes' order and units; "
                                  "kink 1 where the crossing lies on a table breakpoint; error: half the "
                                  "final bracket along the vertex's grid edge, in grid steps (tol: the "
                                  "bracket width aimed at)")
        g.attrs["tol"] = sec.attrs.get("curve_tol", TOL)
        for i, c in enumerate(sec.curves):
            h = g.create_group(f"{i:03d}")
            h.attrs.update({"kind": c.kind, "level": c.level, "label": c.label, "closed": int(c.closed)})
            # named dimensions (vertex, coordinate), so that a netCDF reader opens the group as it is
            vx = h.create_dataset("vertex", data=np.arange(len(c.points)))
            vx.make_scale("vertex")
            co = h.create_dataset("coordinate", data=np.array(list(sec.axis_names[:2]), dtype=h5py_str()))
            co.make_scale("coordinate")
            ds = h.create_dataset("points", data=c.points)
            ds.attrs["axes"] = json.dumps(list(sec.axis_names))
            ds.attrs["units"] = json.dumps([a.units for a in sec.axes])
            ds.dims[0].attach_scale(vx)
            ds.dims[1].attach_scale(co)
            for name, arr in (("kink", c.kink.astype(np.int8)), ("error", c.error)):
                h.create_dataset(name, data=arr).dims[0].attach_scale(vx)
            h.attrs["variable"] = json.dumps(list(c.variable))
    if sec.surfaces:
        g = f.create_group("surfaces")
        g.attrs["description"] = "level surfaces of a stack: vertices (V, 3) in the axes' order and units, faces (F, 3)"
        for s in sec.surfaces:
            h = g.create_group(s["kind"])
            h.attrs["label"] = s["label"]
            h.create_dataset("vertices", data=np.asarray(s["vertices"], float), compression="gzip")
            h.create_dataset("faces", data=np.asarray(s["faces"], np.int32), compression="gzip")
    write_branch(f, sec.branch)


def read(f, sec) -> None:
    """Fill sec.curves, sec.surfaces, sec.branch from an open h5py file (empty where absent)."""
    from .continuation import read as read_branch

    curves, surfaces = [], []
    if "curves" in f:
        for key in sorted(f["curves"]):
            h = f["curves"][key]
            curves.append(Curve(str(h.attrs["kind"]), int(h.attrs["level"]), h["points"][()],
                                h["kink"][()].astype(bool), h["error"][()],
                                json.loads(h.attrs["variable"]), bool(h.attrs["closed"]),
                                float(f["curves"].attrs["tol"])))
    if "surfaces" in f:
        for key in f["surfaces"]:
            h = f["surfaces"][key]
            surfaces.append({"kind": key, "label": str(h.attrs["label"]), "vertices": h["vertices"][()],
                             "faces": h["faces"][()]})
    sec.curves, sec.surfaces, sec.branch = curves, surfaces, read_branch(f)


def add_boundaries(sec, grid, boundaries: bool | str = True, *, aircraft=None):
    """``sec`` (computed from ``grid``, a ``compute.Grid``, or from that spec) with its located
    boundary curves (a section: True the quick pass, "full" every vertex refined) or level
    surfaces (a stack): what ``compute(..., boundaries=...)`` adds; the live explorer adds them
    after showing the set.  ``aircraft``: the spec's, resolved already."""
    from .compute import Grid, SectionSpec, resolve_aircraft  # late: compute imports this module late

    if isinstance(grid, SectionSpec):
        grid = Grid(grid, aircraft if aircraft is not None else resolve_aircraft(grid))
    t1 = time.perf_counter()
    if len(grid.shape) == 2:
        sec.curves = section_curves(sec, grid=grid, max_steps=MAX_STEPS if boundaries == "full" else QUICK_STEPS)
        sec.attrs["curve_tol"] = TOL
    else:
        sec.surfaces = stack_surfaces(sec)
    sec.attrs["boundaries_seconds"] = round(time.perf_counter() - t1, 4)
    return sec


