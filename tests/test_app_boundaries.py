"""Boundary curves and surfaces in the explorer: pure geometry (app/scene.py) and a real server
(the curves' line segments and the stack's translucent meshes reach the browser; the Boundaries
checkbox toggles them; the legend names them)."""
import time

import numpy as np
import pytest

from aeset.app import figures, scene
from aeset.app.style import CURVE_STYLE, LIMIT_COLORS, limit_group, rgb
from aeset.app.view import SURFACE_OPACITY
from conftest import settle  # the explorer and tab fixtures are conftest's


def test_curve_segments_sit_where_the_curve_points_are(ab_section_30x24):
    sec = ab_section_30x24
    lay = scene.layout_for(sec)
    segs = dict(scene.curve_segments(sec, lay))
    assert set(segs) == {c.kind for c in sec.curves}
    dx, dy = lay.spacing
    a0, a1 = sec.axes[0].values, sec.axes[1].values
    for kind, s in segs.items():
        pts = np.concatenate([c.points for c in sec.curves if c.kind == kind])
        # every segment end is a curve vertex mapped onto the grid's scene positions
        back0 = np.interp(s[:, :, 0].ravel() / dx, np.arange(a0.size), a0)
        back1 = np.interp(s[:, :, 1].ravel() / dy, np.arange(a1.size), a1)
        d = np.min(np.hypot(back0[:, None] - pts[None, :, 0], back1[:, None] - pts[None, :, 1]), axis=1)
        assert d.max() < 1e-6
        n_open = sum(len(c.points) - 1 + c.closed for c in sec.curves if c.kind == kind)
        assert 0 < len(s) <= n_open


def _dist_to_polyline(pts, line):
    a, b = line[:-1, None, :2], line[1:, None, :2]
    ab = b - a
    t = np.clip(np.sum((pts[None, :, :2] - a) * ab, axis=2) / np.maximum(np.sum(ab * ab, axis=2), 1e-300), 0, 1)
    near = a + t[..., None] * ab
    return np.min(np.hypot(*(pts[None, :, :2] - near).transpose(2, 0, 1)), axis=0)


def test_drawn_curves_leave_out_only_vertices_within_the_tolerance(ab_section_30x24):
    """Each curve is drawn through a subset of its vertices (both ends kept); every vertex left out
    lies within CURVE_TOLERANCE of the extent of the drawn line, and a curve of nearly collinear
    vertices is drawn in fewer segments."""
    from aeset.app.surfaces import CURVE_TOLERANCE, simplify

    sec = ab_section_30x24
    lay = scene.layout_for(sec)
    tol = CURVE_TOLERANCE * lay.extent
    dx, dy = lay.spacing
    for c in sec.curves:
        i = np.interp(c.points[:, 0], sec.axes[0].values, np.arange(sec.axes[0].values.size))
        j = np.interp(c.points[:, 1], sec.axes[1].values, np.arange(sec.axes[1].values.size))
        p = np.stack([i * dx, j * dy, np.zeros(i.shape)], axis=1)
        q = simplify(p, tol)
        np.testing.assert_array_equal(q[[0, -1]], p[[0, -1]])
        assert _dist_to_polyline(p, q).max() <= tol * (1 + 1e-9)
    # a straight run of 50 vertices with wiggles of a tenth of the tolerance: its two ends
    x = np.linspace(0.0, 5.0, 50)
    wiggly = np.stack([x, 1.0 + 0.1 * tol * np.sin(7 * x), np.zeros_like(x)], axis=1)
    np.testing.assert_array_equal(simplify(wiggly, tol), wiggly[[0, -1]])
    # a corner of three times the tolerance is kept
    bent = np.array([[0.0, 0, 0], [1.0, 3 * tol, 0], [2.0, 0, 0]])
    assert len(simplify(bent, tol)) == 3


def test_legend_names_the_boundary_kinds(ab_section_30x24):
    kinds = figures.boundary_kinds(ab_section_30x24)
    html = figures.legend_html({}, curves=kinds)
    for k in kinds:
        assert CURVE_STYLE[k][2] in html
    assert "curve" not in figures.legend_html({})


def test_curves_csv_holds_every_vertex(ab_section_30x24):
    import csv
    import io

    from aeset.app import exports

    sec = ab_section_30x24
    rows = list(csv.DictReader(io.StringIO(exports.curves_csv(sec).decode())))
    assert len(rows) == sum(len(c.points) for c in sec.curves)
    first = sec.curves[0]
    got = np.array([[float(r["alpha_deg"]), float(r["beta_deg"])] for r in rows if r["curve"] == "0"])
    np.testing.assert_allclose(got, np.degrees(first.points), rtol=1e-9)
    assert {r["kind"] for r in rows} == {c.kind for c in sec.curves}


def _names(client, kind):
    return {m["name"] for m in client.find(lambda m: m["type"] == kind)}


def test_curves_reach_the_browser_and_the_checkbox_hides_them(tab):  # noqa: F811
    client, s = tab
    s.set_form(compute=False, aircraft="f16-sl", axis0="alpha", axis1="beta")
    msg = s.set_range(0, -10.0, 45.0, 14)
    if msg.startswith("computing"):
        assert s.wait(30), s.message
    assert s.section.curves, s.message
    settle(client)
    sent = {n for n in _names(client, "LineSegmentsMessage") if n.startswith("/aeset/curves/")}
    assert sent == {f"/aeset/curves/{k}" for k in figures.boundary_kinds(s.section)}
    assert all(h.visible for h in s.view.boundaries)
    assert "attainability boundary" in s.panel.h_legend.content
    s.panel.h_curves.value = False
    s.set_view()
    assert s.view.boundaries and not any(h.visible for h in s.view.boundaries)
    assert "attainability boundary" not in s.panel.h_legend.content
    s.panel.h_curves.value = True
    s.set_view()
    assert all(h.visible for h in s.view.boundaries)
    assert s.export_curves().startswith("sent ") and s.last_download[0].endswith(".csv")


def test_a_stack_shows_translucent_surfaces(tab):  # noqa: F811
    client, s = tab
    s.panel.h_curves.value = True
    s.set_form(compute=False, aircraft="f16-sl", axis0="alpha", axis1="beta")
    assert s.set_stack("omega_v", -60.0, 60.0, 4) == "stack axis set"
    msg = s.set_range(0, -10.0, 45.0, 12)
    if msg.startswith("computing"):
        assert s.wait(40), s.message
    assert len(s.section.shape) == 3 and s.section.surfaces, s.message
    settle(client)
    t0 = time.monotonic()
    while time.monotonic() - t0 < 5:
        meshes = [m for m in client.find(lambda m: m["type"] == "MeshMessage") if m["name"].startswith("/aeset/surfaces/")]
        if meshes:
            break
        time.sleep(0.05)
    # one mesh per surface kind, the attainability surface one per limiting group
    want = {f"/aeset/surfaces/{kind}" + (f"/{g}" if g else "")
            for kind, g, _, _ in scene.surface_meshes(s.section, scene.layout_for(s.section))}
    assert {m["name"] for m in meshes} == want
    assert {n.split("/")[3] for n in want} == {x["kind"] for x in s.section.surfaces}
    assert all(abs(m["props"]["opacity"] - SURFACE_OPACITY) < 1e-9 for m in meshes)
    # the legend gives the colour of each limiting variable the surface is split into, in that colour
    groups = [n.split("/")[4] for n in want if n.startswith("/aeset/surfaces/attainability/")]
    assert groups and set(groups) == set(s.view.surface_groups)
    legend = s.panel.h_legend.content
    assert "attainability surface, where the trim is limited by" in legend
    for g in groups:
        if g in LIMIT_COLORS:
            assert f"color:{rgb(LIMIT_COLORS[g])};white-space:nowrap'>&#9632; {g}<" in legend, g
    s.panel.h_curves.value = False
    s.set_view()
    assert not any(h.visible for h in s.view.boundaries)
    assert "limited by" not in s.panel.h_legend.content


@pytest.fixture(scope="module")
def ab_stack():
    """A reduced f16-sl alpha x beta x omega_v stack with its level surfaces."""
    from aeset.engine.compute import AxisSpec, SectionSpec, compute
    from aeset.engine.units import DEG

    return compute(SectionSpec("f16-sl", "reduced", ("alpha", "beta", "omega_v"),
                               (AxisSpec("alpha", -10 * DEG, 45 * DEG, 30), AxisSpec("beta", -20 * DEG, 20 * DEG, 30),
                                AxisSpec("omega_v", -150 * DEG, 150 * DEG, 5))))


def test_the_attainability_surface_is_coloured_by_the_limit_that_bounds_it(ab_stack):
    """Every triangle of a limiting group's mesh lies where that group's limit stopped the trim:
    at the unattainable end of the grid edge of at least two of its three (unsimplified) corners."""
    from aeset.app import surfaces

    sec = ab_stack
    att = next(s for s in sec.surfaces if s["kind"] == "attainability")
    frac = np.stack([surfaces.fractional_index(a.values, att["vertices"][:, d]) for d, a in enumerate(sec.axes)], 1)
    vg = np.array(surfaces.vertex_limits(sec, frac), dtype=object)
    # each vertex lies on an edge of the cells' tetrahedra (monotone in every axis: from its floor
    # corner to its ceiling corner, the same fraction along each axis that changes) ...
    lo, hi = np.floor(frac + 1e-9).astype(int), np.ceil(frac - 1e-9).astype(int)
    t = frac - lo
    moving = hi > lo
    assert np.all(np.abs(np.where(moving, t, 0.0) - np.max(np.where(moving, t, 0.0), axis=1, keepdims=True) * moving) < 1e-6)
    # ... between an attainable and an unattainable grid point, whose limit names the vertex
    ok = sec.attainable
    assert all(ok[tuple(a)] != ok[tuple(b)] for a, b in zip(lo, hi) if tuple(a) != tuple(b))
    names = sec.states + sec.controls
    for v in range(0, len(frac), 97):
        a, b = tuple(lo[v]), tuple(hi[v])
        end = b if not ok[b] else a
        k = int(sec["limit"][end])
        assert vg[v] == (limit_group(names[k]) if k >= 0 else surfaces.UNKNOWN)
    groups = set(vg)
    assert len(groups - {surfaces.UNKNOWN}) >= 2, groups  # alpha x beta: more than one limit bounds the set
    lay = scene.layout_for(sec)
    meshes = [m for m in scene.surface_meshes(sec, lay) if m[0] == "attainability"]
    assert {g for _, g, _, _ in meshes} <= groups
    tri = sum(len(f) for _, _, _, f in meshes)
    assert tri < len(att["faces"])  # simplified
    # a simplified triangle's centroid sits among unsimplified vertices of its own group
    scale = np.array([*lay.spacing, lay.layer_gap])
    for _, g, v, f in meshes:
        c = v[f].mean(axis=1) / scale  # grid steps
        mine = frac[vg == g]
        d = np.min(np.linalg.norm(c[:, None, :] - mine[None, :, :], axis=2), axis=1)
        assert np.median(d) < 1.5 and d.max() < 4.0, (g, np.median(d), d.max())


def test_clustering_keeps_a_surface_where_it_was_with_fewer_triangles():
    """A sphere of radius 8 grid steps from marching tetrahedra, clustered on a 3-step lattice:
    every merged vertex stays within one lattice cell's diagonal of the sphere; no degenerate or
    repeated triangle."""
    from aeset.app.surfaces import cluster
    from aeset.engine.contours import isosurface

    n = 24
    g = np.arange(n, dtype=float)
    X, Y, Z = np.meshgrid(g, g, g, indexing="ij")
    v, f = isosurface(np.sqrt((X - 11.5) ** 2 + (Y - 11.5) ** 2 + (Z - 11.5) ** 2) - 8.0, (g, g, g))
    cells = np.array([3.0, 3.0, 3.0])
    cv, cf, origin = cluster(v, f, cells)
    assert len(cf) < len(f) / 4
    r = np.linalg.norm(cv - 11.5, axis=1)
    assert np.all(np.abs(r - 8.0) < np.linalg.norm(cells))
    assert np.all((cf[:, 0] != cf[:, 1]) & (cf[:, 1] != cf[:, 2]) & (cf[:, 0] != cf[:, 2]))
    assert len(np.unique(np.sort(cf, axis=1), axis=0)) == len(cf)
    assert np.all(origin < len(f))
