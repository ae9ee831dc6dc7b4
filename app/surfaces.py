"""Boundary geometry in the scene: a section's curves as line segments, a stack's level surfaces
as meshes, the attainability surface split by the variable whose limit bounds it.  Pure numpy.

A stack's surfaces come from marching tetrahedra (``engine/contours.py``): tens of thousands
of small triangles for a 40 x 40 x 12 stack.  In software WebGL (no GPU) the cost of a frame
grows with the triangles drawn, and a translucent double-sided mesh is drawn twice, so the scene
draws each surface simplified by vertex clustering (``cluster``): vertices within one cell of a
coarser lattice are merged into their mean and the triangles that collapse are dropped.  The
lattice is at most ``SURFACE_CELLS`` cells along each in-plane axis (the layers are kept), so a
surface has a few thousand triangles whatever the grid.

Each vertex of the attainability surface lies on a grid edge between an attainable and an
unattainable point; the unattainable end's limiting variable (``limit`` in the section: the
control or state whose limit stopped the trim) names the vertex, and a triangle takes its
vertices' majority.  One mesh per limiting group (``style.limit_group``), so the surface is
coloured by what bounds the attainable set there; a vertex whose unattainable end has no
limiting variable (not converged) is 'unknown'.
"""
from __future__ import annotations

import numpy as np

from aeset.engine.section import Section
from aeset.engine.status import Status

from .style import limit_group

SURFACE_CELLS = 14  # the clustering lattice's cells along each in-plane axis
UNKNOWN = "unknown"  # an attainability vertex without a limiting variable


def fractional_index(axis_values: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Where values lie on a grid axis, in (fractional) grid steps."""
    return np.interp(values, axis_values, np.arange(axis_values.size, dtype=float))


# a curve drawn in the scene leaves out vertices within this share of the section's extent of
# the line through its neighbours: under a pixel at 1280 x 800 (the section spans about 560
# pixels); each segment is six triangles in the browser
CURVE_TOLERANCE = 0.0015


def simplify(p: np.ndarray, tol: float) -> np.ndarray:
    """The vertices of the polyline ``p`` (M, 3) kept by Douglas-Peucker: every left-out vertex
    lies within ``tol`` (in the xy plane) of the simplified line; both ends are kept."""
    if len(p) < 3:
        return p
    keep = np.zeros(len(p), dtype=bool)
    keep[[0, -1]] = True
    todo = [(0, len(p) - 1)]
    while todo:
        a, b = todo.pop()
        if b - a < 2:
            continue
        q, d = p[a + 1:b, :2] - p[a, :2], p[b, :2] - p[a, :2]
        n = float(np.hypot(*d))
        dist = np.abs(q[:, 0] * d[1] - q[:, 1] * d[0]) / n if n > 0 else np.hypot(q[:, 0], q[:, 1])
        k = int(np.argmax(dist))
        if dist[k] > tol:
            keep[a + 1 + k] = True
            todo += [(a, a + 1 + k), (a + 1 + k, b)]
    return p[keep]


def curve_segments(section: Section, layout) -> list[tuple[str, np.ndarray]]:
    """A 2-D section's boundary curves as scene line segments: (kind, segments (S, 2, 3) float32),
    one entry per kind present, just over the markers' plane, each curve ``simplify``'d to
    ``CURVE_TOLERANCE`` of the extent."""
    if len(section.shape) != 2 or not section.curves:
        return []
    dx, dy = layout.spacing
    out: dict[str, list] = {}
    for c in section.curves:
        i = fractional_index(section.axes[0].values, c.points[:, 0])
        j = fractional_index(section.axes[1].values, c.points[:, 1])
        p = np.stack([i * dx, j * dy, np.full(i.shape, 0.04)], axis=1)
        if c.closed:
            p = np.r_[p, p[:1]]
        p = simplify(p, CURVE_TOLERANCE * layout.extent)
        if len(p) > 1:
            out.setdefault(c.kind, []).append(np.stack([p[:-1], p[1:]], axis=1))
    return [(k, np.concatenate(v).astype(np.float32)) for k, v in out.items()]


def cluster(frac: np.ndarray, faces: np.ndarray, cells: np.ndarray):
    """Vertex clustering: ``frac`` (V, 3) vertices in grid steps, ``faces`` (F, 3), ``cells`` (3,)
    the lattice cell in grid steps per axis.  Returns (vertices (V', 3), faces (F', 3), origin
    (F',) the index of each kept face in ``faces``): no face with two corners in one cell, no
    face twice."""
    if not len(faces):
        return frac[:0], faces[:0], np.zeros(0, dtype=int)
    key = np.floor(frac / cells + 1e-9).astype(np.int64)
    cell_id, inv = np.unique(key, axis=0, return_inverse=True)
    inv = inv.ravel()
    sums = np.zeros((len(cell_id), 3))
    np.add.at(sums, inv, frac)
    verts = sums / np.bincount(inv, minlength=len(cell_id))[:, None]
    f = inv[faces]
    ok = (f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 0] != f[:, 2])
    f, origin = f[ok], np.flatnonzero(ok)
    _, first = np.unique(np.sort(f, axis=1), axis=0, return_index=True)
    first = np.sort(first)
    return verts, f[first], origin[first]


def _lattice(shape) -> np.ndarray:
    return np.array([max(1.0, (shape[0] - 1) / SURFACE_CELLS), max(1.0, (shape[1] - 1) / SURFACE_CELLS), 1.0])


def vertex_limits(section: Section, frac: np.ndarray) -> list[str]:
    """The limiting group of each attainability-surface vertex (``frac`` (V, 3) in grid steps):
    that of the unattainable end of the grid edge the vertex lies on."""
    names = list(section.states + section.controls)
    lim = section["limit"].astype(int)
    unatt = section["status"] != Status.ATTAINABLE
    shape = np.array(section.shape)
    lo = np.clip(np.floor(frac + 1e-9).astype(int), 0, shape - 1)
    hi = np.clip(np.ceil(frac - 1e-9).astype(int), 0, shape - 1)
    out = []
    for a, b in zip(lo, hi):
        end = tuple(b) if unatt[tuple(b)] else tuple(a)
        k = lim[end] if unatt[end] else -1
        out.append(limit_group(names[k]) if k >= 0 else UNKNOWN)
    return out


def compact(verts: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The vertices ``faces`` use, in their order, and the faces renumbered onto them."""
    used, inv = np.unique(faces.ravel(), return_inverse=True)
    return verts[used], inv.reshape(faces.shape).astype(faces.dtype)


def _face_groups(vgroups: list[str], faces: np.ndarray) -> np.ndarray:
    g = np.asarray(vgroups, dtype=object)[faces]  # (F, 3)
    return np.where(g[:, 1] == g[:, 2], g[:, 1], g[:, 0])  # the majority, else the first corner's


def surface_meshes(section: Section, layout) -> list[tuple[str, str | None, np.ndarray, np.ndarray]]:
    """A stack's level surfaces in scene coordinates, simplified (``cluster``): (kind, group,
    vertices (V, 3) float32, faces (F, 3) uint32).  ``group`` is None for the Hopf and
    real-crossing surfaces; the attainability surface gives one entry per limiting group present
    (LIMIT_COLORS keys or UNKNOWN), each holding only the vertices its faces use (``compact``)."""
    if len(section.shape) != 3:
        return []
    dx, dy = layout.spacing
    scale = np.array([dx, dy, layout.layer_gap])
    out = []
    for s in section.surfaces:
        v = np.asarray(s["vertices"], float)
        f = np.asarray(s["faces"], np.int64)
        if not len(f):
            continue
        frac = np.stack([fractional_index(a.values, v[:, d]) for d, a in enumerate(section.axes)], axis=1)
        cv, cf, origin = cluster(frac, f, _lattice(section.shape))
        if not len(cf):
            continue
        verts = (cv * scale).astype(np.float32)
        if s["kind"] != "attainability":
            out.append((s["kind"], None, verts, cf.astype(np.uint32)))
            continue
        groups = _face_groups(vertex_limits(section, frac), f)[origin]
        for g in dict.fromkeys(groups):
            gv, gf = compact(verts, cf[groups == g])
            out.append((s["kind"], str(g), gv, gf.astype(np.uint32)))
    return out


def surface_groups(section: Section, layout) -> tuple[str, ...]:
    """The limiting groups the shown attainability surface is coloured by."""
    return tuple(g for kind, g, _, _ in surface_meshes(section, layout) if kind == "attainability")


__all__ = ["curve_segments", "simplify", "CURVE_TOLERANCE", "surface_meshes", "surface_groups", "cluster", "vertex_limits", "compact", "fractional_index",
           "SURFACE_CELLS", "UNKNOWN"]
