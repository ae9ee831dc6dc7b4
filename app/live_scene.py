"""A live step in the scene: one layer's markers refilled in place (``View.update_markers``).

The grid does not move during a drag, only the class of each grid point does.  Each class's
marker handle is kept and given the markers of its class now (a merged mesh: its vertices and
faces; an instanced mesh: its instances); a class that appears gets a handle, one that is gone
loses its handle.  A drag step's merged meshes take their glyphs' coarse meshes (``style.DETAILS``:
a disc a hexagon, a ring a hexagonal ring, the others as they are), the exact step at the end
the layout's own: in software WebGL a frame costs about its triangles, and a 40 x 40 section's
stable class is its largest (10 triangles a disc, 4 a hexagon).  The dots (unattainable, alternates, limit boundary) are a few small clouds,
made again.  No viser import: the handles are the view's.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from . import canvas, scene
from .style import marker_mesh


def merged_geometry(m: scene.MarkerSet, r: float) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (V, 3) float32 and faces (F, 3) uint32 of every marker of ``m`` in one mesh."""
    v, f = marker_mesh(m.glyph, m.detail)
    n = len(m.positions)
    verts = (m.positions[:, None, :] + r * v[None, :, :]).reshape(-1, 3).astype(np.float32)
    faces = (f[None, :, :] + (np.arange(n, dtype=np.uint32) * len(v))[:, None, None]).reshape(-1, 3)
    return verts, faces.astype(np.uint32)


def refill(handle, m: scene.MarkerSet, r: float, before: np.ndarray | None = None) -> None:
    """Give an existing class handle the markers of ``m`` (same glyph and colour: one class);
    ``before``: the positions it holds, if known: nothing is sent when they are the same, only
    the vertices when their number is (a merged mesh's faces depend on the number alone)."""
    n = len(m.positions)
    if before is not None and before.shape == m.positions.shape and np.array_equal(before, m.positions):
        return
    if hasattr(handle, "point_shape"):  # sprites (a dense grid's discs, diamonds, squares)
        handle.points = m.positions.astype(np.float32)
        return
    if hasattr(handle, "batched_positions"):  # instanced
        handle.batched_wxyzs = np.tile([1.0, 0, 0, 0], (n, 1)).astype(np.float32)
        handle.batched_scales = np.full(n, r, dtype=np.float32)
        handle.batched_positions = m.positions.astype(np.float32)
        return
    verts, faces = merged_geometry(m, r)
    handle.vertices = verts
    if before is None or len(before) != n:
        handle.faces = faces


def update_in_place(view, section, title: str | None) -> bool:
    """``View.update_markers``: every marker stays where it is and takes its new class (shape and
    colour); the unattainable, alternate and limit-boundary dots and the curves follow; the
    frame, ticks, labels, camera and pick ring stay.  The title becomes ``title`` or is hidden
    while it is None (a drag: redrawing text each step costs more than the markers)."""
    if view.section is None or view.layout is None or tuple(section.shape) != tuple(view.section.shape):
        return False
    view.section = section
    for hs in view.level_handles.values():  # level colourings are rebuilt on use
        for _, h in hs:
            h.remove()
    view.level_handles = {}
    with view.client.atomic():
        view.dragging = title is None
        canvas.live_frames(view.client, view.dragging)  # the page draws a drag's steps one frame each
        for k, d in enumerate(view.layers):
            refill_layer(view, d, section, k)
            d["faint_key"] = None  # a stack's faint dots are refilled by apply_options
        for h in view.boundaries:
            h.remove()
        view.boundaries = []
        view._add_boundaries(section, view.layout, view.options)
        if view.title is not None:
            if title is not None:
                view.title.text = title
            view.title.visible = title is not None
    view.apply_options(view.options, motion_images=title is not None)
    return True


def redraw_curves(view, section) -> None:
    """The boundary curves of ``section`` (the one shown, its curves located after it was drawn)."""
    with view.client.atomic():
        for h in view.boundaries:
            h.remove()
        view.boundaries = []
        view._add_boundaries(section, view.layout, view.options)


def refill_layer(view, d: dict, section, k: int) -> None:
    """Layer ``k`` of ``view`` (its handles ``d``) showing ``section`` (same grid) in place."""
    lay = view.layout
    r = lay.marker_radius
    old = {h.name: h for h in d["classes"]}
    # class handle name -> the positions and glyph detail it holds (after a step)
    known = d.setdefault("positions", {})
    low = view.dragging and view.marker_mode == "merged"  # a drag step: merged meshes at the coarse detail
    kept = []
    for m in scene.class_markers(section, lay, k):
        name = f"/aeset/L{k}/{m.key}"
        h = old.pop(name, None)
        if h is None:
            kept.append(view._markers(name, m, r))
        else:
            if low and not hasattr(h, "point_shape"):
                m = replace(m, detail="coarse")
            held = known.get(name)
            refill(h, m, r, held[0] if held is not None and held[1] == m.detail else None)
            kept.append(h)
        known[name] = (m.positions, m.detail)
    for h in old.values():  # a class no point has any more
        h.remove()
        known.pop(h.name, None)
    d["classes"] = kept
    fresh = {"classes": [], "unattainable": None, "alternates": None, "boundary": None}
    old_dots = {key: d.get(key) for key in ("unattainable", "alternates", "boundary")}
    for key in old_dots:
        d[key] = None
    new_dots = _dots(section, lay, k)
    for key, h in old_dots.items():
        pts, cols = new_dots[key]
        if h is not None and len(pts):  # the same cloud, its points moved in place
            h.colors = cols
            h.points = pts
            d[key] = h
        elif h is not None:
            h.remove()
    if any(d[key] is None and len(new_dots[key][0]) for key in old_dots):
        view._add_dots(section, k, fresh)  # clouds that were empty before
        for key in old_dots:
            if d[key] is None:
                d[key] = fresh[key]
            elif fresh[key] is not None:
                fresh[key].remove()
    keep_programs(view)


def _dots(section, lay, k) -> dict:
    """The positions (float32) and colours of layer ``k``'s dots, as ``View._add_dots`` draws them."""
    from .style import LINE_COLOR, UNATTAINABLE

    unatt = scene.unattainable_points(section, lay, k).astype(np.float32)
    alt = scene.alternate_points(section, lay, k)
    bnd, cols, _ = scene.boundary_points(section, lay, k)
    bnd = bnd.copy()
    bnd[:, 2] -= 0.02
    return {"unattainable": (unatt, np.asarray(UNATTAINABLE.color, np.uint8)),
            "alternates": ((alt + [0.0, 0.0, -0.01]).astype(np.float32), np.asarray(LINE_COLOR, np.uint8)),
            "boundary": (bnd.astype(np.float32), cols)}


def keep_programs(view) -> None:
    """A degenerate, never-changed mesh with the class meshes' material: while it exists the
    browser keeps their shader program, so a refilled mesh does not make it compile it again
    (in software WebGL a compile costs more than the rest of a step)."""
    if getattr(view, "_keeper", None) is not None:
        return
    view._keeper = view.client.scene.add_mesh_simple(
        "/aeset/keep_program", np.zeros((3, 3), np.float32), np.array([[0, 1, 2]], np.uint32), color=(0, 0, 0),
        material=canvas.MATERIAL, side="double", flat_shading=True, cast_shadow=False, receive_shadow=False)


__all__ = ["update_in_place", "redraw_curves", "refill_layer", "refill", "merged_geometry", "keep_programs"]
