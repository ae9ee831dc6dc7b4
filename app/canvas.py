"""The page's canvas: set up once per tab (its lights, the drawing passes it does not need), and
where the camera stands to frame a section in it (``camera_for``).

Markers are flat shapes lit by one white ambient light (no directional lights: the same colour
from every view); ``style.scene_color`` gives the mesh colour that viser's lighting and tone
mapping draw as the legend's colour.  With only an ambient light, three.js's toon material
(``MATERIAL``) draws the same colour as the standard (physically based) one, whose extra
terms all need a direct light or an environment map, with a shorter fragment shader: in
software WebGL every shaded pixel counts (``bench/app_orbit.py``).

viser 1.1.1 draws a background-image quad over the whole canvas in every frame, also when no
background image is set (its shader then discards every pixel, having paid for each one, and
it writes ``gl_FragDepth``, which turns off early depth tests).  The explorer never sets a
background image, so ``configure`` hides that quad's material in the page (a few lines of
script sent once; viser runs a ``RunJavascriptMessage`` as given).  The page exposes the
material as ``window.__viserMutable.backgroundMaterial``; without it (another viser) the
script does nothing and the page draws as before.

During a live drag (``app/live.py``) the page's time goes into frames: in software WebGL the
main thread waits for each frame's software rasterising, and viser renders frames for 250 ms
(its ``RENDER_SETTLE_MS``) after every scene message batch, about three frames per live step,
while the slider's mouse moves wait.  ``LIVE_JS`` (sent once per tab by ``configure``) changes
two things while the server says a drag is on (``live_frames``, sent with each drag step's
scene messages; the exact step at the end says it is over):

- one frame per step: a batch of scene messages is applied at once (viser's own
  ``drainMessageQueue``, which it uses for a hidden tab) and one frame is drawn after React has
  committed it, instead of the frame that applies it (still showing the old markers) and the
  250 ms of frames after; if that frame still shows the scene as it was before the batch (its
  geometry and visibility unchanged), one more, at most ``LIVE_TRIES`` frames;
- a drag step's frame is drawn at ``motion.MOTION_PIXELS`` of the pixel ratio (the motion
  script sets the ratio: ``app/motion.py``).

The page learns of a drag from its first step's line, which comes after that step's scene
messages (they have opened viser's settle window): the line closes the window, and the frame
after React's commit shows the step.  The exact step that ends the drag is drawn the same way,
one frame at the drag's ratio (resizing the drawing buffer costs a software-GL page tens of
ms, and a full-ratio frame about a third more than a half-ratio one), then in full (viser's
settle window at the full ratio) ``LIVE_SHARP_MS`` later, unless a new drag began meanwhile.
A new selection during a drag is drawn in full at once.  A drag whose end never comes (a failed
step) is over ``LIVE_HOLD_MS`` after its last step.  ``window.__aesetLive.enabled = false``
turns it off (the bench's baseline), ``ends_low = false`` draws a drag's first step and its end
as any scene update (the bench's 'last').
"""
from __future__ import annotations

import math

import numpy as np
from viser import _messages

from . import motion, scene
from .style import SCENE_AMBIENT

PANEL_PX = 336  # viser's medium control panel (20 em of 16 px) and its margin

MATERIAL = "toon3"  # the marker and surface meshes' material (see the module docstring)

# hide the unused background quad once the canvas has mounted (tried for up to 30 s); a
# background image set later would show again (the quad is hidden only while disabled)
HIDE_BACKGROUND_JS = """(function hide(n) {
  const m = window.__viserMutable;
  const mat = m && m.backgroundMaterial;
  if (mat && mat.uniforms && mat.uniforms.enabled) {
    if (!mat.__aesetHidden) {
      mat.__aesetHidden = true;
      Object.defineProperty(mat, "visible", {get() { return !!mat.uniforms.enabled.value; }, set(_) {}, configurable: true});
      if (m.requestRender) m.requestRender();
    }
  } else if (n < 300) {
    setTimeout(() => hide(n + 1), 100);
  }
})(0);"""


RENDER_SETTLE_MS = 250  # viser 1.1.1's (client/src/App.tsx): LIVE_JS asks for one frame by shifting the clock it reads
LIVE_TRIES = 3
LIVE_HOLD_MS = 2000
# the exact step that ends a drag is drawn as a drag step (one frame, the drag's pixel ratio: no
# resize of the drawing buffer), and this long after it, with no step since, in full (viser's frames)
LIVE_SHARP_MS = 250
LIVE_JS = """(function live(n) {
  const m = window.__viserMutable;
  if (!m || !m.scene || !m.messageQueue) { if (n < 300) setTimeout(() => live(n + 1), 100); return; }
  if (window.__aesetLive) return;
  const st = window.__aesetLive = {enabled: true, ends_low: true, dragging: false, settling: false, steps: 0, starts: 0, ends: 0, sharp: 0,
                                   applied: 0, frames: 0, retries: 0, shown: 0, unshown: 0};
  const SETTLE = %r, TRIES = %r, HOLD = %r, SHARP = %r, clock = performance.now.bind(performance);
  let orig = null, before = null, tries = 0, draining = false, timer = null;
  // one frame: viser's requestRender with its settle window made 0 ms long
  const one = () => { performance.now = () => clock() - SETTLE; try { orig(); } finally { performance.now = clock; } };
  const ids = new WeakMap();
  let nid = 0;
  const idOf = (a) => { let i = ids.get(a); if (i === undefined) ids.set(a, i = ++nid); return i; };
  const signature = () => {  // the drawn scene's objects, visibility and vertex data (React's commit of a batch changes it)
    let h = 0;
    m.scene.traverse((o) => {
      h = (h * 31 + 2 * o.id + (o.visible ? 1 : 0)) | 0;
      const g = o.geometry;
      if (!g) return;
      for (const k in g.attributes) h = (h * 31 + idOf(g.attributes[k].array)) | 0;  // viser swaps in each update's arrays
      if (g.index) h = (h * 31 + idOf(g.index.array)) | 0;
    });
    return h;
  };
  // after React's own task (it schedules its commit from a microtask, then a MessageChannel task):
  // one frame at the next animation frame, unless react-three-fiber drew one since the batch
  // (it asks for a frame when React commits changed props; a second request would draw two)
  let drawn = 0, at = -1;
  const ch = new MessageChannel();
  ch.port1.onmessage = () => {
    if (!(st.enabled && (st.dragging || st.settling))) { before = null; orig(); return; }  // viser's own frames
    requestAnimationFrame(() => { if (drawn === at) one(); });
  };
  const later = () => queueMicrotask(() => ch.port2.postMessage(0));
  const request = function () {
    if (draining) return;  // requests of the messages being applied: the frame after the commit is asked for below
    if (!st.enabled || !st.dragging) return orig.apply(this, arguments);
    if (m.messageQueue.length && m.getRenderRequestState === "ready" && m.drainMessageQueue) {
      // a step whose classes did not change sends only this script's line (and panel text): no frame
      const scene = m.messageQueue.some((msg) => msg.type !== "RunJavascriptMessage" && !msg.type.startsWith("Gui"));
      if (scene) { before = signature(); tries = TRIES; at = drawn; }
      draining = true;
      try { m.drainMessageQueue(); } finally { draining = false; }
      if (scene) st.applied++;  // scene batches applied at once (each then shown by a frame, or unshown)
      if (scene || !st.dragging) later();
      return;
    }
    one();
  };
  const install = () => {
    if (m.requestRender && !m.requestRender.__aesetLive) {
      orig = m.requestRender; m.requestRender = request; request.__aesetLive = true;
    }
  };
  const sharp = () => { st.settling = false; st.sharp++; if (orig) orig(); };  // the full ratio, viser's frames
  // a drag step's scene messages say whether the drag goes on (sent by the server); ``settle``: its
  // end (the exact step) is drawn as a drag step, then in full SHARP ms later (a new selection: at once)
  st.step = (dragging, settle) => {
    install();
    clearTimeout(timer);
    const was = st.dragging || st.settling;
    st.dragging = !!dragging;
    st.settling = false;
    if (st.dragging) {
      st.steps++;
      // the drag's first step: its batch came before this line and opened viser's settle window
      // (frames at the full ratio for 250 ms); closed now, the frame after React's commit shows it
      if (!was && st.enabled && st.ends_low && orig) { st.starts++; one(); }
      timer = setTimeout(() => { st.dragging = false; sharp(); }, HOLD);
    } else if (was && st.enabled) {
      st.ends++;
      if (settle && st.ends_low) { st.settling = true; timer = setTimeout(sharp, SHARP); } else sharp();
    }
  };
  const prev = m.scene.onBeforeRender;
  m.scene.onBeforeRender = function (renderer, scene, camera) {
    install();
    drawn++;
    if (st.enabled && st.dragging) st.frames++;
    if (before !== null) {  // the frame after a drag step's batch: does it show the batch?
      if (signature() !== before) { st.shown++; before = null; }
      else if (--tries > 0) { st.retries++; one(); }  // React has not committed it yet: one more frame
      else { st.unshown++; before = null; }  // (the next request or viser's 1 s heartbeat will)
    }
    if (typeof prev === "function") return prev.apply(this, arguments);
  };
})(0);""" % (RENDER_SETTLE_MS, LIVE_TRIES, LIVE_HOLD_MS, LIVE_SHARP_MS)


# three.js's BufferGeometry.computeVertexNormals, the same arithmetic in the same order on the
# typed arrays (no Vector3 reads and writes per vertex): viser runs it on every mesh update, each
# class mesh of each live step.  Area-weighted normals summed per vertex (indexed) or per face
# (not), in float32 as three stores them, then normalised as Vector3.normalize does.  Geometry
# it was not written for (interleaved or normalised attributes, other item sizes) goes to three's.
NORMALS_JS = """(function normals(n) {
  const m = window.__viserMutable;
  let g = null;
  if (m && m.scene) m.scene.traverse((o) => { if (!g && o.geometry && o.geometry.computeVertexNormals) g = o.geometry; });
  if (!g) { if (n < 300) setTimeout(() => normals(n + 1), 100); return; }
  let P = Object.getPrototypeOf(g);
  while (P && !Object.prototype.hasOwnProperty.call(P, "computeVertexNormals")) P = Object.getPrototypeOf(P);
  if (!P || P.computeVertexNormals.__aeset) return;
  const orig = P.computeVertexNormals;
  const plain = (a) => !!a && !a.isInterleavedBufferAttribute && !a.normalized && a.itemSize === 3 && a.array instanceof Float32Array;
  const base = (C) => { while (Object.getPrototypeOf(C).prototype && Object.getPrototypeOf(C).prototype.isBufferAttribute) C = Object.getPrototypeOf(C); return C; };
  const fast = function () {
    const index = this.index, pos = this.getAttribute("position");
    if (pos === undefined) return;
    let nrm = this.getAttribute("normal");
    const reuse = nrm !== undefined && nrm.count === pos.count;
    if (!plain(pos) || (reuse && !plain(nrm)) || (index && (index.isInterleavedBufferAttribute || index.itemSize !== 1))) return orig.call(this);
    if (reuse) nrm.array.fill(0, 0, 3 * nrm.count);
    else { nrm = new (base(pos.constructor))(new Float32Array(pos.count * 3), 3); this.setAttribute("normal", nrm); }
    const p = pos.array, q = nrm.array;
    if (index) {
      const ix = index.array;
      for (let d = 0, k = index.count; d < k; d += 3) {
        const a = 3 * ix[d], b = 3 * ix[d + 1], c = 3 * ix[d + 2];
        const cx = p[c] - p[b], cy = p[c + 1] - p[b + 1], cz = p[c + 2] - p[b + 2];
        const ax = p[a] - p[b], ay = p[a + 1] - p[b + 1], az = p[a + 2] - p[b + 2];
        const x = cy * az - cz * ay, y = cz * ax - cx * az, z = cx * ay - cy * ax;
        const a0 = q[a] + x, a1 = q[a + 1] + y, a2 = q[a + 2] + z, b0 = q[b] + x, b1 = q[b + 1] + y, b2 = q[b + 2] + z;
        const c0 = q[c] + x, c1 = q[c + 1] + y, c2 = q[c + 2] + z;
        q[a] = a0; q[a + 1] = a1; q[a + 2] = a2; q[b] = b0; q[b + 1] = b1; q[b + 2] = b2; q[c] = c0; q[c + 1] = c1; q[c + 2] = c2;
      }
    } else {
      for (let e = 0, k = pos.count; e < k; e += 3) {
        const a = 3 * e, b = a + 3, c = a + 6;
        const cx = p[c] - p[b], cy = p[c + 1] - p[b + 1], cz = p[c + 2] - p[b + 2];
        const ax = p[a] - p[b], ay = p[a + 1] - p[b + 1], az = p[a + 2] - p[b + 2];
        const x = cy * az - cz * ay, y = cz * ax - cx * az, z = cx * ay - cy * ax;
        for (const v of [a, b, c]) { q[v] = x; q[v + 1] = y; q[v + 2] = z; }
      }
    }
    for (let v = 0, k = 3 * nrm.count; v < k; v += 3) {
      const x = q[v], y = q[v + 1], z = q[v + 2], s = 1 / (Math.sqrt(x * x + y * y + z * z) || 1);
      q[v] = x * s; q[v + 1] = y * s; q[v + 2] = z * s;
    }
    nrm.needsUpdate = true;
  };
  fast.__aeset = true;
  P.computeVertexNormals = fast;
  window.__aesetNormals = {orig: orig, fast: fast};
})(0);"""


def live_frames(client, dragging: bool, settle: bool = True) -> None:
    """Tell ``client``'s page whether a live drag goes on (``LIVE_JS``), in order with the scene
    messages queued around it; the end of a drag (``dragging`` False) with ``settle`` is drawn at the
    drag's pixel ratio first and in full ``LIVE_SHARP_MS`` later, without at once in full."""
    js = lambda b: "true" if b else "false"  # noqa: E731
    client._websock_connection.queue_message(_messages.RunJavascriptMessage(
        source=f"window.__aesetLive && window.__aesetLive.step({js(dragging)}, {js(settle)})"))


def configure(client) -> None:
    """Lights of ``client``'s scene (one white ambient light) and the background quad hidden."""
    sc = client.scene
    sc.set_up_direction("+z")
    sc.configure_environment_map(hdri=None)
    sc.configure_default_lights(False, cast_shadow=False)
    sc.add_light_ambient("/ambient", color=(255, 255, 255), intensity=SCENE_AMBIENT)
    client._websock_connection.queue_message(_messages.RunJavascriptMessage(source=HIDE_BACKGROUND_JS))
    client._websock_connection.queue_message(_messages.RunJavascriptMessage(source=motion.MOTION_JS))
    client._websock_connection.queue_message(_messages.RunJavascriptMessage(source=LIVE_JS))
    client._websock_connection.queue_message(_messages.RunJavascriptMessage(source=NORMALS_JS))


CAMERA_VIEWS = ("reset", "top", "side")
# directions from the look point to the camera for a stack (reset: oblique) and a side view
_DIRECTIONS = {"reset": (0.62, -0.55, 0.56), "side": (0.0, -1.0, 0.06), "top": (0.0, -0.02, 1.0)}


def camera_for(lay: scene.Layout, width: float, height: float, fov: float, kind: str = "reset"):
    """(position, look_at) showing the section (with its tick labels and title) in the
    canvas part left of the panel: ``width`` x ``height`` CSS pixels, vertical ``fov`` (rad).
    ``kind``: 'reset' (a section from above, a little from the front; a stack oblique),
    'top' (straight down) or 'side' (along the second axis: a stack's layers edge-on)."""
    if kind not in CAMERA_VIEWS:
        raise ValueError(f"unknown view {kind!r}; one of {', '.join(CAMERA_VIEWS)}")
    free = max(width - PANEL_PX, 0.45 * width)  # a very narrow page: the panel covers more
    ext = lay.extent
    # what must be seen around the grid: tick labels and axis titles left and below, the
    # title above, layer labels right of a stack
    x0, x1 = -0.35 * ext, 1.08 * ext + (0.35 * ext if lay.layers > 1 else 0.0)
    y0, y1 = -0.3 * ext, 1.18 * ext
    half_v = math.tan(fov / 2)
    half_h = half_v * free / height  # the free part's half-width per unit distance
    zc = lay.z(lay.layers - 1) / 2
    if lay.layers == 1 and kind != "side":
        tilt = 0.18 if kind == "reset" else 0.02  # a little from the front: the labels stay readable
        dist = max((y1 - y0) / 2 / half_v, (x1 - x0) / 2 / half_h) * 1.05
        cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
        # shift the look point right by half the panel's width (in scene units at the plane)
        px_per_unit = (height / 2) / (dist * half_v)
        cx += (width - free) / 2 / px_per_unit
        look = (cx, cy, zc)
        pos = (cx, cy - tilt * dist, zc + dist * math.cos(math.asin(tilt)))
        return pos, look
    diag = math.hypot(x1 - x0, y1 - y0) / 2
    dist = max(diag / half_h, (diag + lay.z(lay.layers - 1)) / half_v) * 0.72
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    px_per_unit = (height / 2) / (dist * half_v)
    d = np.array(_DIRECTIONS[kind], dtype=float)
    d /= np.linalg.norm(d)
    look = np.array([cx, cy, zc])
    # move along the screen's right direction by half the panel's width
    right = np.cross(-d, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    look = look + right * (width - free) / 2 / px_per_unit
    pos = look + d * dist
    return tuple(pos), tuple(look)


__all__ = ["configure", "live_frames", "LIVE_JS", "NORMALS_JS", "MATERIAL", "HIDE_BACKGROUND_JS", "camera_for", "CAMERA_VIEWS", "PANEL_PX"]
