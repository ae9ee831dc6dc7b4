"""Boundary trials' quasi-Newton iteration (engine/edgetrim.py): Broyden's update of the inverse
Jacobian, and trials that converge in fewer residual evaluations than the chord iteration."""
from __future__ import annotations

import numpy as np

from aeset.engine.edgetrim import CHORD_TOL, Trimmer
from aeset.engine.reuse import broyden_update
from normal_forms import SFold


def test_broyden_update_meets_the_secant_condition_and_leaves_other_rows():
    rng = np.random.default_rng(3)
    H = rng.normal(size=(5, 4, 4)) + 4 * np.eye(4)
    s, dF = rng.normal(size=(5, 4)), rng.normal(size=(5, 4))
    s[2] = np.nan   # a first step: no secant yet
    H0 = H.copy()
    rows = np.array([0, 2, 3])
    broyden_update(H, rows, s[rows], dF[rows])
    for i in (0, 3):   # updated: H dF = s
        np.testing.assert_allclose(H[i] @ dF[i], s[i], rtol=0, atol=1e-12 * np.abs(s[i]).max())
        assert not np.allclose(H[i], H0[i])
    for i in (1, 2, 4):   # not asked, or without a finite secant: unchanged
        assert np.array_equal(H[i], H0[i])


class _Counting(SFold):
    calls = 0

    def residual(self, z, y):
        type(self).calls += 1
        return super().residual(z, y)


def test_trials_converge_to_the_equilibrium_in_fewer_evaluations_than_the_chord():
    p = _Counting()
    tr = Trimmer(p, np.zeros(2), (0, 1))
    # known solutions on the upper sheet of the S (x3 = 1.2) at mu2 = 0; the trials half a grid step
    # (0.05) away along mu1, where the Jacobian has changed through x3
    x3 = np.array([1.2, 1.1, 1.3])
    mu1 = x3 ** 3 - x3
    z0 = np.stack([mu1, 0 * mu1, x3, mu1, 0 * mu1], axis=1)
    coords0 = np.stack([mu1, 0 * mu1], axis=1)
    J_inv = tr.jacobian_inverse(coords0, z0)
    coords = coords0 + [0.05, 0.0]
    _Counting.calls = 0
    z, conv = tr.solve(coords, z0, J_inv)
    calls = _Counting.calls
    assert conv.all()
    lam = coords[:, 0]
    np.testing.assert_allclose(z[:, 2] ** 3 - z[:, 2], lam, rtol=0, atol=1e-9)
    # the chord iteration with the same inverse, to the same step tolerance
    zc = z0.copy()
    y = tr.y(coords)
    chord = 0
    while True:
        chord += 1
        dz = -np.einsum("eij,ej->ei", J_inv, SFold.residual(p, zc, y))
        zc += dz
        if np.max(np.abs(dz) / p.range) < CHORD_TOL:
            break
    np.testing.assert_allclose(z, zc, rtol=0, atol=1e-8)
    assert calls < chord, (calls, chord)
