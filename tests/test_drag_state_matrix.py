"""A drag step's state matrix (engine/linearise.py ``DRAG_FORWARD``): the rates' columns by forward
differences, one model row each, the others central as the exact step's; the same classes."""
from dataclasses import replace

import numpy as np

from aeset.engine import equations
from aeset.engine.compute import AxisSpec, Grid, SectionSpec, compute, resolve_aircraft
from aeset.engine.linearise import DRAG_FORWARD, state_matrix
from aeset.engine.stability import classify
from aeset.engine.units import DEG

BASE = SectionSpec("f16-sl", "reduced", ("alpha", "beta", "omega_v"),
                   (AxisSpec("alpha", -10 * DEG, 45 * DEG, 24), AxisSpec("beta", -20 * DEG, 20 * DEG, 20)),
                   fixed=(("omega_v", 0.0),), altitude=5000.0, mach=0.4)


def _column_error(A, ref):
    """|A - ref| relative to each column's largest entry of ref."""
    return np.abs(A - ref) / np.maximum(np.abs(ref).max(axis=1, keepdims=True), 1e-6)


def test_forward_rate_columns_are_the_central_ones_to_1e_7_and_the_rest_identical():
    sec = compute(BASE, boundaries=False)
    prob = Grid(BASE, resolve_aircraft(BASE)).problems[0]
    att = np.flatnonzero(sec.attainable.ravel())
    x, u = sec["x"].reshape(-1, 5)[att], sec["u"].reshape(-1, 3)[att]
    central = state_matrix(prob, x, u)
    np.testing.assert_array_equal(central, sec["A"].reshape(-1, 5, 5)[att])  # the stored (cold) A exactly
    mixed = state_matrix(prob, x, u, DRAG_FORWARD)
    rates = [prob.system.states.index(s) for s in DRAG_FORWARD]
    others = [j for j in range(5) if j not in rates]
    np.testing.assert_array_equal(mixed[:, :, others], central[:, :, others])
    err = _column_error(mixed, central)[:, :, rates]
    # a forward difference's error is about h f'' / 2, h = sqrt(eps) of the scale: far below 1e-7
    # of a column, but not zero (they are other differences)
    assert err.max() < 1e-7 and err.max() > 0.0, err.max()
    # an independent reference: central differences at a tenth of the step (error ~ h^2 f''')
    fine = np.empty_like(central)
    h = 1e-7 * np.maximum(np.abs(x), prob.range[:5])
    for j in rates:
        xp, xm = x.copy(), x.copy()
        xp[:, j] += h[:, j]
        xm[:, j] -= h[:, j]
        fine[:, :, j] = (prob.dyn.f(xp, u) - prob.dyn.f(xm, u)) / (2 * h[:, j, None])
    assert _column_error(mixed, fine)[:, :, rates].max() < 1e-6


def test_a_drag_step_takes_seven_rows_a_point_and_gives_the_classes_of_the_central_a(monkeypatch):
    from aeset.engine import compute as compute_module

    # failed points' residuals in the same call (test below) left out here: Dynamics.f is the A's alone
    monkeypatch.setattr(compute_module, "DEFER_FAILED_RESIDUALS", False)
    prev = compute(BASE, boundaries=False)
    spec = replace(BASE, x_cg=0.31)
    rows = []
    f = equations.Dynamics.f

    def counted(self, x, u, blocks=None):
        rows.append(np.shape(x)[0])
        return f(self, x, u, blocks)

    equations.Dynamics.f = counted
    try:
        step = compute(spec, boundaries=False, warm_start=prev, multistart=False, point_analysis=False)
    finally:
        equations.Dynamics.f = f
    att = np.flatnonzero(step.attainable.ravel())
    assert att.size > 100
    # the state matrix's call (Dynamics.f is only called by it in a drag step): 2 x 2 central rows
    # (alpha, beta) and 3 forward ones (p, q, r), instead of 2 x 5; the point's own row is Newton's
    # final residual's (below: the same A as with it evaluated again)
    assert rows == [7 * att.size], (rows, att.size)
    prob = Grid(spec, resolve_aircraft(spec)).problems[0]
    x, u = step["x"].reshape(-1, 5)[att], step["u"].reshape(-1, 3)[att]
    np.testing.assert_array_equal(step["A"].reshape(-1, 5, 5)[att], state_matrix(prob, x, u, DRAG_FORWARD))
    central = state_matrix(prob, x, u)
    np.testing.assert_array_equal(step["stability"].ravel()[att], classify(np.linalg.eigvals(central)))
    # the exact step (multi-start) keeps the central A of a cold compute
    exact = compute(spec, boundaries=False, warm_start=prev, point_analysis=False)
    ea = np.flatnonzero(exact.attainable.ravel())
    np.testing.assert_array_equal(exact["A"].reshape(-1, 5, 5)[ea],
                                  state_matrix(prob, exact["x"].reshape(-1, 5)[ea], exact["u"].reshape(-1, 3)[ea]))


def test_newtons_final_residual_is_the_residual_at_the_stored_point_bit_for_bit():
    # a drag step's forward columns take their base row f(x, u) from it (state_matrix's f0): it must
    # be the evaluation at the final iterate, not at the one before (a converged point's last step
    # is tiny but not zero: the A would be off by (f(z) - f(z_prev)) / h)
    g = Grid(BASE, resolve_aircraft(BASE))
    prob = g.problems[0]
    idx = np.arange(0, g.P, 7)
    batch = prob.solve(g.y[idx], None, prob_options(), linearize_result=False)
    z = np.concatenate([batch.x, batch.u], axis=1)
    done = np.flatnonzero(np.isfinite(batch.residual_norm))
    assert batch.converged.sum() > 20 and batch.iterations[batch.converged].min() >= 2
    np.testing.assert_array_equal(batch.final_residual[done], prob.residual(z[done], g.y[idx][done]))
    np.testing.assert_array_equal(batch.residual_norm[done], np.abs(batch.final_residual[done]).max(axis=1))
    conv = np.flatnonzero(batch.converged)
    x, u = batch.x[conv], batch.u[conv]
    np.testing.assert_array_equal(state_matrix(prob, x, u, DRAG_FORWARD, batch.final_residual[conv, :5]),
                                  state_matrix(prob, x, u, DRAG_FORWARD))


def prob_options():
    from aeset.engine.trim import TrimOptions

    return TrimOptions().for_start()


def test_a_drag_steps_failed_residuals_ride_in_the_state_matrix_call_with_the_same_results(monkeypatch):
    # warm.DEFER_FAILED_RESIDUALS: Newton leaves the final residuals of a drag step's failed points to
    # compute._assemble, which evaluates them in the state matrix's model call; every array the same
    from aeset.engine import compute as compute_module
    from aeset.engine.status import ATTAINABLE

    calls = []
    f_and_load = equations.Dynamics.f_and_load

    def counted(self, x, u, blocks=None):
        calls.append(np.shape(x)[0])
        return f_and_load(self, x, u, blocks)

    prev = compute(BASE, boundaries=False)
    out = {}
    for defer in (False, True):
        monkeypatch.setattr(compute_module, "DEFER_FAILED_RESIDUALS", defer)
        monkeypatch.setattr(equations.Dynamics, "f_and_load", counted)
        calls.clear()
        p, n = prev, []
        for x_cg in (0.305, 0.31, 0.315, 0.32):
            p = compute(replace(BASE, x_cg=x_cg), boundaries=False, warm_start=p, multistart=False,
                        point_analysis=False)
            n.append(len(calls))
        monkeypatch.setattr(equations.Dynamics, "f_and_load", f_and_load)
        out[defer] = p, np.diff([0] + n)
    (old, n_old), (new, n_new) = out[False], out[True]
    for key in old.data:
        np.testing.assert_array_equal(new.data[key], old.data[key], err_msg=key)
    np.testing.assert_array_equal(new.seeds, old.seeds)
    np.testing.assert_array_equal(new.jacobian_inverses, old.jacobian_inverses)
    failed = (np.asarray(new["status"]) != ATTAINABLE) & np.isfinite(new["residual_norm"]) & (new["iterations"] > 0)
    assert failed.sum() > 5, failed.sum()  # points whose residual_norm came from the state matrix's call
    assert np.all(n_new <= n_old) and n_new.sum() < n_old.sum(), (n_old, n_new)
