"""scikit-learn's ``LinearRegression`` least squares without its per-call overhead, same numbers.

``LinearRegression(tol=cutoff).fit(X, y, sample_weight=w)`` on the small dense problems skills
make spends most of its time outside LAPACK: input validation (twice: the estimator's and its
preprocessing's), array-namespace look-ups, and scipy's ``lstsq`` argument checks and LAPACK
routine look-up.  :func:`fit` does what that call does, operation for operation:

1. centre ``X`` and ``y`` on their weighted means (``np.average``'s arithmetic), when fitting
   an intercept;
2. scale the rows by the square roots of the weights;
3. solve with LAPACK's ``gelsd`` at ``rcond = cutoff``, its work size asked of LAPACK as scipy
   asks it;
4. the intercept from the means and the coefficients.

Its coefficients and intercepts are bit-for-bit ``LinearRegression``'s
(``tests/learn/test_lstsq.py`` compares them on single- and multi-output, weighted, wide and
tall, rank-deficient problems), so policies and their digests do not change.  Where scipy's
private work-size helper is missing, or the input is not a plain finite problem,
:func:`fit` returns None and the caller uses ``LinearRegression``.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import LinAlgError
from scipy.linalg.lapack import get_lapack_funcs

try:
    from scipy.linalg.lapack import _compute_lwork
except ImportError:  # pragma: no cover - another scipy layout
    _compute_lwork = None

# The float64 routines scipy's lstsq picks for float64 arrays (its default driver, gelsd).
_GELSD, _GELSD_LWORK = get_lapack_funcs(("gelsd", "gelsd_lwork"), (np.zeros((1, 1)),))


def _average(A: np.ndarray, w: np.ndarray) -> np.ndarray:
    """``np.average(A, axis=0, weights=w)`` for 1-d ``w``: the weights as an (n, 1) column
    for 2-d ``A`` (as numpy broadcasts them), the weighted sum over their sum."""
    wgt = w.reshape(-1, 1) if A.ndim == 2 else w
    return np.multiply(A, wgt).sum(axis=0) / wgt.sum(axis=0)


def _applies(X: np.ndarray, y: np.ndarray, w: np.ndarray) -> bool:
    """Whether :func:`fit` solves this problem: dense C-ordered float64 rows, as many targets
    and weights as rows, all finite (else LinearRegression's own checks say what is wrong)."""
    if _compute_lwork is None or X.ndim != 2 or not X.flags.c_contiguous:
        return False
    if not X.dtype == y.dtype == w.dtype == np.float64:
        return False
    m, n = X.shape
    return m > 0 and n > 0 and len(y) == len(w) == m and bool(
        np.isfinite(X).all() and np.isfinite(y).all())


def fit(X: np.ndarray, y: np.ndarray, w: np.ndarray, cutoff: float,
        fit_intercept: bool = True) -> tuple[np.ndarray, np.ndarray | float] | None:
    """``(coef_, intercept_)`` of ``LinearRegression(tol=cutoff, fit_intercept=...)`` fitted
    to C-ordered float64 ``X`` (rows x features), ``y`` (rows, or rows x outputs) and positive
    weights ``w``; None where this path does not apply.  ``X`` and ``y`` are not changed."""
    if not _applies(X, y, w):
        return None
    X, y = X.copy(), y.copy()
    if fit_intercept:
        x_offset = _average(X, w)
        X -= x_offset
        y_offset = _average(y, w)
        y -= y_offset
    sw = np.sqrt(w)
    X *= sw[:, None]
    y *= sw if y.ndim == 1 else sw[:, None]
    coef = _gelsd(X, y, cutoff)
    if coef is None:  # pragma: no cover - arguments are built above
        return None
    if not fit_intercept:
        return coef, 0.0
    return coef, y_offset - x_offset @ (coef if coef.ndim == 1 else coef.T)


def _gelsd(X: np.ndarray, y: np.ndarray, cutoff: float) -> np.ndarray | None:
    """scipy's ``lstsq(X, y, cond=cutoff)`` (driver gelsd) past its checks, transposed as
    LinearRegression keeps it: (outputs, features), or (features,) for 1-d ``y``."""
    m, n = X.shape
    nrhs = y.shape[1] if y.ndim == 2 else 1
    if m < n:  # LAPACK writes the (longer) solution into b
        b = np.zeros((n, nrhs) if y.ndim == 2 else n)
        b[:m] = y
        y = b
    lwork, iwork = _compute_lwork(_GELSD_LWORK, m, n, nrhs, cutoff)
    x, _, _, info = _GELSD(X, y, lwork, iwork, cutoff, False, False)
    if info > 0:
        raise LinAlgError("SVD did not converge in Linear Least Squares")
    if info < 0:  # pragma: no cover
        return None
    return (x[:n] if m > n else x).T
