"""A drag step's seeds get at most ``warm.SEED_ITERATIONS`` Newton iterations: a seed that has not
converged by then is left to the step's flood from its converged neighbours, which gives those
points the labels a long seed solve gives them (bench/live.py's x_cg sweep past x_cg 0.375, where
points lose their equilibrium at a fold and their seeds ran 6 to 8 iterations before they stopped)."""
from dataclasses import replace

import numpy as np

from aeset.engine import warm
from aeset.engine.compute import AxisSpec, Grid, SectionSpec, compute
from aeset.engine.units import DEG

BENCH = SectionSpec("f16-sl", "reduced", ("alpha", "beta", "omega_v"),
                    (AxisSpec("alpha", -10 * DEG, 45 * DEG, 40), AxisSpec("beta", -20 * DEG, 20 * DEG, 40)),
                    fixed=(("omega_v", 0.0),), altitude=5000.0, mach=0.4, x_cg=0.375)


def _drag(values, limit, monkeypatch):
    """Drag steps along x_cg from a cold section at BENCH's x_cg; returns each step's labels and
    the iterations of the seed solves' unconverged points."""
    monkeypatch.setattr(warm, "SEED_ITERATIONS", limit)
    seeds_failed, orig = [], Grid.solve

    def solve(self, idx, z0, options, jacobian_inverse=None):
        r = orig(self, idx, z0, options, jacobian_inverse)
        if jacobian_inverse is not None:   # the seed solve (the flood's solves keep no inverses)
            seeds_failed.append(r["iterations"][~r["converged"]])
        return r

    monkeypatch.setattr(Grid, "solve", solve)
    prev, labels = compute(BENCH, boundaries=False), []
    for v in values:
        prev = compute(replace(BENCH, x_cg=v), boundaries=False, warm_start=prev, multistart=False,
                       point_analysis=False)
        labels.append(np.stack([prev["status"], prev["stability"]], axis=-1))
    return labels, np.concatenate(seeds_failed)


def test_a_seed_that_fails_is_left_to_the_flood_with_the_same_labels(monkeypatch):
    values, limit = [0.38, 0.385, 0.39, 0.395], warm.SEED_ITERATIONS
    assert limit < 6
    long, failed_long = _drag(values, 12, monkeypatch)
    short, failed_short = _drag(values, limit, monkeypatch)
    # without the limit, seeds of points that lost their equilibrium ran past it ...
    assert np.sum(failed_long > limit) >= 10
    # ... with it none does, and every step labels its points as without it
    assert failed_short.size and failed_short.max() <= limit
    for a, b in zip(long, short):
        assert np.mean(np.all(a == b, axis=-1)) >= 0.999
