"""The certified count of unstable eigenvalues (engine/inertia.py): wherever it decides, it is the
count ``np.linalg.eigvals`` gives, and the class of a drag step is ``classify(eigvals(A))``."""
from dataclasses import replace

import numpy as np
import pytest

from aeset.engine.compute import AxisSpec, SectionSpec, compute
from aeset.engine.inertia import characteristic, classes, routh_count, unstable_count
from aeset.engine.section import check_invariants
from aeset.engine.stability import SADDLE, STABLE, UNSTABLE_TOL, classify, unstable_counts
from aeset.engine.units import DEG


def _count(w):
    real, pairs = unstable_counts(w)
    return real + 2 * pairs


def test_routh_counts_the_right_half_plane_roots_of_a_known_polynomial():
    # (s - 1)(s + 2)(s + 3)(s - 4)(s + 5): two roots right of the axis; (s + 1)^2 (s + 2)(s^2 + 1/4 s + 4):
    # none (the pair -1/8 +- 1.996 i); coefficients by np.poly of the roots, exact in binary
    c = np.array([np.poly([1, -2, -3, 4, -5]), np.poly([-1, -1, -2, -0.125 + 1.99609j, -0.125 - 1.99609j]).real])
    assert routh_count(c, np.zeros_like(c)).tolist() == [2, 0]
    # a coefficient interval that reaches across a sign change of the first column is undecided
    assert routh_count(c[:1], np.full((1, 6), 50.0)).tolist() == [-1]


def test_the_characteristic_polynomial_and_its_bound():
    rng = np.random.default_rng(3)
    A = rng.normal(size=(200, 5, 5))
    c, err, _ = characteristic(A)
    ref = np.array([np.poly(a) for a in A])   # numpy's, from the eigenvalues
    # the two agree to rounding, and the bound is not below what they differ by (a bound of the
    # rounding of either, far above it: it covers the worst case)
    scale = np.linalg.norm(A, axis=(1, 2))[:, None] ** np.arange(6)
    assert np.all(np.abs(c - ref) <= 1e-12 * scale)
    assert np.all(err[:, 1:] >= 0) and np.all(err[:, 1:] <= 1e-11 * scale[:, 1:])


def test_decided_counts_are_eigvals_counts_near_the_boundary():
    """Spectra with an eigenvalue (or a pair) right next to Re = UNSTABLE_TOL, turned by random
    similarity transforms: the count is left undecided there, and where it is decided it is the
    count of the eigenvalues eigvals returns."""
    rng = np.random.default_rng(1)
    decided = wrong = 0
    for n in (4, 5, 8):
        E = 6000
        lam = rng.normal(size=(E, n)) * rng.choice([0.01, 1.0, 10.0], size=(E, 1))
        lam[:, 0] = UNSTABLE_TOL + rng.choice([-1, 1], size=E) * 10.0 ** rng.uniform(-16, -3, size=E)
        T = np.zeros((E, n, n))
        T[:, np.arange(n), np.arange(n)] = lam
        near = rng.random(E) < 0.5   # a pair with its real part next to the tolerance too
        re = np.where(near, UNSTABLE_TOL + rng.choice([-1, 1], size=E) * 10.0 ** rng.uniform(-16, -2, size=E), lam[:, 1])
        om = 10.0 ** rng.uniform(-12, 0, size=E)
        T[:, 1, 1] = T[:, 2, 2] = re
        T[:, 1, 2], T[:, 2, 1] = om, -om
        V = rng.normal(size=(E, n, n))
        A = V @ T @ np.linalg.inv(V)
        U = unstable_count(A)
        w = np.linalg.eigvals(A)
        decided += int(np.sum(U >= 0))
        wrong += int(np.sum((U >= 0) & (U != _count(w))))
        cls, _, _ = classes(A)
        wrong += int(np.sum(cls != classify(w)))
    assert wrong == 0
    assert 1000 < decided < 0.5 * 3 * 6000   # it decides some, and leaves the close calls


def test_a_clear_case_is_decided_and_classed():
    A = np.zeros((3, 5, 5))
    A[:, np.arange(5), np.arange(5)] = [-1.0, -2.0, -0.5, -3.0, -0.25]
    A[1, 4, 4] = 0.25          # one unstable real eigenvalue: a saddle
    A[2, 0, 1], A[2, 1, 0] = 2.0, -2.0
    A[2, 0, 0] = A[2, 1, 1] = 0.1   # an unstable pair 0.1 +- 2 i: U = 2, eigvals decides the class
    U = unstable_count(A)
    assert U.tolist() == [0, 1, 2]
    cls, w, need = classes(A)
    assert cls.tolist() == [STABLE, SADDLE, int(classify(np.linalg.eigvals(A[2:]))[0])]
    assert need.tolist() == [False, False, True] and np.all(np.isnan(w[:2])) and np.all(np.isfinite(w[2]))


@pytest.fixture(scope="module")
def drag():
    base = SectionSpec("f16-sl", "reduced", ("alpha", "beta", "omega_v"),
                       (AxisSpec("alpha", -10 * DEG, 45 * DEG, 24), AxisSpec("beta", -20 * DEG, 20 * DEG, 20)),
                       fixed=(("omega_v", 30 * DEG),), altitude=5000.0, mach=0.4)
    prev = compute(base, boundaries=False)
    steps = []
    for m in (0.41, 0.42):
        prev = compute(replace(base, mach=m), boundaries=False, warm_start=prev, multistart=False,
                       point_analysis=False)
        steps.append(prev)
    return steps


def _copy(sec):
    """The section with its own arrays: reading a drag step's eigenvalues fills them in."""
    return replace(sec, data={k: v.copy() for k, v in sec.data.items()})


def test_a_drag_steps_classes_are_those_of_its_eigenvalues(drag):
    for sec in map(_copy, drag):
        att = sec.attainable
        skipped = att & np.any(np.isnan(sec.data["eigenvalues"]), axis=-1)
        assert skipped.sum() >= 0.5 * att.sum()   # most points got their class without eigvals
        A = sec.data["A"][att]
        assert np.array_equal(sec.data["stability"][att], classify(np.linalg.eigvals(A)))
        # read, the eigenvalues are all there: eig of the stored A, the stored class theirs
        ev = sec["eigenvalues"]
        assert not np.any(np.isnan(ev[att]))
        assert check_invariants(sec, residual_tol=2e-6) == []


def test_a_matrix_near_the_shifted_zero_is_never_decided_wrong():
    """A = UNSTABLE_TOL I + B with ||B|| around 1e-15, far below ||A||: dgeev's rounding is relative
    to ||A||, so the certificate must widen by that (a review found 2,421 of 20,000 such 2 x 2
    matrices decided wrong when the widening was taken from ||B||)."""
    rng = np.random.default_rng(0)
    for n in (2, 3, 5):
        E, scale = 4000, 1e-15
        lam = -scale * rng.uniform(0.5, 3, size=(E, n))
        lam[:, 0] = rng.choice([-1, 1], size=E) * scale * 10.0 ** rng.uniform(-12, -6, size=E)
        V = rng.normal(size=(E, n, n))
        A = V @ (lam[:, :, None] * np.linalg.inv(V))
        A[:, np.arange(n), np.arange(n)] += UNSTABLE_TOL
        U, w = unstable_count(A), np.linalg.eigvals(A)
        decided = U >= 0
        assert np.array_equal(U[decided], _count(w[decided])), n
        cls, _, _ = classes(A)
        assert np.array_equal(cls, classify(w)), n


def test_full_system_matrices_go_to_eigvals():
    """8 x 8 (the full system): every point's eigenvalues computed, the class theirs."""
    rng = np.random.default_rng(4)
    A = rng.normal(size=(50, 8, 8)) * np.logspace(-2, 2, 8)[None, :, None]
    cls, w, need = classes(A)
    assert need.all() and np.allclose(w, np.linalg.eigvals(A))
    assert np.array_equal(cls, classify(np.linalg.eigvals(A)))


def test_a_clicked_point_of_a_drag_step_gets_its_eigenvalues_alone(drag):
    """Reading one point's eigenvalues (the clicked point during a drag) computes them there only,
    equal to eig of the stored A; the other skipped points stay to be computed when read."""
    sec = _copy(drag[0])
    att = sec.attainable
    skipped = att & np.any(np.isnan(sec.data["eigenvalues"]), axis=-1)
    idx = tuple(int(i) for i in np.argwhere(skipped)[0])
    ev = sec.eigenvalues_at(idx)
    assert np.allclose(np.sort_complex(ev), np.sort_complex(np.linalg.eigvals(sec.data["A"][idx])), rtol=0, atol=1e-12)
    still = att & np.any(np.isnan(sec.data["eigenvalues"]), axis=-1)
    assert still.sum() == skipped.sum() - 1 and not still[idx]
    assert np.array_equal(sec.point(idx)["eigenvalues"], ev)
