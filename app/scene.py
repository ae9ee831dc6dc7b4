"""Scene geometry of a section: pure functions from a Section to marker arrays.

No viser here: ``serve``/``session`` hand these arrays to ``client.scene``.  The tests check
them without a server.

Layout.  The section plane is the scene's z = const plane; axis 0 of the section runs along
scene x, axis 1 along scene y, each mapped onto [0, EXTENT] whatever its units, so a
40 x 40 alpha x beta grid and a 40 x 40 Mach x altitude grid look alike.  A stack (3 axes)
puts slice k at z = k * layer_gap.  Markers are flat meshes in their plane, one mesh per
stability class (the paper's Fig. 2 shapes, from ``style``), sized from the grid spacing, with
fewer triangles on a dense grid (``Layout.detail``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from aeset.engine.analysis import boundary_mask
from aeset.engine.section import Section
from aeset.engine.stability import StabilityClass
from aeset.engine.status import Status
from aeset.engine.units import display_value

from .style import CLASS_STYLE, LIMIT_COLORS, limit_group
from .surfaces import curve_segments, surface_meshes  # noqa: F401  (re-exported: the scene's geometry)

EXTENT = 10.0  # scene units spanned by each in-plane axis
STACK_HEIGHT = 6.0  # scene units spanned by a stack's layers (at most MAX_LAYER_GAP apart)
MAX_LAYER_GAP = 2.0
# above this many points along an in-plane axis the markers take their coarse meshes (a disc a
# hexagon, a ring a hexagonal ring): at 1280 x 800 the section spans about 560 pixels, a marker
# of a 61-point axis about 7
COARSE_POINTS = 60

@dataclass(frozen=True)
class Layout:
    """Where grid point (i, j[, k]) sits in the scene.  ``shape`` is the section's grid shape."""

    shape: tuple[int, ...]
    extent: float = EXTENT

    @property
    def spacing(self) -> tuple[float, float]:
        n0, n1 = self.shape[0], self.shape[1]
        return self.extent / max(n0 - 1, 1), self.extent / max(n1 - 1, 1)

    @property
    def layers(self) -> int:
        return self.shape[2] if len(self.shape) > 2 else 1

    @property
    def layer_gap(self) -> float:
        if self.layers < 2:
            return 0.0
        return min(MAX_LAYER_GAP, STACK_HEIGHT / (self.layers - 1))

    @property
    def detail(self) -> str:
        """The markers' mesh detail (``style.DETAILS``): 'coarse' on a grid of more than
        ``COARSE_POINTS`` points along an in-plane axis, where a marker spans a few pixels."""
        return "coarse" if max(self.shape[:2]) > COARSE_POINTS else "fine"

    @property
    def marker_radius(self) -> float:
        """Half of 80 % of the smaller spacing: neighbouring markers never touch."""
        return 0.4 * min(self.spacing)

    def z(self, layer: int = 0) -> float:
        return layer * self.layer_gap

    def positions(self, i: np.ndarray, j: np.ndarray, layer: int = 0) -> np.ndarray:
        """(N, 3) scene positions of grid points (i, j) of one layer."""
        dx, dy = self.spacing
        i = np.asarray(i, dtype=float)
        j = np.asarray(j, dtype=float)
        return np.stack([i * dx, j * dy, np.full(i.shape, self.z(layer))], axis=-1)

    def ray_to_index(self, origin, direction, layer: int = 0) -> tuple[int, ...] | None:
        """The grid point under a click ray on the plane of ``layer``, or None.

        The ray is intersected with the plane z = z(layer) and the hit rounded to the nearest
        grid node; a hit more than half a spacing outside the grid, a ray parallel to the
        plane or pointing away from it gives None.
        """
        o = np.asarray(origin, dtype=float)
        d = np.asarray(direction, dtype=float)
        if o.shape != (3,) or d.shape != (3,) or not (np.all(np.isfinite(o)) and np.all(np.isfinite(d))):
            return None
        if abs(d[2]) < 1e-12:
            return None
        t = (self.z(layer) - o[2]) / d[2]
        if t < 0:
            return None
        hit = o + t * d
        dx, dy = self.spacing
        fi, fj = hit[0] / dx, hit[1] / dy
        i, j = int(round(fi)), int(round(fj))
        if not (0 <= i < self.shape[0] and 0 <= j < self.shape[1]):
            return None
        return (i, j) if len(self.shape) == 2 else (i, j, int(layer))


def layout_for(section: Section) -> Layout:
    if len(section.shape) not in (2, 3):
        raise ValueError(f"a scene shows a section (2 axes) or a stack (3), got {len(section.shape)} axes")
    return Layout(tuple(section.shape))


def _layer_view(section: Section, name: str, layer: int | None):
    arr = section[name]
    if arr.ndim >= 3 and len(section.shape) == 3:
        return arr[:, :, layer or 0]
    return arr


@dataclass
class MarkerSet:
    """One stability class on one layer: ``positions (N, 3)``, grid ``indices (N, ndim)``."""

    key: str
    name: str
    glyph: str
    color: tuple[int, int, int]
    positions: np.ndarray
    indices: np.ndarray
    detail: str = "fine"  # the glyph mesh's level of detail (Layout.detail)


def class_markers(section: Section, layout: Layout, layer: int = 0) -> list[MarkerSet]:
    """One MarkerSet per stability class present on the layer (classes in code order)."""
    cls = _layer_view(section, "stability", layer)
    out = []
    for c in StabilityClass.classes():
        key = c.key
        i, j = np.nonzero(cls == c)
        if i.size == 0:
            continue
        idx = np.stack([i, j], axis=1) if len(section.shape) == 2 else np.stack([i, j, np.full_like(i, layer)], axis=1)
        st = CLASS_STYLE[key]
        out.append(MarkerSet(key, st.name, st.glyph, st.color, layout.positions(i, j, layer), idx, layout.detail))
    return out


def level_markers(section: Section, layout: Layout, variable: str, layer: int = 0) -> list[MarkerSet]:
    """One MarkerSet (a disc) per handling-qualities level present among the attainable points of
    the layer: ``variable`` is hq_short_period or hq_dutch_roll (0 not assessed, 1-3, 4 worse)."""
    from aeset.engine.handling import LEVEL_NAMES

    from .style import HQ_COLORS

    lv = _layer_view(section, variable, layer)
    att = _layer_view(section, "status", layer) == Status.ATTAINABLE
    out = []
    for level, name in enumerate(LEVEL_NAMES):
        i, j = np.nonzero(att & (lv == level))
        if i.size == 0:
            continue
        idx = np.stack([i, j], axis=1) if len(section.shape) == 2 else np.stack([i, j, np.full_like(i, layer)], axis=1)
        out.append(MarkerSet(f"level{level}", name, "disc", HQ_COLORS[level], layout.positions(i, j, layer), idx,
                             layout.detail))
    return out


def layer_points(section: Section, layout: Layout, layer: int = 0, colouring: str = "class"):
    """Every attainable point of a layer as one dot each, for a stack's faint layers: (positions
    (N, 3), colours (N, 3) uint8) by stability class or, for a level ``colouring``, by level."""
    att = _layer_view(section, "status", layer) == Status.ATTAINABLE
    if colouring == "class":
        cls = _layer_view(section, "stability", layer)
        table = {int(c): CLASS_STYLE[c.key].color for c in StabilityClass.classes()}
        keys = cls
    else:
        from .style import HQ_COLORS

        table, keys = HQ_COLORS, _layer_view(section, colouring, layer)
    att &= np.isin(keys, list(table))
    i, j = np.nonzero(att)
    colors = np.array([table[int(c)] for c in keys[i, j]], dtype=np.uint8).reshape(-1, 3)
    return layout.positions(i, j, layer), colors


def unattainable_points(section: Section, layout: Layout, layer: int = 0) -> np.ndarray:
    """(N, 3) positions of unattainable grid points (drawn faint)."""
    st = _layer_view(section, "status", layer)
    i, j = np.nonzero(st != Status.ATTAINABLE)
    return layout.positions(i, j, layer)


def boundary_points(section: Section, layout: Layout, layer: int = 0):
    """Unattainable points next to an attainable one (4-neighbours in the layer), with the
    variable that stopped the trim.  Returns (positions (N, 3), colors (N, 3) uint8,
    groups list of LIMIT_COLORS keys).  Points without a limiting variable (not converged)
    are left out: they carry no reading of the boundary."""
    lim = _layer_view(section, "limit", layer).astype(int)
    i, j = np.nonzero(boundary_mask(section, layer if len(section.shape) == 3 else None))
    names = list(section.states + section.controls)
    groups = [limit_group(names[k]) for k in lim[i, j]]
    colors = np.array([LIMIT_COLORS[g] for g in groups], dtype=np.uint8).reshape(-1, 3)
    return layout.positions(i, j, layer), colors, groups


def _same(a, b, tol=1e-9) -> bool:
    if a is None or b is None:
        return a is None and b is None
    try:
        return abs(float(a) - float(b)) <= tol * max(1.0, abs(float(a)), abs(float(b)))
    except (TypeError, ValueError):
        return a == b


def line_in_section(section: Section, line: Section) -> int | None:
    """The layer of ``section`` whose plane holds ``line`` (a 1-axis Section), or None.

    Same aircraft, system, constraints, flight condition, x_cg and rotor; the line runs along
    one of the two in-plane axes; its fixed value of the other in-plane axis lies inside that
    axis; each of the section's fixed values is the line's; a stack's axis value is a layer's.
    """
    if len(line.shape) != 1 or len(section.shape) not in (2, 3):
        return None
    sa, la = section.attrs, line.attrs
    if (sa.get("aircraft"), sa.get("system"), tuple(sa.get("constraints") or ())) != \
            (la.get("aircraft"), la.get("system"), tuple(la.get("constraints") or ())):
        return None
    sc, lc = sa.get("condition") or {}, la.get("condition") or {}
    if not all(_same(sc.get(k), lc.get(k)) for k in ("altitude", "mach")):
        return None
    if not (_same(sa.get("x_cg"), la.get("x_cg")) and _same(sa.get("h_x"), la.get("h_x"))):
        return None
    along = line.axes[0].name
    names = [a.name for a in section.axes[:2]]
    if along not in names:
        return None
    lfixed = dict(la.get("fixed") or {})
    other = section.axes[1 - names.index(along)]
    v = lfixed.get(other.name)
    lo, hi = float(np.min(other.values)), float(np.max(other.values))
    if v is None or not lo - 1e-9 <= float(v) <= hi + 1e-9:
        return None
    for k, sv in (sa.get("fixed") or {}).items():
        if k not in lfixed or not _same(lfixed[k], sv):
            return None
    if len(section.shape) == 2:
        return 0
    stack = section.axes[2]
    v = lfixed.get(stack.name)
    if v is None:
        return None
    hits = [k for k, sv in enumerate(stack.values) if _same(sv, v)]
    return hits[0] if hits else None


def alternate_points(section: Section, layout: Layout, layer: int = 0) -> np.ndarray:
    """(N, 3) positions of the grid points of ``layer`` where another equilibrium was found."""
    idx = {tuple(int(v) for v in a["index"]) for a in section.alternates}
    if len(section.shape) == 3:
        idx = {i[:2] for i in idx if i[2] == layer}
    if not idx:
        return np.zeros((0, 3))
    ij = np.array(sorted(idx))
    return layout.positions(ij[:, 0], ij[:, 1], layer)


def title_position(layout: Layout) -> tuple[float, float, float]:
    """Where the scene's title sits: above the top edge of the top layer, centred."""
    dy = layout.spacing[1]
    return (layout.extent / 2, layout.extent + 0.6 * dy + 0.35, layout.z(layout.layers - 1))


def line_points(section: Section, layout: Layout, line: Section):
    """Where ``line``'s points lie over the section: (positions (N, 3), attainable (N,) bool),
    only the points inside the section's ranges, at their exact values (not rounded to grid
    nodes); None if the section's plane does not hold the line (``line_in_section``)."""
    k = line_in_section(section, line)
    if k is None:
        return None
    along = line.axes[0].name
    names = [a.name for a in section.axes[:2]]
    d = names.index(along)
    fixed = dict(line.attrs.get("fixed") or {})
    coords = [None, None]
    coords[d] = np.asarray(line.axes[0].values, dtype=float)
    coords[1 - d] = np.full(coords[d].shape, float(fixed[names[1 - d]]))
    frac = []
    inside = np.ones(coords[d].shape, dtype=bool)
    for c, ax in zip(coords, section.axes[:2]):
        v0, v1 = float(ax.values[0]), float(ax.values[-1])
        f = (c - v0) / (v1 - v0) if v1 != v0 else np.zeros_like(c)
        inside &= (f >= -1e-9) & (f <= 1 + 1e-9)
        frac.append(f)
    pos = np.stack([frac[0] * layout.extent, frac[1] * layout.extent, np.full(frac[0].shape, layout.z(k))], axis=1)
    att = line.attainable
    return pos[inside], att[inside]


# -- axes -----------------------------------------------------------------------------------

def axis_title(name: str) -> str:
    """'alpha (deg)', 'omega_v (deg/s)', 'mach', 'altitude (m)'."""
    _, unit = display_value(name, 1.0)
    return f"{name} ({unit.strip()})" if unit.strip() else name


def nice_ticks(lo: float, hi: float, target: int = 5) -> np.ndarray:
    """Round tick values inside [lo, hi] (display units)."""
    span = hi - lo
    if not span > 0:
        return np.array([lo])
    raw = span / target
    mag = 10 ** math.floor(math.log10(raw))
    step = min((m * mag for m in (1, 2, 2.5, 5, 10) if m * mag >= raw), default=10 * mag)
    start = math.ceil(lo / step - 1e-9) * step
    return np.arange(start, hi + step * 1e-9, step)


def axis_ticks(section: Section, layout: Layout):
    """Tick labels and the frame of the section plane.

    Returns (labels, segments): labels a list of (text, position (3,), anchor); segments
    (S, 2, 3) line segments (the frame of layer 0 and the tick marks)."""
    labels, segs = [], []
    ext = layout.extent
    dx, dy = layout.spacing
    pad = 0.6 * max(dx, dy)
    z = layout.z(0)
    x0, x1, y0, y1 = -pad, ext + pad, -pad, ext + pad
    segs += [[[x0, y0, z], [x1, y0, z]], [[x1, y0, z], [x1, y1, z]], [[x1, y1, z], [x0, y1, z]],
             [[x0, y1, z], [x0, y0, z]]]
    for d, ax in enumerate(section.axes[:2]):
        vals = np.array([display_value(ax.name, v)[0] for v in ax.values])
        lo, hi = float(vals[0]), float(vals[-1])
        for t in nice_ticks(lo, hi):
            frac = (t - lo) / (hi - lo) if hi > lo else 0.0
            s = frac * ext
            text = f"{t:g}"
            if d == 0:
                labels.append((text, np.array([s, y0 - 0.25, z]), "top-center"))
                segs.append([[s, y0, z], [s, y0 - 0.15, z]])
            else:
                labels.append((text, np.array([x0 - 0.25, s, z]), "center-right"))
                segs.append([[x0, s, z], [x0 - 0.15, s, z]])
        title = axis_title(ax.name)
        if d == 0:
            labels.append((title, np.array([ext / 2, y0 - 1.0, z]), "top-center"))
        else:
            labels.append((title, np.array([x0 - 1.4, ext / 2, z]), "center-right"))
    if len(section.axes) == 3:
        ax = section.axes[2]
        for k, v in enumerate(ax.values):
            shown, unit = display_value(ax.name, float(v))
            # non-breaking spaces: a layer label never wraps ("omega_v = -" / "150 deg/s")
            text = f"{ax.name} = {shown:.4g}{unit}".replace(" ", "\u00a0")
            labels.append((text, np.array([x1 + 0.3, y1, layout.z(k)]), "center-left"))
            if k > 0:  # each layer's own frame, so a layer reads as a plane of its own
                z = layout.z(k)
                segs += [[[x0, y0, z], [x1, y0, z]], [[x1, y0, z], [x1, y1, z]], [[x1, y1, z], [x0, y1, z]],
                         [[x0, y1, z], [x0, y0, z]]]
    return labels, np.asarray(segs, dtype=np.float32)


__all__ = ["Layout", "layout_for", "MarkerSet", "class_markers", "layer_points", "curve_segments", "surface_meshes", "unattainable_points", "boundary_points",
           "axis_ticks", "alternate_points", "title_position", "line_in_section", "line_points", "axis_title", "nice_ticks", "EXTENT"]
