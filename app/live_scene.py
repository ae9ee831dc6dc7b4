"""A live step in the scene: one layer's markers refilled in place (``View.update_markers``).

The grid does not move during a drag, only the class of each grid point does.  Each class's
marker handle is kept and given the markers of its class now (a merged mesh: its vertices and
faces; an instanced mesh: its instances); a class that appears gets a handle, one that is gone
loses its handle.  The dots (unattainable, alternates, limit boundary) are a few small clouds,
made again.  No viser import: the handles are the view's.
"""
from __future__ import annotations

import numpy as np

from . import scene
from .style import marker_mesh


def merged_geometry(m: scene.MarkerSet, r: float) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (V, 3) float32 and faces (F, 3) uint32 of every marker of ``m`` in one mesh."""
    v, f = marker_mesh(m.glyph)
    n = len(m.positions)
    verts = (m.positions[:, None, :] + r * v[None, :, :]).reshape(-1, 3).astype(np.float32)
    faces = (f[None, :, :] + (np.arange(n, dtype=np.uint32) * len(v))[:, None, None]).reshape(-1, 3)
    return verts, faces.astype(np.uint32)


def refill(handle, m: scene.MarkerSet, r: float) -> None:
    """Give an existing class handle the markers of ``m`` (same glyph and colour: one class)."""
    n = len(m.positions)
    if hasattr(handle, "batched_positions"):  # instanced
        handle.batched_wxyzs = np.tile([1.0, 0, 0, 0], (n, 1)).astype(np.float32)
        handle.batched_scales = np.full(n, r, dtype=np.float32)
        handle.batched_positions = m.positions.astype(np.float32)
        return
    verts, faces = merged_geometry(m, r)
    handle.vertices = verts
    handle.faces = faces


def refill_layer(view, d: dict, section, k: int) -> None:
    """Layer ``k`` of ``view`` (its handles ``d``) showing ``section`` (same grid) in place."""
    lay = view.layout
    r = lay.marker_radius
    old = {h.name: h for h in d["classes"]}
    kept = []
    for m in scene.class_markers(section, lay, k):
        name = f"/aeset/L{k}/{m.key}"
        h = old.pop(name, None)
        if h is None:
            kept.append(view._markers(name, m, r))
        else:
            refill(h, m, r)
            kept.append(h)
    for h in old.values():  # a class no point has any more
        h.remove()
    d["classes"] = kept
    for key in ("unattainable", "alternates", "boundary"):
        if d.get(key) is not None:
            d[key].remove()
            d[key] = None
    view._add_dots(section, k, d)


__all__ = ["refill_layer", "refill", "merged_geometry"]
