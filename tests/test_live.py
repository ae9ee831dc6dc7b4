"""Warm-started sections (engine/warm.py): the same set as a cold compute, from a section in
memory or read from a file; refused when the grids differ."""
from dataclasses import replace

import numpy as np
import pytest

from aeset.engine.compute import AxisSpec, SectionSpec, compute
from aeset.engine.errors import SpecError
from aeset.engine.section import Section
from aeset.engine.status import Status
from aeset.engine.units import DEG

BASE = SectionSpec("f16-sl", "reduced", ("alpha", "beta", "omega_v"),
                   (AxisSpec("alpha", -10 * DEG, 45 * DEG, 24), AxisSpec("beta", -20 * DEG, 20 * DEG, 20)),
                   fixed=(("omega_v", 30 * DEG),), altitude=5000.0, mach=0.4)


def _labels(sec):
    return np.stack([sec["status"], sec["stability"]], axis=-1)


def _same_equilibria(a, b):
    """Attainable in both: the same (x, u) to well inside the Newton tolerance's scale."""
    both = a.attainable & b.attainable
    return np.max(np.abs(a["x"][both] - b["x"][both])), np.max(np.abs(a["u"][both] - b["u"][both]))


@pytest.mark.parametrize("field,values", [("mach", [0.42, 0.44, 0.46]), ("x_cg", [0.30, 0.32, 0.34])])
def test_warm_sweep_gives_the_cold_set(field, values):
    prev = compute(BASE, boundaries=False)
    same = total = 0
    for v in values:
        spec = replace(BASE, **{field: v})
        cold = compute(spec, boundaries=False)
        warm = compute(spec, boundaries=False, warm_start=prev)
        assert warm.attrs["warm_start"] == 1
        eq = np.all(_labels(cold) == _labels(warm), axis=-1)
        same += int(eq.sum())
        total += eq.size
        dx, du = _same_equilibria(cold, warm)
        # both converge to the same root: differences at the solver's tolerance, not a branch
        assert dx < 1e-6 and du < 1e-6, (v, dx, du)
        # the warm result is complete (linearised, classified) as a cold one
        assert np.all(np.isfinite(warm["eigenvalues"][warm.attainable]))
        prev = warm
    # issue 18's criterion: labels at least 99.5 % identical over a sweep
    assert same / total >= 0.995, same / total


def test_warm_start_from_a_file_seeds_from_its_attainable_points(tmp_path):
    sec = compute(BASE, boundaries=False)
    p = sec.save(tmp_path / "s.h5")
    loaded = Section.load(p)
    assert loaded.seeds is None  # never written: only the attainable points' x, u seed it
    spec = replace(BASE, mach=0.43)
    warm = compute(spec, boundaries=False, warm_start=loaded)
    cold = compute(spec, boundaries=False)
    assert np.mean(np.all(_labels(cold) == _labels(warm), axis=-1)) >= 0.995
    assert int(np.sum(warm["status"] == Status.ATTAINABLE)) == int(np.sum(cold["status"] == Status.ATTAINABLE))


def test_live_step_without_multistart_keeps_the_seeded_set():
    prev = compute(BASE, boundaries=False)
    spec = replace(BASE, mach=0.41)
    quick = compute(spec, boundaries=False, warm_start=prev, multistart=False)
    cold = compute(spec, boundaries=False)
    assert np.mean(np.all(_labels(cold) == _labels(quick), axis=-1)) >= 0.995


def test_warm_start_on_another_grid_is_refused():
    prev = compute(BASE, boundaries=False)
    other = BASE.with_axes(AxisSpec("alpha", -10 * DEG, 45 * DEG, 12), BASE.axes[1])
    with pytest.raises(SpecError, match="warm start: grid"):
        compute(other, boundaries=False, warm_start=prev)


def test_drag_steps_chain_on_kept_jacobians_and_give_the_cold_classes():
    """Drag steps (no multi-start, no point analysis) warm-started from each other, so that the
    second steps with the inverse Jacobians the first kept (engine/reuse.py): the cold labels."""
    prev = compute(BASE, boundaries=False)
    assert prev.jacobian_inverses is None  # a cold compute keeps none
    for mach in (0.41, 0.42):
        spec = replace(BASE, mach=mach)
        step = compute(spec, boundaries=False, warm_start=prev, multistart=False, point_analysis=False)
        cold = compute(spec, boundaries=False)
        assert step.jacobian_inverses is not None
        kept = np.all(np.isfinite(step.jacobian_inverses), axis=(1, 2))
        assert np.all(kept[step.attainable.ravel()])  # every solution has its inverse
        assert np.mean(np.all(_labels(cold) == _labels(step), axis=-1)) >= 0.995
        dx, du = _same_equilibria(cold, step)
        assert dx < 1e-6 and du < 1e-6, (mach, dx, du)
        # without the point analysis: eigenvalues and classes, no eigenvectors or mode names
        assert step.attrs["point_analysis"] == 0
        att = step.attainable
        assert np.all(np.isnan(step["eigenvectors"][att])) and np.all(step["mode_name"][att] == -1)
        np.testing.assert_allclose(np.sort_complex(step["eigenvalues"][att]), np.sort_complex(cold["eigenvalues"][att]),
                                   rtol=1e-5, atol=1e-7)
        prev = step


def test_drag_step_keeps_the_reason_of_points_nothing_reaches():
    """Points that neither a seed nor the flood reaches in a drag step keep the warm section's
    status and limit (no default-guess trim); the exact (multi-start) step trims them."""
    prev = compute(BASE, boundaries=False)
    spec = replace(BASE, mach=0.41)
    step = compute(spec, boundaries=False, warm_start=prev, multistart=False, point_analysis=False)
    untouched = step["iterations"] == 0
    assert np.any(untouched)  # this section has points far from every converged one
    for k in ("status", "limit", "limit_side"):
        np.testing.assert_array_equal(step[k][untouched], prev[k][untouched])
    exact = compute(spec, boundaries=False, warm_start=prev)
    assert np.all(exact["iterations"][untouched] > 0)


def test_an_exact_step_on_its_classes_completes_to_the_full_point_analysis():
    """The explorer shows an exact step computed without the point analysis, then completes it
    (``warm.point_analysis_data``): the same arrays as the full compute of the same step."""
    from aeset.engine.compute import resolve_aircraft
    from aeset.engine.warm import point_analysis_data

    prev = compute(BASE, boundaries=False)
    spec = replace(BASE, mach=0.41)
    quick = compute(spec, boundaries=False, warm_start=prev, point_analysis=False)
    full = compute(spec, boundaries=False, warm_start=prev)
    att = full.attainable
    assert np.any(att) and np.array_equal(quick.attainable, att)
    assert np.all(np.isnan(quick["B"][att])) and np.all(quick["mode_name"][att] == -1)
    data = point_analysis_data(quick, spec, resolve_aircraft(spec))
    quick.data.update(data)
    for k in ("A", "B", "eigenvalues", "eigenvectors", "participation"):
        np.testing.assert_allclose(quick[k][att], full[k][att], rtol=1e-12, atol=1e-14, err_msg=k)
    for k in ("stability", "mode_name", "hq_short_period", "hq_dutch_roll", "nonsmooth"):
        np.testing.assert_array_equal(quick[k], full[k], err_msg=k)
    assert point_analysis_data(full, spec, resolve_aircraft(spec)) == {}  # nothing left out


def test_a_drag_steps_point_is_analysed_on_demand():
    """``point.section_point`` of a drag step's section (no B, no eigenvectors stored): A and B
    of the point by central differences, an eigen-decomposition of that A (A v = v w)."""
    from aeset.engine.point import section_point

    prev = compute(BASE, boundaries=False)
    spec = replace(BASE, mach=0.41)
    step = compute(spec, boundaries=False, warm_start=prev, multistart=False, point_analysis=False)
    exact = compute(spec, boundaries=False, warm_start=prev)
    idx = tuple(int(v) for v in np.argwhere(step.attainable & exact.attainable)[5])
    _, x, u, A, B, w, v = section_point(step, idx)
    assert np.all(np.isfinite(B)) and np.all(np.isfinite(v))
    np.testing.assert_allclose(A @ v, v * w, atol=1e-9 * np.abs(A).max())
    # the drag step's trim is the exact one to its looser tolerance (warm.DRAG_TOL)
    np.testing.assert_allclose(A, exact["A"][idx], rtol=1e-4, atol=1e-6 * np.abs(A).max())
    np.testing.assert_allclose(B, exact["B"][idx], rtol=1e-4, atol=1e-6 * np.abs(B).max())


def test_a_cancel_stops_the_exact_step_between_its_phases():
    """A newer live target cancels the exact step; its phases (seeds, flood, multi-start, default
    guesses, other branches) each start with a progress call, so a cancel set once the seeds are
    solved stops it before any solve from default guesses (the multi-start's), even when no flood
    wave reports progress in between (here a flood that does nothing)."""
    import threading

    from aeset.engine.compute import Grid, resolve_aircraft
    from aeset.engine.flood import Cancelled, Progress, State, coarse_points
    from aeset.engine.warm import warm_fill

    prev = compute(BASE, boundaries=False)
    spec = replace(BASE, mach=0.41)
    grid = Grid(spec, resolve_aircraft(spec), warm=True)
    solves, orig = [], grid.solve

    def recorded(idx, z0, options, jacobian_inverse=None):
        solves.append("default" if z0 is None else "seeded")
        return orig(idx, z0, options, jacobian_inverse)

    grid.solve = recorded
    cancel = threading.Event()

    def cancel_after_seeds(fraction, message):
        if message == "warm start":
            cancel.set()  # as a slider message while the seeds were solved would

    with pytest.raises(Cancelled):
        warm_fill(grid, State(grid.P, grid.k), prev, spec.options, Progress(cancel_after_seeds, cancel, grid.P), [],
                  lambda *a, **k: None, coarse_points(grid.shape))
    assert solves == ["seeded"], solves


def test_a_warm_start_over_many_flight_conditions_is_one_batch_with_the_same_trims():
    """An alpha x altitude section has a flight condition per altitude; a warm start solves all its
    points in one Newton batch (``warm.solve_over``, ``TrimProblem.over``) instead of one batch per
    condition: the same trims, point by point.  Its drag and exact steps give the cold labels."""
    from aeset.engine.compute import Grid, resolve_aircraft
    from aeset.engine.flood import fields

    alt = SectionSpec("f16-sl", "reduced", ("alpha", "beta", "omega_v"),
                      (AxisSpec("alpha", -10 * DEG, 45 * DEG, 16), AxisSpec("altitude", 0.0, 12000.0, 6)),
                      fixed=(("beta", 0.0), ("omega_v", 0.0)), mach=0.4)
    prev = compute(alt, boundaries=False)
    spec = replace(alt, x_cg=0.31)
    grid = Grid(spec, resolve_aircraft(spec), warm=True)
    idx = np.flatnonzero(np.all(np.isfinite(prev.seeds), axis=1))
    assert np.unique(grid.group[idx]).size == 6
    per_condition = {}  # a cold grid's way: one Newton batch per condition (with the inverses kept)
    for g in np.unique(grid.group[idx]):
        sel = np.flatnonzero(grid.group[idx] == g)
        b = fields(grid.problems[g].solve(grid.y[idx[sel]], prev.seeds[idx[sel]], spec.options,
                                          linearize_result=False, record_jacobian=True))
        for k, v in b.items():
            per_condition.setdefault(k, np.empty((idx.size,) + v.shape[1:], v.dtype))[sel] = v
    one = grid.solve(idx, prev.seeds[idx], spec.options)  # a warm grid's: one batch over them all
    for k in ("status", "converged", "iterations", "limit"):
        np.testing.assert_array_equal(one[k], per_condition[k], err_msg=k)
    np.testing.assert_allclose(one["z"], per_condition["z"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(one["jacobian_inverse"], per_condition["jacobian_inverse"], rtol=1e-9, atol=1e-12)
    cold = compute(spec, boundaries=False)
    step = compute(spec, boundaries=False, warm_start=prev, multistart=False, point_analysis=False)
    for sec in (step, compute(spec, boundaries=False, warm_start=prev)):
        assert np.mean(np.all(_labels(cold) == _labels(sec), axis=-1)) >= 0.995
    # the drag step's A, linearised in one batch over the conditions, is each condition's own
    from aeset.engine.linearise import DRAG_FORWARD, state_matrix

    att = np.flatnonzero(step.attainable.ravel())
    n = len(step.states)
    A = step["A"].reshape(-1, n, n)
    x, u = step["x"].reshape(grid.P, n), step["u"].reshape(grid.P, -1)
    for g in np.unique(grid.group[att]):
        i = att[grid.group[att] == g]
        np.testing.assert_allclose(A[i], state_matrix(grid.problems[g], x[i], u[i], DRAG_FORWARD), rtol=1e-12, atol=1e-12)


def test_a_drag_along_one_value_extrapolates_its_seeds():
    """A section warm-started from one that differs in one value (Mach) keeps how its solutions
    moved (``Section.seed_slope``) and the earlier sections along that value; the next warm start
    along it seeds each point on the polynomial through them (``predictor.predicted_seeds``): the
    quadratic where its term stands out of the solutions' noise (``predictor.CURVATURE``), else the
    linear: fewer Newton iterations than from the last solutions, and the cold labels.  Another
    value moved too, or a step too long: no extrapolation."""
    from aeset.engine.compute import Grid, resolve_aircraft
    from aeset.engine.predictor import CURVATURE, MAX_EXTRAPOLATION, predicted_seeds
    from aeset.engine.warm import warm_seeds

    drag = dict(boundaries=False, multistart=False, point_analysis=False)
    c = compute(BASE, boundaries=False)
    s0 = compute(replace(BASE, mach=0.41), warm_start=c, **drag)
    s1 = compute(replace(BASE, mach=0.42), warm_start=s0, **drag)
    slope = s1.seed_slope
    assert slope["key"] == "mach" and slope["step"] == pytest.approx(0.01, abs=1e-12)
    assert [v for v, _ in slope["history"]] == [0.40, 0.41]
    assert slope["history"][0][1] is c.seeds and slope["history"][1][1] is s0.seeds
    both = np.all(np.isfinite(s0.seeds), axis=1) & np.all(np.isfinite(s1.seeds), axis=1)
    assert both.sum() > 100
    np.testing.assert_allclose(slope["dz"][both], s1.seeds[both] - s0.seeds[both], rtol=0, atol=1e-15)
    assert not np.any(np.isfinite(slope["dz"][~both]))

    spec = replace(BASE, mach=0.435)  # 1.5 times the last step
    grid = Grid(spec, resolve_aircraft(spec), warm=True)
    idx, seeds, _ = warm_seeds(grid, s1)
    linear = s1.seeds + 1.5 * slope["dz"]
    # the parabola through Mach 0.40, 0.41, 0.42 at 0.435: Lagrange weights 1.875, -5.25, 4.375
    quadratic = 1.875 * c.seeds - 5.25 * s0.seeds + 4.375 * s1.seeds
    all3 = both & np.all(np.isfinite(c.seeds), axis=1)
    with np.errstate(invalid="ignore"):
        shows = all3 & (np.max(np.abs(quadratic - linear) / grid.range, axis=1) > CURVATURE)
    expected = np.where(shows[:, None], quadratic, np.where(both[:, None], linear, s1.seeds))
    np.testing.assert_allclose(seeds, expected[idx], rtol=0, atol=1e-12)

    predicted = compute(spec, warm_start=s1, **drag)
    plain = compute(spec, warm_start=replace(s1, seed_slope=None), **drag)
    att = predicted.attainable
    # 4.0 against 5.9 a point when this was written
    assert predicted["iterations"][att].mean() < 0.8 * plain["iterations"][att].mean()
    cold = compute(spec, boundaries=False)
    assert np.mean(np.all(_labels(cold) == _labels(predicted), axis=-1)) >= 0.995
    assert predicted.seed_slope["key"] == "mach"
    assert [v for v, _ in predicted.seed_slope["history"]] == [0.41, 0.42]  # the last ORDER sections

    for other in (replace(BASE, mach=0.44, x_cg=0.33), replace(BASE, mach=0.42 + 0.01 * (MAX_EXTRAPOLATION + 0.5))):
        assert predicted_seeds(Grid(other, resolve_aircraft(other), warm=True), s1) is None
    assert compute(replace(BASE, mach=0.42), boundaries=False, warm_start=s1).seed_slope is None  # nothing moved


def test_an_x_cg_drag_seeds_on_the_parabola_closer_than_on_the_line(monkeypatch):
    """An x_cg step moves the solutions a hundred times as far as a Mach step of the sliders, and
    along a curve: the quadratic predictor's seeds are far nearer the step's solutions than the
    linear one's (median 1e-6 against 1e-4 of a range on the 40 x 40 section of bench/live.py)."""
    from aeset.engine import predictor
    from aeset.engine.compute import Grid, resolve_aircraft

    drag = dict(boundaries=False, multistart=False, point_analysis=False)
    prev = compute(replace(BASE, x_cg=0.30), boundaries=False)
    for v in (0.305, 0.31, 0.315):
        prev = compute(replace(BASE, x_cg=v), warm_start=prev, **drag)
    spec = replace(BASE, x_cg=0.32)
    grid = Grid(spec, resolve_aircraft(spec), warm=True)
    quadratic = predictor.predicted_seeds(grid, prev)
    monkeypatch.setattr(predictor, "ORDER", 1)
    linear = predictor.predicted_seeds(grid, prev)
    monkeypatch.undo()
    step = compute(spec, warm_start=prev, **drag)
    ok = np.all(np.isfinite(step.seeds), axis=1) & np.all(np.isfinite(quadratic), axis=1)
    err = {k: np.median(np.max(np.abs(z[ok] - step.seeds[ok]) / grid.range, axis=1))
           for k, z in (("quadratic", quadratic), ("linear", linear))}
    assert err["quadratic"] < err["linear"] / 5, err
    cold = compute(spec, boundaries=False)
    assert np.mean(np.all(_labels(cold) == _labels(step), axis=-1)) >= 0.995


def test_a_drag_step_leaves_out_front_points_nothing_changed_for():
    """Front points (unconverged, next to a converged one) that failed keep their reason for up to
    ``front.SKIPS`` drag steps while no neighbour converged anew or moved by more than
    ``front.MOVE`` of a range (``engine/front.py``); the drag steps keep the cold labels."""
    from types import SimpleNamespace

    from aeset.engine import front
    from aeset.engine.compute import Grid, resolve_aircraft
    from aeset.engine.flood import neighbours

    drag = dict(boundaries=False, multistart=False, point_analysis=False)
    prev = compute(BASE, boundaries=False)
    steps = []
    for m in (0.41, 0.42, 0.43, 0.44, 0.45):
        spec = replace(BASE, mach=m)
        prev = compute(spec, warm_start=prev, **drag)
        steps.append(prev)
        cold = compute(spec, boundaries=False)
        assert np.mean(np.all(_labels(cold) == _labels(prev), axis=-1)) >= 0.995
    first = steps[0].front_tries
    conv = np.all(np.isfinite(steps[0].seeds), axis=1)
    assert first["points"].size > 10 and not np.any(conv[first["points"]])
    assert np.all(np.any(np.isfinite(first["seeds"][..., 0]), axis=1))  # each has a converged neighbour
    counts = np.concatenate([s.front_tries["skipped"] for s in steps])
    assert counts.max() == front.SKIPS and counts.min() == 0
    left_out = steps[1].front_tries["points"][steps[1].front_tries["skipped"] > 0]
    np.testing.assert_array_equal(steps[1]["status"].ravel()[left_out], steps[0]["status"].ravel()[left_out])

    # the rule itself, on the first step's front: nothing changed -> all left out
    spec = replace(BASE, mach=0.42)
    grid = Grid(spec, resolve_aircraft(spec), warm=True)
    st = SimpleNamespace(z=steps[0].seeds.copy(), converged=conv.copy())
    np.testing.assert_array_equal(front.unchanged(grid, st, first), first["points"])
    p = int(first["points"][0])
    off = next(d[0] for j, d in enumerate(neighbours(grid.shape)) if np.isfinite(first["seeds"][0, j, 0]))
    st.z[p + off] += 2 * front.MOVE * grid.range  # a neighbour's solution moved
    assert p not in front.unchanged(grid, st, first)
    st.z[p + off] -= 2 * front.MOVE * grid.range
    lost = [d[0] for jj, d in enumerate(neighbours(grid.shape)) if not np.isfinite(first["seeds"][0, jj, 0])
            and d[1][p]]
    if lost:  # a neighbour that had not converged has
        st.converged[p + lost[0]] = True
        st.z[p + lost[0]] = st.z[p + off]
        assert p not in front.unchanged(grid, st, first)
        st.converged[p + lost[0]] = False
    tired = dict(first, skipped=np.full(first["points"].size, front.SKIPS, dtype=np.int16))
    assert front.unchanged(grid, st, tired).size == 0


def test_a_drag_back_to_a_value_it_had_predicts_without_dividing_by_zero():
    """Mach 0.40 -> 0.41 -> 0.40 -> 0.41: the third step's parabola would go through 0.40 twice
    (its Lagrange weights divided by zero: 'live step failed' in the explorer).  The predictor
    keeps the line through the last two there (at 0.41: the solutions it had there), and the step
    has the cold section's labels."""
    from aeset.engine.compute import Grid, resolve_aircraft
    from aeset.engine.predictor import predicted_seeds

    drag = dict(boundaries=False, multistart=False, point_analysis=False)
    prev = compute(BASE, boundaries=False)
    for mach in (0.41, 0.40):
        prev = compute(replace(BASE, mach=mach), warm_start=prev, **drag)
    assert [v for v, _ in prev.seed_slope["history"]] == [0.40, 0.41]
    spec = replace(BASE, mach=0.41)
    seeds = predicted_seeds(Grid(spec, resolve_aircraft(spec), warm=True), prev)
    both = np.all(np.isfinite(prev.seeds), axis=1) & np.all(np.isfinite(prev.seed_slope["history"][-1][1]), axis=1)
    # the line through Mach 0.41 and 0.40, at 0.41, is the solutions the drag had at 0.41
    np.testing.assert_allclose(seeds[both], prev.seed_slope["history"][-1][1][both], rtol=0, atol=1e-12)
    step = compute(spec, warm_start=prev, **drag)
    cold = compute(spec, boundaries=False)
    assert np.mean(np.all(_labels(cold) == _labels(step), axis=-1)) >= 0.995
