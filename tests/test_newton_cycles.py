"""Newton stops a point whose iterate returns to where it was two or three steps before, or that goes
round a cycle of period 2 to 4 twice to within a millionth of its steps (engine/newton.py).

Newton's map is deterministic: once an iterate repeats, the point cycles for as many iterations
as it is allowed and never converges.  Two cases: the textbook cubic x^3 - 2x + 2, whose Newton
iteration from 0 cycles 0, 1, 0, 1 (a superattracting 2-cycle; from -2 it converges to the real
root), and the f16's leading-edge-flap switch (the flap jumps from 0 to 15 deg at alpha = 5 deg,
JSBSim f16.xml, fcs/lef-pos-rad), across which the loads jump at two level trims of the bench's
grid flown in standard gravity (the bench itself takes JSBSim's gravity, where all of them trim).
"""
from __future__ import annotations

import numpy as np
import pytest

from aeset.engine import FlightCondition, load_aircraft
from aeset.engine.equations import FULL, System
from aeset.engine.status import ATTAINABLE, NOT_CONVERGED
from aeset.engine.trim import TrimOptions, TrimProblem
from aeset.engine.units import DEG


class Cubic(TrimProblem):
    """f(x) = x^3 - 2 x + 2 = 0 with a control held by its constraint u = y."""

    def __init__(self):
        self.system = System("cubic", ("x",), ("u",))
        self.constraint_names = ("u",)
        self.lower, self.upper = np.array([-5.0, -5.0]), np.array([5.0, 5.0])
        self.range = self.upper - self.lower
        self.hard_lower, self.hard_upper = np.full(2, -np.inf), np.full(2, np.inf)
        self.dyn = None

    def residual(self, z, y, blocks=None):
        x = z[:, 0]
        return np.stack([x ** 3 - 2.0 * x + 2.0, z[:, 1] - y[:, 0]], axis=1)


def test_a_two_cycle_is_stopped_and_a_converging_point_is_not():
    prob = Cubic()
    z0 = np.array([[0.0, 0.0], [-2.0, 0.0]])
    opts = TrimOptions(max_iterations=200)
    b = prob.solve(np.zeros((2, 1)), z0, opts, linearize_result=False)
    # from 0: the iterates 0, 1, 0, 1, ... : stopped after a few steps, not after 200
    assert b.status[0] == NOT_CONVERGED and not b.converged[0]
    assert b.iterations[0] <= 6
    assert min(abs(b.x[0, 0]), abs(b.x[0, 0] - 1.0)) < 1e-6   # where it stopped: on the cycle
    assert b.residual_norm[0] >= 1.0 - 1e-6                     # f(0) = 2, f(1) = 1: no root there
    # from -2: the real root of x^3 - 2 x + 2, -1.76929235... (Cardano), to the residual tolerance
    assert b.status[1] == ATTAINABLE and b.converged[1]
    assert abs(b.x[1, 0] - (-1.7692923542386314)) < 1e-9
    assert b.residual_norm[1] <= opts.residual_tol


class Arctan(Cubic):
    """f(x) = arctan x: Newton's map has an unstable 2-cycle +-c (arctan c = 2 c / (1 + c^2),
    c = 1.3917...); started just inside it, the iterates alternate near +-c with a deviation that
    grows every step, escape, and converge to the root 0 (a review's counterexample)."""

    def residual(self, z, y, blocks=None):
        return np.stack([np.arctan(z[:, 0]), z[:, 1] - y[:, 0]], axis=1)


def test_a_point_leaving_an_unstable_cycle_is_not_stopped(monkeypatch):
    """The repeats of a point that leaves an unstable cycle of Newton's map grow: it is not taken
    for a cycling point, and converges as it does without the watch."""
    import aeset.engine.newton as newton

    opts = TrimOptions(max_iterations=80)
    solve = lambda x0: Arctan().solve(np.zeros((len(x0), 1)), np.stack([x0, np.zeros(len(x0))], axis=1),  # noqa: E731
                                      opts, linearize_result=False)
    periods = newton.CYCLE_PERIODS
    monkeypatch.setattr(newton, "CYCLE_PERIODS", ())
    lo, hi = 1.39, 1.3918   # converges from lo, not from hi (the cycle of the difference Newton map lies between)
    assert solve(np.array([lo])).converged[0]
    assert not solve(np.array([hi])).converged[0]
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if solve(np.array([mid])).converged[0] else (lo, mid)
    # just inside: some starts ride the cycle a while (20 iterations or more) and converge, some
    # are thrown out (the basin's edge is not one point); those that converge must do so watched
    x0 = lo - 10.0 ** -np.arange(8.0, 14.0, 0.5)
    free = solve(x0)
    rode = free.converged & (free.iterations >= 20)
    assert rode.sum() >= 3
    monkeypatch.setattr(newton, "CYCLE_PERIODS", periods)
    watched = solve(x0)
    assert watched.converged[rode].all() and np.array_equal(watched.iterations[rode], free.iterations[rode])
    assert np.all(np.abs(watched.x[rode, 0]) < 1e-9)


class ThreeCycle(Cubic):
    """A piecewise linear f without a root whose Newton map takes 0 to 1, 1 to 2 and 2 back to 0:
    on x < 0.5 f = x - 1, on 0.5 <= x < 1.5 f = x - 2, on x >= 1.5 f = x (each piece's own root lies
    in another piece).  Its forward-difference slopes are the pieces' slopes, 1: Newton jumps to the
    piece's root exactly."""

    def residual(self, z, y, blocks=None):
        x = z[:, 0]
        f = np.where(x < 0.5, x - 1.0, np.where(x < 1.5, x - 2.0, x))
        return np.stack([f, z[:, 1] - y[:, 0]], axis=1)


def test_a_three_cycle_is_stopped():
    prob = ThreeCycle()
    z0 = np.array([[0.0, 0.0], [3.0, 0.0]])
    opts = TrimOptions(max_iterations=200)
    b = prob.solve(np.zeros((2, 1)), z0, opts, linearize_result=False)
    # from 0: 0, 1, 2, 0, 1, ... stopped when the iterate is back at 0 (3 steps) or on the next
    # repeat, not after 200; without the period-3 check it ran to 200
    for i in (0, 1):   # from 3: one step to 0 first (f = x there), then the same cycle
        assert b.status[i] == NOT_CONVERGED and not b.converged[i]
        assert b.iterations[i] <= 5
        assert np.min(np.abs(b.x[i, 0] - np.array([0.0, 1.0, 2.0]))) < 1e-9   # stopped on the cycle
        assert b.residual_norm[i] >= 1.0 - 1e-9   # |f| is 1, 1 and 2 on the cycle: no root


@pytest.fixture(scope="module")
def f16():
    return load_aircraft("jsbsim:f16")


def _level(ac, cases):
    """Level trims (V, gamma 0, no turn, beta 0) at (altitude m, Mach) pairs, one batch."""
    fcs = [FlightCondition.from_mach(h, 0.5, "jsbsim") for h, _ in cases]
    prob = TrimProblem.over(ac, fcs, FULL, ("V", "gamma", "turn_rate", "beta"))
    y = np.array([[m * fc.air.a, 0.0, 0.0, 0.0] for fc, (_, m) in zip(fcs, cases)])
    return prob.solve(y, None, TrimOptions(max_step=0.2, max_iterations=60), linearize_result=False)


def test_the_f16_flap_switch_stops_the_cycle(f16):
    # two of bench/jsbsim_trim.py's grid points (alt 1 + 9 i / 19 km, Mach 0.35 + 0.45 k / 19) whose
    # level trim in standard gravity needs the lift the flap switch jumps over, and an ordinary one
    h, m = np.linspace(1000.0, 10000.0, 20), np.linspace(0.35, 0.8, 20)
    cases = [(h[11], m[6]), (h[17], m[1]), (h[11], m[7])]
    b = _level(f16, cases)
    for i in (0, 1):
        assert b.status[i] == NOT_CONVERGED
        assert b.iterations[i] <= 10          # stopped on the repeat, not after 60
        assert b.residual_norm[i] > 1e-4      # no equilibrium: the loads jump across it
    assert abs(b.x[0, 3] - 5.0 * DEG) < 0.1 * DEG and abs(b.x[1, 3] - 15.0 * DEG) < 0.1 * DEG
    assert b.status[2] == ATTAINABLE and b.residual_norm[2] <= 1e-9
    alone = _level(f16, cases[2:])   # the ordinary point is what it is without the others
    assert np.array_equal(alone.x[0], b.x[2]) and alone.iterations[0] == b.iterations[2]


def test_the_kept_inverse_path_is_not_stopped_by_its_retries(f16):
    """A live step's kept inverses (engine/reuse.py) send a retried point back to where it was:
    that is not a cycle.  Seeded from the converged trims with their inverses, a Mach step
    converges as it does without the check."""
    cases = [(5000.0, 0.5), (5000.0, 0.6)]
    fcs = [FlightCondition.from_mach(h, 0.5, "jsbsim") for h, _ in cases]
    names = ("V", "gamma", "turn_rate", "beta")
    prob = TrimProblem.over(f16, fcs, FULL, names)
    y = np.array([[m * fc.air.a, 0.0, 0.0, 0.0] for fc, (_, m) in zip(fcs, cases)])
    first = prob.solve(y, None, TrimOptions(max_step=0.2), linearize_result=False, record_jacobian=True)
    assert np.all(first.status == ATTAINABLE)
    y2 = y.copy()
    y2[:, 0] *= 1.01
    seeded = prob.solve(
        y2, np.concatenate([first.x, first.u], axis=1), TrimOptions(), linearize_result=False,
        jacobian_inverse=first.jacobian_inverse)
    assert np.all(seeded.status == ATTAINABLE) and np.all(seeded.residual_norm <= 1e-9)


class DoubleRoot(Cubic):
    """f(x) = (x - 1)^2: a double root, which Newton approaches linearly (the error halves each
    step), a long run of fresh steps none of which comes back."""

    def residual(self, z, y, blocks=None):
        x = z[:, 0]
        return np.stack([(x - 1.0) ** 2, z[:, 1] - y[:, 0]], axis=1)


def test_a_slowly_converging_point_is_not_taken_for_a_cycle():
    b = DoubleRoot().solve(np.zeros((1, 1)), np.array([[3.0, 0.0]]), TrimOptions(max_iterations=100),
                           linearize_result=False)
    assert b.status[0] == ATTAINABLE and b.iterations[0] > 20  # the cycle checks saw every step of it
    assert abs(b.x[0, 0] - 1.0) < 1e-7  # a double root: the error is about the square root of the residual's


def test_the_cycle_stop_changes_no_label_of_a_section_and_saves_iterations(monkeypatch):
    """bench/live.py's 40 x 40 reduced f16-sl section at x_cg 0.40, cold: points whose iterates go
    round a 2- or 3-cycle that repeats only to 1e-9 (steps of a tenth of the ranges; above the
    exact checks' step_tol) are stopped there instead of at the iteration limit; every point's
    status and stability is the same as without the stop."""
    import aeset.engine.newton as newton_module
    from aeset.engine.compute import AxisSpec, SectionSpec, compute

    spec = SectionSpec("f16-sl", "reduced", ("alpha", "beta", "omega_v"),
                       (AxisSpec("alpha", -10 * DEG, 45 * DEG, 40), AxisSpec("beta", -20 * DEG, 20 * DEG, 40)),
                       fixed=(("omega_v", 0.0),), altitude=5000.0, mach=0.4, x_cg=0.40)
    now = compute(spec, boundaries=False, point_analysis=False)
    monkeypatch.setattr(newton_module, "CYCLE_PERIODS", ())
    before = compute(spec, boundaries=False, point_analysis=False)
    assert np.array_equal(now["status"], before["status"])
    assert np.array_equal(now["stability"], before["stability"])
    # 5920 against 6823 iterations, 299 against 383 Newton passes (2026-12-20)
    assert now["iterations"].sum() < before["iterations"].sum() - 400
