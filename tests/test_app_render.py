"""How the view draws a stack (app/view.py), on a real server: the highlighted layer as glyph
meshes, every other layer as one point cloud of washed-out dots (no translucent meshes, which
cost twice as much to draw in software WebGL), lines a thickness in screen pixels.  The dots
follow the Faint slider and the highlighted layer in place."""
import numpy as np
import pytest

from aeset.app import scene
from aeset.app.style import CLASS_STYLE
from aeset.engine.stability import StabilityClass
from aeset.engine.status import Status
from conftest import settle  # the explorer and tab fixtures are conftest's


@pytest.fixture()
def stack_tab(tab):  # noqa: F811
    client, s = tab
    s.set_form(compute=False, aircraft="f16-sl", axis0="alpha", axis1="beta")
    assert s.set_stack("omega_v", -60.0, 60.0, 4) == "stack axis set"
    msg = s.set_range(0, -10.0, 45.0, 12)
    if msg.startswith("computing"):
        assert s.wait(60), s.message
    assert len(s.section.shape) == 3, s.message
    settle(client)
    return client, s


def _washed(color, a):
    return np.rint(a * np.asarray(color, float) + (1 - a) * 255.0)


def test_other_layers_are_washed_dots_and_the_highlighted_layer_glyphs(stack_tab):
    client, s = stack_tab
    sec, view = s.section, s.view
    k0 = s.layer
    for k, d in enumerate(view.layers):
        if k == k0:
            assert d["classes"] and all(h.visible for h in d["classes"])
            assert d.get("faint") is None or not d["faint"].visible
            continue
        assert not any(h.visible for h in d["classes"])
        h = d["faint"]
        assert h.visible
        # viser draws a dot 2 point sizes wide: no wider than a glyph (2 radii), so neighbouring
        # dots never overlap (their pixels are the cost of a frame in software WebGL)
        assert 0.5 * view.layout.marker_radius <= h.point_size <= view.layout.marker_radius
        # one dot per attainable point of the layer, where the grid puts it, in its class colour
        # washed by the Faint strength
        att = sec["status"][:, :, k] == Status.ATTAINABLE
        assert len(h.points) == int(att.sum())
        i, j = np.nonzero(att)
        np.testing.assert_allclose(h.points[:, :2], view.layout.positions(i, j, k)[:, :2], atol=0.01)  # float16 on the wire
        cls = sec["stability"][:, :, k][i, j]
        want = np.array([_washed(CLASS_STYLE[StabilityClass(int(c)).key].color, view.options.faint) for c in cls])
        np.testing.assert_array_equal(h.colors, want)
    # no marker mesh is translucent
    assert all(getattr(h, "opacity", None) is None for d in view.layers for h in d["classes"])
    # the Faint slider recolours the dots in place (the same handles)
    k1 = (k0 + 1) % len(view.layers)
    h = view.layers[k1]["faint"]
    s.panel.h_faint.value = 0.6
    s.set_view()
    assert view.layers[k1]["faint"] is h
    i, j = np.nonzero(sec["status"][:, :, k1] == Status.ATTAINABLE)
    c0 = sec["stability"][:, :, k1][i[0], j[0]]
    np.testing.assert_array_equal(h.colors[0], _washed(CLASS_STYLE[StabilityClass(int(c0)).key].color, 0.6))
    # another highlighted layer: its glyphs shown, its dots hidden, the old one's dots shown
    s.set_layer(k1)
    assert all(x.visible for x in view.layers[k1]["classes"]) and not view.layers[k1]["faint"].visible
    assert not any(x.visible for x in view.layers[k0]["classes"]) and view.layers[k0]["faint"].visible


def test_lines_are_screen_pixels_thick(stack_tab):
    client, s = stack_tab
    settle(client)
    lines = [m for m in client.find(lambda m: m["type"] == "LineSegmentsMessage") if m["name"].startswith("/aeset/")]
    assert lines
    assert all(m["props"]["thickness_units"] == "screen" and 0.5 <= m["props"]["thickness"] <= 4 for m in lines)


def test_layer_points_match_the_class_markers(ab_section_30x24):
    sec = ab_section_30x24
    lay = scene.layout_for(sec)
    pos, cols = scene.layer_points(sec, lay, 0)
    ms = scene.class_markers(sec, lay, 0)
    assert len(pos) == sum(len(m.positions) for m in ms)
    for m in ms:
        for p in m.positions[:: max(1, len(m.positions) // 7)]:
            n = np.flatnonzero(np.all(np.abs(pos - p) < 1e-9, axis=1))
            assert len(n) == 1 and tuple(cols[n[0]]) == m.color


def test_a_dense_grid_draws_discs_diamonds_and_squares_as_sprites(tab):
    """On a grid of more than COARSE_POINTS points along an axis, a disc, diamond or square
    class is one point cloud of sprites (style.SPRITES: their shape, two point sizes wide, the
    glyph's width), one sprite at each of its grid points in the class colour; the other
    classes stay coarse meshes.  A live step refills a sprite cloud in place."""
    from aeset.app import live_scene
    from aeset.app.style import SPRITES, marker_mesh
    from aeset.engine.compute import AxisSpec, SectionSpec, compute
    from aeset.engine.units import DEG

    client, s = tab
    n = scene.COARSE_POINTS + 1
    dense = compute(SectionSpec("f16-sl", "reduced", ("alpha", "beta", "omega_v"),
                                (AxisSpec("alpha", -10 * DEG, 45 * DEG, n), AxisSpec("beta", -5 * DEG, 5 * DEG, 2)),
                                fixed=(("omega_v", 0.0),)))
    with s.lock:
        s.show(dense, "dense")
    view = s.view
    lay = view.layout
    r = lay.marker_radius
    handles = {h.name: h for h in view.layers[0]["classes"]}
    sets = scene.class_markers(dense, lay, 0)
    assert {m.glyph for m in sets} & set(SPRITES) and {m.glyph for m in sets} - set(SPRITES)  # both kinds
    for m in sets:
        h = handles[f"/aeset/L0/{m.key}"]
        if m.glyph in SPRITES:
            shape, size = SPRITES[m.glyph]
            assert (h.point_shape, h.point_size) == (shape, pytest.approx(size * r, rel=1e-9))
            np.testing.assert_allclose(h.points, m.positions, atol=1e-6)
            assert tuple(np.asarray(h.colors).reshape(-1, 3)[0]) == CLASS_STYLE[m.key].color
        else:
            assert not hasattr(h, "point_shape")
            assert len(h.faces) == len(m.positions) * len(marker_mesh(m.glyph, "coarse")[1])
    m = next(m for m in sets if m.glyph in SPRITES)
    h = handles[f"/aeset/L0/{m.key}"]
    fewer = scene.MarkerSet(m.key, m.name, m.glyph, m.color, m.positions[:2] + [0.01, 0.0, 0.0], m.indices[:2], m.detail)
    live_scene.refill(h, fewer, r)
    np.testing.assert_allclose(h.points, fewer.positions, atol=1e-6)
