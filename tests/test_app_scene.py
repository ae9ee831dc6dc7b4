"""Scene builder (app/scene.py): marker arrays and the click-ray -> grid index mapping.

Pure functions of a computed Section; no server.  The section is the cheap f16-sl
alpha x beta grid (under a second)."""
import numpy as np
import pytest

from aeset.app import figures, scene
from aeset.app.style import CLASS_STYLE, LIMIT_COLORS, limit_group
from aeset.engine.compute import AxisSpec, SectionSpec, compute
from aeset.engine.stability import CLASS_KEYS
from aeset.engine.status import Status
from aeset.engine.units import DEG

RED = ("alpha", "beta", "omega_v")


@pytest.fixture(scope="module")
def section(ab_section_30x24):
    return ab_section_30x24


@pytest.fixture(scope="module")
def stack():
    return compute(SectionSpec("f16-sl", "reduced", RED, (AxisSpec("alpha", 0.0, 30 * DEG, 10),
                                                          AxisSpec("beta", -10 * DEG, 10 * DEG, 8),
                                                          AxisSpec("omega_v", 0.0, 60 * DEG, 3))))


def test_one_marker_per_attainable_point_with_the_papers_shape(section):
    lay = scene.layout_for(section)
    sets = scene.class_markers(section, lay)
    assert sum(len(m.positions) for m in sets) == int(np.sum(section.attainable))
    assert [m.key for m in sets] == [k for c, k in enumerate(CLASS_KEYS) if np.any(section["stability"] == c)]
    for m in sets:
        code = CLASS_KEYS.index(m.key)
        assert np.all(section["stability"][m.indices[:, 0], m.indices[:, 1]] == code)
        # positions are exactly the layout's positions of those grid indices
        np.testing.assert_array_equal(m.positions, lay.positions(m.indices[:, 0], m.indices[:, 1]))
    for m in sets:  # each marker set drawn in its class's house style
        assert (m.glyph, m.color) == (CLASS_STYLE[m.key].glyph, CLASS_STYLE[m.key].color)


def test_a_dense_grid_draws_the_coarse_glyphs(section):
    """More than COARSE_POINTS points along an in-plane axis: the markers' meshes are the coarse
    ones (``style.marker_mesh(glyph, 'coarse')``), each marker's corners within its radius of its
    grid point; a grid at or below it keeps the fine ones."""
    from aeset.app.live_scene import merged_geometry
    from aeset.app.style import marker_mesh

    n = scene.COARSE_POINTS
    assert scene.Layout((n, n)).detail == "fine" and scene.Layout((n + 1, 3)).detail == "coarse"
    assert scene.Layout((3, n + 1, 4)).detail == "coarse"
    assert {m.detail for m in scene.class_markers(section, scene.layout_for(section))} == {"fine"}
    dense = compute(SectionSpec("f16-sl", "reduced", RED, (AxisSpec("alpha", -10 * DEG, 45 * DEG, n + 1),
                                                           AxisSpec("beta", -5 * DEG, 5 * DEG, 2)),
                                fixed=(("omega_v", 0.0),)))
    lay = scene.layout_for(dense)
    sets = scene.class_markers(dense, lay)
    assert sets and {m.detail for m in sets} == {"coarse"}
    disc_seen = False
    for m in sets:
        v, f = merged_geometry(m, lay.marker_radius)
        cv, cf = marker_mesh(m.glyph, "coarse")
        assert len(f) == len(m.positions) * len(cf) and len(v) == len(m.positions) * len(cv)
        d = v.reshape(len(m.positions), len(cv), 3) - m.positions[:, None, :]
        assert np.max(np.hypot(d[..., 0], d[..., 1])) <= lay.marker_radius * (1 + 1e-5)
        disc_seen |= m.glyph == "disc"
        if m.glyph == "disc":  # 4 triangles a stable marker, not the fine 12-gon's 10
            assert len(f) == 4 * len(m.positions)
    assert disc_seen


def test_unattainable_points_are_the_rest(section):
    lay = scene.layout_for(section)
    n_att = sum(len(m.positions) for m in scene.class_markers(section, lay))
    assert len(scene.unattainable_points(section, lay)) + n_att == section["status"].size


@pytest.mark.parametrize("direction", [(0.0, 0.0, -1.0), (0.3, -0.4, -1.0), (-0.7, 0.2, -0.5)])
def test_ray_through_each_node_maps_back_to_it(section, direction):
    lay = scene.layout_for(section)
    d = np.asarray(direction)
    n0, n1 = section.shape
    for i in range(n0):
        for j in range(0, n1, 3):
            p = lay.positions(np.array([i]), np.array([j]))[0]
            origin = p - 8.0 * d  # start above the plane, on the ray through the node
            assert lay.ray_to_index(origin, d) == (i, j)


def test_ray_within_half_a_spacing_picks_the_nearest_node(section):
    lay = scene.layout_for(section)
    dx, dy = lay.spacing
    p = lay.positions(np.array([7]), np.array([5]))[0]
    # 0.45 of a spacing off still rounds to the node; 0.55 goes to the neighbour
    assert lay.ray_to_index(p + [0.45 * dx, -0.45 * dy, 5.0], (0, 0, -1)) == (7, 5)
    assert lay.ray_to_index(p + [0.55 * dx, 0.0, 5.0], (0, 0, -1)) == (8, 5)


def test_rays_off_the_section_give_none(section):
    lay = scene.layout_for(section)
    assert lay.ray_to_index((-3.0, 5.0, 5.0), (0, 0, -1)) is None  # beside the grid
    assert lay.ray_to_index((5.0, 5.0, 5.0), (1.0, 0.0, 0.0)) is None  # parallel to the plane
    assert lay.ray_to_index((5.0, 5.0, 5.0), (0.0, 0.0, 1.0)) is None  # pointing away
    assert lay.ray_to_index((np.nan, 5.0, 5.0), (0.0, 0.0, -1.0)) is None


def test_stack_layers_sit_on_their_own_planes(stack):
    lay = scene.layout_for(stack)
    assert lay.layers == 3 and lay.layer_gap > 0
    for k in range(3):
        sets = scene.class_markers(stack, lay, k)
        assert sum(len(m.positions) for m in sets) == int(np.sum(stack.attainable[:, :, k]))
        for m in sets:
            assert np.all(m.positions[:, 2] == lay.z(k)) and np.all(m.indices[:, 2] == k)
        p = lay.positions(np.array([4]), np.array([3]), k)[0]
        assert lay.ray_to_index(p + [0.5, -0.5, 3.0], (-0.5, 0.5, -3.0), layer=k) == (4, 3, k)


def test_boundary_points_are_unattainable_neighbours_with_their_limit(section):
    lay = scene.layout_for(section)
    pos, colors, groups = scene.boundary_points(section, lay)
    assert len(pos) == len(colors) == len(groups) > 0
    dx, dy = lay.spacing
    ii = np.rint(pos[:, 0] / dx).astype(int)
    jj = np.rint(pos[:, 1] / dy).astype(int)
    st = section["status"]
    names = section.states + section.controls
    for i, j, g, c in zip(ii, jj, groups, colors):
        assert st[i, j] != Status.ATTAINABLE and section["limit"][i, j] >= 0
        nb = [st[a, b] for a, b in ((i - 1, j), (i + 1, j), (i, j - 1), (i, j + 1))
              if 0 <= a < st.shape[0] and 0 <= b < st.shape[1]]
        assert Status.ATTAINABLE in nb
        assert g == limit_group(names[section["limit"][i, j]])
        assert tuple(c) == LIMIT_COLORS[g]
    assert "rudder" in groups  # f16-sl alpha x beta: the sideslip edges are rudder-limited


def test_axis_labels_carry_degrees(section):
    labels, segs = scene.axis_ticks(section, scene.layout_for(section))
    texts = [t for t, _, _ in labels]
    assert "alpha (deg)" in texts and "beta (deg)" in texts
    assert "0" in texts and "40" in texts  # alpha ticks in degrees, not radians
    assert segs.shape[1:] == (2, 3)
    assert scene.axis_title("omega_v") == "omega_v (deg/s)" and scene.axis_title("mach") == "mach"


def test_status_text_names_the_limit(section):
    st, lim = section["status"], section["limit"]
    i, j = np.argwhere((st == Status.CONTROL_SATURATED) & (lim >= 0))[0]
    text = figures.status_text(section, (i, j))
    names = section.states + section.controls
    assert text.startswith("unattainable: control saturated") and names[lim[i, j]] in text
    i, j = np.argwhere(st == Status.ATTAINABLE)[0]
    assert figures.status_text(section, (i, j)).startswith("attainable, ")


def test_line_points_only_over_a_section_that_holds_the_line():
    """f16-fig7 (alpha = 10 deg, beta = 0, omega_v 0..360 deg/s) lies in f16-fig6b (alpha x
    omega_v, beta = 0) and f16-fig6c (omega_v x beta, alpha = 10 deg), not in f16-fig6a
    (alpha x beta) nor f16-fig6d (alpha = 35 deg) nor another aircraft's section."""
    from aeset.engine.aircraft import DATA_DIR
    from aeset.engine.section import Section
    from aeset.engine.units import DEG

    load = lambda n: Section.load(DATA_DIR / "sections" / f"{n}.h5")  # noqa: E731
    line = load("f16-fig7")
    for name in ("f16-fig6a", "f16-fig6d", "f18-fig4b"):
        sec = load(name)
        assert scene.line_in_section(sec, line) is None
        assert scene.line_points(sec, scene.layout_for(sec), line) is None
    for name, d in (("f16-fig6b", 1), ("f16-fig6c", 0)):
        sec = load(name)
        lay = scene.layout_for(sec)
        assert scene.line_in_section(sec, line) == 0
        pos, att = scene.line_points(sec, lay, line)
        assert len(pos) == line.shape[0] and np.array_equal(att, line.attainable)
        ax = sec.axes[d]
        np.testing.assert_allclose(pos[:, d], (line.axes[0].values - ax.values[0]) / (ax.values[-1] - ax.values[0]) * lay.extent)
        other = sec.axes[1 - d]
        fixed = 10 * DEG if other.name == "alpha" else 0.0
        np.testing.assert_allclose(pos[:, 1 - d], (fixed - other.values[0]) / (other.values[-1] - other.values[0]) * lay.extent)
        assert np.all(pos[:, 2] == 0)


def _project(pos, look, fov, w, h, points):
    """Pinhole projection with +z up (as viser's camera with up direction +z)."""
    pos, look = np.asarray(pos, float), np.asarray(look, float)
    f = look - pos
    f /= np.linalg.norm(f)
    r = np.cross(f, [0.0, 0.0, 1.0])
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    p = np.asarray(points, float) - pos
    x, y, z = p @ r, p @ u, p @ f
    focal = (h / 2) / np.tan(fov / 2)
    return np.stack([w / 2 + focal * x / z, h / 2 - focal * y / z], axis=1), z


@pytest.mark.parametrize("shape", [(40, 40), (40, 40, 12)])
@pytest.mark.parametrize("kind", ["reset", "top", "side"])
@pytest.mark.parametrize("size", [(1280, 800), (1024, 700)])
def test_camera_frames_the_grid_left_of_the_panel(shape, kind, size):
    """Every grid corner of every layer lands in the canvas part the panel leaves free, for
    each camera button; 'side' sees a stack's layers edge-on, 'top' looks straight down."""
    from aeset.app.view import PANEL_PX, camera_for

    lay = scene.Layout(shape)
    w, h = size
    fov = np.deg2rad(50.0)
    pos, look = camera_for(lay, w, h, fov, kind)
    corners = np.array([[x, y, lay.z(k)] for x in (0, lay.extent) for y in (0, lay.extent) for k in range(lay.layers)])
    px, depth = _project(pos, look, fov, w, h, corners)
    assert np.all(depth > 0)
    assert px[:, 0].min() >= 0 and px[:, 0].max() <= w - PANEL_PX + 1e-6, (kind, px[:, 0].min(), px[:, 0].max())
    assert px[:, 1].min() >= 0 and px[:, 1].max() <= h
    d = np.asarray(pos) - np.asarray(look)
    if kind == "side":
        assert abs(d[2]) < 0.1 * np.linalg.norm(d)
    if kind == "top":
        assert np.hypot(d[0], d[1]) < 0.05 * np.linalg.norm(d)
