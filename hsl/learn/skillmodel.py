"""One skill's learned model: an operation chooser plus per-operation output models.

``SkillModel(spec, layout, learner)`` follows scikit-learn conventions (parameters stored by
``__init__``, ``fit`` returns self, fitted state ends in ``_``) but fits a whole
:class:`~hsl.learn.features.SkillData`: the chooser (logistic regression, or a table) learns
the operation; for each operation, a least-squares regressor learns its real outputs and one
classifier per enum output learns that value.  With ``learner="hsl"`` the output models of
an operation train on the steps that truly chose it; ``learner="hilmt"`` reproduces the
authors' code: raw features, the operation's outputs regressed as plain numbers (enums too,
rounded afterwards) on the steps the chooser *predicted* for it, with whatever values those
steps carried in that position.

``ChoiceModel`` implements ``A | B``: internal cross-validation on its training data picks the
first option that validates (else the one with the fewest errors).
"""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator

from . import estimators, metrics
from .estimators import C_HILMT, PolyClassifier, PolyRegressor, Timed
from .features import Layout, SkillData
from ..modelspec import ChoiceSpec, FamilySpec, Spec, TimedSpec

LEARNERS = ("hsl", "hilmt")
# The authors' scikit-learn (0.19, 2018) solved least squares with scipy's lstsq at its default
# singular-value cut-off, machine precision.  scikit-learn 1.9 passes its `tol` (1e-6) instead,
# which on raw pixel features drops real directions of the fit (LEARNING_NOTES.md); the
# baseline reproduces the authors' method, not that later change.
AUTHORS_CUTOFF = float(np.finfo(float).eps)


def component(spec: Spec, kind: str, layout: Layout, learner: str = "hsl"):
    """The estimator of family ``spec`` for a classifier (``kind="clf"``) or regressor."""
    if isinstance(spec, TimedSpec):
        return Timed(component(spec.inner, kind, layout, learner), layout.cnt_col, spec.cap)
    if not isinstance(spec, FamilySpec):
        raise TypeError(f"no single estimator for {spec.text}")
    fam = spec.family
    if fam.degree == 0:  # a family without a degree (table)
        return getattr(estimators, fam.classifier if kind == "clf" else fam.regressor)()
    if learner == "hilmt":
        if kind == "clf":
            return PolyClassifier(spec.degree, C=C_HILMT, scale=False, max_iter=100,
                                  solver="liblinear")
        return PolyRegressor(spec.degree, scale=False, cutoff=AUTHORS_CUTOFF,
                             bias_column=spec.degree > 1, taper=1.0)
    return getattr(estimators, fam.classifier if kind == "clf" else fam.regressor)(spec.degree)


def _cols(layout: Layout, k: int) -> tuple[list[int], list[int]]:
    start, stop = layout.blocks[k]
    real = [j for j in range(start, stop) if not layout.out_cols[j].is_enum]
    enum = [j for j in range(start, stop) if layout.out_cols[j].is_enum]
    return real, enum


def _shared_targets(layout: Layout, data: SkillData, k: int) -> np.ndarray:
    """The authors' padded output vector, read at operation k's positions for every row."""
    start, stop = layout.blocks[k]
    out = np.zeros((data.n, stop - start))
    for j in range(len(layout.ops)):
        rows = data.op == j
        if not rows.any():
            continue
        s, e = layout.blocks[j]
        w = min(e - s, stop - start)
        out[rows, :w] = data.Y[rows, s:s + w]
    return out


class SkillModel(BaseEstimator):
    """Chooser + output models of one skill for a non-choice ``spec``."""

    def __init__(self, spec: Spec | None = None, layout: Layout | None = None,
                 learner: str = "hsl"):
        self.spec = spec
        self.layout = layout
        self.learner = learner

    def fit(self, data: SkillData):
        lay, spec = self.layout, self.spec
        if data.n == 0:
            raise ValueError("no training steps")
        self.chooser_ = component(spec, "clf", lay, self.learner)._fit(data.X, data.op)
        chosen = self.chooser_._predict(data.X) if self.learner == "hilmt" else data.op
        self.outputs_ = []
        for k in range(len(lay.ops)):
            rows = chosen == k
            real, enum = _cols(lay, k)
            if not rows.any() or not (real or enum):
                self.outputs_.append(None)
            elif self.learner == "hilmt":
                y = _shared_targets(lay, data, k)[rows]
                self.outputs_.append({"all": component(spec, "reg", lay, self.learner)
                                      ._fit(data.X[rows], y)})
            else:
                X = data.X[rows]
                self.outputs_.append({
                    "real": component(spec, "reg", lay)._fit(X, data.Y[rows][:, real])
                    if real else None,
                    "enum": [component(spec, "clf", lay)._fit(X, data.Y[rows, j].astype(int))
                             for j in enum]})
        return self

    def predict_ops(self, X: np.ndarray) -> np.ndarray:
        return np.asarray(self.chooser_._predict(X), int)

    def predict_outputs(self, X: np.ndarray, ops: np.ndarray) -> np.ndarray:
        """Target rows for the given operations (other blocks NaN; enums as indices)."""
        lay = self.layout
        Y = np.full((len(X), len(lay.out_cols)), np.nan)
        for k in np.unique(ops):
            rows = ops == k
            start, stop = lay.blocks[k]
            out = self.outputs_[k] if 0 <= k < len(self.outputs_) else None
            if out is None:
                Y[np.ix_(rows, range(start, stop))] = 0.0
                continue
            real, enum = _cols(lay, k)
            if "all" in out:
                p = np.asarray(out["all"]._predict(X[rows])).reshape(int(rows.sum()), -1)
                for i, j in enumerate(range(start, stop)):
                    col = lay.out_cols[j]
                    Y[rows, j] = np.clip(np.rint(p[:, i]), 0, len(col.members) - 1) \
                        if col.is_enum else p[:, i]
                continue
            if real:
                p = np.asarray(out["real"]._predict(X[rows])).reshape(int(rows.sum()), -1)
                Y[np.ix_(rows, real)] = p
            for j, clf in zip(enum, out["enum"]):
                Y[rows, j] = clf._predict(X[rows])
        return Y

    def predict(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        ops = self.predict_ops(X)
        return ops, self.predict_outputs(X, ops)

    @property
    def family(self) -> str:
        return self.spec.text


def cross_scores(model: BaseEstimator, data: SkillData, split) -> metrics.Scores:
    """Pooled held-out scores of clones of ``model`` over the given splits."""
    total = metrics.zero(model.layout)
    for train, test in split:
        fresh = type(model)(**model.get_params(deep=False))  # a shallow clone
        total = total + fit_score(fresh, data.take(train), data.take(test))
    return total


def fit_score(model, train: SkillData, test: SkillData) -> metrics.Scores:
    model.fit(train)
    return metrics.score(model.layout, test, model.predict_ops(test.X),
                         model.predict_outputs(test.X, test.op))


class ChoiceModel(BaseEstimator):
    """``A | B | ...``: picked by internal cross-validation on the training data."""

    def __init__(self, spec: ChoiceSpec | None = None, layout: Layout | None = None,
                 learner: str = "hsl", tol: np.ndarray | None = None, folds: int = 20,
                 seed: int = 0):
        self.spec = spec
        self.layout = layout
        self.learner = learner
        self.tol = tol
        self.folds = folds
        self.seed = seed

    def fit(self, data: SkillData):
        by = "step" if self.learner == "hilmt" else "demo"
        split = metrics.splits(data, self.folds, by, self.seed)
        self.scores_ = []
        self.chosen_ = 0
        if split:
            # The first option that validates is taken, so the ones after it need no scores.
            for opt in self.spec.options:
                self.scores_.append(cross_scores(make_model(opt, self.layout, self.learner),
                                                 data, split))
                if metrics.validated(self.scores_[-1], self.tol):
                    break
            ok = [i for i, s in enumerate(self.scores_) if metrics.validated(s, self.tol)]
            self.chosen_ = ok[0] if ok else min(
                range(len(self.scores_)), key=lambda i: (metrics.badness(self.scores_[i],
                                                                         self.tol), i))
        self.model_ = make_model(self.spec.options[self.chosen_], self.layout,
                                 self.learner).fit(data)
        return self

    def predict_ops(self, X):
        return self.model_.predict_ops(X)

    def predict_outputs(self, X, ops):
        return self.model_.predict_outputs(X, ops)

    def predict(self, X):
        return self.model_.predict(X)

    @property
    def family(self) -> str:
        return self.model_.family


def make_model(spec: Spec, layout: Layout, learner: str = "hsl", tol=None, folds: int = 20,
               seed: int = 0):
    if learner not in LEARNERS:
        raise ValueError(f"unknown learner {learner!r} (one of {', '.join(LEARNERS)})")
    if isinstance(spec, ChoiceSpec):
        if tol is None:
            tol = np.full(len(layout.out_cols), 1e-6)
        return ChoiceModel(spec, layout, learner, tol, folds, seed)
    return SkillModel(spec, layout, learner)
