"""The page's canvas, set up once per tab: its lights and the drawing passes it does not need.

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

from viser import _messages

from .style import SCENE_AMBIENT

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


__all__ = ["configure", "MATERIAL", "HIDE_BACKGROUND_JS"]
