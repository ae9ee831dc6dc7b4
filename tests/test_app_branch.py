"""A line's continued branch in the trim-control and locus figures (stable solid, unstable dashed,
folds marked, the parameter turning back), and a section's curves over its stability map."""
import numpy as np
import pytest

from aeset.app import figures, line_figures
from aeset.app.branch import stretches
from aeset.engine.continuation import follow
from aeset.engine.section import Axis, Section
from aeset.engine.stability import StabilityClass
from aeset.engine.status import Status
from normal_forms import FOLD_LAMBDA, SFold


@pytest.fixture(scope="module")
def s_line():
    """The S-shaped branch of tests/normal_forms.SFold as a line section: the grid part holds only
    the lower sheet up to its fold (what a line computed point by point gets)."""
    p = SFold()
    z0 = p.default_guess(np.array([[-1.0, 0.0]]))[0]
    br = follow(p, np.zeros(2), 0, z0, -1.0, (-1.0, 1.0), parameter="mu1")
    lower = np.flatnonzero(np.cumsum(np.r_[0, np.diff(br.value) < 0]) == 0)  # up to the first fold
    n, m = 3, 2
    k = lower.size
    data = {"x": br.x[lower], "u": br.u[lower], "eigenvalues": br.eigenvalues[lower],
            "stability": br.stability[lower], "status": br.status[lower],
            "A": np.zeros((k, n, n)), "B": np.zeros((k, n, m)), "eigenvectors": np.zeros((k, n, n), complex)}
    sec = Section(axes=[Axis("mu1", br.value[lower], "1")], states=("x1", "x2", "x3"), controls=("u1", "u2"),
                  data=data, attrs={"region_lower": list(p.lower), "region_upper": list(p.upper)})
    sec.branch = br
    return sec


def test_controls_figure_draws_the_whole_s_with_stable_solid_and_unstable_dashed(s_line):
    br = s_line.branch
    fig = line_figures.line_controls_figure(s_line)
    u1 = [t for t in fig.data if t.name == "u1" and t.mode == "lines"]
    runs = stretches(br)
    assert len(u1) == len(runs) == 3  # lower stable, middle saddle, upper stable
    assert [t.line.dash for t in u1] == ["solid", "dash", "solid"]
    # the dashed stretch is the middle sheet: it runs backwards in the parameter, between the folds
    mid = np.asarray(u1[1].x, float)
    assert np.all(np.diff(mid) < 0) and mid.max() == pytest.approx(FOLD_LAMBDA, abs=1e-3)
    assert mid.min() == pytest.approx(-FOLD_LAMBDA, abs=1e-3)
    # together the stretches are the whole branch, mu1 from -1 to 1 and back past the folds
    xs = np.concatenate([np.asarray(t.x, float) for t in u1])
    assert xs.min() == pytest.approx(-1.0) and xs.max() == pytest.approx(1.0)
    folds = [t for t in fig.data if t.name and t.name.startswith("fold at")]
    assert len(folds) == 2 * len(s_line.controls)  # on each control's curve, named once in the legend
    assert sorted({round(float(t.x[0]), 9) for t in folds}) == pytest.approx([-FOLD_LAMBDA, FOLD_LAMBDA], abs=1e-8)
    assert sum(bool(t.showlegend) for t in folds) == 2
    assert {t.name for t in fig.data} >= {"stable", "unstable", "beyond a limit"}  # what the dashes mean


def test_locus_shows_the_equilibria_past_the_fold(s_line):
    br = s_line.branch
    fig = line_figures.eigen_locus_figure(s_line)
    locus = fig.data[0]
    att = br.status == Status.ATTAINABLE
    assert len(locus.x) == int(att.sum()) * 3  # every branch point, not only the line's grid
    assert len(locus.x) > s_line.shape[0] * 3
    sym = np.asarray(locus.marker.symbol)
    unstable = np.repeat(br.stability[att] != StabilityClass.STABLE, 3)
    assert np.all(sym[unstable] == "circle-open") and np.all(sym[~unstable] == "circle")
    # the saddle's real eigenvalue 1 - 3 x3^2 > 0 is in the locus
    assert np.max(np.asarray(locus.x, float)) == pytest.approx(1.0, abs=0.01)


def test_stability_map_draws_the_sections_curves(ab_section_30x24):
    sec = ab_section_30x24
    assert sec.curves
    fig = figures.stability_map_figure(sec)
    drawn = [t for t in fig.data if t.legendgroup in {c.kind for c in sec.curves}]
    assert len(drawn) == len(sec.curves)
    for t, c in zip(drawn, sec.curves):
        n = len(c.points) + (1 if c.closed else 0)
        assert len(t.x) == n
        np.testing.assert_allclose(np.asarray(t.x, float)[:len(c.points)], np.degrees(c.points[:, 0]))
    # one legend entry per kind
    named = [t.name for t in drawn if t.showlegend]
    assert len(named) == len(set(named)) == len({c.kind for c in sec.curves})
