"""A trim problem over several flight conditions (``TrimProblem.over``): every point flies in its
own altitude, air and gravity, all in one Newton batch.  It must give what one problem per
condition gives, point by point (the rows of a batch are independent, so the same iterates)."""
import dataclasses

import numpy as np
import pytest

from aeset.engine import FULL, REDUCED, FlightCondition, SpecError, TrimOptions, TrimProblem, load_aircraft
from aeset.engine.atmosphere import stack_conditions

OPTIONS = TrimOptions(max_step=0.2, max_iterations=60)
NAMES = ("V", "gamma", "turn_rate", "beta")


def per_condition_and_over(ac, atm, alts, machs, system=FULL, names=NAMES, y_of=None):
    per, conds, ys = [], [], []
    for i, h in enumerate(alts):
        fc = FlightCondition.from_mach(h, 0.5, atm)
        fc = dataclasses.replace(fc, air=dataclasses.replace(fc.air, g=9.80665 - 3e-6 * h))  # own gravity too
        prob = TrimProblem(ac, fc, system, names)
        y = y_of(fc) if y_of else np.stack([machs * fc.air.a, 0 * machs, 0 * machs, 0 * machs], axis=1)
        per.append(prob.solve(y, None, OPTIONS))
        conds += [fc] * len(y)
        ys.append(y)
    over = TrimProblem.over(ac, conds, system, names).solve(np.concatenate(ys), None, OPTIONS)
    return per, over


def cat(per, key):
    return np.concatenate([getattr(b, key) for b in per])


@pytest.mark.parametrize("name,atm", [("jsbsim:f16", "jsbsim"), ("f16", "isa")])
def test_all_conditions_batch_gives_the_per_condition_trims(name, atm):
    ac = load_aircraft(name)
    # 1..10 km, M 0.2..0.8: the built-in f16 saturates its elevator at the slow end (a limit per point)
    per, over = per_condition_and_over(ac, atm, np.linspace(1000, 10000, 4), np.linspace(0.2, 0.8, 5))
    assert np.array_equal(cat(per, "status"), over.status)
    ok = over.status == 0
    assert ok.sum() >= 8 and (~ok).sum() >= (2 if name == "f16" else 0)   # the f16: limits, reasons too
    for key in ("x", "u"):
        assert np.max(np.abs(cat(per, key)[ok] - getattr(over, key)[ok])) <= 1e-10
    ev = np.sort_complex(cat(per, "eigenvalues")[ok])
    assert np.max(np.abs(ev - np.sort_complex(over.eigenvalues[ok])) / np.maximum(1.0, np.abs(ev))) <= 1e-8
    assert np.array_equal(cat(per, "stability"), over.stability)
    reasons = [b.reason(i) for b in per for i in range(b.status.size)]
    assert reasons == [over.reason(i) for i in range(over.status.size)]
    # one point's linear model is that of its own condition
    i = int(np.flatnonzero(ok)[-1])
    j, k = divmod(i, 5)
    assert np.allclose(over.point(i).linear_model().A, per[j].point(k).linear_model().A, rtol=0, atol=1e-9)


def test_speed_bounds_follow_each_points_speed_of_sound():
    """V's interval is the data's Mach range times each point's own speed of sound."""
    ac = load_aircraft("f16")
    lo = FlightCondition.from_mach(0.0, 0.5, "isa")
    hi = FlightCondition.from_mach(11000.0, 0.5, "isa")
    prob = TrimProblem.over(ac, [lo, hi], FULL, NAMES)
    assert prob.upper[0, 5] == pytest.approx(ac.mach_range[1] * lo.air.a, rel=1e-12)
    assert prob.upper[1, 5] == pytest.approx(ac.mach_range[1] * hi.air.a, rel=1e-12)
    assert prob.upper[0, 5] > prob.upper[1, 5] + 20.0   # a: 340.3 m/s at sea level, 295.1 at 11 km (ISA)


def test_reduced_system_over_conditions():
    ac = load_aircraft("f16")
    names = ("alpha", "beta", "omega_v")
    a = np.linspace(0.0, 0.5, 6)

    def y_of(fc):
        return np.stack([a, 0 * a, 0.2 + 0 * a], axis=1)

    per, over = per_condition_and_over(ac, "isa", [2000.0, 6000.0, 9000.0], None, REDUCED, names, y_of)
    assert np.array_equal(cat(per, "status"), over.status)
    ok = over.status == 0
    assert ok.sum() >= 9
    assert np.max(np.abs(cat(per, "u")[ok] - over.u[ok])) <= 1e-10


def test_wrong_number_of_points_is_refused():
    ac = load_aircraft("f16")
    fc = FlightCondition.from_mach(1000.0, 0.4, "isa")
    prob = TrimProblem.over(ac, [fc, fc], FULL, NAMES)
    with pytest.raises(SpecError, match="3 points for a problem over 2 flight conditions"):
        prob.solve(np.zeros((3, 4)))
    with pytest.raises(Exception, match="different atmospheres"):
        stack_conditions([fc, FlightCondition.from_mach(1000.0, 0.4, "jsbsim")])
