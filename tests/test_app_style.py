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


@pytest.mark.parametrize("glyph", sorted(style.GLYPHS))
def test_glyph_meshes_fit_the_unit_circle_with_few_triangles(glyph):
    v, f = style.marker_mesh(glyph)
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
