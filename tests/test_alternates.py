"""Alternates: a second attainable equilibrium kept at a grid point (``Section.alternates``).

The case (tests/conftest.py ``two_branch_specs``): the F/A-18 HARV at M 0.4, 5 km holds each load
factor n_z = 3.0 .. 3.1 g at two angles of attack, before and past its lift peak.  The section
warm-started from a post-stall alpha x beta section keeps one of each pair on the grid and the
other as an alternate.  Both are checked against the trim equations themselves (residuals), against
an independent single-point Newton trim from a guess on each side of the lift peak, and their
classes against the eigenvalues of a fresh finite-difference Jacobian.
"""
import numpy as np
import pytest

from aeset.engine.aircraft import load_aircraft
from aeset.engine.atmosphere import FlightCondition
from aeset.engine.linearise import linearize
from aeset.engine.section import Section
from aeset.engine.stability import StabilityClass, classify
from aeset.engine.trim import TrimProblem, trim
from aeset.engine.units import DEG

from conftest import assert_section_sound, two_branch_specs


@pytest.fixture(scope="module")
def case(two_branch_section):
    sec = two_branch_section
    spec = two_branch_specs()[0]
    ac = load_aircraft(spec.aircraft)
    fc = FlightCondition.from_mach(spec.altitude, spec.mach, spec.atmosphere)
    problem = TrimProblem(ac, fc, spec.system, spec.constraints)
    return sec, ac, fc, problem


def _y(sec, problem, index):
    """The grid point's maneuver parameters in the problem's constraint order."""
    vals = {a.name: float(a.values[k]) for a, k in zip(sec.axes, index)} | dict(sec.attrs["fixed"])
    return np.array([vals[k] for k in problem.constraint_names])


def test_the_section_has_alternates_that_are_other_real_equilibria(case):
    sec, ac, fc, problem = case
    assert_section_sound(sec)
    alpha = sec.states.index("alpha")
    assert len(sec.alternates) >= 6, len(sec.alternates)
    seen = set()
    for a in sec.alternates:
        idx = tuple(a["index"])
        assert idx not in seen   # one other equilibrium per point here
        seen.add(idx)
        assert sec.attainable[idx]   # the grid holds an attainable one too
        y = _y(sec, problem, idx)
        z_alt = np.r_[a["x"], a["u"]]
        z_grid = np.r_[sec["x"][idx], sec["u"][idx]]
        # both satisfy the trim equations f(x, u) = 0, g(x, u) = y
        for z in (z_alt, z_grid):
            assert np.max(np.abs(problem.residual(z[None], y[None]))) < 1e-8
        # they are different equilibria: alpha apart by far more than the solver's tolerance
        # (either side of the lift peak near 47 deg), not one point found twice
        assert abs(a["x"][alpha] - sec["x"][idx][alpha]) > 8 * DEG
        assert min(a["x"][alpha], sec["x"][idx][alpha]) < 45 * DEG < max(a["x"][alpha], sec["x"][idx][alpha])
        # within the aircraft's data and control limits
        assert np.all(z_alt >= problem.lower - 1e-9) and np.all(z_alt <= problem.upper + 1e-9)
        # the class is that of the eigenvalues of a fresh Jacobian at the alternate
        A, _ = linearize(problem, z_alt[None, :problem.system.n], z_alt[None, problem.system.n:])
        w = np.linalg.eigvals(A[0])
        stored = np.array([complex(re_, im) for re_, im in a["eigenvalues"]])
        assert np.max(np.min(np.abs(w[:, None] - stored[None, :]), axis=0)) < 1e-6 * max(1.0, np.abs(w).max())
        assert a["stability"] == int(classify(w[None])[0]) != StabilityClass.NOT_CLASSIFIED
    # before the lift peak stable, past it an unstable focus: the two branches differ in class
    pre, post = set(), set()
    for a in sec.alternates:
        idx = tuple(a["index"])
        pair = sorted([(a["x"][alpha], a["stability"]), (sec["x"][idx][alpha], int(sec["stability"][idx]))])
        pre.add(pair[0][1])
        post.add(pair[1][1])
    assert pre == {StabilityClass.STABLE} and post == {StabilityClass.UNSTABLE_FOCUS}, (pre, post)


def test_a_plain_trim_from_either_side_of_the_lift_peak_finds_the_same_two(case):
    """An independent check: the single-point Newton trim (``trim``), started at alpha 35 deg and
    at 55 deg, converges to the grid's and the alternate's equilibria at each alternate's point."""
    sec, ac, fc, problem = case
    alpha = sec.states.index("alpha")
    for a in sec.alternates:
        idx = tuple(a["index"])
        cons = dict(zip(problem.constraint_names, _y(sec, problem, idx)))
        found = []
        for a0 in (35 * DEG, 55 * DEG):
            guess = np.zeros(problem.system.n + problem.system.m)
            guess[alpha] = a0
            r = trim(ac, fc, "reduced", cons, guess=guess)
            assert r.attainable, r.reason
            found.append(np.r_[r.x, r.u])
        both = [np.r_[a["x"], a["u"]], np.r_[sec["x"][idx], sec["u"][idx]]]
        both.sort(key=lambda z: z[alpha])
        for z_trim, z_sec in zip(found, both):
            assert np.max(np.abs(z_trim - z_sec) / problem.range) < 1e-6


def test_alternates_survive_the_file_and_mark_their_points(case, tmp_path):
    from aeset.app import scene

    sec = case[0]
    sec.save(tmp_path / "two.h5")
    back = Section.load(tmp_path / "two.h5")
    assert back.alternates == sec.alternates
    lay = scene.layout_for(back)
    marks = scene.alternate_points(back, lay)
    idx = np.array([a["index"] for a in back.alternates])
    np.testing.assert_allclose(np.sort(marks, axis=0), np.sort(lay.positions(idx[:, 0], idx[:, 1], 0), axis=0))


def test_the_warm_seeded_branch_stays_on_the_grid_and_the_panel_says_so(case):
    """engine/warm.py: where the multi-start finds another equilibrium than the warm seed's, the
    seeded one (past the lift peak, continued from the post-stall warm section) stays on the
    grid and the multi-start's (before the peak) is the alternate; no point was re-solved from
    its neighbours.  The point panel names where each one came from."""
    from aeset.app.reasons import alternates_html

    sec = case[0]
    alpha = sec.states.index("alpha")
    assert sec.attrs["warm_start"] == 1 and sec.attrs["warm_branch_points"] == 0
    for a in sec.alternates:
        idx = tuple(a["index"])
        assert "source" not in a  # the multi-start's, not a replaced warm solution
        assert a["x"][alpha] < 45 * DEG < sec["x"][idx][alpha]
        html = alternates_html(sec, idx)
        assert "continued from the section it was warm-started from" in html and "from the multi-start" in html
