"""The scene while the camera moves (app/motion.py): each shown layer's marks painted into one
image, kept on the server as a hidden image node the page shows only in moving frames (the
page side is tests/test_browser.py's moving-camera test)."""
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from aeset.app import motion, scene
from aeset.app.style import CLASS_STYLE, UNATTAINABLE
from aeset.app.view import ViewOptions
from aeset.engine.status import Status
from conftest import settle  # the explorer and tab fixtures are conftest's
from test_app_render import stack_tab  # noqa: F401  (a fixture: a 12 x 12 x 4 stack shown)


def _cells(img, lay, ppc):
    """(nx, ny, ppc, ppc, 4): the image cut into grid cells, cell (i, j) at grid point (i, j)."""
    nx, ny = lay.shape[0], lay.shape[1]
    return img.reshape(ny, ppc, nx, ppc, 4).transpose(2, 0, 1, 3, 4)


def test_each_mark_is_painted_in_its_colour_in_its_own_cell(ab_section_30x24):
    sec = ab_section_30x24
    lay = scene.layout_for(sec)
    view = SimpleNamespace(section=sec, layout=lay, options=ViewOptions())
    ppc = motion.cell_pixels(tuple(lay.shape))
    img = motion.layer_image(lay, motion.layer_marks(sec, lay, view.options, 0), ppc)
    assert img.shape == (lay.shape[1] * ppc, lay.shape[0] * ppc, 4) and img.dtype == np.uint8
    cells = _cells(img, lay, ppc)
    for m in scene.class_markers(sec, lay, 0):
        want = np.array(CLASS_STYLE[m.key].color)
        for i, j in m.indices[:, :2]:
            c = cells[i, j].reshape(-1, 4)
            full = c[c[:, 3] == 255]  # pixels the glyph covers wholly: the class colour as it is
            assert len(full) >= 2, (m.key, i, j)
            assert np.abs(full[:, :3].astype(int) - want).max() <= 1, (m.key, full[:3])
    st = sec["status"]
    i, j = np.nonzero(st != Status.ATTAINABLE)
    assert len(i)
    centre = cells[i, j, ppc // 2, ppc // 2]  # an unattainable point: its grey dot at the centre
    assert np.all(centre[:, 3] == 255) and np.all(np.abs(centre[:, :3].astype(int) - UNATTAINABLE.color) <= 1)
    # between marks (a cell's corner pixel: marks stay inside 0.46 of a spacing) nothing is drawn
    assert np.all(cells[:, :, 0, 0, 3] == 0) and np.all(cells[:, :, 0, 0, :3] == 255)


def test_the_marks_follow_the_view_options(ab_section_30x24):
    sec = ab_section_30x24
    lay = scene.layout_for(sec)
    grey = tuple(UNATTAINABLE.color)

    def colours(options):
        marks = motion.layer_marks(sec, lay, options, 0)
        return {tuple(int(v) for v in c) for _, _, cols in marks for c in np.unique(cols, axis=0)}
    assert grey in colours(ViewOptions(unattainable=True))
    assert grey not in colours(ViewOptions(unattainable=False))
    n_class = sum(len(m.positions) for m in scene.class_markers(sec, lay, 0))
    marks = motion.layer_marks(sec, lay, ViewOptions(unattainable=False), 0)
    assert sum(len(p) for p, shape, _ in marks if shape[0] == "mesh") == n_class


def test_a_square_and_a_circle_cover_what_viser_draws():
    """viser draws a point ``size`` wide 2 sizes across: a square of half-width 1 covers the
    whole cell of a 2-unit cell, a circle of radius 1 its inscribed disc (pi/4 of it), viser's
    'rounded' dot the unit ball of the 3-norm (area 4 Gamma(4/3)^2 / Gamma(5/3), the area of
    a p-norm ball, over the cell's 4) and a diamond the 1-norm's (half the cell)."""
    from math import gamma

    sq = motion.coverage(("square", 1.0), 8, 2.0 / 8, 2.0 / 8)
    assert sq.shape == (8, 8) and np.all(sq == 1.0)
    disc = motion.coverage(("circle", 1.0), 8, 2.0 / 8, 2.0 / 8)
    assert disc.mean() == pytest.approx(np.pi / 4, abs=0.02)
    rounded = motion.coverage(("rounded", 1.0), 8, 2.0 / 8, 2.0 / 8)
    assert rounded.mean() == pytest.approx(gamma(4 / 3) ** 2 / gamma(5 / 3), abs=0.02)  # 0.883
    assert motion.coverage(("diamond", 1.0), 16, 2.0 / 16, 2.0 / 16).mean() == pytest.approx(0.5, abs=0.02)
    with pytest.raises(ValueError):
        motion.coverage(("star", 1.0), 8, 0.25, 0.25)


def test_the_dots_are_painted_in_the_shapes_sizes_and_colours_the_view_draws(stack_tab):
    """Each dot cloud the view draws (unattainable, limit boundary, alternates on the highlighted
    layer; a faint layer's dots) is painted with its point cloud's shape, size and colours."""
    client, s = stack_tab
    view, sec, lay = s.view, s.section, s.view.layout
    with s.lock:
        view.apply_options(replace(view.options, boundary=True, unattainable=True))
    o = view.options
    k0 = o.layer
    k1 = next(k for k in range(lay.layers) if k != k0)
    clouds = [(k0, view.layers[k0][key]) for key in ("unattainable", "boundary", "alternates")]
    clouds.append((k1, view.layers[k1]["faint"]))
    checked = 0
    for k, h in clouds:
        if h is None:
            continue
        pts = np.asarray(h.points, float)  # viser keeps a cloud's points in float16: the same to 1e-3
        got = [(shape, cols) for pos, shape, cols in motion.layer_marks(sec, lay, o, k)
               if pos.shape == pts.shape and np.allclose(pos[:, :2], pts[:, :2], rtol=0, atol=0.1 * min(lay.spacing))]
        assert len(got) == 1, (h.name, [m[1] for m in motion.layer_marks(sec, lay, o, k)])
        shape, cols = got[0]
        assert shape == (h.point_shape, pytest.approx(h.point_size)), h.name
        want = np.broadcast_to(np.asarray(h.colors, np.uint8).reshape(-1, 3), cols.shape)
        assert np.array_equal(cols, want), h.name
        checked += 1
    assert checked >= 3  # unattainable, boundary and faint dots at least


def test_a_change_the_images_do_not_show_keeps_them(stack_tab):
    """The images are painted again when what they show changes (the Unattainable option), not
    for a Curves toggle (the surfaces are no image's)."""
    client, s = stack_tab
    view = s.view
    assert motion.wait(view)
    handles, gen = list(view.motion), view.motion_gen
    assert handles
    with s.lock:
        view.apply_options(replace(view.options, curves=not view.options.curves))
    assert motion.wait(view)
    assert view.motion_gen == gen and len(view.motion) == len(handles)
    assert all(a is b for a, b in zip(view.motion, handles))
    with s.lock:
        view.apply_options(replace(view.options, unattainable=not view.options.unattainable))
    assert motion.wait(view)
    assert view.motion_gen > gen and len(view.motion) == len(handles)
    assert not any(a is b for a, b in zip(view.motion, handles))


def test_the_view_keeps_one_hidden_image_per_shown_layer(stack_tab):
    client, s = stack_tab
    view = s.view
    assert motion.wait(view)
    settle(client)
    lay = view.layout
    nx, ny = lay.shape[0], lay.shape[1]
    dx, dy = lay.spacing
    assert [h.name for h in view.motion] == [f"{motion.PREFIX}{k}" for k in range(4)]
    for k, h in enumerate(view.motion):
        assert not h.visible  # the page shows it only while the camera moves
        assert (h.render_width, h.render_height) == (pytest.approx(nx * dx), pytest.approx(ny * dy))
        np.testing.assert_allclose(h.position, [(nx - 1) * dx / 2, (ny - 1) * dy / 2, lay.z(k) - motion.BELOW])
    # a layer switched off has no image; the others are made again from what they show
    with s.lock:
        view.apply_options(replace(view.options, layers_visible=(True, False, True, True)))
    assert motion.wait(view)
    assert [h.name for h in view.motion] == [f"{motion.PREFIX}{k}" for k in (0, 2, 3)]
    # a live drag's steps (no title) remove the images; its last step (with its title) makes them
    with s.lock:
        assert view.update_markers(s.section, None)
        assert view.motion == []
        assert view.update_markers(s.section, "title")
    assert motion.wait(view)
    assert len(view.motion) == 3
    with s.lock:
        view.show(None, ViewOptions())
    assert view.motion == []
