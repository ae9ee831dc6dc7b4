"""The scene while the camera moves: each layer's marks drawn as one image (a level of detail).

In software WebGL (no GPU) a frame costs about the vertices drawn: each marker mesh vertex or
point-cloud dot costs microseconds (``bench/app_orbit.py``), so a 100 x 100 section or a
40 x 40 x 12 stack cannot orbit smoothly however few triangles a glyph has.  As in
ParaView's level of detail while interacting, the page draws a cheaper scene only while the
camera moves: each shown layer's marks (class glyphs or level discs, the unattainable,
alternate and limit-boundary dots, a stack's faint dots, as the view shows them) are painted
here into one RGBA image, ``layer_image``, and sent as an image node (two triangles) under
``/aeset/motion/L<k>``, hidden (``refresh``: by a thread, shortly after a change of the view that
changes what they show, ``image_key``).
The script ``MOTION_JS`` (sent once per tab by ``canvas.configure``) compares the camera of each
frame with the previous frame's: in a frame whose camera moved (in it or less than
``MOTION_HOLD_MS`` before), it shows a layer's image (once its texture has loaded), hides that
layer's nodes ``/aeset/L<k>/...``, draws at ``MOTION_PIXELS`` of the pixel ratio (a stack at
``MOTION_PIXELS_STACK``) and a stack's translucent surfaces in one pass; in any other frame it
leaves every node as the server set it, so the frame at rest is the full scene, drawn exactly
as without the images (during a live drag, at half the pixel ratio until shortly after its exact
step, ``canvas.LIVE_JS``, and scaled up to the canvas without filtering, CSS ``image-rendering:
pixelated``: the software display compositor spent 11-15 ms a frame scaling it smoothly, 6-7
pixelated, in a scratch trace of 12 frames each way, three rounds, load 3).  A moving frame asks for one more frame ``MOTION_HOLD_MS`` later, which
is the rest frame once the camera has stopped.  The frame, ticks, labels, curves, surfaces, pick ring and line stay as they are.

The script also fixes the canvas's pixel ratio at the device's (viser's dev setting
``fixedDpr``): viser otherwise lowers it after a few slow frames and keeps it lowered, so a
rest frame after an orbit was blurrier than the one before.  Without viser's page internals
(``window.__viserMutable``, another viser) the script does nothing and the images stay hidden.
"""
from __future__ import annotations

import functools
import logging
import threading
import time
from dataclasses import replace

import numpy as np

from . import scene
from .style import DOTS, LINE_COLOR, UNATTAINABLE, marker_mesh

PREFIX = "/aeset/motion/L"
PIXEL_BUDGET = 1_000_000  # image pixels of all layers together
MIN_CELL_PX, MAX_CELL_PX = 4, 16  # image pixels along a grid cell
SUPERSAMPLE = 4  # samples along a pixel when painting a glyph's coverage
SETTLE_S = 0.3  # the images are made this long after the view's last change
_lock = threading.RLock()  # view.motion and view.motion_gen, between the session's and the painter's threads
BELOW = 0.03  # the image lies this far under its layer (under the dots at -0.02): never over a mark

# the script (see the module docstring); window.__aesetMotion.enabled = false turns it off.
# A frame is a moving frame if the camera changed in it or less than MOTION_HOLD_MS before
# (a drag's frames do not all see a new camera).  In a moving frame a stack's translucent
# surfaces are drawn in one pass (three.js draws a translucent double-sided mesh twice, back
# faces then front faces: the order shows less while moving).  A shown image is drawn opaque
# (its uncovered pixels discarded: one pass, no blending), and a
# moving frame is drawn at MOTION_PIXELS of the rest frame's pixel ratio (fewer pixels to shade)
MOTION_PIXELS = 0.5
# a stack: its layers' images and surfaces overlap, each pixel is shaded several times.  At 0.35 a
# 40 x 40 x 12 stack orbited at 12-14.4 fps, at 0.25 at 15.1-18.5 (bench/app_orbit.py, 5 rounds, load
# 1.5-2.1); the labels in the canvas blur while it moves, as everything does in a level of detail, and
# are sharp again in the rest frame
MOTION_PIXELS_STACK = 0.25
MOTION_HOLD_MS = 150  # a frame within this long of the camera's last change is a moving frame
MOTION_JS = """(function motion(n) {
  const m = window.__viserMutable;
  if (!m || !m.scene || !m.nodeRefFromName) { if (n < 300) setTimeout(() => motion(n + 1), 100); return; }
  if (window.__aesetMotion) return;
  const st = window.__aesetMotion = {enabled: true, moving: false, movingFrames: 0, restFrames: 0};
  const tp = window.__viserTestpoints, dev = tp && tp.devSettings;
  if (dev && dev.get().fixedDpr == null) dev.set({fixedDpr: window.devicePixelRatio || 1});
  const rest = () => (dev && dev.get().fixedDpr) || window.devicePixelRatio || 1;
  const PREFIX = "%s", REST = /^\\/aeset\\/L(\\d+)\\//, SHARE = %r, SHARE_STACK = %r, HOLD = %r, SURFACES = "/aeset/surfaces/";
  let last = null, movedAt = -1e9, timer = null;
  const quad = (obj) => { let q = null; obj.traverse((o) => { if (o.material && o.material.map) q = o; }); return q; };
  const prev = m.scene.onBeforeRender;
  m.scene.onBeforeRender = function (renderer, scene, camera) {
    if (typeof prev === "function") prev.apply(this, arguments);
    const now = camera.matrixWorld.elements.concat(camera.projectionMatrix.elements);
    const t = performance.now();
    if (last !== null && now.some((v, i) => v !== last[i])) movedAt = t;
    last = now;
    st.moving = st.enabled && t - movedAt < HOLD;
    if (st.moving) {  // and one more frame once the camera has been still for HOLD ms: the rest frame
      st.movingFrames++;
      clearTimeout(timer);
      timer = setTimeout(() => { if (m.requestRender) m.requestRender(); }, HOLD + 10);
    } else st.restFrames++;
    const shown = new Set();
    for (const name in m.nodeRefFromName) {
      if (!name.startsWith(PREFIX)) continue;
      const obj = m.nodeRefFromName[name], q = obj && quad(obj);
      if (!q) continue;
      const on = st.moving;
      obj.visible = on;
      if (!on) continue;
      shown.add(name.slice(PREFIX.length));
      if (q.material.transparent) {
        q.material.transparent = false; q.material.alphaTest = 0.5; q.material.needsUpdate = true;
      }
    }
    for (const name in m.nodeRefFromName) {  // translucent double-sided surfaces: one pass, not two
      if (!name.startsWith(SURFACES) || !m.nodeRefFromName[name]) continue;
      m.nodeRefFromName[name].traverse((o) => { if (o.material) o.material.forceSinglePass = shown.size > 0; });
    }
    const live = window.__aesetLive, drag = !!(live && live.enabled && (live.dragging || live.settling));  // a live drag's frames (app/canvas.py)
    const ratio = shown.size ? rest() * (shown.size > 1 ? SHARE_STACK : SHARE) : drag ? rest() * SHARE : rest();
    if (renderer.getPixelRatio() !== ratio) renderer.setPixelRatio(ratio);
    // a live drag's half-ratio frames are scaled up to the canvas's CSS size by the display
    // compositor without filtering: in software compositing that costs it about half as much
    const px = drag && !shown.size ? "pixelated" : "", cs = renderer.domElement.style;
    if (cs.imageRendering !== px) cs.imageRendering = px;
    if (!shown.size) return;
    for (const name in m.nodeRefFromName) {
      const k = REST.exec(name), obj = m.nodeRefFromName[name];
      if (k && obj && shown.has(k[1])) obj.visible = false;
    }
  };
})(0);""" % (PREFIX, MOTION_PIXELS, MOTION_PIXELS_STACK, MOTION_HOLD_MS)


def cell_pixels(shape: tuple[int, ...]) -> int:
    """Image pixels along a grid cell: all layers' images within ``PIXEL_BUDGET`` pixels."""
    n = int(np.prod(shape[:2])) * (shape[2] if len(shape) > 2 else 1)
    return int(np.clip(np.floor(np.sqrt(PIXEL_BUDGET / max(n, 1))), MIN_CELL_PX, MAX_CELL_PX))


def _samples(ppc: int, px_w: float, px_h: float) -> np.ndarray:
    """(ppc*S, ppc*S, 2) sample points of one cell (world offsets from its centre), row 0 lowest y."""
    s = (np.arange(ppc * SUPERSAMPLE) + 0.5) / SUPERSAMPLE - ppc / 2
    x, y = np.meshgrid(s * px_w, s * px_h)
    return np.stack([x, y], axis=-1)


# viser 1.1.1's point shapes as the norm whose unit ball its point shader fills
# (point_ball_norm, client/src/ThreeAssets.tsx)
BALL_NORMS = {"square": np.inf, "diamond": 1.0, "circle": 2.0, "rounded": 3.0}


@functools.lru_cache(maxsize=64)
def coverage(shape: tuple, ppc: int, px_w: float, px_h: float) -> np.ndarray:
    """(ppc, ppc) share of each pixel of a cell that a mark covers.  ``shape``: ('mesh', glyph,
    detail, radius) a glyph's triangles (``style.marker_mesh``) scaled by radius; ('circle' |
    'square' | 'diamond' | 'rounded', half-width) a dot as viser draws a point ``half-width``
    in size with that point shape."""
    p = _samples(ppc, px_w, px_h).reshape(-1, 2)
    if shape[0] == "mesh":
        _, glyph, detail, radius = shape
        v, f = marker_mesh(glyph, detail)
        tri = v[f][:, :, :2].astype(float) * radius  # (F, 3, 2)
        a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]

        def side(u, w):  # sign of the cross product (w - u) x (p - u), per face and sample
            return (w[:, None, 0] - u[:, None, 0]) * (p[None, :, 1] - u[:, None, 1]) - \
                   (w[:, None, 1] - u[:, None, 1]) * (p[None, :, 0] - u[:, None, 0])
        s1, s2, s3 = side(a, b), side(b, c), side(c, a)
        inside = ((s1 >= 0) & (s2 >= 0) & (s3 >= 0)) | ((s1 <= 0) & (s2 <= 0) & (s3 <= 0))
        hit = inside.any(axis=0)
    elif shape[0] in BALL_NORMS:  # viser's point shader: the unit ball of this norm
        hit = np.linalg.norm(p / shape[1], ord=BALL_NORMS[shape[0]], axis=1) <= 1.0
    else:
        raise ValueError(f"unknown mark shape {shape[0]!r}")
    return hit.reshape(ppc, SUPERSAMPLE, ppc, SUPERSAMPLE).mean(axis=(1, 3))


def layer_marks(sec, lay: scene.Layout, o, k: int) -> list[tuple[np.ndarray, tuple, np.ndarray]]:
    """What layer ``k`` of section ``sec`` shows with view options ``o``, back to front, as
    (positions (N, 3), mark shape (see ``coverage``), colours (N, 3) uint8): the same choices
    as ``View.apply_options``."""
    from .view import faint_dots

    r = lay.marker_radius
    out = []

    def each(pos, shape, color):
        if len(pos):
            out.append((np.asarray(pos, float), shape, np.broadcast_to(np.asarray(color, np.uint8), (len(pos), 3))))

    def dots(kind, pos, color):  # as View._add_dots and View.refill_faint draw them
        each(pos, (DOTS[kind][0], DOTS[kind][1] * r), color)
    if lay.layers > 1 and k != o.layer:  # a faint layer: its dots
        dots("faint", *faint_dots(sec, lay, k, o))
        return out
    if o.boundary:
        dots("boundary", *scene.boundary_points(sec, lay, k)[:2])
    dots("alternates", scene.alternate_points(sec, lay, k), LINE_COLOR)
    colouring = o.colouring_in(sec)
    sets = scene.class_markers(sec, lay, k) if colouring == "class" else scene.level_markers(sec, lay, colouring, k)
    for m in sets:
        each(m.positions, ("mesh", m.glyph if colouring == "class" else "disc", m.detail, r), m.color)
    if o.unattainable:
        dots("unattainable", scene.unattainable_points(sec, lay, k), UNATTAINABLE.color)
    return out


def layer_image(lay: scene.Layout, marks, ppc: int) -> np.ndarray:
    """(ny * ppc, nx * ppc, 4) uint8 RGBA image of ``marks`` (``layer_marks``) over the layer's
    grid, row 0 at the lowest y (viser draws an image's first row at its -y edge).  Texels are
    the marks' sRGB colours: viser's image material draws them as they are (measured in the
    browser test), so a mark draws in its legend colour; uncovered pixels are transparent white."""
    nx, ny = lay.shape[0], lay.shape[1]
    dx, dy = lay.spacing
    img = np.ones((ny, nx, ppc, ppc, 4), dtype=np.float32)
    img[..., 3] = 0.0
    for pos, shape, cols in marks:
        i = np.clip(np.rint(pos[:, 0] / dx).astype(int), 0, nx - 1)
        j = np.clip(np.rint(pos[:, 1] / dy).astype(int), 0, ny - 1)
        a = coverage(shape, ppc, dx / ppc, dy / ppc).astype(np.float32)[None, :, :, None]
        col = (np.asarray(cols, np.float32) / 255.0)[:, None, None, :]
        cell = img[j, i]
        cell[..., :3] = a * col + (1.0 - a) * cell[..., :3]
        cell[..., 3:] = a + (1.0 - a) * cell[..., 3:]
        img[j, i] = cell
    out = img.transpose(0, 2, 1, 3, 4).reshape(ny * ppc, nx * ppc, 4)
    return np.rint(np.clip(out, 0.0, 1.0) * 255.0, dtype=np.float32).astype(np.uint8)


def shown_layers(lay: scene.Layout, o) -> list[int]:
    """The layers ``View.apply_options`` shows with options ``o``."""
    return [k for k in range(lay.layers) if o.shows_layer(k)]


def image_key(view) -> tuple | None:
    """What ``view``'s images depend on (None: nothing shown): its section and layout (compared
    by identity), the layers shown and the highlighted one, the colouring drawn, the dots'
    options and a stack's Faint strength; not the curves or surfaces, which are no image's."""
    sec, lay, o = view.section, view.layout, view.options
    if sec is None or lay is None:
        return None
    stack = lay.layers > 1
    return (sec, lay, tuple(shown_layers(lay, o)), o.layer if stack else 0, o.colouring_in(sec), bool(o.unattainable),
            bool(o.boundary), float(o.faint) if stack else None)


def refresh(view) -> None:
    """Replace ``view``'s motion images by ones of what it shows now, unless they show it
    already (``image_key``).  The old ones go at once; the new ones are painted and sent by a
    thread after ``SETTLE_S`` (painting and PNG-encoding a 100 x 100 layer takes a few tenths of
    a second: not in the step of a click or a slider), unless the view changed again meanwhile."""
    with _lock:
        key = image_key(view)
        old = view.motion_key
        if key is not None and old is not None and old[0] is key[0] and old[1] is key[1] and old[2:] == key[2:]:
            return  # the images show what the view shows (a Curves toggle, a view button)
        clear(view)
        if key is None:
            return
        view.motion_key = key
        gen = view.motion_gen
        snap = (view.section, view.layout, replace(view.options))
    t = threading.Thread(target=_build, args=(view, gen, snap), name="aeset-motion", daemon=True)
    view.motion_thread = t
    t.start()


def _build(view, gen: int, snap) -> None:
    try:
        _paint(view, gen, snap)
    except Exception:  # noqa: BLE001 - a failed image leaves the markers drawn while moving, never a stuck key
        logging.getLogger(__name__).exception("motion images not made")
        with _lock:
            if view.motion_gen == gen:
                view.motion_key = None   # the next refresh tries again


def _paint(view, gen: int, snap) -> None:
    time.sleep(SETTLE_S)
    sec, lay, o = snap
    ppc = cell_pixels(tuple(lay.shape))
    nx, ny = lay.shape[0], lay.shape[1]
    dx, dy = lay.spacing
    for k in shown_layers(lay, o):
        if view.motion_gen != gen:
            return
        marks = layer_marks(sec, lay, o, k)
        if not marks:
            continue
        img = layer_image(lay, marks, ppc)
        with _lock:
            if view.motion_gen != gen:
                return
            view.motion.append(view.client.scene.add_image(
                f"{PREFIX}{k}", img, nx * dx, ny * dy, format="png", cast_shadow=False, receive_shadow=False,
                position=((nx - 1) * dx / 2, (ny - 1) * dy / 2, lay.z(k) - BELOW), visible=False))


def wait(view, timeout: float = 30.0) -> bool:
    """Until ``view``'s motion images are sent (tests, the bench); False on a timeout."""
    t = getattr(view, "motion_thread", None)
    if t is not None:
        t.join(timeout)
        return not t.is_alive()
    return True


def clear(view) -> None:
    """Remove ``view``'s motion images (and stop a thread still making them)."""
    with _lock:
        view.motion_gen += 1
        view.motion_key = None
        for h in view.motion:
            h.remove()
        view.motion = []


__all__ = ["MOTION_JS", "PREFIX", "BALL_NORMS", "cell_pixels", "coverage", "layer_marks", "layer_image", "shown_layers",
           "image_key", "refresh",
           "wait", "clear"]
