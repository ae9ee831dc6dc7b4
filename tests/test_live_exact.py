"""A live exact step (``compute(..., warm_start=section)`` with the multi-start, engine/warm.py): its
coarse multi-start and default guesses run in the background of its flood (``Grid.background``,
engine/flood.py ``Overlap``), in fewer model calls, with the result they give one after the other."""
from dataclasses import replace

import numpy as np
import pytest

from aeset.engine import equations
from aeset.engine.compute import AxisSpec, Grid, SectionSpec, compute, resolve_aircraft
from aeset.engine.flood import Background
from aeset.engine.units import DEG

# bench/live.py's section: 40 x 40 reduced f16-sl, alpha x beta, Omega_V 0, H 5 km, M 0.4
SPEC = SectionSpec("f16-sl", "reduced", ("alpha", "beta", "omega_v"),
                   (AxisSpec("alpha", -10 * DEG, 45 * DEG, 40), AxisSpec("beta", -20 * DEG, 20 * DEG, 40)),
                   fixed=(("omega_v", 0.0),), altitude=5000.0, mach=0.4)


@pytest.fixture
def calls(model_calls):
    return model_calls


def _at_once(self, idx, options):
    """``Grid.background`` as the solves were before it: solved at once, one after the other."""
    r = self.solve(idx, None, options)
    return Background(lambda: r)


def test_the_exact_steps_background_solves_give_its_result_in_fewer_model_calls(calls, monkeypatch):
    # a drag along x_cg to 0.39, where points of the multi-start and of the default guesses run to
    # their 80 and 30 iterations (drifting 2-cycles): then the exact step there, both ways
    prev = compute(replace(SPEC, x_cg=0.375), boundaries=False)
    for x in (0.3825, 0.39):
        spec = replace(SPEC, x_cg=x)
        prev = compute(spec, aircraft=resolve_aircraft(spec), warm_start=prev, multistart=False,
                       boundaries=False, point_analysis=False)
    ac = resolve_aircraft(spec)
    calls[0] = 0
    now = compute(spec, aircraft=ac, warm_start=prev, boundaries=False)
    n_now = calls[0]
    monkeypatch.setattr(Grid, "background", _at_once)
    calls[0] = 0
    before = compute(spec, aircraft=ac, warm_start=prev, boundaries=False)
    n_before = calls[0]
    assert set(now.data) == set(before.data)
    for k in now.data:  # the same trims, statuses, reasons, linearisations: bit for bit
        assert np.array_equal(now.data[k], before.data[k], equal_nan=True), k
    assert now.alternates == before.alternates
    assert np.array_equal(now.seeds, before.seeds, equal_nan=True)
    assert np.array_equal(now.jacobian_inverses, before.jacobian_inverses, equal_nan=True)
    # 85 against 139 model calls (2026-12-20): the long runs share the flood's calls
    assert n_now < 0.8 * n_before, (n_now, n_before)
    cold = compute(spec, aircraft=ac, boundaries=False)
    same = (now["status"] == cold["status"]) & (now["stability"] == cold["stability"])
    assert np.mean(same) >= 0.995  # issue 18's criterion; 100 % here


def test_a_cancel_stops_the_exact_step_within_a_round(calls):
    """A newer live target (compute's cancel) stops the exact step between two rounds of its flood
    and background solves, not at the end of a flood wave or of the multi-start's 80 iterations."""
    import threading

    from aeset.engine.flood import Cancelled

    prev = compute(replace(SPEC, x_cg=0.375), boundaries=False)
    spec = replace(SPEC, x_cg=0.39)
    prev = compute(spec, aircraft=resolve_aircraft(spec), warm_start=prev, multistart=False, boundaries=False,
                   point_analysis=False)
    for at in (12, 40):  # in the flood with the multi-start beside it; in the multi-start's long run
        cancel = threading.Event()
        calls[0] = 0
        f = equations.Dynamics.f_and_load

        def cancelling(self, *a, **k):
            if calls[0] == at:
                cancel.set()
            return f(self, *a, **k)
        equations.Dynamics.f_and_load = cancelling
        try:
            with pytest.raises(Cancelled):
                compute(spec, aircraft=resolve_aircraft(spec), warm_start=prev, boundaries=False, cancel=cancel)
        finally:
            equations.Dynamics.f_and_load = f
        # the round the cancel came in finishes (its model call, the final residuals riding along)
        assert calls[0] <= at + 2, (at, calls[0])
