"""The propeller's steady speed solver (engine/jsbsim/steady.py, solve_bracketed): the root the
grid selects, to 1e-13 relative, in a few calls, also where the function has a kink or a jump
at the root; and on the c172p's own power balance, every point to the root scipy's brentq finds
in the same grid cell."""
from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq

from aeset.engine.jsbsim import steady
from aeset.engine.jsbsim.steady import GRID, solve_bracketed


class Counted:
    """f(x, rows) of per-point functions g(x, r), counting calls and each point's evaluations."""

    def __init__(self, g, n):
        self.g, self.calls, self.evals = g, 0, np.zeros(n, dtype=int)

    def __call__(self, x, rows):
        self.calls += 1
        np.add.at(self.evals, rows, 1)
        return self.g(np.asarray(x, dtype=float), np.asarray(rows))


def c172p_at_random_states(seed: int, n: int = 200):
    """The set-up of the tests at random c172p states: the aircraft, its engine unit, a random
    generator seeded with ``seed``, the flight condition they share and ``n`` zeros."""
    from aeset.engine import FlightCondition, load_aircraft

    ac = load_aircraft("jsbsim:c172p")
    return (ac, ac.model.m.engines[0].engine, np.random.default_rng(seed),
            FlightCondition.from_speed(1500.0, 50.0, "jsbsim"), np.zeros(n))


def spy_on_solver(monkeypatch) -> list:
    """Every solve_bracketed call from now on: (f, lo, hi, roots, Counted) appended to the list."""
    seen, solve = [], steady.solve_bracketed

    def spy(f, lo, hi, rtol=1e-13, seed=None):
        c = Counted(f, np.size(lo))
        out = solve(c, lo, hi, rtol, seed)
        seen.append((f, lo, hi, out, c))
        return out

    monkeypatch.setattr(steady, "solve_bracketed", spy)
    return seen


ROOTS = np.array([950.0, 1234.5678, 2222.0, 2700.0])


def _solve(g):
    f = Counted(g, ROOTS.size)
    x = solve_bracketed(f, np.full(ROOTS.size, 300.0), np.full(ROOTS.size, 8100.0))
    return x, f


def test_smooth_power_balance_converges_to_1e13_in_few_calls():
    # a piston-like surplus: engine power ~ linear in speed, absorbed ~ cube
    x, f = _solve(lambda x, r: 50.0 * x * (1.0 - (x / ROOTS[r]) ** 2))
    np.testing.assert_allclose(x, ROOTS, rtol=1e-13)
    assert f.calls <= 1 + 4, f.calls


@pytest.mark.parametrize("ratio", [10.0, 0.1])
def test_kink_at_the_root_still_converges_superlinearly(ratio):
    """A table breakpoint at the root: slope changes by ``ratio`` there (Illinois stalled on
    such ends: the secant fell on the near-zero end and the far end was halved ~20 times)."""
    def g(x, r):
        d = x / ROOTS[r] - 1.0
        return np.where(d < 0, -d, -ratio * d) * 1e5
    x, f = _solve(g)
    np.testing.assert_allclose(x, ROOTS, rtol=1e-13)
    assert f.calls <= 1 + 8, f.calls


def test_jump_at_the_root_is_bisected_to_the_tolerance():
    x, f = _solve(lambda x, r: np.where(x < ROOTS[r], 1.0, -1.0))
    np.testing.assert_allclose(x, ROOTS, rtol=1e-13)
    assert f.calls <= 1 + steady.ITERATIONS


def test_highest_surplus_to_deficit_change_is_the_root():
    """Three roots (a windmilling fold): surplus, deficit, surplus, deficit; the highest
    change from surplus to deficit is the stable speed JSBSim's time march settles on."""
    x, _ = _solve(lambda x, r: -(x - 600.0) * (x - 900.0) * (x - ROOTS[r] - 1000.0))
    np.testing.assert_allclose(x, ROOTS + 1000.0, rtol=1e-13)


def test_no_sign_change_gives_the_end_with_the_smaller_value():
    x, _ = _solve(lambda x, r: x + 0.0 * r)
    np.testing.assert_array_equal(x, 300.0)


def test_c172p_balance_every_point_at_brentqs_root_in_seven_calls(monkeypatch):
    """The c172p's own power balance at 200 random states (speed, throttle, alpha, rates): each
    propeller speed is the root brentq finds in the grid cell the solver chose, to 1e-12, and
    the batch needed at most six paired steps after the grid (the old Illinois iterations
    took up to 35 on ~8 % of a section's points)."""
    ac, unit, rng, fc, z = c172p_at_random_states(3)
    n = len(z)
    u = {"elevator": z, "aileron": z, "rudder": z, "throttle": rng.uniform(0.0, 1.0, n)}
    env, _ = ac.model.env_for(rng.uniform(-0.05, 0.25, n), z, *rng.uniform(-0.3, 0.3, (3, n)),
                              rng.uniform(20.0, 75.0, n), u, fc, 0.0)
    seen = spy_on_solver(monkeypatch)
    rpm = env.get("propulsion/engine/propeller-rpm")
    (f, lo, hi, out, c), = seen
    np.testing.assert_array_equal(np.sort(out), np.sort(rpm))   # distinct states: each solved once
    assert c.calls <= 1 + 6, c.calls
    xs = lo[0] * (hi[0] / lo[0]) ** np.linspace(0.0, 1.0, GRID)
    for k in range(n):
        g = lambda v: float(f(np.array([v]), np.array([k]))[0])  # noqa: E731
        j = np.searchsorted(xs, out[k]) - 1
        ref = brentq(g, xs[j], xs[j + 1], xtol=1e-14 * out[k], rtol=1e-15)
        assert abs(out[k] - ref) <= 1e-12 * ref, (k, out[k], ref)


def test_points_with_equal_inputs_are_solved_once_and_get_the_same_state(monkeypatch):
    """A Jacobian's rows that perturb only a surface or the roll rate (the propeller's x-axis
    flow does not see p) have the point's propeller inputs: solved once, the same speed as
    the point alone."""
    from aeset.engine import FlightCondition, load_aircraft

    ac = load_aircraft("jsbsim:c172p")
    fc = FlightCondition.from_speed(1500.0, 50.0, "jsbsim")
    base = dict(alpha=np.array([0.05, 0.1]), V=np.array([40.0, 60.0]), throttle=np.array([0.3, 0.7]))

    def rpm(rep, p=0.0, elevator=0.0):
        z = np.zeros(2 * rep)
        u = {"elevator": z + elevator, "aileron": z, "rudder": z, "throttle": np.tile(base["throttle"], rep)}
        pp = z + np.repeat(np.arange(rep), 2) * p
        env, _ = ac.model.env_for(np.tile(base["alpha"], rep), z, pp, z, z, np.tile(base["V"], rep), u, fc, 0.0)
        return env.get("propulsion/engine/propeller-rpm")

    seen = spy_on_solver(monkeypatch)
    alone = rpm(1)
    many = rpm(4, p=0.01, elevator=0.1)
    assert [np.size(lo) for _, lo, *_ in seen] == [2, 2]
    np.testing.assert_array_equal(many, np.tile(alone, 4))


def test_engine_power_beyond_the_lever_stops_continues_with_the_end_slopes():
    """Throttle past 1 (or below 0): the power at the stop plus the secant slope of the last
    0.1 times the excess, at every speed and for any subset of points (rows)."""
    from aeset.engine import FlightCondition, load_aircraft
    from aeset.engine.jsbsim.steady import EnginePower

    ac = load_aircraft("jsbsim:c172p")
    eng = ac.model.m.engines[0].engine.engine
    fc = FlightCondition.from_speed(1500.0, 50.0, "jsbsim")
    thr = np.array([-0.2, 0.5, 1.0, 1.3])
    z = np.zeros(4)
    env, _ = ac.model.env_for(z + 0.05, z, z, z, z, z + 50.0, {"elevator": z, "aileron": z, "rudder": z, "throttle": thr}, fc, 0.0)
    mix = eng.inputs(env, "")
    rpm = np.array([1900.0, 2100.0, 2300.0, 2500.0])
    hp = lambda t: eng.power_hp(env, rpm, np.full(4, t), **mix)  # noqa: E731
    want = np.array([hp(0.0)[0] - 0.2 * (hp(0.1)[0] - hp(0.0)[0]) / 0.1, hp(0.5)[1], hp(1.0)[2],
                     hp(1.0)[3] + 0.3 * (hp(1.0)[3] - hp(0.9)[3]) / 0.1])
    power = EnginePower(eng, env, thr, mix)
    np.testing.assert_allclose(power(rpm), want, rtol=1e-14)
    rows = np.array([3, 0, 0, 1])
    np.testing.assert_allclose(power(rpm[rows], rows), want[rows], rtol=1e-14)


def test_seeds_from_the_last_solves_give_the_same_root_in_fewer_calls(monkeypatch):
    """The c172p at 200 random states solved cold, then again a Jacobian's step away (seeded by
    the memo of the first solve): the same roots as a cold solve to 1e-13, in at most 3 calls;
    a seed in another grid cell than the root's changes nothing (the grid's cell decides)."""
    from aeset.engine.jsbsim.steady import PropUnit

    ac, unit, rng, fc, z = c172p_at_random_states(5)
    n = len(z)
    thr, alpha, V = rng.uniform(0.0, 1.0, n), rng.uniform(-0.05, 0.25, n), rng.uniform(20.0, 75.0, n)

    def rpm(dV=0.0):
        u = {"elevator": z, "aileron": z, "rudder": z, "throttle": thr}
        env, _ = ac.model.env_for(alpha, z, z, z, z, V + dV, u, fc, 0.0)
        return env.get("propulsion/engine/propeller-rpm")

    seen = spy_on_solver(monkeypatch)
    unit._recent, unit._memo = (), None
    rpm()
    seeded = rpm(1e-6 * 50.0)
    unit._recent, unit._memo = (), None
    cold = rpm(1e-6 * 50.0)
    # seeds from far-away states only (a 20 ft/s faster batch): still the grid's roots
    unit._recent, unit._memo = (), None
    rpm(20.0)
    far = rpm(1e-6 * 50.0)
    calls = [c.calls for *_, c in seen]
    np.testing.assert_allclose(seeded, cold, rtol=1e-13)
    np.testing.assert_allclose(far, cold, rtol=1e-13)
    assert calls[1] <= 3 < calls[0], calls
    assert isinstance(unit, PropUnit) and "_memo" in unit.__dict__
    import pickle
    assert pickle.loads(pickle.dumps(unit))._memo is None   # seeds stay in their process
