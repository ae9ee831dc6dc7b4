"""Newton with kept inverse Jacobians (engine/reuse.py): the same equilibria and statuses as
plain Newton, whatever the kept inverses are worth."""
import numpy as np

from aeset.engine import REDUCED, FlightCondition, TrimOptions, TrimProblem, load_aircraft
from aeset.engine.units import DEG

F16 = load_aircraft("f16-sl")
NAMES = ("alpha", "beta", "omega_v")


def _grid(n=8):
    a, b = np.meshgrid(np.linspace(-5, 35, n) * DEG, np.linspace(-10, 10, n) * DEG, indexing="ij")
    return np.stack([a.ravel(), b.ravel(), np.zeros(a.size)], axis=1)


def _z(batch):
    return np.concatenate([batch.x, batch.u], axis=1)


def _solved_nearby():
    """Solutions at Mach 0.40 with their kept inverses, and the problem at Mach 0.41."""
    y = _grid()
    near = TrimProblem(F16, FlightCondition.from_mach(5000.0, 0.40), REDUCED, NAMES)
    first = near.solve(y, None, TrimOptions().for_start(), linearize_result=False, record_jacobian=True)
    prob = TrimProblem(F16, FlightCondition.from_mach(5000.0, 0.41), REDUCED, NAMES)
    return y, first, prob


def test_recorded_inverses_are_the_inverse_jacobians_at_the_solutions():
    y, first, _ = _solved_nearby()
    ok = first.converged
    assert ok.sum() > 20
    near = first.problem
    _, J = near.residual_jacobian(_z(first)[ok], y[ok], TrimOptions().fd_step)
    # the last Newton Jacobian is taken one (tiny) step before the solution: equal to FD accuracy
    prod = np.einsum("aij,ajk->aik", first.jacobian_inverse[ok], J)
    assert np.max(np.abs(prod - np.eye(J.shape[1]))) < 1e-4


def test_kept_inverses_give_the_same_equilibria_as_newton():
    y, first, prob = _solved_nearby()
    ok = first.converged
    seeds = _z(first)[ok]
    plain = prob.solve(y[ok], seeds, linearize_result=False)
    kept = prob.solve(y[ok], seeds, linearize_result=False, jacobian_inverse=first.jacobian_inverse[ok])
    np.testing.assert_array_equal(kept.status, plain.status)
    both = plain.converged & kept.converged
    assert both.sum() == plain.converged.sum()
    assert np.max(np.abs(_z(kept)[both] - _z(plain)[both]) / prob.range) < 1e-9
    assert np.all(kept.residual_norm[both] <= TrimOptions().residual_tol)
    assert kept.jacobian_inverse.shape == (ok.sum(), 8, 8)


def test_useless_kept_inverses_fall_back_to_fresh_jacobians():
    """Inverses that do not contract (a scaled identity, and NaN for some points) are renewed:
    the result is still Newton's."""
    y, first, prob = _solved_nearby()
    ok = first.converged
    seeds = _z(first)[ok]
    bad = np.repeat(1e3 * np.eye(8)[None], ok.sum(), axis=0)
    bad[::3] = np.nan
    plain = prob.solve(y[ok], seeds, linearize_result=False)
    kept = prob.solve(y[ok], seeds, linearize_result=False, jacobian_inverse=bad)
    np.testing.assert_array_equal(kept.status, plain.status)
    both = plain.converged & kept.converged
    assert both.sum() == plain.converged.sum()
    assert np.max(np.abs(_z(kept)[both] - _z(plain)[both]) / prob.range) < 1e-9


def test_broyden_updates_of_the_kept_inverses_save_iterations_and_keep_the_equilibria(monkeypatch):
    """Seeds and inverses from x_cg 0.30 at x_cg 0.33 (the kept inverses are off by the pitch
    moment's change): with Broyden's update after each kept step (``reuse.BROYDEN``) the same
    equilibria as plain Newton in fewer iterations than the chord iteration (331 against 481
    over these 64 points when this was written)."""
    from aeset.engine import reuse

    y = _grid()
    cond = FlightCondition.from_mach(5000.0, 0.40)
    near = TrimProblem(F16.with_x_cg(0.30), cond, REDUCED, NAMES)
    first = near.solve(y, None, TrimOptions().for_start(), linearize_result=False, record_jacobian=True)
    ok = first.converged
    seeds, H = _z(first)[ok], first.jacobian_inverse[ok]
    prob = TrimProblem(F16.with_x_cg(0.33), cond, REDUCED, NAMES)
    plain = prob.solve(y[ok], seeds, linearize_result=False)
    runs = {}
    for on in (False, True):
        monkeypatch.setattr(reuse, "BROYDEN", on)
        runs[on] = prob.solve(y[ok], seeds, linearize_result=False, jacobian_inverse=H)
    for r in runs.values():
        np.testing.assert_array_equal(r.status, plain.status)
        both = plain.converged & r.converged
        assert both.sum() == plain.converged.sum()
        assert np.max(np.abs(_z(r)[both] - _z(plain)[both]) / prob.range) < 1e-9
    assert runs[True].iterations.sum() < 0.85 * runs[False].iterations.sum()


def test_a_point_whose_kept_steps_keep_failing_goes_on_with_plain_newton(monkeypatch):
    """Points of the x_cg sweep that lose their equilibrium (alpha 43.6 deg, x_cg 0.365 -> 0.37 on
    the 40 x 40 section of bench/live.py): a kept step fails, a fresh Jacobian's step is taken, the
    next kept step fails again ...  With the alternation after ``reuse.REJECTIONS`` failed kept
    steps stopped, they stop as plain Newton does (its cycle check), instead of at the iteration
    limit (30 each without the rule)."""
    from aeset.engine import reuse

    beta = (-20 + np.arange(16, 24) * 40 / 39) * DEG
    y = np.stack([np.full(beta.size, (-10 + 38 * 55 / 39) * DEG), beta, np.zeros(beta.size)], axis=1)
    cond = FlightCondition.from_mach(5000.0, 0.40)
    before = TrimProblem(F16.with_x_cg(0.365), cond, REDUCED, NAMES)
    first = before.solve(y, None, TrimOptions().for_start(), linearize_result=False, record_jacobian=True)
    prob = TrimProblem(F16.with_x_cg(0.37), cond, REDUCED, NAMES)
    plain = prob.solve(y, _z(first), linearize_result=False)
    lost = first.converged & ~plain.converged
    assert lost.sum() >= 3
    kept = prob.solve(y, _z(first), linearize_result=False, jacobian_inverse=first.jacobian_inverse)
    np.testing.assert_array_equal(kept.status, plain.status)
    assert np.all(kept.iterations[lost] < TrimOptions().max_iterations)
    monkeypatch.setattr(reuse, "REJECTIONS", 127)  # the alternation runs to the limit
    endless = prob.solve(y, _z(first), linearize_result=False, jacobian_inverse=first.jacobian_inverse)
    assert np.all(endless.iterations[lost] == TrimOptions().max_iterations)
