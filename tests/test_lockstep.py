"""Newton solves advanced together (engine/lockstep.py, flood.solve_together): each solve's result
is the one it gets alone, bit for bit, in fewer model calls than the solves one after the other."""
from __future__ import annotations

import numpy as np
import pytest

from aeset.engine.compute import AxisSpec, Grid, SectionSpec, resolve_aircraft
from aeset.engine.flood import coarse_points, solve_together
from aeset.engine.lockstep import Lockstep
from aeset.engine.trim import TrimOptions
from aeset.engine.units import DEG


@pytest.fixture(scope="module")
def grid():
    spec = SectionSpec("f16-sl", "reduced", ("alpha", "beta", "omega_v"),
                       (AxisSpec("alpha", -10 * DEG, 45 * DEG, 9), AxisSpec("beta", -20 * DEG, 20 * DEG, 7)),
                       fixed=(("omega_v", 0.0),))
    return Grid(spec, resolve_aircraft(spec))


@pytest.fixture
def calls(model_calls):
    return model_calls


def test_start_and_multistart_together_equal_each_alone(grid, calls):
    opts = TrimOptions()
    jobs = [(np.array([grid.P // 2]), opts.for_start()), (coarse_points(grid.shape), opts.for_multistart())]
    alone = []
    calls[0] = 0
    for idx, o in jobs:
        alone.append(grid.solve(idx, None, o))
    n_alone = calls[0]
    calls[0] = 0
    together = solve_together(grid, jobs)
    n_together = calls[0]
    for a, t in zip(alone, together):
        assert set(a) == set(t)
        for k in a:
            assert a[k].dtype == t[k].dtype and np.array_equal(a[k], t[k], equal_nan=True), k
    assert alone[0]["converged"].all() and alone[1]["converged"].any()
    # one call a round for both (the final residuals ride along): at most the longer solve's count + 1
    n_each = [int(a["iterations"].max()) + 1 for a in alone]
    assert n_together <= max(n_each) + 1 < n_alone, (n_together, n_each, n_alone)


def test_results_arrive_as_points_stop(grid):
    """A point's result is delivered once it stopped and its final residual is in, while the others
    of its solve still iterate; each delivered result equals the solve's own."""
    idx = coarse_points(grid.shape)
    opts = TrimOptions().for_multistart()
    ref = grid.solve(idx, None, opts)
    prob = grid.problems[0]
    got = {}
    rounds = []
    ls = Lockstep()
    ls.add(prob, grid.y[idx], prob.default_guess(grid.y[idx]), opts, lambda rows, r: got.update(
        {int(i): (len(rounds), {k: v[j] for k, v in r.items()}) for j, i in enumerate(rows)}))
    while ls:
        ls.round()
        rounds.append(1)
    assert sorted(got) == list(range(idx.size))
    for i, (when, r) in got.items():
        for k, v in r.items():
            assert np.array_equal(v, ref[k][i], equal_nan=True), (i, k)
        # delivered the round after its last iteration
        assert when == int(ref["iterations"][i]), (i, when)
    assert len({w for w, _ in got.values()}) > 1   # not all at the end
