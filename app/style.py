"""The house style: how each stability class, limit and event looks, in one place.

One table, ``CLASS_STYLE``, gives every stability class its colour and its glyph (the
paper's Fig. 2 shapes); ``GLYPHS`` gives every glyph its three drawings: the flat scene
mesh (unit radius, in the xy plane), the plotly marker symbol and the legend's inline SVG.
The explorer's scene, its legend, its plotly figures and the docs figures
(``scripts/paper_figures.py``) all read these tables, so they cannot disagree.
Adding a stability class to the engine means adding its row here, nothing else
(``tests/test_app_style.py`` fails for a class without a style).

Pure numpy: no viser, no plotly.  Colours are RGB 0-255 tuples; ``rgb()`` gives the CSS form.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from aeset.engine.analysis import limit_group  # the LIMIT_COLORS key of a limiting variable
from aeset.engine.stability import StabilityClass


def rgb(c) -> str:
    """(r, g, b) 0-255 -> 'rgb(r,g,b)'."""
    return f"rgb({int(c[0])},{int(c[1])},{int(c[2])})"


# -- glyph meshes (unit radius, in the xy plane, facing +z) -------------------------------
# Few triangles: in software WebGL a frame's cost grows with the triangles drawn, and a 100 x 100
# section draws 10,000 markers.  A convex shape is a fan from one corner (n - 2 triangles for an
# n-gon, no centre vertex); a disc is a 12-gon, not a 32-gon.  Each glyph has a second, coarser
# mesh (``DETAILS``) for dense grids, where a marker spans a few pixels (``scene.Layout.detail``):
# the disc a hexagon, the ring a hexagonal ring, the other shapes as they are.

DETAILS = ("fine", "coarse")


def _polygon(n: int, r: float = 1.0, phase: float = 0.0):
    ang = phase + 2 * np.pi * np.arange(n) / n
    v = np.stack([r * np.cos(ang), r * np.sin(ang), np.zeros(n)], 1)
    f = np.array([[0, k, k + 1] for k in range(1, n - 1)])
    return v, f


def _bars(angles_deg, half_width=0.17):
    half_len = math.sqrt(1.0 - half_width ** 2)  # bar corners on the unit circle
    verts, faces = [], []
    for a in angles_deg:
        c, s = math.cos(math.radians(a)), math.sin(math.radians(a))
        ex, ey = np.array([c, s]), np.array([-s, c])
        corners = [half_len * ex + half_width * ey, -half_len * ex + half_width * ey,
                   -half_len * ex - half_width * ey, half_len * ex - half_width * ey]
        b = len(verts)
        verts += [[p[0], p[1], 0.0] for p in corners]
        faces += [[b, b + 1, b + 2], [b, b + 2, b + 3]]
    return np.array(verts), np.array(faces)


def _ring(n: int = 12, inner: float = 0.6):
    ang = 2 * np.pi * np.arange(n) / n
    outer = np.stack([np.cos(ang), np.sin(ang), np.zeros(n)], 1)
    v = np.concatenate([outer, inner * outer])
    f = []
    for k in range(n):
        a, b = k, (k + 1) % n
        f += [[a, b, n + b], [a, n + b, n + a]]
    return v, np.array(f)


@dataclass(frozen=True)
class Glyph:
    """One marker shape drawn three ways."""

    mesh: Callable[[], tuple]  # () -> (vertices (V, 3), faces (F, 3)), unit radius
    plotly: str  # plotly marker symbol
    svg: str  # SVG body in a 16 x 16 box, '{c}' for the colour
    coarse: Callable[[], tuple] | None = None  # the mesh on dense grids (None: ``mesh``)


GLYPHS: dict[str, Glyph] = {
    "disc": Glyph(lambda: _polygon(12), "circle", "<circle cx='8' cy='8' r='6' fill='{c}'/>",
                  coarse=lambda: _polygon(6)),
    "ring": Glyph(_ring, "circle-open", "<circle cx='8' cy='8' r='5' fill='none' stroke='{c}' stroke-width='2.4'/>",
                  coarse=lambda: _ring(6)),
    "cross": Glyph(lambda: _bars([45, -45]), "x-thin-open",
                   "<path d='M3 3L13 13M13 3L3 13' stroke='{c}' stroke-width='2.6'/>"),
    "asterisk": Glyph(lambda: _bars([90, 30, -30], half_width=0.14), "asterisk-open",
                      "<path d='M8 2V14M2.8 5L13.2 11M13.2 5L2.8 11' stroke='{c}' stroke-width='2.2'/>"),
    "diamond": Glyph(lambda: _polygon(4, 1.0, 0.0), "diamond", "<path d='M8 2L14 8L8 14L2 8Z' fill='{c}'/>"),
    "triangle": Glyph(lambda: _polygon(3, 1.0, np.pi / 2), "triangle-up", "<path d='M8 2L14 13H2Z' fill='{c}'/>"),
    "square": Glyph(lambda: _polygon(4, 0.99, np.pi / 4), "square",
                    "<rect x='3' y='3' width='10' height='10' fill='{c}'/>"),
    "dot": Glyph(lambda: _polygon(6, 0.35), "circle", "<circle cx='8' cy='8' r='2.5' fill='{c}'/>"),
}


# On a dense grid ('coarse') the glyphs that a point sprite draws exactly are drawn as sprites
# (one vertex a marker instead of a mesh's triangles): glyph -> (viser point shape, the
# sprite's point size in marker radii; viser draws a sprite two point sizes wide).  The
# square glyph's corners are 0.99 radii out, so its half-side is 0.7 radii.  A sprite faces
# the viewer: seen obliquely it stays a circle, diamond or square (the legend says so).
SPRITES: dict[str, tuple[str, float]] = {"disc": ("circle", 1.0), "diamond": ("diamond", 1.0), "square": ("square", 0.7)}


def marker_sprite(glyph: str, detail: str = "fine") -> tuple[str, float] | None:
    """(point shape, point size in marker radii) if ``glyph`` is drawn as a point sprite at
    ``detail``, else None (a mesh, ``marker_mesh``)."""
    return SPRITES.get(glyph) if detail == "coarse" else None


@dataclass(frozen=True)
class ClassStyle:
    key: str  # the engine's class key (StabilityClass.key)
    name: str  # the engine's label (StabilityClass.label)
    color: tuple[int, int, int]
    glyph: str  # a GLYPHS key

    @property
    def plotly_symbol(self) -> str:
        return GLYPHS[self.glyph].plotly

    def svg(self, size: int = 16) -> str:
        return glyph_svg(self.glyph, self.color, size)


# The paper's Fig. 2 shapes.  Colours: ColorBrewer Dark2 (print- and colour-blind-safe),
# grey for "other".
_CLASS_ROWS = {
    "stable": ((27, 158, 119), "disc"),
    "saddle": ((217, 95, 2), "cross"),
    "unstable_focus": ((117, 112, 179), "ring"),
    "unstable_node": ((231, 41, 138), "asterisk"),
    "saddle_focus": ((166, 118, 29), "diamond"),
    # Dark2's (230, 171, 2) with its blue raised to 40: the scene's tone mapping (below) cannot
    # draw a yellow that bright with less blue, and legend and scene must agree
    "saddle_node": ((230, 171, 40), "triangle"),
    "other": ((90, 90, 90), "square"),
}
CLASS_STYLE: dict[str, ClassStyle] = {c.key: ClassStyle(c.key, c.label, *_CLASS_ROWS[c.key])
                                      for c in StabilityClass.classes() if c.key in _CLASS_ROWS}

UNATTAINABLE = ClassStyle("unattainable", "unattainable", (200, 200, 200), "dot")
LINE_COLOR = (0, 0, 0)  # a line's points over the section, and the picked point's ring
FRAME_COLOR = (90, 90, 90)

# the dots of a layer, point clouds as viser draws them (a point 2 point sizes across): viser's
# point shape and the point size in marker radii.  A faint dot (a stack's layers other than the
# highlighted one) is 1.6 radii wide; an alternate's square (another equilibrium at the point)
# 2.3 radii across, a rim around the marker inside its grid cell (it was 4.6: over the
# neighbours' markers on a coarse grid); a limit-boundary dot a rounded square under the marker
DOTS = {"unattainable": ("circle", 0.5), "alternates": ("square", 1.15), "boundary": ("rounded", 1.15),
        "faint": ("circle", 0.8)}


def washed(colors, strength: float) -> np.ndarray:
    """``colors`` (N, 3) keeping ``strength`` (0..1) of their colour, the rest white, as uint8."""
    a = float(np.clip(strength, 0.0, 1.0))
    return np.rint(a * np.asarray(colors, float) + (1.0 - a) * 255.0).astype(np.uint8)

# boundary colour by the variable that stopped the trim (paper: "rudder saturated", ...)
LIMIT_COLORS: dict[str, tuple[int, int, int]] = {
    "elevator": (31, 119, 180), "aileron": (44, 160, 44), "rudder": (214, 39, 40),
    "throttle": (148, 103, 189), "state": (127, 127, 127),
}

# events on a line: (colour, plotly symbol, legend name)
EVENT_STYLE: dict[str, tuple[str, str, str]] = {
    "hopf": ("#d62728", "star", "Hopf"), "real_crossing": ("#1f77b4", "square", "real crossing"),
    "saturation": ("#ff7f0e", "x", "saturation"), "state_limit": ("#7f7f7f", "x", "state limit"),
    "fold": ("#000000", "diamond", "fold"), "branch_point": ("#9467bd", "cross", "branch point"),
}

# boundary curves of a section (engine/boundaries.py): (colour, line width, legend name); Hopf and
# real crossing in their event colours, the attainability boundary black, folds purple
CURVE_STYLE: dict[str, tuple[tuple[int, int, int], float, str]] = {
    "hopf": ((214, 39, 40), 2.5, "Hopf curve"), "real_crossing": ((31, 119, 180), 2.5, "real-crossing curve"),
    "fold": ((148, 103, 189), 3.0, "fold curve"), "attainability": ((20, 20, 20), 1.5, "attainability boundary"),
}


# -- the scene's colours -----------------------------------------------------------------
# viser 1.1.1 draws a batched mesh with three.js's MeshStandardMaterial: the per-instance colour
# is taken as *linear* albedo a = c / 255, an ambient light of intensity I gives a * I / pi, and
# the canvas (react-three-fiber's default) applies ACES filmic tone mapping and then the sRGB
# encoding.  Drawn with the legend's colour, a saddle (217, 95, 2) came out (153, 98, 3).
# ``scene_color`` inverts that chain, so a marker is drawn in its legend colour; the ambient
# intensity is the smallest that lets the brightest class colour be reached (albedo <= 1).
# tests/test_browser.py checks the rendered pixels against the legend.
_ACES_IN = np.array([[0.59719, 0.35458, 0.04823], [0.07600, 0.90834, 0.01566], [0.02840, 0.13383, 0.83777]])
_ACES_OUT = np.array([[1.60475, -0.53108, -0.07367], [-0.10208, 1.10813, -0.00605], [-0.00327, -0.07276, 1.07602]])


def _srgb_to_linear(c):
    c = np.asarray(c, dtype=float) / 255.0
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def _linear_to_srgb(c):
    c = np.clip(np.asarray(c, dtype=float), 0.0, 1.0)
    return 255.0 * np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1 / 2.4) - 0.055)


def _aces(v):
    """three.js ACESFilmicToneMapping (exposure 1) of linear colour(s) v (..., 3)."""
    x = np.asarray(v, dtype=float) / 0.6 @ _ACES_IN.T
    x = (x * (x + 0.0245786) - 0.000090537) / (x * (0.983729 * x + 0.4329510) + 0.238081)
    return np.clip(x @ _ACES_OUT.T, 0.0, 1.0)


def drawn_color(albedo, intensity: float) -> np.ndarray:
    """The sRGB colour (0-255 floats) viser draws for a batched-mesh colour ``albedo`` (0-255)."""
    return _linear_to_srgb(_aces(np.asarray(albedo, dtype=float) / 255.0 * intensity / np.pi))


def _pre_tonemap(color) -> np.ndarray:
    """The linear light (before tone mapping) that ACES maps to sRGB ``color``; < 0 clipped."""
    y = np.linalg.solve(_ACES_OUT, _srgb_to_linear(color))
    a, b, c = 1 - 0.983729 * y, 0.0245786 - 0.4329510 * y, -0.000090537 - 0.238081 * y
    v = (-b + np.sqrt(np.maximum(b * b - 4 * a * c, 0.0))) / (2 * a)
    return np.maximum(0.6 * np.linalg.solve(_ACES_IN, v), 0.0)


def _scene_palette():
    colors = [st.color for st in CLASS_STYLE.values()]
    intensity = float(np.pi * max(_pre_tonemap(c).max() for c in colors))
    return intensity


SCENE_AMBIENT = _scene_palette()  # the ambient light's intensity for the markers


def scene_color(color) -> tuple[int, int, int]:
    """The batched-mesh colour (0-255) that viser draws as ``color``: the uint8 rounding (up or
    down per channel) with the smallest drawn error."""
    want = np.asarray(color, dtype=float)
    exact = np.clip(_pre_tonemap(color) * np.pi / SCENE_AMBIENT * 255.0, 0.0, 255.0)
    lo = np.floor(exact)
    best, err = None, np.inf
    for bits in range(8):
        cand = np.clip(lo + [(bits >> k) & 1 for k in range(3)], 0, 255)
        e = float(np.linalg.norm(drawn_color(cand, SCENE_AMBIENT) - want))
        if e < err:
            best, err = cand, e
    return tuple(int(v) for v in best)


# modes (engine/modes.py MODE_KEYS): the eigenvalue-locus branches and the point panel
MODE_COLORS: dict[str, tuple[int, int, int]] = {
    "short-period": (31, 119, 180), "phugoid": (140, 86, 75), "dutch-roll": (214, 39, 40),
    "roll": (44, 160, 44), "spiral": (148, 103, 189), "coupled": (127, 127, 127),
}
# handling-qualities levels (engine/handling.py): 0 not assessed, 1..3, 4 worse than Level 3
HQ_COLORS: dict[int, tuple[int, int, int]] = {
    0: (190, 190, 190), 1: (26, 152, 80), 2: (254, 224, 139), 3: (244, 109, 67), 4: (165, 0, 38),
}


def scene_mesh_color(color) -> tuple[int, int, int]:
    """The same for a plain mesh's single ``color``, which three.js takes as sRGB (decoded to
    linear) where an instance colour is taken as linear."""
    want = np.asarray(color, dtype=float)
    lin = np.clip(_pre_tonemap(color) * np.pi / SCENE_AMBIENT, 0.0, 1.0)
    exact = _linear_to_srgb(lin)
    lo = np.floor(exact)
    best, err = None, np.inf
    for bits in range(8):
        cand = np.clip(lo + [(bits >> k) & 1 for k in range(3)], 0, 255)
        e = float(np.linalg.norm(drawn_color(_srgb_to_linear(cand) * 255.0, SCENE_AMBIENT) - want))
        if e < err:
            best, err = cand, e
    return tuple(int(v) for v in best)


def class_style(code_or_key) -> ClassStyle:
    """The style of a class code (int) or key (str)."""
    key = code_or_key if isinstance(code_or_key, str) else StabilityClass(int(code_or_key)).key
    return CLASS_STYLE[key]


def marker_mesh(glyph: str, detail: str = "fine") -> tuple[np.ndarray, np.ndarray]:
    """(vertices (V, 3) float32, faces (F, 3) uint32) of a unit marker of the given glyph, at a
    level of ``DETAILS`` ('coarse': the mesh for dense grids)."""
    if glyph not in GLYPHS:
        raise ValueError(f"unknown marker glyph {glyph!r}")
    if detail not in DETAILS:
        raise ValueError(f"unknown marker detail {detail!r}; one of {', '.join(DETAILS)}")
    g = GLYPHS[glyph]
    v, f = (g.coarse or g.mesh)() if detail == "coarse" else g.mesh()
    return np.asarray(v, dtype=np.float32), np.asarray(f, dtype=np.uint32)


def glyph_svg(glyph: str, color, size: int = 16) -> str:
    body = GLYPHS[glyph].svg.format(c=rgb(color))
    return f"<svg width='{size}' height='{size}' viewBox='0 0 16 16' style='vertical-align:middle'>{body}</svg>"


__all__ = ["MODE_COLORS", "HQ_COLORS", "scene_color", "scene_mesh_color", "drawn_color", "SCENE_AMBIENT", "CLASS_STYLE", "ClassStyle", "GLYPHS", "Glyph", "UNATTAINABLE",
           "LINE_COLOR", "FRAME_COLOR", "LIMIT_COLORS", "EVENT_STYLE", "CURVE_STYLE", "class_style", "limit_group",
           "marker_mesh", "marker_sprite", "SPRITES", "DETAILS", "glyph_svg", "rgb"]
