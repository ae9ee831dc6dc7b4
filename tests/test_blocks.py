"""Rows whose build-up inputs are equal (engine/blocks.py): a finite-difference batch's theta and
phi rows get the point's loads copied instead of evaluated, with rows riding along as well
(``TrimProblem.residual_jacobian(..., extra=)``, engine/lockstep.py), and no number changes."""
from __future__ import annotations

import numpy as np
import pytest

from aeset.engine import FlightCondition, equations, load_aircraft
from aeset.engine.trim import TrimProblem


@pytest.fixture
def rows(monkeypatch):
    n = []
    f = equations.Dynamics.forces

    def counted(self, x, u, rows=None):
        n.append(np.atleast_2d(x).shape[0])
        return f(self, x, u, rows)
    monkeypatch.setattr(equations.Dynamics, "forces", counted)
    return n


@pytest.mark.parametrize("name", ["f16", "jsbsim:f16"])
def test_extra_rows_ride_along_with_the_theta_phi_blocks_copied(name, rows):
    ac = load_aircraft(name)
    fc = FlightCondition.from_mach(5000.0, 0.5, "jsbsim" if name.startswith("jsbsim") else "isa")
    prob = TrimProblem(ac, fc, "full", ("V", "gamma", "turn_rate", "beta"))
    rng = np.random.default_rng(2)
    N, E = 6, 4
    y = np.column_stack([rng.uniform(120, 200, N + E), rng.uniform(-0.1, 0.1, N + E),
                         rng.uniform(-0.1, 0.1, N + E), np.zeros(N + E)])
    z = prob.default_guess(y) + rng.normal(scale=0.01, size=(N + E, 12))
    k = z.shape[1]
    F, J = prob.residual_jacobian(z[:N], y[:N], 1e-8)
    R_extra = prob.residual(z[N:], y[N:])
    rows.clear()
    F2, J2, R2 = prob.residual_jacobian(z[:N], y[:N], 1e-8, extra=(z[N:], y[N:]))
    assert np.array_equal(F, F2) and np.array_equal(J, J2) and np.array_equal(R_extra, R2)
    # one build-up call; the theta and phi rows of each point (2 of its k + 1) not evaluated
    assert rows == [N * (k + 1 - 2) + E]
