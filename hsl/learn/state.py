"""Fitted estimators <-> plain JSON-able dicts (policy files hold numbers, never pickles)."""

from __future__ import annotations

from math import comb

import numpy as np

from .. import modelspec
from . import estimators
from .estimators import Timed

# Every estimator a model family builds, and the timed wrapper; each class names the fitted
# attributes stored (``state_fields``), so a new family's estimators need no entry here.
_CLASSES = {c.__name__: c for c in [Timed] + [
    getattr(estimators, name) for f in modelspec.KINDS.values()
    for name in (f.classifier, f.regressor)]}
SOLVERS = ("lbfgs", "newton-cg", "liblinear")  # the only strings a policy's parameters may hold
# Bounds checked before anything is built from a policy file, so that no parameter can make
# loading slow or large: a polynomial's expansion grows as C(features + degree, degree).
MAX_FEATURES = 10_000
MAX_TERMS = 200_000


def _json(v):
    if isinstance(v, np.ndarray):
        return {"array": v.tolist(), "dtype": v.dtype.kind}
    if isinstance(v, np.generic):
        return v.item()
    return v


def to_state(est) -> dict:
    """A fitted estimator as plain JSON-able data (no code, no pickles)."""
    name = type(est).__name__
    if name not in _CLASSES:
        raise TypeError(f"cannot store a {name}")
    params = est.get_params(deep=False)
    if name == "Timed":
        params = {"column": est.column, "cap": est.cap, "estimator": to_state(est.estimator)
                  if hasattr(est.estimator, "n_features_in_") else _unfitted(est.estimator)}
    fitted = {a: _json(getattr(est, a)) for a in _CLASSES[name].state_fields if hasattr(est, a)}
    fitted["n_features_in_"] = int(est.n_features_in_)
    out = {"type": name, "params": params, "fitted": fitted}
    if name == "Timed":
        out["estimators"] = [to_state(e) for e in est.estimators_]
    return out


def _unfitted(est) -> dict:
    return {"type": type(est).__name__, "params": est.get_params(deep=False)}


def _array(v, kind: str) -> np.ndarray:
    if not isinstance(v, dict) or not isinstance(v.get("array"), list):
        raise ValueError("expected an array")
    try:
        if kind == "f":
            a = np.asarray(v["array"], dtype=float)
            if not np.all(np.isfinite(a)):
                raise ValueError("non-finite numbers")
            return a
        if kind in "iu":
            return np.asarray(v["array"], dtype=np.int64)
        return np.asarray(v["array"])  # labels of a user's own classifier (strings)
    except (OverflowError, TypeError):  # an integer beyond 64 bits, a number beyond float
        raise ValueError("a number out of range in an array") from None


def _build(d: object):
    if not isinstance(d, dict) or d.get("type") not in _CLASSES:
        raise ValueError(f"unknown estimator {d.get('type') if isinstance(d, dict) else d!r}")
    cls = _CLASSES[d["type"]]
    params = dict(d.get("params") or {})
    if cls is Timed:
        inner = params.get("estimator")
        if isinstance(inner, dict) and inner.get("type") == "Timed":
            raise ValueError("Timed: the inner estimator cannot be timed itself")
        params["estimator"] = _build(inner)
    if "degree" in params:
        deg = params["degree"]
        if not isinstance(deg, int) or isinstance(deg, bool) or not 1 <= deg <= modelspec.MAX_DEGREE:
            raise ValueError(f"{cls.__name__}: degree must be 1 to {modelspec.MAX_DEGREE}")
    allowed = set(cls().get_params(deep=False))
    if set(params) - allowed:
        raise ValueError(f"{cls.__name__}: unknown parameters {sorted(set(params) - allowed)}")
    for k, v in params.items():
        if k == "solver" and v in SOLVERS:
            continue
        if k != "estimator" and not (v is None or isinstance(v, (bool, int, float))):
            raise ValueError(f"{cls.__name__}: parameter {k} has a bad value {v!r}")
    return cls(**params)


def from_state(d: dict, n_features: int | None = None):
    """Rebuild a fitted estimator from :func:`to_state` output; ValueError when malformed.

    With ``n_features``, one that sees another number of features is refused before anything
    of it is built."""
    est = _build(d)
    name = type(est).__name__
    fitted = d.get("fitted")
    if not isinstance(fitted, dict):
        raise ValueError(f"{name}: no fitted state")
    n_in = _n_features(est, fitted, n_features)
    est.n_features_in_ = n_in
    for a in _CLASSES[name].state_fields:
        if a not in fitted:
            continue
        v = fitted[a]
        if isinstance(v, dict):
            v = _array(v, str(v.get("dtype", "f")))
        elif a == "n_outputs_" and not (isinstance(v, int) and v >= 0):
            raise ValueError(f"{name}: bad {a}")
        setattr(est, a, v)
    if name == "Timed":
        _timed_from_state(est, d, n_in)
    _check_shapes(est)
    return est


def _n_features(est, fitted: dict, n_features: int | None) -> int:
    """The stored estimator's number of features, checked before anything is built of it."""
    name = type(est).__name__
    n_in = fitted.get("n_features_in_")
    if not isinstance(n_in, int) or isinstance(n_in, bool) or not 1 <= n_in <= MAX_FEATURES:
        raise ValueError(f"{name}: bad n_features_in_")
    if n_features is not None and n_in != n_features:
        raise ValueError(f"{name}: expects {n_in} features, the skill has {n_features}")
    degree = getattr(est, "degree", None)
    if degree is not None and comb(n_in + degree, degree) > MAX_TERMS:
        raise ValueError(f"{name}: degree {degree} of {n_in} features expands to more than "
                         f"{MAX_TERMS} terms")
    return n_in


def _timed_from_state(est, d: dict, n_in: int) -> None:
    subs = d.get("estimators")
    if not isinstance(subs, list) or not subs:
        raise ValueError("Timed: no estimators")
    est.estimators_ = [from_state(s, n_in) for s in subs]
    est.keys_ = np.asarray(est.keys_, np.int64)
    if est.keys_.shape != (len(subs),) or np.any(np.diff(est.keys_) <= 0):
        raise ValueError("Timed: keys do not match the estimators")
    if any(s.n_features_in_ != n_in for s in est.estimators_):
        raise ValueError("Timed: inner estimators see a different number of features")


def _check_shapes(est) -> None:
    """Refuse a state whose arrays could not be used together (a crash at run time)."""
    check = _SHAPES.get(type(est).__name__)
    if check is not None:
        check(est, est.n_features_in_, type(est).__name__)


def _poly_shapes(est, n: int, name: str) -> None:
    if est.scale and (np.asarray(getattr(est, "mean_", None)).shape != (n,)
                      or np.asarray(getattr(est, "scale_", None)).shape != (n,)
                      or np.any(est.scale_ == 0)):
        raise ValueError(f"{name}: scaling does not match {n} features")
    p = est._expand(np.zeros((1, n))).shape[1]
    if est.coef_.ndim != 2 or est.coef_.shape[1] != p \
            or est.intercept_.shape != (est.coef_.shape[0],):
        raise ValueError(f"{name}: coefficients do not match {p} expanded features")
    if name == "PolyClassifier":
        k = len(est.classes_)
        if k < 1 or est.coef_.shape[0] != (1 if k <= 2 else k):
            raise ValueError(f"{name}: coefficients do not match {k} classes")
    elif est.n_outputs_ not in (0, est.coef_.shape[0]) or \
            (est.n_outputs_ == 0 and est.coef_.shape[0] != 1):
        raise ValueError(f"{name}: coefficients do not match the outputs")


def _table_classifier_shapes(est, n: int, name: str) -> None:
    k = len(est.classes_)
    if est.keys_.ndim != 2 or est.keys_.shape[1] != n or \
            est.labels_.shape != (len(est.keys_),) or not isinstance(est.default_, int) \
            or not 0 <= est.default_ < k or np.any((est.labels_ < 0) | (est.labels_ >= k)):
        raise ValueError(f"{name}: table does not match {n} features and {k} classes")
    est._make_index()


def _table_regressor_shapes(est, n: int, name: str) -> None:
    m = est.values_.shape[1] if est.values_.ndim == 2 else -1
    if est.keys_.ndim != 2 or est.keys_.shape[1] != n or \
            est.values_.shape[0] != len(est.keys_) or est.default_.shape != (m,) \
            or est.n_outputs_ not in (0, m) or (est.n_outputs_ == 0 and m != 1):
        raise ValueError(f"{name}: table does not match {n} features")
    est._make_index()


def _timed_shapes(est, n: int, name: str) -> None:
    if not 0 <= est.column < n:
        raise ValueError("Timed: counter column out of range")


# Per estimator class, the check that its fitted arrays fit together.
_SHAPES = {"PolyClassifier": _poly_shapes, "PolyRegressor": _poly_shapes,
           "TableClassifier": _table_classifier_shapes,
           "TableRegressor": _table_regressor_shapes, "Timed": _timed_shapes}
