"""hsl.learn.lstsq gives scikit-learn's LinearRegression least squares to the bit."""

import numpy as np
import pytest
from sklearn.linear_model import LinearRegression

from hsl.learn import lstsq
from hsl.learn.estimators import CUTOFF, PolyRegressor
from hsl.learn.learners import AUTHORS_CUTOFF


def _problem(seed: int, rows: int, cols: int, outputs: int, rank: int | None):
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(rows, cols)) * rng.uniform(0.1, 10, cols)
    if rank is not None:  # exact collinearities, as one-hot expansions give (x * x == x)
        X = X[:, :rank] @ rng.normal(size=(rank, cols))
    y = rng.normal(size=(rows, outputs)) if outputs else rng.normal(size=rows)
    w = rng.integers(1, 5, rows).astype(float)
    return X, y, w


@pytest.mark.parametrize("seed,rows,cols,outputs,rank", [
    (0, 30, 5, 0, None), (1, 40, 135, 0, None), (2, 38, 135, 3, None), (3, 60, 20, 2, 7),
    (4, 12, 434, 0, 3), (5, 200, 3, 4, None), (6, 80, 30, 1, 29), (7, 1, 6, 0, None)])
def test_same_coefficients_as_linear_regression(seed, rows, cols, outputs, rank):
    X, y, w = _problem(seed, rows, cols, outputs, rank)
    for cutoff in (CUTOFF, AUTHORS_CUTOFF):
        for intercept in (True, False):
            ref = LinearRegression(tol=cutoff, fit_intercept=intercept).fit(
                X, y, sample_weight=w)
            X0, y0 = X.copy(), y.copy()
            got = lstsq.fit(X, y, w, cutoff, intercept)
            assert got is not None
            np.testing.assert_array_equal(X, X0)  # the inputs are left alone
            np.testing.assert_array_equal(y, y0)
            for a, b in zip(got, (ref.coef_, ref.intercept_)):
                a, b = np.asarray(a), np.asarray(b)
                assert a.shape == b.shape and a.dtype == b.dtype
                np.testing.assert_array_equal(a, b)  # bit for bit, not approximately


def test_what_it_does_not_solve_goes_to_linear_regression():
    X, y, w = _problem(8, 10, 3, 0, None)
    assert lstsq.fit(np.asfortranarray(X), y, w, CUTOFF) is None
    assert lstsq.fit(X.astype(np.float32), y, w, CUTOFF) is None
    X[0, 0] = np.nan
    assert lstsq.fit(X, y, w, CUTOFF) is None


def test_the_regressor_fits_through_it(monkeypatch):
    calls = []
    real = lstsq.fit
    monkeypatch.setattr(lstsq, "fit", lambda *a: calls.append(1) or real(*a))
    X, y, _ = _problem(9, 30, 4, 2, None)
    fast = PolyRegressor(degree=2).fit(X, y)
    assert calls
    monkeypatch.setattr(lstsq, "fit", lambda *a: None)  # the fallback: the same model
    slow = PolyRegressor(degree=2).fit(X, y)
    np.testing.assert_array_equal(fast.coef_, slow.coef_)
    np.testing.assert_array_equal(fast.intercept_, slow.intercept_)
