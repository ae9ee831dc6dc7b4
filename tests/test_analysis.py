"""engine/analysis.py on its own: sections built by hand where every answer is known by
construction (and checked against a plain loop), and one computed section whose symmetry is
a property of its aircraft."""
from collections import Counter

import numpy as np
import pytest

from aeset.engine import analysis as an
from aeset.engine.compute import AxisSpec, SectionSpec, compute
from aeset.engine.section import Axis, Section
from aeset.engine.stability import StabilityClass
from aeset.engine.status import Status
from aeset.engine.units import DEG

STATES = ("p", "q", "r", "alpha", "beta")
CONTROLS = ("elevator", "aileron", "rudder")
NAMES = STATES + CONTROLS


def synthetic(att: np.ndarray, limit: np.ndarray | None = None, stability=None, x0=None, x1=None) -> Section:
    """A 2-D section with the given attainable mask; unattainable points are control-saturated
    with ``limit`` (index into NAMES, -1: not converged)."""
    n0, n1 = att.shape
    limit = np.full(att.shape, 7) if limit is None else limit
    status = np.where(att, Status.ATTAINABLE, np.where(limit >= 0, Status.CONTROL_SATURATED, Status.NOT_CONVERGED))
    stab = np.where(att, StabilityClass.STABLE if stability is None else stability, StabilityClass.NOT_CLASSIFIED)
    ev = np.full(att.shape + (5,), -1.0 + 0j)
    data = {"status": status.astype(np.int8), "stability": stab.astype(np.int8),
            "limit": np.where(att, -1, limit).astype(np.int8), "limit_side": np.where(att, 0, 1).astype(np.int8),
            "limit_value": np.zeros(att.shape), "eigenvalues": ev}
    axes = [Axis("alpha", np.linspace(-10, 30, n0) * DEG if x0 is None else x0, "rad"),
            Axis("beta", np.linspace(-20, 20, n1) * DEG if x1 is None else x1, "rad")]
    return Section(axes=axes, states=STATES, controls=CONTROLS, data=data)


def disc(n0=9, n1=11, r=3.2):
    i, j = np.meshgrid(np.arange(n0) - (n0 - 1) / 2, np.arange(n1) - (n1 - 1) / 2, indexing="ij")
    return i * i + j * j <= r * r


def test_boundary_mask_is_the_ring_around_the_set():
    att = disc()
    rng = np.random.default_rng(0)
    limit = rng.choice([-1, 5, 6, 7, 3], size=att.shape)
    sec = synthetic(att, limit)
    expected = np.zeros_like(att)
    for i in range(att.shape[0]):
        for j in range(att.shape[1]):
            nb = [(i + di, j + dj) for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1))
                  if 0 <= i + di < att.shape[0] and 0 <= j + dj < att.shape[1]]
            expected[i, j] = (not att[i, j]) and limit[i, j] >= 0 and any(att[a, b] for a, b in nb)
    got = an.boundary_mask(sec)
    assert np.array_equal(got, expected) and got.sum() > 10
    groups = {5: "elevator", 6: "aileron", 7: "rudder", 3: "state"}
    assert an.boundary_counts(sec) == Counter(groups[int(k)] for k in limit[expected])


def test_side_limits_and_extents():
    att = np.zeros((4, 6), bool)
    att[0, 1:4] = True  # row 0: attainable 1..3, stopped at 4 (aileron) and 0 (rudder)
    att[1, 2:] = True  # row 1: reaches the high grid edge
    att[3, 0:2] = True  # row 3: reaches the low grid edge, stopped at 2 (not converged)
    limit = np.full(att.shape, 7)
    limit[0, 4] = 6
    limit[3, 2] = -1
    sec = synthetic(att, limit)
    assert an.side_limits(sec, 1, +1) == Counter({"aileron": 1, "grid edge": 1, "not converged": 1})
    assert an.side_limits(sec, 1, -1) == Counter({"rudder": 2, "grid edge": 1})
    assert an.side_limits(sec, 1, +1, rows=[0]) == Counter({"aileron": 1})
    b = sec.axes[1].values
    assert an.attainable_extent(sec, 1) == (b[0], b[-1])
    assert an.attainable_extent(sec, 1, mask=np.array([True, False, False, False])[:, None]) == (b[1], b[3])
    # row 0 holds beta = b[1] < 0 .. b[3] > 0: the largest of each sign
    assert b[1] < 0 < b[3]
    assert an.max_abs_attainable(sec, 1, np.array([True, False, False, False])) == (b[3], -b[1])
    pos, neg = an.max_abs_attainable(sec, 1, np.array([False, False, False, True]))
    assert pos == 0.0 and neg == pytest.approx(-b[0])


def test_mirror_asymmetry_counts_both_images():
    att = disc(9, 11)
    sec = synthetic(att)
    assert an.mirror_asymmetry(sec, 1) == (0, int(att.sum()))
    att2 = att.copy()
    att2[4, 0] = True  # one extra point at beta = -20: it and its empty mirror at +20 differ
    d, tot = an.mirror_asymmetry(synthetic(att2), 1)
    assert (d, tot) == (2, int(att.sum()) + 2)
    rows = np.zeros(9, bool)
    rows[:3] = True
    assert an.mirror_asymmetry(synthetic(att2), 1, rows) == (0, int(att[:3].sum()))


def test_class_counts_and_oscillatory():
    att = np.ones((2, 3), bool)
    stab = np.array([[0, 1, 2], [2, 4, 0]])
    sec = synthetic(att, stability=stab)
    assert an.class_counts(sec) == Counter({"stable": 2, "unstable focus": 2, "saddle": 1, "saddle-focus": 1})
    # in the order the classes first occur (C order), as a Counter over the points gave them
    assert list(an.class_counts(sec)) == ["stable", "saddle", "unstable focus", "saddle-focus"]
    part = synthetic(np.array([[True, False, True], [True, True, True]]), stability=stab)
    assert an.class_counts(part, mask=np.array([[True] * 3, [True, True, False]])) == Counter(
        {"stable": 1, "unstable focus": 2, "saddle-focus": 1})  # the unattainable and masked-out points not
    assert an.count_class(sec, StabilityClass.UNSTABLE_FOCUS, mask=np.array([[True] * 3, [False] * 3])) == 1
    ev = np.array([[-1, 0.5 + 2j, 0.5 - 2j], [0.3, -1 + 1j, -1 - 1j], [-1, -2, -3]], dtype=complex)
    assert an.oscillatory_unstable(ev).tolist() == [True, False, False]
    assert an.real_unstable(ev[1]).tolist() == [0.3]


def test_line_ends_and_events():
    att = np.array([False, True, True, True, False])
    line = Section(axes=[Axis("omega_v", np.linspace(0, 1, 5), "rad/s")], states=STATES, controls=CONTROLS,
                   data={"status": np.where(att, 0, 1).astype(np.int8), "limit": np.array([6, -1, -1, -1, 7], np.int8),
                         "limit_side": np.array([-1, 0, 0, 0, 1], np.int8)},
                   events=[{"type": "hopf", "value": 0.4}, {"type": "saturation", "value": 0.8, "variable": "rudder"}])
    assert an.line_ends(line) == [("low", "aileron", "min"), ("high", "rudder", "max")]
    assert an.events(line) == [("hopf", 0.4, None), ("saturation", 0.8, "rudder")]
    assert an.event_values(line, "saturation") == [0.8]


def test_a_symmetric_aircraft_gives_a_mirror_symmetric_section():
    """f18-harv is linear in beta, p, r, aileron and rudder (MODELS.md, aircraft A), so without
    rotor momentum it is left-right symmetric and alpha x beta at Omega_V = 0 is a mirror image of
    itself across beta = 0; with the rotor (h_x != 0) the gyroscopic moment may break it."""
    spec = SectionSpec("f18-harv", "reduced", ("alpha", "beta", "omega_v"),
                       (AxisSpec("alpha", -5 * DEG, 60 * DEG, 12), AxisSpec("beta", -20 * DEG, 20 * DEG, 11)),
                       fixed=(("omega_v", 0.0),), h_x=0.0)
    sec = compute(spec)
    d, tot = an.mirror_asymmetry(sec, 1)
    assert tot > 20 and d == 0
    # the class of every point equals its mirror's, and so do the boundary's limits
    assert np.array_equal(sec["stability"], sec["stability"][:, ::-1])
    flipped = Section(axes=sec.axes, states=sec.states, controls=sec.controls,
                      data={k: v[:, ::-1] for k, v in sec.data.items()})
    assert an.boundary_counts(sec) == an.boundary_counts(flipped)


def _loop_edges(att, along, side):
    """The last attainable point of each grid line, found by a plain loop."""
    out = []
    n_other = att.shape[1 - along]
    for r in range(n_other):
        line = att[r, :] if along == 1 else att[:, r]
        ks = [k for k in range(line.size) if line[k]]
        if ks:
            k = max(ks) if side > 0 else min(ks)
            out.append((r, k) if along == 1 else (k, r))
    return out


def test_edge_points_and_what_stops_each_line():
    att = disc(9, 11)
    att[0, 5] = att[8, 5] = True  # lines that reach the grid's low and high ends along axis 0
    rng = np.random.default_rng(1)
    limit = rng.choice([-1, 3, 5, 6, 7], size=att.shape)
    sec = synthetic(att, limit)
    groups = {5: "elevator", 6: "aileron", 7: "rudder", 3: "state", -1: "not converged"}
    for along in (0, 1):
        for side in (-1, 1):
            pts = an.edge_points(sec, along, side)
            assert pts == _loop_edges(att, along, side) and len(pts) > 3
            expected = []
            for i, j in pts:
                k = (j if along == 1 else i) + side
                nb = (i, k) if along == 1 else (k, j)
                inside = 0 <= k < att.shape[along]
                expected.append(((i if along == 1 else j), groups[int(limit[nb])] if inside else "grid edge"))
            assert an.edge_limits(sec, along, side) == expected
            assert an.side_limits(sec, along, side) == Counter(g for _, g in expected)
    assert ("grid edge" in an.side_limits(sec, 0, +1)) and ("grid edge" in an.side_limits(sec, 0, -1))
    assert an.both_side_limits(sec, 1) == an.side_limits(sec, 1, +1) + an.side_limits(sec, 1, -1)
    assert an.both_side_limits(sec, 1, rows=[4]) == Counter(g for r, g in an.edge_limits(sec, 1, 1) + an.edge_limits(sec, 1, -1)
                                                           if r == 4)


def test_edge_state_reads_the_state_at_the_edge_points():
    att = disc(9, 11)
    sec = synthetic(att)
    x = np.random.default_rng(2).normal(size=att.shape + (5,))
    sec.data["x"] = x
    pts = an.edge_points(sec, 0, +1)
    assert np.allclose(an.edge_state(sec, 0, +1, "beta"), [abs(x[i, j, 4]) for i, j in pts])
    assert an.spread([3.0, 1.0, 2.0, 10.0]) == (1.0, 2.5, 10.0)
    assert all(np.isnan(an.spread([])))


def test_bands_masks_and_counts():
    att = disc(9, 11)
    stab = np.where(np.arange(11)[None, :] < 5, StabilityClass.STABLE, StabilityClass.UNSTABLE_FOCUS) * np.ones((9, 1), int)
    sec = synthetic(att, stability=stab)
    a, b = sec.axes[0].values, sec.axes[1].values  # alpha -10..30 deg in 9, beta -20..20 deg in 11
    assert an.band(a, 0.0, 10 * DEG).tolist() == [(0 < v < 10 * DEG) for v in a]
    assert an.band(a, 0.0, 10 * DEG, closed="both").sum() == 3 and an.band(a, 0.0, 10 * DEG, closed="left").sum() == 2
    assert an.band(b, hi=8 * DEG, absolute=True, closed="right").tolist() == [abs(v) <= 8 * DEG + 1e-15 for v in b]
    m = an.axis_band(sec, 1, lo=0.0)
    assert m.shape == att.shape and np.array_equal(m, np.broadcast_to(b > 0, att.shape))
    col = an.axis_index_mask(sec, 1, 5)
    assert col.sum() == 9 and col[:, 5].all()
    # counts against plain numpy over the same masks
    assert an.count_attainable(sec, m) == int(np.sum(att & (b > 0)[None, :]))
    assert an.count_class(sec, StabilityClass.STABLE, an.axis_band(sec, 1, hi=0.0)) == int(np.sum(att[:, :5]))
    assert np.array_equal(an.unstable_mask(sec), att & (stab != StabilityClass.STABLE))
    st, n_neg, sp, n_pos = an.stable_by_sign(sec, 1)
    assert (st, n_neg, sp, n_pos) == (int(att[:, :5].sum()), int(att[:, :5].sum()), 0, int(att[:, 6:].sum()))
    lo, hi = an.axis_extent_where(sec, 0, att & col)
    rows = np.flatnonzero(att[:, 5])
    assert (lo, hi) == (a[rows.min()], a[rows.max()])
    assert an.smallest_abs(sec, 1, att & an.axis_band(sec, 1, lo=5 * DEG, absolute=True)) == pytest.approx(8 * DEG)
    assert an.count_status(sec, Status.ATTAINABLE) == int(att.sum())
    assert an.count_status(sec, Status.CONTROL_SATURATED, an.status_mask(sec, Status.CONTROL_SATURATED)) == int((~att).sum())
    other = synthetic(att[:, ::-1])
    assert an.attainable_agreement(sec, other) == int(np.sum(att == att[:, ::-1]))
    assert an.class_label(-1) == "unattainable" and an.class_label(StabilityClass.SADDLE) == "saddle"


def test_unstable_eigenvalues_lists_a_pair_once_and_the_control_extent():
    ev = np.array([-1.0, 0.2 + 1j, 0.2 - 1j, 0.7, -0.5 + 2j, -0.5 - 2j], dtype=complex)
    got = an.unstable_eigenvalues(ev)
    assert got.tolist() == [0.7, 0.2 + 1j]
    att = disc(9, 11)
    sec = synthetic(att)
    u = np.random.default_rng(3).normal(size=att.shape + (3,))
    sec.data["u"] = u
    assert an.control_extent(sec, "aileron") == (u[att][:, 1].min(), u[att][:, 1].max())
    osc = synthetic(att)
    pair = np.array([0.3 + 1j, 0.3 - 1j, -1, -2, -3])  # an unstable complex pair where beta index > 7
    calm = np.array([-0.3 + 1j, -0.3 - 1j, -1, -2, 0.5])  # a real instability only elsewhere
    osc.data["eigenvalues"] = np.where(np.arange(11)[None, :, None] > 7, pair, calm) * np.ones(att.shape + (5,))
    assert an.count_oscillatory_unstable(osc) == int(att[:, 8:].sum())
