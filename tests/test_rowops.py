"""engine/rowops.py: the same values as numpy's reductions along axis 1, NaN and inf included."""
import numpy as np

from aeset.engine.rowops import row_all, row_max, rows_finite


def test_the_row_reductions_are_numpys():
    rng = np.random.default_rng(5)
    a = rng.normal(size=(500, 8))
    a[rng.random(a.shape) < 0.05] = np.nan
    a[rng.random(a.shape) < 0.05] = np.inf
    a[rng.random(a.shape) < 0.05] = -np.inf
    for x in (a, a[::3], a[:, :5], np.abs(a) / np.arange(1.0, 9.0), a[:0]):
        np.testing.assert_array_equal(row_max(x), np.max(x, axis=1))   # NaN where a row has one
        np.testing.assert_array_equal(row_all(x > 0), np.all(x > 0, axis=1))
        np.testing.assert_array_equal(rows_finite(x), np.all(np.isfinite(x), axis=1))
    assert np.isnan(row_max(a)).sum() == np.isnan(a).any(axis=1).sum() > 0
