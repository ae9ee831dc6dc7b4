"""Figure builders (app/figures.py): pure functions from engine results to plotly figures."""
import re

import html

import numpy as np
import pytest

from aeset.app import figures, line_figures
from aeset.engine.compute import AxisSpec, SectionSpec
from aeset.engine.lines import compute_line
from aeset.engine.stability import CLASS_KEYS, CLASS_NAMES
from aeset.engine.units import DEG

RED = ("alpha", "beta", "omega_v")


def _arr(v):
    """A plotly trace array (list, tuple or ndarray; plotly 6+ keeps ndarrays) as floats."""
    return np.asarray(v, dtype=float)


@pytest.fixture(scope="module")
def section(ab_section_30x24):
    return ab_section_30x24


@pytest.fixture(scope="module")
def line():
    """A line of grid points only (the continued branch's drawing: tests/test_app_branch.py)."""
    return compute_line(SectionSpec("f16-sl", "reduced", RED, (AxisSpec("omega_v", 0.0, 360 * DEG, 61),),
                                    fixed=(("alpha", 10 * DEG), ("beta", 0.0))), branch=False)


def _unstable_point(section):
    att = np.argwhere((section.attainable) & (section["stability"] > 0))
    return tuple(att[len(att) // 2])


def test_spectrum_holds_exactly_the_points_eigenvalues(section):
    idx = _unstable_point(section)
    ev = section["eigenvalues"][idx]
    fig = figures.spectrum_figure(ev)
    tr = fig.data[0]
    # the same floats, in the same order: no tolerance needed (nothing is recomputed)
    np.testing.assert_array_equal(_arr(tr.x), ev.real)
    np.testing.assert_array_equal(_arr(tr.y), ev.imag)
    assert len(fig.data) == 1
    # the unstable half-plane is shaded from Re = 0 rightwards and covers every eigenvalue's Im
    rect = [s for s in fig.layout.shapes if s.type == "rect"][0]
    assert rect.x0 == 0 and rect.x1 >= ev.real.max() and rect.y0 <= ev.imag.min() and rect.y1 >= ev.imag.max()
    # the hover text gives each eigenvalue's natural frequency and damping
    for lam, text in zip(ev, tr.hovertext):
        wn = float(re.search(r"wn = ([-0-9.e+]+)", text).group(1))
        assert wn == pytest.approx(abs(lam), rel=1e-3)  # printed to 4 significant digits


def test_spectrum_of_an_unattainable_point_is_empty(section):
    idx = tuple(np.argwhere(~section.attainable)[0])
    fig = figures.spectrum_figure(section["eigenvalues"][idx])
    assert len(fig.data[0].x) == 0


def test_stability_map_has_one_trace_per_class_present(section):
    fig = figures.stability_map_figure(section)
    cls = [t for t in fig.data if t.legendgroup == "class"]
    present = [CLASS_NAMES[c] for c in range(len(CLASS_KEYS)) if np.any(section["stability"] == c)]
    assert [t.name for t in cls] == present
    for t in cls:
        assert len(t.x) == int(np.sum(section["stability"] == CLASS_NAMES.index(t.name)))
    un = [t for t in fig.data if t.name == "unattainable"]
    assert len(un) == 1 and len(un[0].x) == int(np.sum(~section.attainable))
    # the map's axes are in degrees
    assert _arr(cls[0].x).min() >= -10 - 1e-9 and _arr(cls[0].x).max() <= 45 + 1e-9
    assert fig.layout.xaxis.title.text == "alpha (deg)"
    # paper Fig. 2 symbols: stable filled circle, saddle x, unstable focus open circle
    sym = {t.name: t.marker.symbol for t in cls}
    assert {"stable", "saddle", "unstable focus"} <= set(sym)  # all three are in this section
    assert sym["stable"] == "circle" and sym["saddle"].startswith("x") and sym["unstable focus"] == "circle-open"


def test_point_table_in_degrees(section):
    idx = tuple(np.argwhere(section.attainable)[0])
    html = figures.point_html(section, idx)
    alpha_deg = section["x"][idx][section.states.index("alpha")] / DEG
    assert f"{alpha_deg:.4g}" in html and "deg/s" in html
    for c in section.controls:
        assert f"<td>{c}</td>" in html
    # one row per mode (real eigenvalue or complex pair)
    ev = section["eigenvalues"][idx]
    n_modes = int(np.sum(ev.imag > 1e-9 * np.maximum(1, abs(ev))) + np.sum(np.abs(ev.imag) <= 1e-9 * np.maximum(1, abs(ev))))
    assert html.count("<tr") - 1 - (len(section.states) + len(section.controls) + 1) == n_modes


def test_legend_lists_every_class(section):
    html = figures.legend_html(figures.class_counts(section), boundary=True)
    for name in CLASS_NAMES:
        assert name in html
    assert "rudder" in html and "unattainable" in html


def test_line_figures_mark_the_events(line):
    assert {e["type"] for e in line.events} >= {"hopf", "saturation"}  # F-16 Fig. 7-like line
    fu = line_figures.line_controls_figure(line)
    # one plot (the three surfaces share deg), one trace per control, named in a legend
    assert [t.name for t in fu.data] == list(line.controls)
    assert {t.xaxis for t in fu.data} == {"x"} and fu.layout.showlegend
    np.testing.assert_allclose(_arr(fu.data[0].y), line["u"][:, 0] / DEG)
    # one y title only (three stacked ones overlapped in the narrow panel)
    titles = [fu.layout[k].title.text for k in fu.layout if k.startswith("yaxis") and fu.layout[k].title.text]
    assert titles == ["control (deg)"]
    # each control's min and max limit: a dashed horizontal line in the control's colour
    limits = line_figures.control_limits(line)
    assert set(limits) == set(line.controls)
    hl = {s.name: s for s in fu.layout.shapes if s.line.dash == "dash"}
    assert len(hl) == 2 * len(line.controls)
    for t in fu.data:
        for side, v in zip(("min", "max"), limits[t.name]):
            s = hl[f"{t.name} {side}"]
            assert s.y0 == pytest.approx(v / DEG) and s.y1 == s.y0 and s.line.color == t.line.color
    # the saturated control reaches its limit line at the saturation event
    sat = [e for e in line.events if e["type"] == "saturation"][0]
    c = line.controls.index(sat["variable"])
    end = np.flatnonzero(line.attainable)[-1]
    side = 1 if sat["side"] == "max" else 0
    assert abs(line["u"][end, c] - limits[sat["variable"]][side]) < 2 * DEG
    # one dotted vertical line per event, at the event's value in deg/s
    vlines = [s for s in fu.layout.shapes if s.line.dash == "dot"]
    assert len(vlines) == len(line.events)
    assert sorted({round(s.x0, 9) for s in vlines}) == sorted({round(e["value"] / DEG, 9) for e in line.events})
    fe = line_figures.eigen_locus_figure(line)
    locus = fe.data[0]
    # the colourbar title sits on top in two short lines (a vertical one was cut off)
    cb = locus.marker.colorbar.title
    assert cb.side == "top" and cb.text == "omega_v<br>(deg/s)"
    att = line.attainable
    assert len(locus.x) == int(att.sum()) * len(line.states)
    marked = [t for t in fe.data[1:] if t.legendgroup != "mode"]
    assert {t.name for t in marked} == {e["label"] for e in line.events if e["type"] in ("hopf", "real_crossing")}
    hopf = [t for t in marked if t.name.startswith("hopf")][0]
    # a Hopf point shows the pair nearest the imaginary axis: conjugates, small real part
    assert _arr(hopf.y)[0] == pytest.approx(-_arr(hopf.y)[1]) and abs(_arr(hopf.x)[0]) < 0.2
    assert "hopf" in line_figures.events_html(line)


def test_point_panel_warns_on_a_table_breakpoint(section):
    """f16-fig7 lies on alpha = 10 deg, a table breakpoint: the point panel says so at every point
    flagged, says that the class depends on the side only where it does, and says nothing at an
    unattainable point or at a smooth attainable one."""
    from aeset.engine.aircraft import DATA_DIR
    from aeset.engine.section import Section
    from aeset.app.figures import point_html

    sec = Section.load(DATA_DIR / "sections" / "f16-fig7.h5")
    flag = sec["nonsmooth"]
    both = "different stability classes"
    for i in np.flatnonzero(flag == 2):
        text = point_html(sec, (int(i),))
        assert "table breakpoint" in text and both in text
    ones = np.flatnonzero(flag == 1)
    assert ones.size and np.flatnonzero(flag == 2).size
    for i in ones:
        text = point_html(sec, (int(i),))
        assert "table breakpoint" in text and both not in text
    unattainable = np.flatnonzero(~sec.attainable)
    assert unattainable.size > 0 and np.all(flag[unattainable] == 0)
    for i in unattainable:
        assert "table breakpoint" not in point_html(sec, (int(i),))
    smooth = np.argwhere(section.attainable & (section["nonsmooth"] == 0))
    assert len(smooth) > 0
    assert "table breakpoint" not in point_html(section, tuple(smooth[0]))


def test_panel_texts_fit_the_narrow_panel(section, line):
    """The panel's map wraps a long title (it was cut at the right edge); the point table
    prints a trim's round-off as 0; a long event list scrolls."""
    long = dict(section.attrs, title="F-18 HARV, Fig. 4b: alpha x Omega_V, beta = 0, M 0.4, H 5 km")
    from aeset.engine.section import Section

    sec = Section(axes=section.axes, states=section.states, controls=section.controls, data=section.data,
                  attrs=long)
    panel = figures.stability_map_figure(sec, legend=False).layout.title.text
    assert "<br>" in panel and all(len(part) <= 44 for part in panel.split("<br>"))
    assert panel.replace("<br>", " ") == long["title"]
    assert figures.stability_map_figure(sec).layout.title.text == long["title"]  # export: one line
    assert "e-32" not in figures._fmt_row("beta", -1.9e-32 * DEG) and ">0<" in figures._fmt_row("beta", -1.9e-32)
    assert "overflow-y:auto" in line_figures.events_html(line)


def test_a_limited_point_names_its_limit_beside_what_the_trim_needed():
    """Issue 11.8: 'rudder at its max limit (59.74 deg)' read as if 59.74 deg were the limit.
    The point panel names both: the limit (the section's region bound) and the value needed."""
    from aeset.engine.aircraft import DATA_DIR
    from aeset.engine.section import Section
    from aeset.engine.status import Status

    sec = Section.load(DATA_DIR / "sections" / "f16-fig6a.h5")
    names = sec.states + sec.controls
    hits = np.argwhere((sec["status"] == Status.CONTROL_SATURATED) & (sec["limit"] >= 0))
    assert len(hits)
    for idx in map(tuple, hits[:: max(1, len(hits) // 20)]):
        k, v = int(sec["limit"][idx]), float(sec["limit_value"][idx])
        bound = (sec.attrs["region_upper"] if v > 0 else sec.attrs["region_lower"])[k]
        text = figures.status_text(sec, idx)
        assert f"{names[k]} " in text and f"{'max' if v > 0 else 'min'} of {bound / DEG:.4g} deg" in text, text
        assert f"{v / DEG:.4g} deg" in text
        assert html.escape(text) in figures.point_html(sec, idx)


def test_exported_figures_label_events_and_keep_the_legend_inside(section, line):
    """Issue 11.11: event lines in the controls figure had no labels, and the exported
    stability map's horizontal legend below the plot was cut off at 900 x 700."""
    from aeset.app.style import EVENT_STYLE

    fu = line_figures.line_controls_figure(line)
    words = [a.text for a in fu.layout.annotations if a.text in {w for _, _, w in EVENT_STYLE.values()}]
    assert sorted(words) == sorted(EVENT_STYLE[e["type"]][2] for e in line.events) and words
    fig = figures.stability_map_figure(section)
    assert fig.layout.legend.orientation == "v" and fig.layout.legend.x > 1 and fig.layout.margin.r >= 150
    assert not figures.stability_map_figure(section, legend=False).layout.showlegend


def test_alternates_are_marked_and_listed_with_class_and_spectrum(section):
    """Issue 11.12: other equilibria at a grid point were only counted.  The scene marks the
    point and its panel lists each one with its class, trim and eigenvalues."""
    import copy

    from aeset.app import scene
    from aeset.engine.stability import StabilityClass

    sec = copy.copy(section)
    i, j = (int(v) for v in np.argwhere(section.attainable)[3])
    ev = np.array([-1.5 + 2.0j, -1.5 - 2.0j, 0.25, -0.1, -3.0])
    sec.alternates = [{"index": [i, j], "x": list(section["x"][i, j]), "u": list(section["u"][i, j]),
                       "stability": int(StabilityClass.SADDLE), "eigenvalues": [[l.real, l.imag] for l in ev]}]
    lay = scene.layout_for(sec)
    np.testing.assert_array_equal(scene.alternate_points(sec, lay), lay.positions(np.array([i]), np.array([j])))
    html = figures.point_html(sec, (i, j))
    assert "1 other equilibrium here" in html and "saddle" in html
    assert "0.25" in html and "&plusmn; 2j" in html  # its spectrum, not only its count
    assert figures.alternates_html(sec, (i, j + 1)) == "" and len(scene.alternate_points(section, lay)) == 0
    assert "another equilibrium found at the point (1)" in figures.legend_html(alternates=1)


def test_legend_counts_are_the_engine_analysis_counts(section):
    """The legend's counts come from engine/analysis.py (one place counts classes): on a computed
    section, a bundled paper section and each layer of a computed stack they equal
    ``analysis.class_counts`` and a recount of the classes from the stored eigenvalues."""
    from collections import Counter
    from pathlib import Path

    from aeset.engine import analysis
    from aeset.engine.compute import compute
    from aeset.engine.section import Section
    from aeset.engine.stability import StabilityClass, classify

    bundled = Section.load(Path(__file__).resolve().parents[1] / "data" / "sections" / "f18-fig3a.h5")
    stack = compute(SectionSpec("f16-sl", "reduced", RED, (AxisSpec("alpha", -10 * DEG, 45 * DEG, 12),
                                                             AxisSpec("beta", -20 * DEG, 20 * DEG, 8),
                                                             AxisSpec("omega_v", -100 * DEG, 100 * DEG, 3))))
    cases = [(section, None, section.attainable), (bundled, None, bundled.attainable)] + \
        [(stack, k, stack.attainable[:, :, k]) for k in range(3)]
    for sec, layer, att in cases:
        got = figures.class_counts(sec, layer)
        mask = None if layer is None else analysis.axis_index_mask(sec, 2, layer)
        engine = analysis.class_counts(sec, mask)
        ev = sec["eigenvalues"] if layer is None else sec["eigenvalues"][:, :, layer]
        recount = Counter(classify(ev[att]).tolist())
        for c in StabilityClass.classes():
            assert got[c.key] == engine.get(c.label, 0) == recount.get(int(c), 0), (sec.attrs["title"], layer, c)
        assert got["unattainable"] == int(np.sum(~att)) and sum(got.values()) == att.size
        assert 0 < int(np.sum(att)) < att.size   # both kinds present: the counts are not vacuous
    # the layers differ, so a count that ignored the layer would fail above
    assert len({tuple(figures.class_counts(stack, k).values()) for k in range(3)}) > 1


def test_every_figure_is_in_plotly_white_exactly_as_update_layout_would_set_it(section, line):
    """figures.white sets the template without plotly's validation pass (60-130 ms a figure): the
    JSON must be what ``update_layout(template="plotly_white")`` gives, for every builder."""
    import json

    import plotly.graph_objects as go
    from aeset.app.depth import simulation_figure  # noqa: F401  (imports white from figures)
    from aeset.app.panel import _blank

    slow = go.Figure(layout=dict(template="plotly_white", height=10, margin=dict(l=0, r=0, t=0, b=0)))
    assert json.loads(_blank().to_json()) == json.loads(slow.to_json())
    want = json.loads(go.Figure(layout=dict(template="plotly_white")).to_json())["layout"]["template"]
    assert want["layout"]["plot_bgcolor"] == "white"   # plotly_white, not the default "plotly"
    ij = _unstable_point(section)
    for fig in (figures.spectrum_figure(section["eigenvalues"][ij]), figures.stability_map_figure(section),
                line_figures.line_controls_figure(line), line_figures.eigen_locus_figure(line)):
        assert json.loads(fig.to_json())["layout"]["template"] == want
    fig = figures.white(go.Figure())
    fig.update_layout(title="t", margin=dict(l=1))   # validation is back on afterwards
    with pytest.raises(ValueError):
        fig.update_layout(margin=dict(nonsense=1))
