"""Readings of a computed section: boundary points, class and limit counts, mirror symmetry,
attainable extents, line ends and event summaries.

Pure functions of a ``Section`` (no plotting); the explorer and the paper comparison (``scripts/paper_findings.py``)
use them, so a figure, the explorer and a sentence in the docs read a section the same way.
Values are SI and radians like the section's; a 2-D section is read directly, a stack's layer
with ``layer``.  A limiting variable is grouped as its control's name or as "state"
(``limit_group``).
"""
from __future__ import annotations

from collections import Counter

import numpy as np

from .section import Section
from .stability import StabilityClass, unstable_counts
from .status import Status

CONTROLS = ("elevator", "aileron", "rudder", "throttle")


def limit_group(name: str) -> str:
    """A limiting variable's group: the control's own name, or 'state' for any state."""
    return name if name in CONTROLS else "state"


def _layer(sec: Section, name: str, layer: int | None) -> np.ndarray:
    arr = sec[name]
    return arr[:, :, layer] if (layer is not None and len(sec.shape) == 3) else arr


def attainable(sec: Section, layer: int | None = None) -> np.ndarray:
    return _layer(sec, "status", layer) == Status.ATTAINABLE


def boundary_mask(sec: Section, layer: int | None = None) -> np.ndarray:
    """(n0, n1) bool: unattainable points 4-next to an attainable one that have a limiting
    variable (a not-converged point carries no reading of the boundary)."""
    att = attainable(sec, layer)
    near = np.zeros_like(att)
    near[1:, :] |= att[:-1, :]
    near[:-1, :] |= att[1:, :]
    near[:, 1:] |= att[:, :-1]
    near[:, :-1] |= att[:, 1:]
    return near & ~att & (_layer(sec, "limit", layer) >= 0)


def limit_groups(sec: Section, layer: int | None = None) -> np.ndarray:
    """Object array of each point's limit group ('' where no limiting variable)."""
    names = np.array([""] + [limit_group(n) for n in sec.states + sec.controls], dtype=object)
    return names[_layer(sec, "limit", layer).astype(int) + 1]


def boundary_counts(sec: Section, layer: int | None = None) -> Counter:
    """How many boundary points each limit group stops."""
    return Counter(limit_groups(sec, layer)[boundary_mask(sec, layer)].tolist())


def class_counts(sec: Section, mask: np.ndarray | None = None) -> Counter:
    """Attainable points per class label (within ``mask``), in the order the classes first occur
    (C order); counted in numpy (the live explorer's legend recounts at every drag step)."""
    cl = np.asarray(sec["stability"] if mask is None else sec["stability"][mask]).ravel()
    codes, first, n = np.unique(cl[cl >= 0], return_index=True, return_counts=True)
    return Counter({StabilityClass(int(codes[i])).label: int(n[i]) for i in np.argsort(first)})


def count_class(sec: Section, cls: StabilityClass, mask: np.ndarray | None = None) -> int:
    cl = sec["stability"] if mask is None else sec["stability"][mask]
    return int(np.sum(cl == cls))


def oscillatory_unstable(eigenvalues: np.ndarray) -> np.ndarray:
    """True for each row of eigenvalues (..., n) with at least one unstable complex pair."""
    return unstable_counts(eigenvalues)[1] >= 1


def oscillatory_unstable_mask(sec: Section) -> np.ndarray:
    """Per grid point: attainable with an unstable complex pair."""
    out = np.zeros(sec.shape, dtype=bool)
    att = sec.attainable
    out[att] = oscillatory_unstable(sec["eigenvalues"][att])
    return out


def edge_points(sec: Section, along: int, side: int, rows=None) -> list[tuple[int, int]]:
    """The last attainable point of each grid line along axis ``along`` (0 or 1) of a 2-D section,
    at its high (side=+1) or low (-1) end, as (i, j) grid indices; lines with none are left out.
    ``rows``: indices along the other axis to read (default all)."""
    att = sec.attainable if along == 1 else sec.attainable.T
    out = []
    for r in range(att.shape[0]) if rows is None else rows:
        idx = np.flatnonzero(att[r])
        if idx.size:
            k = int(idx.max() if side > 0 else idx.min())
            out.append((r, k) if along == 1 else (k, r))
    return out


def edge_limits(sec: Section, along: int, side: int, rows=None) -> list[tuple[int, str]]:
    """What stops each grid line along axis ``along`` beyond its last attainable point (see
    ``edge_points``): [(index along the other axis, limit group)], the group 'not converged' if that
    point has no limiting variable, 'grid edge' if the line reaches the grid's end."""
    groups = limit_groups(sec)
    n = sec.shape[along]
    out = []
    for i, j in edge_points(sec, along, side, rows):
        k = (j if along == 1 else i) + (1 if side > 0 else -1)
        row = i if along == 1 else j
        if 0 <= k < n:
            out.append((row, groups[(i, k) if along == 1 else (k, j)] or "not converged"))
        else:
            out.append((row, "grid edge"))
    return out


def side_limits(sec: Section, along: int, side: int, rows=None) -> Counter:
    """How many grid lines along axis ``along`` each limit group stops at that end (``edge_limits``)."""
    return Counter(g for _, g in edge_limits(sec, along, side, rows))


def both_side_limits(sec: Section, along: int, rows=None) -> Counter:
    """``side_limits`` of both ends together: what bounds the set along that axis."""
    return side_limits(sec, along, +1, rows) + side_limits(sec, along, -1, rows)


def edge_state(sec: Section, along: int, side: int, state: str, rows=None) -> np.ndarray:
    """|state| (SI) at each ``edge_points`` point: e.g. alpha and bank angle along an envelope's edge."""
    k = sec.states.index(state)
    pts = edge_points(sec, along, side, rows)
    return np.array([abs(float(sec["x"][i, j, k])) for i, j in pts])


def attainable_extent(sec: Section, axis: int, mask: np.ndarray | None = None) -> tuple[float, float]:
    """(min, max) of axis ``axis``'s values over the attainable points (within mask); NaN if none."""
    att = sec.attainable if mask is None else sec.attainable & mask
    other = tuple(d for d in range(att.ndim) if d != axis)
    v = sec.axes[axis].values[att.any(axis=other)]
    return (float(v.min()), float(v.max())) if v.size else (float("nan"), float("nan"))


def max_abs_attainable(sec: Section, along: int, rows_mask: np.ndarray) -> tuple[float, float]:
    """(largest positive value, largest negative magnitude) of axis ``along`` (0 or 1) over the
    attainable points whose other-axis value is selected by ``rows_mask``; 0 for a side with none."""
    att = sec.attainable if along == 1 else sec.attainable.T
    v = sec.axes[along].values
    cols = np.flatnonzero(att[rows_mask].any(axis=0))
    if cols.size == 0:
        return float("nan"), float("nan")
    pos, neg = v[cols][v[cols] > 0], v[cols][v[cols] < 0]
    return (float(pos.max()) if pos.size else 0.0), (float(-neg.min()) if neg.size else 0.0)


def mirror_asymmetry(sec: Section, axis: int, mask: np.ndarray | None = None) -> tuple[int, int]:
    """(points whose attainability differs from their mirror image across the middle of axis
    ``axis``, points attainable in either): 0 differing for a set symmetric in that axis
    (e.g. beta -> -beta).  ``mask`` selects rows along the other axis of a 2-D section."""
    att = sec.attainable
    mirror = np.flip(att, axis=axis)
    if mask is not None:
        att, mirror = (att[mask], mirror[mask]) if axis == 1 else (att[:, mask], mirror[:, mask])
    return int(np.sum(att != mirror)), int(np.sum(att | mirror))


def line_ends(line: Section) -> list[tuple[str, str | None, str | None]]:
    """What stops a line at its low and high end: [(end, variable or None, 'min'/'max' or None)],
    variable None where the attainable part reaches the grid's end."""
    att = line.attainable
    idx = np.flatnonzero(att)
    if idx.size == 0:
        return []
    names = line.limiting_variable()
    out = []
    for j, end in ((idx.min() - 1, "low"), (idx.max() + 1, "high")):
        if 0 <= j < att.size and names[j]:
            out.append((end, names[j], {1: "max", -1: "min"}.get(int(line["limit_side"][j]))))
        else:
            out.append((end, None, None))
    return out


def events(line: Section, kind: str | None = None) -> list[tuple[str, float, str | None]]:
    """The line's located events as (type, parameter value SI, limiting variable or None),
    in order along the line; only those of ``kind`` if given."""
    return [(e["type"], float(e["value"]), e.get("variable")) for e in line.events
            if kind is None or e["type"] == kind]


def event_values(line: Section, kind: str) -> list[float]:
    return [v for _, v, _ in events(line, kind)]


def nearest(values, v: float) -> int:
    return int(np.argmin(np.abs(np.asarray(values) - v)))


def real_unstable(eigenvalues: np.ndarray, *, tol: float = 1e-9) -> np.ndarray:
    """The real unstable eigenvalues of one point, (k,)."""
    ev = np.asarray(eigenvalues)
    return ev[(np.abs(ev.imag) <= tol) & (ev.real > tol)].real


def unstable_eigenvalues(eigenvalues: np.ndarray, *, tol: float = 1e-9) -> np.ndarray:
    """One point's unstable eigenvalues, a complex pair once (its Im >= 0 member), by Re descending."""
    ev = np.asarray(eigenvalues)
    out = ev[(ev.real > tol) & (ev.imag >= -tol) & ~((np.abs(ev.imag) <= tol) & (ev.imag < 0))]
    return out[np.argsort(-out.real)]


# -- masks and counts over a 2-D section's grid -----------------------------------------------

def band(values, lo: float | None = None, hi: float | None = None, *, closed: str = "neither",
         absolute: bool = False) -> np.ndarray:
    """Bool per value: between lo and hi (None: no bound); ``closed`` 'neither', 'left', 'right' or
    'both' says which bounds belong to the band; ``absolute`` compares the magnitudes."""
    v = np.abs(np.asarray(values)) if absolute else np.asarray(values)
    m = np.ones(v.shape, bool)
    if lo is not None:
        m &= (v >= lo) if closed in ("left", "both") else (v > lo)
    if hi is not None:
        m &= (v <= hi) if closed in ("right", "both") else (v < hi)
    return m


def axis_band(sec: Section, axis: int, lo: float | None = None, hi: float | None = None, *,
              closed: str = "neither", absolute: bool = False) -> np.ndarray:
    """Grid-shaped mask of the points whose axis-``axis`` value lies in ``band(lo, hi)`` (SI)."""
    return _spread_along(sec, axis, band(sec.axes[axis].values, lo, hi, closed=closed, absolute=absolute))


def axis_index_mask(sec: Section, axis: int, k: int) -> np.ndarray:
    """Grid-shaped mask of the grid line at index ``k`` of axis ``axis``."""
    m = np.zeros(sec.shape[axis], bool)
    m[k] = True
    return _spread_along(sec, axis, m)


def _spread_along(sec: Section, axis: int, m: np.ndarray) -> np.ndarray:
    shape = [1] * len(sec.shape)
    shape[axis] = m.size
    return np.broadcast_to(m.reshape(shape), sec.shape)


def unstable_mask(sec: Section) -> np.ndarray:
    """Attainable points of any class but stable."""
    return sec.attainable & (sec["stability"] != StabilityClass.STABLE)


def status_mask(sec: Section, status: Status) -> np.ndarray:
    return sec["status"] == status


def spread(values) -> tuple[float, float, float]:
    """(min, median, max) of some values (NaN for none)."""
    v = np.asarray(values, dtype=float)
    return (float(v.min()), float(np.median(v)), float(v.max())) if v.size else (float("nan"),) * 3


def control_extent(sec: Section, control: str) -> tuple[float, float]:
    """(min, max) of a trim control (SI) over the attainable points."""
    u = sec["u"][sec.attainable][:, sec.controls.index(control)]
    return (float(u.min()), float(u.max())) if u.size else (float("nan"), float("nan"))


def smallest_abs(sec: Section, axis: int, mask: np.ndarray) -> float:
    """The smallest |value| of axis ``axis`` among the grid points of ``mask`` (NaN if none)."""
    other = tuple(d for d in range(mask.ndim) if d != axis)
    v = np.abs(sec.axes[axis].values[np.asarray(mask).any(axis=other)])
    return float(v.min()) if v.size else float("nan")


def count_attainable(sec: Section, mask: np.ndarray | None = None) -> int:
    att = sec.attainable
    return int(np.sum(att if mask is None else att & mask))


def count_oscillatory_unstable(sec: Section, mask: np.ndarray | None = None) -> int:
    """Attainable points (within mask) with an unstable complex pair."""
    m = oscillatory_unstable_mask(sec)
    return int(np.sum(m if mask is None else m & mask))


def count_status(sec: Section, status: Status, mask: np.ndarray | None = None) -> int:
    st = sec["status"] == status
    return int(np.sum(st if mask is None else st & mask))


def axis_extent_where(sec: Section, axis: int, mask: np.ndarray) -> tuple[float, float]:
    """(min, max) of axis ``axis``'s values over the grid points of ``mask``; NaN if none."""
    other = tuple(d for d in range(mask.ndim) if d != axis)
    v = sec.axes[axis].values[np.asarray(mask).any(axis=other) if other else np.asarray(mask)]
    return (float(v.min()), float(v.max())) if v.size else (float("nan"), float("nan"))


def stable_by_sign(sec: Section, axis: int) -> tuple[int, int, int, int]:
    """(stable, attainable) at negative, then at positive values of axis ``axis``: e.g. left and
    right turns, whose difference is the engine rotors' gyroscopic term."""
    neg, pos = axis_band(sec, axis, hi=0.0), axis_band(sec, axis, lo=0.0)
    stable = sec["stability"] == StabilityClass.STABLE
    return (int(np.sum(stable & neg)), count_attainable(sec, neg), int(np.sum(stable & pos)), count_attainable(sec, pos))


def attainable_agreement(a: Section, b: Section) -> int:
    """Grid points where two sections on the same grid agree on attainability."""
    return int(np.sum(a.attainable == b.attainable))


def curve_summary(curves) -> dict[str, tuple[int, int, int]]:
    """Per curve kind (engine.boundaries.KINDS): (curves, vertices, vertices on a table breakpoint)."""
    out = {}
    for c in curves:
        n, v, k = out.get(c.kind, (0, 0, 0))
        out[c.kind] = (n + 1, v + len(c.points), k + int(np.sum(c.kink)))
    return out


def curve_vertices_on(curves, kind: str, axis: int, value: float, tol: float) -> list[tuple[float, bool]]:
    """Vertices of the curves of ``kind`` within ``tol`` of the grid line axis ``axis`` = value (SI):
    sorted (the other coordinate, on a breakpoint)."""
    return sorted((float(c.points[i, 1 - axis]), bool(c.kink[i])) for c in curves if c.kind == kind
                  for i in range(len(c.points)) if abs(c.points[i, axis] - value) <= tol)


def class_label(code) -> str:
    """A stability class's label, 'unattainable' for the code of an unattainable point."""
    return "unattainable" if int(code) < 0 else StabilityClass(int(code)).label


__all__ = ["limit_group", "attainable", "boundary_mask", "limit_groups", "boundary_counts", "class_counts",
           "count_class", "oscillatory_unstable", "oscillatory_unstable_mask", "edge_points", "edge_limits",
           "side_limits", "both_side_limits", "edge_state", "attainable_extent", "max_abs_attainable",
           "mirror_asymmetry", "line_ends", "events", "event_values", "nearest", "real_unstable",
           "unstable_eigenvalues", "band", "axis_band", "axis_index_mask", "unstable_mask", "status_mask",
           "spread", "control_extent", "smallest_abs", "count_attainable", "count_oscillatory_unstable", "count_status",
           "axis_extent_where", "stable_by_sign", "attainable_agreement", "curve_summary", "curve_vertices_on", "class_label", "CONTROLS"]
