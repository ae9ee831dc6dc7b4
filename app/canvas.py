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


def configure(client) -> None:
    """Lights of ``client``'s scene (one white ambient light) and the background quad hidden."""
    sc = client.scene
    sc.set_up_direction("+z")
    sc.configure_environment_map(hdri=None)
    sc.configure_default_lights(False, cast_shadow=False)
    sc.add_light_ambient("/ambient", color=(255, 255, 255), intensity=SCENE_AMBIENT)
    client._websock_connection.queue_message(_messages.RunJavascriptMessage(source=HIDE_BACKGROUND_JS))
    client._websock_connection.queue_message(_messages.RunJavascriptMessage(source=motion.MOTION_JS))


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


__all__ = ["configure", "MATERIAL", "HIDE_BACKGROUND_JS", "camera_for", "CAMERA_VIEWS", "PANEL_PX"]
