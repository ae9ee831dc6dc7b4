"""One vocabulary for trim status and stability class: the enums, the one sentence that says why a
point is (un)attainable, and a style for every class in every view of the explorer."""
import re

import numpy as np
import pytest

from aeset.app import figures, scene, style
from aeset.engine.section import Axis, Section
from aeset.engine.stability import CLASS_KEYS, CLASS_NAMES, StabilityClass, classify
from aeset.engine.status import STATUS_NAMES, Status, describe
from aeset.engine.units import DEG

NAMES = ("p", "q", "r", "alpha", "beta", "elevator", "aileron", "rudder")


def test_enums_are_the_stored_vocabulary():
    assert [int(s) for s in Status] == list(range(len(Status)))
    assert STATUS_NAMES == ("attainable", "control_saturated", "state_outside", "not_converged", "singular_jacobian")
    assert [int(c) for c in StabilityClass.classes()] == list(range(len(CLASS_KEYS)))
    assert CLASS_NAMES == tuple(c.label for c in StabilityClass.classes())
    assert len(set(CLASS_NAMES)) == len(CLASS_NAMES) and all(c.description for c in StabilityClass)
    # classify only ever answers a member of the enum
    rng = np.random.default_rng(0)
    ev = rng.normal(size=(500, 6)) + 1j * rng.normal(size=(500, 6)) * (rng.random((500, 6)) > 0.5)
    ev = np.concatenate([ev, ev.conj()], axis=1)
    assert set(np.unique(classify(ev)).tolist()) <= {int(c) for c in StabilityClass}


def test_describe_names_the_status_the_variable_and_the_value():
    assert describe(NAMES, Status.ATTAINABLE, -1, 0, np.nan, StabilityClass.SADDLE_FOCUS) == "attainable, saddle-focus"
    assert describe(NAMES, Status.ATTAINABLE, -1, 0, np.nan) == "attainable"
    text = describe(NAMES, Status.CONTROL_SATURATED, 7, +1, 31.25 * DEG)
    assert text == "unattainable: control saturated, rudder beyond its max (31.25 deg)"
    text = describe(NAMES, Status.STATE_OUTSIDE, 3, -1, -12 * DEG)
    assert text == "unattainable: state outside, alpha beyond its min (-12 deg)"
    assert describe(NAMES, Status.NOT_CONVERGED, -1, 0, np.nan) == "unattainable: not converged"


def test_a_reason_says_which_limit_stopped_the_trim_with_both_numbers():
    """Issue 11.8: 'state outside, alpha at its max limit (87.18 deg)' for an F-16 grid point at
    alpha 87.18 deg where X goes to 90 deg.  What stops it is the solver's hard stop for alpha
    (1.5 rad = 85.94 deg, trim.HARD_STOPS), not X's max: the reason says so, with the value, the
    stop and the data's max.  Each kind of limit reads with the bound beside the value."""
    from aeset.engine.status import HARD_STOPS, limit_phrase

    a = limit_phrase("alpha", +1, 87.18 * DEG, 90 * DEG, converged=False, hard=HARD_STOPS["alpha"][1])
    assert a == ("alpha reached 87.18 deg, past 85.94 deg, where the solver stops following alpha "
                 "(its max in the data is 90 deg): no trim found")
    assert limit_phrase("rudder", +1, 62.02 * DEG, 30 * DEG, converged=True) == \
        "rudder needs 62.02 deg, beyond its max of 30 deg"
    assert limit_phrase("rudder", -1, -74.0 * DEG, -30 * DEG, converged=False).startswith(
        "rudder reached -74 deg before Newton converged, beyond its min of -30 deg")
    assert limit_phrase("beta", +1, 30 * DEG, 30 * DEG, converged=True).startswith("beta is at its max of 30 deg, the edge")
    # the one line of a point says it too; without the bound it keeps the short form
    assert describe(NAMES, Status.STATE_OUTSIDE, 3, +1, 87.18 * DEG, bound=90 * DEG, converged=False,
                    hard=1.5) == "unattainable: state outside, " + a
    assert describe(NAMES, Status.STATE_OUTSIDE, 3, +1, 87.18 * DEG) == \
        "unattainable: state outside, alpha beyond its max (87.18 deg)"


def test_the_f16_alpha_87_point_is_stopped_by_the_solver_not_by_x():
    """The numbers of the reason checked against the engine: the bundled F-16 Fig. 6a point at
    alpha 87.18 deg, re-trimmed now, stops with alpha past the hard stop and inside X."""
    from aeset.engine.aircraft import DATA_DIR
    from aeset.engine.compute import Grid
    from aeset.engine.section import Section
    from aeset.engine.status import HARD_STOPS
    from aeset.engine.trim import TrimOptions

    sec = Section.load(DATA_DIR / "sections" / "f16-fig6a.h5")
    a = sec.axes[0].values
    i = int(np.argmin(np.abs(a - 87.18 * DEG)))
    assert abs(a[i] / DEG - 87.18) < 0.01
    idx = (i, sec.shape[1] // 2)
    text = sec.reason(idx)
    assert sec["status"][idx] == Status.STATE_OUTSIDE and sec.states[int(sec["limit"][idx])] == "alpha", text
    hard, x_max = HARD_STOPS["alpha"][1], sec.attrs["region_upper"][3]
    assert x_max / DEG == pytest.approx(90.0) and hard < a[i] < x_max
    assert f"past {hard / DEG:.4g} deg, where the solver stops following alpha" in text
    assert f"its max in the data is {x_max / DEG:.4g} deg" in text and "87.18 deg" in text
    # the engine, now: the same point trimmed again stops the same way, at the same value
    from aeset.engine.compute import SectionSpec, resolve_aircraft
    spec = SectionSpec.from_dict(sec.attrs["spec"])
    grid = Grid(spec, resolve_aircraft(spec))
    flat = int(np.ravel_multi_index(idx, sec.shape))
    r = grid.solve(np.array([flat]), None, TrimOptions())
    assert int(r["status"][0]) == Status.STATE_OUTSIDE and int(r["limit"][0]) == 3 and int(r["limit_side"][0]) == 1
    assert hard < r["limit_value"][0] <= x_max


def _one_of_each() -> Section:
    """A 3 x 3 section holding every stability class once, then unattainable points."""
    classes = [int(c) for c in StabilityClass.classes()]
    n = len(classes)
    side = int(np.ceil(np.sqrt(n + 2)))
    stab = np.full(side * side, int(StabilityClass.NOT_CLASSIFIED), dtype=np.int8)
    status = np.full(side * side, int(Status.CONTROL_SATURATED), dtype=np.int8)
    stab[:n] = classes
    status[:n] = Status.ATTAINABLE
    limit = np.where(status == Status.ATTAINABLE, -1, 7).astype(np.int8)
    data = {"stability": stab.reshape(side, side), "status": status.reshape(side, side),
            "limit": limit.reshape(side, side), "limit_side": np.ones((side, side), np.int8),
            "limit_value": np.full((side, side), 0.6)}
    ax = [Axis("alpha", np.linspace(0, 0.5, side), "rad"), Axis("beta", np.linspace(-0.2, 0.2, side), "rad")]
    return Section(axes=ax, states=NAMES[:5], controls=NAMES[5:], data=data)


def test_section_reason_is_the_trim_sentence():
    sec = _one_of_each()
    for idx in np.ndindex(sec.shape):
        d = sec.data
        expected = describe(NAMES, d["status"][idx], d["limit"][idx], d["limit_side"][idx], d["limit_value"][idx],
                            d["stability"][idx])  # no region in the attrs: the short form
        assert sec.reason(idx) == expected == figures.status_text(sec, idx)
    assert sec.reason((0, 0)) == "attainable, stable"
    assert sec.reason((sec.shape[0] - 1, sec.shape[1] - 1)).startswith("unattainable: control saturated, rudder")


def test_every_class_has_a_style_in_every_view():
    """Adding a class to StabilityClass must come with its style: scene marker (shape, colour,
    mesh), plotly symbol and legend glyph, each class distinct from the others."""
    sec = _one_of_each()
    labels = [c.label for c in StabilityClass.classes()]
    sets = scene.class_markers(sec, scene.layout_for(sec))
    assert [m.name for m in sets] == labels
    assert len({m.glyph for m in sets}) == len({tuple(m.color) for m in sets}) == len(labels)
    for m in sets:
        v, f = style.marker_mesh(m.glyph)
        assert len(v) >= 3 and len(f) >= 1
    fig = figures.stability_map_figure(sec)
    traces = [t for t in fig.data if t.name in labels]
    assert [t.name for t in traces] == labels
    assert len({t.marker.symbol for t in traces}) == len({t.marker.color for t in traces}) == len(labels)
    assert all(t.marker.symbol for t in traces)
    legend = figures.legend_html(figures.class_counts(sec))
    for label in labels:
        glyph = re.search(r"<svg[^>]*>(.*?)</svg> " + re.escape(label) + r" \(1\)", legend)
        assert glyph and glyph.group(1), label
