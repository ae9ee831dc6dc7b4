"""The house style (app/style.py): one table for every stability class, and its glyphs drawn
the same way in the scene, in plotly and in the legend."""
import numpy as np
import pytest

from aeset.app import figures, style
from aeset.engine.stability import CLASS_KEYS, CLASS_NAMES


def test_every_stability_class_has_a_style_of_its_own():
    """A class added to the engine without a row in style.CLASS_STYLE fails here."""
    assert set(style.CLASS_STYLE) == set(CLASS_KEYS)
    for code, key in enumerate(CLASS_KEYS):
        st = style.class_style(code)
        assert st is style.class_style(key) and st.name == CLASS_NAMES[code]
        assert st.glyph in style.GLYPHS
    # the paper's Fig. 2 shapes, each class its own glyph and colour
    glyphs = {k: s.glyph for k, s in style.CLASS_STYLE.items()}
    assert (glyphs["stable"], glyphs["saddle"], glyphs["unstable_focus"], glyphs["unstable_node"],
            glyphs["saddle_focus"]) == ("disc", "cross", "ring", "asterisk", "diamond")
    assert len(set(glyphs.values())) == len(CLASS_KEYS)
    assert len({s.color for s in style.CLASS_STYLE.values()}) == len(CLASS_KEYS)
    assert style.UNATTAINABLE.color not in {s.color for s in style.CLASS_STYLE.values()}


@pytest.mark.parametrize("detail", style.DETAILS)
@pytest.mark.parametrize("glyph", sorted(style.GLYPHS))
def test_glyph_meshes_fit_the_unit_circle_with_few_triangles(glyph, detail):
    v, f = style.marker_mesh(glyph, detail)
    assert v.dtype == np.float32 and f.dtype == np.uint32
    assert v.shape[1] == 3 and f.shape[1] == 3 and f.max() < len(v) and f.min() >= 0
    # radius <= 1 (+ rounding), so markers scaled by 0.4 x spacing never touch a neighbour
    assert np.max(np.hypot(v[:, 0], v[:, 1])) <= 1.0 + 1e-6
    assert np.all(v[:, 2] == 0.0)
    # 10,000 markers must orbit in software WebGL: at most 24 triangles a glyph
    assert len(f) <= 24
    # every triangle has area (no degenerate faces)
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    area = 0.5 * np.abs(np.cross(b - a, c - a)[:, 2])
    assert np.all(area > 1e-4)


def _covers(v, f, p):
    """Whether the point p (2,) lies inside one of the triangles f of the vertices v."""
    a, b, c = v[f[:, 0], :2], v[f[:, 1], :2], v[f[:, 2], :2]

    def side(q, r):
        return (r[:, 0] - q[:, 0]) * (p[1] - q[:, 1]) - (r[:, 1] - q[:, 1]) * (p[0] - q[:, 0])
    s1, s2, s3 = side(a, b), side(b, c), side(c, a)
    return bool(np.any(((s1 >= 0) & (s2 >= 0) & (s3 >= 0)) | ((s1 <= 0) & (s2 <= 0) & (s3 <= 0))))


def _area(v, f):
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    return float(np.sum(0.5 * np.abs(np.cross(b - a, c - a)[:, 2])))


@pytest.mark.parametrize("glyph, corners, radius", [("disc", 12, 1.0), ("diamond", 4, 1.0), ("triangle", 3, 1.0),
                                                    ("square", 4, 0.99)])
def test_convex_glyphs_are_fans_of_their_polygon(glyph, corners, radius):
    """A convex glyph is its polygon in n - 2 triangles (a fan from one corner, no centre vertex):
    the fewest triangles that draw it, and the same area as the n-gon, (n / 2) r^2 sin(2 pi / n)."""
    v, f = style.marker_mesh(glyph)
    assert len(v) == corners and len(f) == corners - 2
    np.testing.assert_allclose(_area(v, f), corners / 2 * radius ** 2 * np.sin(2 * np.pi / corners), rtol=1e-6)


def test_coarse_meshes_have_fewer_triangles_and_keep_each_shape():
    """The coarse meshes (dense grids): never more triangles than the fine ones; the disc a
    hexagon (4 triangles, filled at its centre), the ring a hexagonal ring (12, open at its
    centre), each within 20 % of its fine mesh's area; the other glyphs unchanged."""
    for g in style.GLYPHS:
        (vf, ff), (vc, fc) = style.marker_mesh(g, "fine"), style.marker_mesh(g, "coarse")
        assert len(fc) <= len(ff)
        assert abs(_area(vc, fc) - _area(vf, ff)) <= 0.2 * _area(vf, ff)
        assert _covers(vc, fc, (0.0, 0.0)) == _covers(vf, ff, (0.0, 0.0))
        if g not in ("disc", "ring"):
            np.testing.assert_array_equal(fc, ff)
            np.testing.assert_array_equal(vc, vf)
    assert len(style.marker_mesh("disc", "coarse")[1]) == 4 and len(style.marker_mesh("ring", "coarse")[1]) == 12
    assert _covers(*style.marker_mesh("disc", "coarse"), (0.0, 0.0))
    assert not _covers(*style.marker_mesh("ring", "coarse"), (0.0, 0.0))
    with pytest.raises(ValueError, match="unknown marker detail"):
        style.marker_mesh("disc", "medium")


def test_plotly_map_and_legend_use_the_table(ab_section_30x24):
    sec = ab_section_30x24
    fig = figures.stability_map_figure(sec)
    for tr in fig.data:
        if tr.name == "unattainable":
            assert tr.marker.color == style.rgb(style.UNATTAINABLE.color)
            continue
        if tr.legendgroup in style.CURVE_STYLE:  # the section's boundary curves, in their table colour
            assert tr.line.color == style.rgb(style.CURVE_STYLE[tr.legendgroup][0])
            continue
        if tr.legendgroup == "_kink":  # crosses on the curve vertices that lie on a table breakpoint
            continue
        st = style.CLASS_STYLE[CLASS_KEYS[CLASS_NAMES.index(tr.name)]]
        assert tr.marker.symbol == st.plotly_symbol and tr.marker.color == style.rgb(st.color)
    legend = figures.legend_html()
    for st in style.CLASS_STYLE.values():
        assert st.svg() in legend and style.rgb(st.color) in legend


def test_every_limiting_variable_has_a_boundary_colour():
    """The engine groups a limiting variable (analysis.limit_group); the style table colours each
    group: every state and control of both systems lands on a colour, controls on their own."""
    from aeset.engine.analysis import limit_group
    from aeset.engine.equations import SYSTEMS

    for system in SYSTEMS.values():
        for name in system.states + system.controls:
            assert style.limit_group(name) == limit_group(name) and limit_group(name) in style.LIMIT_COLORS
        for c in system.controls:
            assert limit_group(c) == c
    assert len({style.LIMIT_COLORS[g] for g in style.LIMIT_COLORS}) == len(style.LIMIT_COLORS)
