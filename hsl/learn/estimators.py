"""The model families as scikit-learn estimators: polynomial, table, and timed wrappers.

* :class:`PolyClassifier` — logistic regression over polynomial features (chooses operations
  and enum outputs); :class:`PolyRegressor` — least squares over the same features.
  ``degree`` 1 is ``linear``, 2 ``quadratic``.  Inputs are standardised *before* the expansion
  (``scale=True``); the authors' code expanded raw values, kept as ``scale=False``.
* :class:`TableClassifier`, :class:`TableRegressor` — look-up of seen input rows, the most
  common output for unseen ones.
* :class:`Timed` — one clone of an estimator per value of the step-counter column; counters
  at or above ``cap``, and counters above anything seen, use the last model (never a crash).

Identical training rows are merged with their count as sample weight before fitting: the
optimum is the same and demonstrations repeat coded steps many times over.  The public
``fit``/``predict`` validate their input the scikit-learn way; the skill model, which feeds
them arrays it built itself, calls ``_fit``/``_predict`` and skips that (it cost more than the
fits on the small problems skills make).  Fitted models predict with plain numpy; see
:mod:`hsl.learn.state` for turning them into JSON and back.
"""

from __future__ import annotations

import functools
import warnings
from collections import Counter
from itertools import combinations_with_replacement

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin, MetaEstimatorMixin, RegressorMixin, clone
from sklearn.exceptions import ConvergenceWarning
from sklearn.linear_model import LinearRegression, LogisticRegression
from sklearn.utils import get_tags
from sklearn.utils.multiclass import check_classification_targets
from sklearn.utils.validation import _check_sample_weight, check_is_fitted, validate_data

from . import logistic, lstsq

# Least squares treats singular values below CUTOFF x the largest as zero.  The number is
# sklearn's default, but it means something else here: on *standardised* features every
# direction a skill depends on sat above 1e-2 of the largest in the data we measured (HIL-MT's
# real traces, fetch Reach), the exact collinearities of one-hot expansions (x*x == x) near
# 1e-16, and near-collinear sensor channels (a rotation and its velocity) in between, where
# fitting them turned held-out predictions into 1e8-sized nonsense.  On raw features the same
# cut-off drops real directions (measured on pixel coordinates, as the authors' perception
# gives them); the authors' baseline keeps that flaw.
CUTOFF = 1e-6
# A feature whose spread over the training rows is below FLAT (SI units; relative to its
# magnitude when above 1) is left unscaled, so that the cut-off drops it: its variation is
# noise a model cannot learn from, and scaling it to unit variance made a held-out value a
# millimetre off count a million standard deviations (measured: fetch Reach, gripper rot_z).
FLAT = 1e-6
TAPER = 0.1  # see PolyRegressor._fit
C_HSL = 1e4  # weak regularisation: demonstrations of coded skills are exactly separable
C_HILMT = 100.0  # the authors' constant


def _weights(sample_weight, X) -> np.ndarray:
    return _check_sample_weight(sample_weight, X, ensure_non_negative=True)


def _dedupe(X: np.ndarray, y: np.ndarray, w: np.ndarray | None):
    """Merge identical (input, output) rows, summing their weights; sorted, so order-free.

    Rows of weight zero are dropped, as if they were not there."""
    if w is None:
        w = np.ones(len(X))
    keep = w > 0
    X, y, w = X[keep], y[keep], w[keep]
    both = np.concatenate([X, y.reshape(len(X), -1)], axis=1)
    first, inv = unique_rows(both)
    weights = np.bincount(inv, weights=w, minlength=len(first))
    d = X.shape[1]
    u = both[first] + 0.0
    return u[:, :d], (u[:, d:] if y.ndim > 1 else u[:, d]), weights


def unique_rows(A: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Indices of the distinct rows of ``A`` (in byte order) and each row's distinct number.

    Rows are compared by their bytes after folding -0.0 into 0.0: much faster than
    ``np.unique(axis=0)`` and exact for the finite values demonstrations hold."""
    B = np.ascontiguousarray(A + 0.0, dtype=float)
    rows = B.view(np.dtype((np.void, B.dtype.itemsize * max(B.shape[1], 1)))).ravel() \
        if B.shape[1] else np.zeros(len(B), dtype="V1")
    _, first, inv = np.unique(rows, return_index=True, return_inverse=True)
    return first, inv.ravel()


def monomials(n_features: int, degree: int) -> list[np.ndarray]:
    """Index tuples of the monomials of each degree 1..degree (sklearn's PolynomialFeatures
    order), one (terms, k) array per degree k (read-only: they are shared)."""
    return list(_monomials(n_features, degree))


@functools.lru_cache(maxsize=256)
def _monomials(n_features: int, degree: int) -> tuple[np.ndarray, ...]:
    # Every fit of every fold asked for the same few tables again (measured: 4,700 times in
    # one hsl learn of 8 skills); a pure function of two integers, so kept.
    out = []
    for k in range(1, degree + 1):
        idx = np.array(list(combinations_with_replacement(range(n_features), k)), int)
        idx = idx.reshape(-1, k)
        idx.setflags(write=False)
        out.append(idx)
    return tuple(out)


def _average(X: np.ndarray, w: np.ndarray) -> np.ndarray:
    """``np.average(X, axis=0, weights=w)`` for 2-d ``X`` and 1-d ``w``: its very operations
    (the weights as an (n, 1) column; the weighted sum over rows over the weights' sum)
    without its argument checks, which cost twice the arithmetic on these sizes."""
    wgt = w.reshape(-1, 1)
    return np.multiply(X, wgt).sum(axis=0) / wgt.sum(axis=0)


class _ClassifierFit:
    """Public ``fit``: scikit-learn's input checks, then the estimator's own ``_fit``, which
    the library calls directly on arrays it built (skipping checks it knows to be moot)."""

    def fit(self, X, y, sample_weight=None):
        X, y = validate_data(self, X, y)
        check_classification_targets(y)
        return self._fit(X, y, _weights(sample_weight, X))


class _RegressorFit:
    """As :class:`_ClassifierFit`, for numeric (possibly multi-output) targets."""

    def fit(self, X, y, sample_weight=None):
        X, y = validate_data(self, X, y, multi_output=True, y_numeric=True)
        return self._fit(X, np.asarray(y, float), _weights(sample_weight, X))


class _Poly:
    """Shared expansion: optional standardisation, then polynomial features."""

    scale: bool  # parameters of the estimators that share it
    degree: int

    def _expand(self, X: np.ndarray) -> np.ndarray:
        if self.scale:
            X = (X - self.mean_) / self.scale_
        terms = getattr(self, "_terms", None)
        if terms is None or terms[0] != X.shape[1]:
            terms = self._terms = (X.shape[1], monomials(X.shape[1], self.degree)[1:])
        parts = [np.ones((len(X), 1))] if getattr(self, "bias_column", False) else []
        parts.append(X)
        for idx in terms[1]:
            parts.append(np.prod(X[:, idx], axis=2))
        return np.concatenate(parts, axis=1) if len(parts) > 1 else X

    def _fit_scale(self, X: np.ndarray, w: np.ndarray) -> None:
        # StandardScaler's arithmetic (weighted mean and population standard deviation, a
        # constant column keeps scale 1) without its input checks, which cost more than the
        # fits of small skills.
        if self.scale:
            self.mean_ = _average(X, w)
            var = _average((X - self.mean_) ** 2, w)
            scale = np.sqrt(var)
            tiny = scale < FLAT * np.maximum(1.0, np.abs(self.mean_))
            self.scale_ = np.where(tiny, 1.0, scale)


class PolyClassifier(_Poly, _ClassifierFit, ClassifierMixin, BaseEstimator):
    """Logistic regression over (standardised) polynomial features of degree ``degree``."""

    # fitted attributes a policy file stores (hsl.learn.state)
    state_fields = ("classes_", "coef_", "intercept_", "mean_", "scale_")

    def __init__(self, degree: int = 2, C: float = C_HSL, scale: bool = True,
                 max_iter: int = 2000, solver: str = "newton-cg"):
        self.degree = degree
        self.C = C
        self.scale = scale
        self.max_iter = max_iter
        self.solver = solver

    def _fit(self, X, y, w=None):
        self.n_features_in_ = X.shape[1]
        if w is not None:
            X, y, w = X[w > 0], y[w > 0], w[w > 0]
        self.classes_, yi = np.unique(y, return_inverse=True)
        Xu, yu, w = _dedupe(X, yi.astype(float), w)
        self._fit_scale(Xu, w)
        Z = self._expand(Xu)
        if len(self.classes_) == 1:
            self.coef_, self.intercept_ = np.zeros((1, Z.shape[1])), np.zeros(1)
            self.n_iter_ = np.zeros(1, int)
            return self
        with warnings.catch_warnings():
            # A separable problem never "converges" in the weights; its predictions have.
            warnings.simplefilter("ignore", ConvergenceWarning)
            if self.solver == "liblinear" and len(self.classes_) > 2:
                # scikit-learn 0.19's default, which the authors used: one binary liblinear
                # model per class, the highest score wins (one-vs-rest).
                fits = [self._liblinear(Z, (yu == k).astype(int), w)
                        for k in range(len(self.classes_))]
                self.coef_ = np.vstack([f[0] for f in fits])
                self.intercept_ = np.concatenate([f[1] for f in fits])
                self.n_iter_ = np.concatenate([f[2] for f in fits])
                return self
            # newton-cg: on these small, nearly separable problems it reaches the same
            # optimum as lbfgs in a fifth of the time (measured: 300 steps x 135 features);
            # hsl.learn.logistic gives LogisticRegression's numbers without its overhead.
            fitted = logistic.fit(Z, yu.astype(int), w, self.C, self.max_iter) \
                if self.solver == "newton-cg" else None
            if fitted is not None:
                _, self.coef_, self.intercept_, self.n_iter_ = fitted
                return self
            lr = LogisticRegression(C=self.C, max_iter=self.max_iter, solver=self.solver)
            lr.fit(Z, yu.astype(int), sample_weight=w)
        self.coef_, self.intercept_, self.n_iter_ = lr.coef_, lr.intercept_, lr.n_iter_
        return self

    def _liblinear(self, Z, y, w):
        """One binary liblinear model: (coef_, intercept_, n_iter_)."""
        fitted = logistic.fit_liblinear(Z, y, w, self.C, self.max_iter)
        if fitted is None:
            f = LogisticRegression(C=self.C, max_iter=self.max_iter, solver="liblinear").fit(
                Z, y, sample_weight=w)
            fitted = f.coef_, f.intercept_, f.n_iter_
        return fitted

    def decision_function(self, X):
        check_is_fitted(self)
        return self._decision(validate_data(self, X, reset=False))

    def _decision(self, X):
        s = self._expand(X) @ self.coef_.T + self.intercept_
        return s[:, 0] if s.shape[1] == 1 else s

    def predict(self, X):
        check_is_fitted(self)
        return self._predict(validate_data(self, X, reset=False))

    def _predict(self, X):
        s = self._decision(X)
        if s.ndim == 1:
            return self.classes_[(s > 0).astype(int)] if len(self.classes_) > 1 \
                else np.repeat(self.classes_, len(s))
        return self.classes_[np.argmax(s, axis=1)]


class PolyRegressor(_Poly, _RegressorFit, RegressorMixin, BaseEstimator):
    """Least squares over (standardised) polynomial features, with a deliberate cut-off."""

    state_fields = ("coef_", "intercept_", "mean_", "scale_", "n_outputs_")

    def __init__(self, degree: int = 2, scale: bool = True, cutoff: float = CUTOFF,
                 bias_column: bool = False, taper: float = TAPER):
        self.degree = degree
        self.scale = scale
        self.cutoff = cutoff
        self.bias_column = bias_column  # the authors' pipeline: a bias feature, no intercept
        self.taper = taper

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.target_tags.multi_output = True
        return tags

    def _fit(self, X, y, w=None):
        self.n_features_in_ = X.shape[1]
        Xu, yu, w = _dedupe(X, y, w)
        self._fit_scale(Xu, w)
        Z = self._expand(Xu)
        # Columns of degree k are shrunk by taper**(k-1) for the solve and the coefficients
        # grown back: the fit is the same whenever the data determine it, and where they do
        # not (fewer distinct rows than monomials), the minimum-norm solution then prefers
        # low-degree terms, e.g. the exact linear copy of an input over a quadratic
        # interpolant of it (measured: fetch Reach's returned positions, 1 cm -> 1e-15 m).
        d = self._degree_weights(Z.shape[1])
        Zd = Z * d
        # hsl.learn.lstsq gives LinearRegression's numbers without its overhead
        fitted = lstsq.fit(Zd, yu, w, self.cutoff, not self.bias_column)
        if fitted is None:
            lin = LinearRegression(tol=self.cutoff, fit_intercept=not self.bias_column)
            lin.fit(Zd, yu, sample_weight=w)
            fitted = lin.coef_, lin.intercept_
        coef, intercept = fitted
        self.coef_ = np.atleast_2d(coef) * d
        self.intercept_ = np.atleast_1d(np.asarray(intercept, float)) \
            * np.ones(self.coef_.shape[0])
        self.n_outputs_ = 0 if y.ndim == 1 else y.shape[1]  # 0: a 1-d target
        return self

    def _degree_weights(self, n_columns: int) -> np.ndarray:
        n = self.n_features_in_
        degs = [np.zeros(1)] if self.bias_column else []
        degs.append(np.ones(n))
        for k, idx in enumerate(monomials(n, self.degree)[1:], start=2):
            degs.append(np.full(len(idx), float(k)))
        deg = np.concatenate(degs)
        assert len(deg) == n_columns
        return np.where(deg > 1, float(self.taper) ** (deg - 1), 1.0)

    def predict(self, X):
        check_is_fitted(self)
        return self._predict(validate_data(self, X, reset=False))

    def _predict(self, X):
        p = self._expand(X) @ self.coef_.T + self.intercept_
        return p[:, 0] if self.n_outputs_ == 0 else p


# Table keys are rounded to this many decimals: inputs that other learned models computed
# carry float noise (a counter of 1e-15 instead of 0), and an exact look-up then missed every
# row (measured: a learned MoveDishes feeding a table MoveDish).  1e-6 is the default
# tolerance of outputs, so values that close count as the same value.
KEY_DECIMALS = 6


def _quantise(X: np.ndarray) -> np.ndarray:
    return np.round(np.asarray(X, dtype=float), KEY_DECIMALS) + 0.0  # + 0.0: -0.0 is 0.0


def _row_key(row: np.ndarray) -> bytes:
    return np.ascontiguousarray(row, dtype=float).tobytes()


class _Table:
    keys_: np.ndarray  # fitted by the estimators that share it

    def _make_index(self) -> None:
        self._index = {_row_key(r): i for i, r in enumerate(self.keys_)}

    def _lookup(self, X: np.ndarray) -> np.ndarray:
        return np.array([self._index.get(_row_key(r), -1) for r in _quantise(X)], int)

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        if tags.estimator_type == "regressor":
            tags.target_tags.multi_output = True
        return tags

    def predict(self, X):
        check_is_fitted(self)
        return self._predict(validate_data(self, X, reset=False))


class TableClassifier(_Table, _ClassifierFit, ClassifierMixin, BaseEstimator):
    """Look-up of seen input rows (majority label per row); the most common label otherwise."""

    state_fields = ("classes_", "keys_", "labels_", "default_")

    def _fit(self, X, y, w=None):
        self.n_features_in_ = X.shape[1]
        w = np.ones(len(X)) if w is None else w
        X, y, w = X[w > 0], y[w > 0], w[w > 0]
        self.classes_, yi = np.unique(y, return_inverse=True)
        X = _quantise(X)
        first, inv = unique_rows(X)
        keys = X[first]
        votes = np.zeros((len(keys), len(self.classes_)))
        np.add.at(votes, (inv, yi), w)
        self.keys_ = keys
        self.labels_ = np.argmax(votes, axis=1)  # ties: the smallest label
        self.default_ = int(np.argmax(votes.sum(axis=0)))
        self._make_index()
        return self

    def _predict(self, X):
        i = self._lookup(X)
        return self.classes_[np.where(i >= 0, self.labels_[np.maximum(i, 0)], self.default_)]


class TableRegressor(_Table, _RegressorFit, RegressorMixin, BaseEstimator):
    """Look-up of seen input rows (their mean output); the most common output row otherwise."""

    state_fields = ("keys_", "values_", "default_", "n_outputs_")

    def _fit(self, X, y, w=None):
        self.n_features_in_ = X.shape[1]
        w = np.ones(len(X)) if w is None else w
        X, y, w = X[w > 0], y[w > 0], w[w > 0]
        y2 = y.reshape(len(X), -1)
        X = _quantise(X)
        first, inv = unique_rows(X)
        keys = X[first]
        tot = np.zeros((len(keys), y2.shape[1]))
        np.add.at(tot, inv, y2 * w[:, None])
        wsum = np.bincount(inv, weights=w, minlength=len(keys))
        self.keys_ = keys
        self.values_ = tot / np.where(wsum > 0, wsum, 1.0)[:, None]
        counts: Counter = Counter()
        for r, wi in zip(map(tuple, y2 + 0.0), w):
            counts[r] += wi
        best = max(counts.values())
        self.default_ = np.array(min(r for r, c in counts.items() if c == best))
        self.n_outputs_ = 0 if y.ndim == 1 else y2.shape[1]
        self._make_index()
        return self

    def _predict(self, X):
        i = self._lookup(X)
        p = np.where((i >= 0)[:, None], self.values_[np.maximum(i, 0)], self.default_)
        return p[:, 0] if self.n_outputs_ == 0 else p


class Timed(MetaEstimatorMixin, BaseEstimator):
    """One clone of ``estimator`` per value of the counter in column ``column``.

    Counters at or above ``cap`` share one model; a counter between seen values uses the
    nearest seen value below it (above all of them: the last), below all: the first.
    """

    state_fields = ("classes_", "keys_")

    def __init__(self, estimator=None, column: int = 0, cap: int | None = None):
        self.estimator = estimator
        self.column = column
        self.cap = cap

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        inner = get_tags(self.estimator if self.estimator is not None else PolyClassifier())
        tags.estimator_type = inner.estimator_type
        tags.classifier_tags = inner.classifier_tags
        tags.regressor_tags = inner.regressor_tags
        tags.target_tags = inner.target_tags
        tags.input_tags.allow_nan = False
        return tags

    def _keys(self, X: np.ndarray) -> np.ndarray:
        c = np.floor(np.nan_to_num(X[:, self.column], nan=0.0, posinf=1e9, neginf=0.0))
        c = np.clip(c, 0, 1e9).astype(np.int64)
        return c if self.cap is None else np.minimum(c, self.cap)

    def _is_classifier(self) -> bool:
        return get_tags(self).estimator_type == "classifier"

    def fit(self, X, y, sample_weight=None):
        clf = self._is_classifier()
        X, y = validate_data(self, X, y, multi_output=True, y_numeric=not clf)
        if clf:
            check_classification_targets(y)
        return self._fit(X, y, _weights(sample_weight, X))

    def _fit(self, X, y, w=None):
        if not 0 <= self.column < X.shape[1]:
            raise ValueError(f"counter column {self.column} is out of range for "
                             f"n_features = {X.shape[1]}")
        self.n_features_in_ = X.shape[1]
        w = np.ones(len(X)) if w is None else w
        X, y, w = X[w > 0], y[w > 0], w[w > 0]
        if self._is_classifier():
            self.classes_ = np.unique(y)
        keys = self._keys(X)
        self.keys_ = np.unique(keys)
        self.estimators_ = []
        for k in self.keys_:
            m = keys == k
            self.estimators_.append(clone(self.estimator)._fit(X[m], y[m], w[m]))
        return self

    def score(self, X, y, sample_weight=None):
        mixin = ClassifierMixin if self._is_classifier() else RegressorMixin
        return mixin.score(self, X, y, sample_weight=sample_weight)

    def predict(self, X):
        check_is_fitted(self)
        return self._predict(validate_data(self, X, reset=False))

    def _predict(self, X):
        which = np.maximum(np.searchsorted(self.keys_, self._keys(X), side="right") - 1, 0)
        out = None
        for i in np.unique(which):
            m = which == i
            p = self.estimators_[i]._predict(X[m])
            if out is None:
                out = np.empty((len(X),) + p.shape[1:], dtype=p.dtype)
            out[m] = p
        if out is None:  # no rows
            probe = self.estimators_[0]._predict(np.zeros((1, X.shape[1])))
            out = np.empty((0,) + probe.shape[1:], dtype=probe.dtype)
        return out
