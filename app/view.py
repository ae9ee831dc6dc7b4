"""The scene of one tab: every scene handle of the shown section, its point and its line.

``show(section)`` builds the section's nodes once (per layer: one mesh per stability class, the
unattainable dots, the limit boundary; the frame, ticks, axis titles and a title).
Checkboxes only toggle ``visible`` or ``opacity`` of those handles (``apply_options``);
nothing is rebuilt.  ``show_point`` and ``show_line`` replace only their own marks, and
``show(None)`` removes everything.  The caller holds the tab's lock, so the worker thread
and viser's callback threads never replace handles at once.

Drawing cost.  Orbiting in software WebGL (no GPU) costs about the triangles drawn plus the
pixels shaded, and a translucent mesh costs twice an opaque one, so (``bench/app_orbit.py``): markers
are opaque, with fewer triangles on a dense grid (``scene.Layout.detail``: there discs, diamonds and
squares are point sprites, ``style.SPRITES``); a stack's layers other
than the highlighted one are one point cloud each (a dot per point, narrower than a glyph, its
class colour washed towards white by the Faint slider) instead of glyph meshes; lines
have a thickness in screen pixels (world-unit lines get a second, antialiasing pass); the
surfaces are simplified (``surfaces.cluster``); ``refill_faint`` refills a layer's dots; the meshes
use ``canvas.MATERIAL`` and the canvas skips viser's unused background pass (``canvas.configure``).

Camera: the section is framed in the part of the canvas that the panel leaves free (the
panel floats over the right ``PANEL_PX`` pixels), from the canvas size the browser reports
(``canvas.camera_for``).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aeset.engine.section import Section

from . import canvas, live_scene, motion, scene
from .canvas import CAMERA_VIEWS, PANEL_PX, camera_for
from .style import (CURVE_STYLE, DOTS, FRAME_COLOR, LIMIT_COLORS, LINE_COLOR, UNATTAINABLE, marker_mesh,
                    marker_sprite, scene_color, scene_mesh_color, washed)

FAINT = 0.25  # how much of its class colour a dot of a stack's other layers keeps (the rest white)
FAINT_DOT = DOTS["faint"][1]  # point sizes in marker radii (style.DOTS)
ALTERNATE_MARK = DOTS["alternates"][1]
SURFACE_OPACITY = 0.35  # the boundary surfaces of a stack: translucent, the markers show through


@dataclass
class ViewOptions:
    unattainable: bool = True
    boundary: bool = False
    layer: int = 0
    only_layer: bool = False
    layers_visible: tuple = ()
    curves: bool = True  # boundary curves (sections) and surfaces (stacks)
    colouring: str = "class"  # or a section variable of handling-qualities levels (panel.COLOURINGS)

    faint: float = FAINT  # colour strength of a stack's layers other than the highlighted one

    def colouring_in(self, section) -> str:
        """The colouring drawn for ``section``: 'class' unless the level variable is in its data."""
        return self.colouring if self.colouring != "class" and self.colouring in section.data else "class"

    def shows_layer(self, k: int) -> bool:
        """Layer ``k`` is shown: its checkbox on (layers without one are) and not hidden by Only layer."""
        return (self.layers_visible[k] if k < len(self.layers_visible) else True) and \
            not (self.only_layer and k != self.layer)


def faint_dots(section, lay, k: int, options: ViewOptions) -> tuple[np.ndarray, np.ndarray]:
    """Layer ``k``'s faint dots (a stack's layers other than the highlighted one): positions
    (N, 3) and their colours (N, 3) uint8, washed towards white by the Faint strength."""
    pos, cols = scene.layer_points(section, lay, k, options.colouring_in(section))
    return pos, washed(cols, options.faint)


class View:
    def __init__(self, client):
        self.client = client
        canvas.configure(client)  # lights; the unused background pass hidden
        self.section: Section | None = None
        self.layout: scene.Layout | None = None
        self.layers: list[dict] = []  # per layer: {"classes": [...], "unattainable": h, "boundary": h}
        self.static: list = []  # frame, ticks, titles
        self.boundaries: list = []  # curve segments (sections) and translucent surfaces (stacks)
        self.surface_groups: tuple[str, ...] = ()  # the limiting groups of the attainability surface
        self.pick = None
        self.line_handles: list = []
        self.options = ViewOptions()
        self._framed: tuple | None = None
        self.level_handles: dict[str, list] = {}  # colouring -> its marker meshes (built on first use)
        self.marker_mode = "merged"  # or "batched" (instanced): see _markers
        self.title = None
        self.motion: list = []  # per shown layer: its marks as one image, drawn while the camera moves
        self.motion_gen = 0  # counts the view's changes: an image painted for an older one is not sent
        self.motion_thread = None
        self.motion_key = None  # what the images show (motion.image_key)
        self.dragging = False  # the page was told a live drag is on (live_scene.update_in_place)

    # -- the section ---------------------------------------------------------------------
    def _clear(self) -> None:
        for d in self.layers:
            for h in d["classes"] + [d["unattainable"], d["boundary"], d.get("alternates"), d.get("faint")]:
                if h is not None:
                    h.remove()
        for h in self.static + self.boundaries:
            h.remove()
        self.layers, self.static, self.boundaries = [], [], []
        for hs in self.level_handles.values():
            for _, h in hs:
                h.remove()
        self.level_handles = {}
        motion.clear(self)
        self.clear_point()
        self.clear_line()

    def show(self, section: Section | None, options: ViewOptions, title: str = "") -> None:
        """Build the nodes of ``section`` (None: an empty scene) with ``options``."""
        self._clear()
        if self.dragging:  # another selection in the middle of a drag: its frames drawn as any
            self.dragging = False
            canvas.live_frames(self.client, False, settle=False)
        self.section = section
        self.options = options
        if section is None:
            self.layout = None
            return
        lay = self.layout = scene.layout_for(section)
        sc = self.client.scene
        r = lay.marker_radius
        with self.client.atomic():
            for k in range(lay.layers):
                d = {"classes": [], "unattainable": None, "boundary": None, "alternates": None, "faint": None}
                for m in scene.class_markers(section, lay, k):
                    d["classes"].append(self._markers(f"/aeset/L{k}/{m.key}", m, r))
                self._add_dots(section, k, d)
                self.layers.append(d)
            self._add_boundaries(section, lay, options)
            labels, segs = scene.axis_ticks(section, lay)
            self.static.append(sc.add_line_segments("/aeset/frame", segs, FRAME_COLOR, thickness=1.0,
                                                    thickness_units="screen"))
            for n_, (text, pos, anchor) in enumerate(labels):
                self.static.append(sc.add_label(f"/aeset/label{n_}", text, position=tuple(pos), anchor=anchor,
                                                font_screen_scale=0.9))
            self.title = None
            if title:
                self.title = sc.add_label("/aeset/title", title, position=scene.title_position(lay),
                                          anchor="bottom-center", font_screen_scale=1.05)
                self.static.append(self.title)
        self.apply_options(options)
        self.frame()

    def _add_dots(self, section: Section, k: int, d: dict) -> None:
        """Layer ``k``'s unattainable, alternate and limit-boundary dots as new handles in ``d``."""
        sc, lay = self.client.scene, self.layout
        r = lay.marker_radius
        pts = scene.unattainable_points(section, lay, k)
        if len(pts):
            d["unattainable"] = sc.add_point_cloud(
                f"/aeset/L{k}/unattainable", pts.astype(np.float32), UNATTAINABLE.color,
                point_size=DOTS["unattainable"][1] * r, point_shape=DOTS["unattainable"][0], point_shading="flat",
                visible=False)
        alt = scene.alternate_points(section, lay, k)
        if len(alt):  # another equilibrium found here: a black square just around the marker
            d["alternates"] = sc.add_point_cloud(
                f"/aeset/L{k}/alternates", (alt + [0.0, 0.0, -0.01]).astype(np.float32), LINE_COLOR,
                point_size=ALTERNATE_MARK * r, point_shape=DOTS["alternates"][0], point_shading="flat")
        pts, cols, _ = scene.boundary_points(section, lay, k)
        if len(pts):
            pts = pts.copy()
            pts[:, 2] -= 0.02
            d["boundary"] = sc.add_point_cloud(
                f"/aeset/L{k}/boundary", pts.astype(np.float32), cols, point_size=DOTS["boundary"][1] * r,
                point_shape=DOTS["boundary"][0], point_shading="flat", visible=False)

    def _add_boundaries(self, section: Section, lay, options: ViewOptions) -> None:
        """The section's boundary curves (or a stack's surfaces) as new handles."""
        sc = self.client.scene
        for kind, segs in scene.curve_segments(section, lay):
            color, width, _ = CURVE_STYLE[kind]
            self.boundaries.append(sc.add_line_segments(f"/aeset/curves/{kind}", segs, color, thickness=width,
                                                        thickness_units="screen", visible=options.curves))
        self.surface_groups = ()
        for kind, group, v, f in scene.surface_meshes(section, lay):
            if group is not None:
                self.surface_groups += (group,)
            color = CURVE_STYLE[kind][0] if group is None else LIMIT_COLORS.get(group, UNATTAINABLE.color)
            self.boundaries.append(sc.add_mesh_simple(
                f"/aeset/surfaces/{kind}" + (f"/{group}" if group else ""), v, f, color=scene_mesh_color(color),
                opacity=SURFACE_OPACITY, side="double", material=canvas.MATERIAL, flat_shading=False, cast_shadow=False,
                receive_shadow=False, visible=options.curves))

    def update_markers(self, section: Section, title: str | None = None) -> bool:
        """A live step: ``section`` (same grid) shown in place, its markers where they were and of
        their new classes; the title set to ``title``, hidden while None; False if the grid differs
        (``live_scene.update_in_place``).  During a drag (``title`` None) the motion images are
        removed, not made again: the step's last frame (with its title) makes them."""
        return live_scene.update_in_place(self, section, title)

    def _levels(self, variable: str) -> list:
        """The markers coloured by a level variable (one disc mesh per level and layer), built once."""
        if variable not in self.level_handles:
            sec, lay, sc = self.section, self.layout, self.client.scene
            v, f = marker_mesh("disc", lay.detail)
            hs = []
            with self.client.atomic():
                for k in range(lay.layers):
                    for m in scene.level_markers(sec, lay, variable, k):
                        n = len(m.positions)
                        h = sc.add_batched_meshes_simple(
                            f"/aeset/L{k}/{variable}/{m.key}", v, f, np.tile([1.0, 0, 0, 0], (n, 1)), m.positions,
                            batched_scales=np.full(n, lay.marker_radius), batched_colors=scene_color(m.color), lod="off",
                            side="double", cast_shadow=False, receive_shadow=False, flat_shading=True, visible=False,
                            material=canvas.MATERIAL)
                        hs.append((k, h))
            self.level_handles[variable] = hs
        return self.level_handles[variable]
    def _markers(self, name: str, m, r: float):
        """One class's markers on one layer.  On a dense grid a disc, diamond or square class is
        one point cloud of sprites.  Otherwise 'merged' (the default): one plain mesh holding
        every marker's triangles, placed here; 'batched': one instanced mesh.  In software
        WebGL the plain mesh orbits faster (bench/app_orbit.py): no per-instance work per frame."""
        sc = self.client.scene
        sprite = marker_sprite(m.glyph, m.detail)
        if sprite is not None:  # a dense grid: one point sprite a marker (style.SPRITES)
            shape, size = sprite
            return sc.add_point_cloud(name, m.positions.astype(np.float32), m.color, point_size=size * r,
                                      point_shape=shape, point_shading="flat", precision="float32")
        v, f = marker_mesh(m.glyph, m.detail)
        n = len(m.positions)
        if self.marker_mode == "batched":
            return sc.add_batched_meshes_simple(
                name, v, f, np.tile([1.0, 0, 0, 0], (n, 1)), m.positions, batched_scales=np.full(n, r),
                batched_colors=scene_color(m.color), lod="off", side="double", cast_shadow=False,
                receive_shadow=False, flat_shading=True, material=canvas.MATERIAL)
        verts, faces = live_scene.merged_geometry(m, r)
        return sc.add_mesh_simple(name, verts, faces, color=scene_mesh_color(m.color), material=canvas.MATERIAL,
                                  side="double", flat_shading=True, cast_shadow=False, receive_shadow=False)

    def apply_options(self, options: ViewOptions, *, motion_images: bool = True) -> None:
        """Checkbox and layer choices: visibility and opacity of the existing handles."""
        self.options = options
        n = len(self.layers)
        by_class = options.colouring == "class" or self.section is None
        if not by_class:
            self._levels(options.colouring)
        for var, hs in self.level_handles.items():
            for k, h in hs:
                shown = options.shows_layer(k)
                h.visible = shown and var == options.colouring and not (n > 1 and k != options.layer)
        for k, d in enumerate(self.layers):
            shown = options.shows_layer(k)
            faint = n > 1 and k != options.layer
            for h in d["classes"]:
                h.visible = shown and by_class and not faint
            if shown and faint:
                self.refill_faint(k)
            if d.get("faint") is not None:
                d["faint"].visible = shown and faint
            if d["unattainable"] is not None:
                d["unattainable"].visible = shown and options.unattainable and not faint
            if d["boundary"] is not None:
                d["boundary"].visible = shown and options.boundary and not faint
            if d.get("alternates") is not None:
                d["alternates"].visible = shown and not faint
        for h in self.line_handles:
            h.visible = self._line_layer_shown()
        for h in self.boundaries:
            h.visible = options.curves
        if motion_images:
            motion.refresh(self)
        else:  # a live drag's step: its last step (with a title) makes the images again
            motion.clear(self)

    def refill_faint(self, k: int, force: bool = False) -> None:
        """Layer ``k``'s faint dots for the shown section, colouring and Faint strength (sent only
        when one of them changed, or ``force``: a live step gave the layer new classes)."""
        d, o = self.layers[k], self.options
        key = (o.colouring_in(self.section), float(o.faint))
        if d.get("faint_key") == key and not force:
            return
        pos, cols = faint_dots(self.section, self.layout, k, o)
        pos = (pos - [0.0, 0.0, 0.005]).astype(np.float32)  # under the pick ring and a line
        h = d.get("faint")
        with self.client.atomic():
            if h is not None and len(h.points) == len(pos) and len(pos):  # in place
                h.colors = cols
                h.points = pos
            else:
                if h is not None:
                    h.remove()
                d["faint"] = None
                if len(pos):
                    d["faint"] = self.client.scene.add_point_cloud(
                        f"/aeset/L{k}/faint", pos, cols, point_size=FAINT_DOT * self.layout.marker_radius,
                        point_shape=DOTS["faint"][0], point_shading="flat")
        d["faint_key"] = key

    # -- camera --------------------------------------------------------------------------
    def aim(self, kind: str) -> bool:
        """A view button: 'reset', 'top' or 'side' (see ``camera_for``)."""
        return self.frame(force=True, kind=kind)

    def frame(self, force: bool = False, kind: str = "reset") -> bool:
        """Aim the camera at the section (from above, a little from the front) or the stack
        (oblique), fitted into the canvas left of the panel.  False before the browser has
        reported its camera (the server's initial camera then applies)."""
        lay = self.layout
        if lay is None:
            return False
        try:
            cam = self.client.camera
            w, h, fov = float(cam.image_width), float(cam.image_height), float(cam.fov)
        except (AssertionError, AttributeError, TypeError):
            return False
        key = (lay.layers, w, h)
        if key == self._framed and not force:
            return True
        pos, look = camera_for(lay, w, h, fov, kind)
        try:
            cam.position = pos
            cam.look_at = look
        except AssertionError:
            return False
        self._framed = key
        return True

    # -- point and line ------------------------------------------------------------------
    def clear_point(self) -> None:
        if self.pick is not None:
            self.pick.remove()
            self.pick = None

    def show_point(self, index) -> None:
        self.clear_point()
        lay = self.layout
        if lay is None or index is None:
            return
        k = index[2] if len(index) == 3 else 0
        pos = lay.positions(np.array([index[0]]), np.array([index[1]]), k)
        pos[:, 2] += 0.01
        v, f = marker_mesh("ring")
        self.pick = self.client.scene.add_batched_meshes_simple(
            "/aeset/pick", v, f, np.array([[1.0, 0, 0, 0]]), pos, batched_scales=np.array([1.5 * lay.marker_radius]),
            batched_colors=LINE_COLOR, lod="off", side="double", cast_shadow=False, receive_shadow=False)

    def clear_line(self) -> None:
        for h in self.line_handles:
            h.remove()
        self.line_handles = []
        self._line_layer = None

    def _line_layer_shown(self) -> bool:
        k, o = getattr(self, "_line_layer", None), self.options
        if k is None:
            return False
        return o.shows_layer(k)

    def show_line(self, line: Section | None) -> bool:
        """The line's points over the section (black dots joined where consecutive points are
        attainable) if the section's plane holds it; True if drawn."""
        self.clear_line()
        sec, lay = self.section, self.layout
        if sec is None or line is None:
            return False
        got = scene.line_points(sec, lay, line)
        if got is None:
            return False
        self._line_layer = scene.line_in_section(sec, line)
        pos, att = got
        pos = pos.copy()
        pos[:, 2] += 0.03  # over the markers
        r = lay.marker_radius
        sc = self.client.scene
        pair = att[:-1] & att[1:]
        visible = self._line_layer_shown()
        with self.client.atomic():
            if pair.any():
                segs = np.stack([pos[:-1][pair], pos[1:][pair]], axis=1).astype(np.float32)
                self.line_handles.append(sc.add_line_segments("/aeset/line/path", segs, LINE_COLOR, thickness=3.0,
                                                              thickness_units="screen", visible=visible))
            if att.any():
                self.line_handles.append(sc.add_point_cloud(
                    "/aeset/line/points", pos[att].astype(np.float32), LINE_COLOR, point_size=0.45 * r,
                    point_shape="circle", point_shading="flat", visible=visible))
        return bool(self.line_handles)


__all__ = ["View", "ViewOptions", "camera_for", "CAMERA_VIEWS", "PANEL_PX"]
