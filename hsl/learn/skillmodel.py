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

from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np
from sklearn.base import BaseEstimator

from . import learners
from .. import modelspec as S
from . import estimators, metrics, parallel, reuse
from . import state as est_state
from .estimators import Timed
from .features import Layout, SkillData, decode, encode_input
from ..modelspec import ChoiceSpec, FamilySpec, Spec, TimedSpec



def component(spec: Spec, kind: str, layout: Layout, learner: str = "hsl"):
    """The estimator of family ``spec`` for a classifier (``kind="clf"``) or regressor."""
    if isinstance(spec, TimedSpec):
        return Timed(component(spec.inner, kind, layout, learner), layout.cnt_col, spec.cap)
    if not isinstance(spec, FamilySpec):
        raise TypeError(f"no single estimator for {spec.text}")
    fam = spec.family
    if fam.kind == "poly":  # the learner sets the polynomial estimators' options
        return learners.get(learner).poly(kind, spec.degree)
    return getattr(estimators, fam.classifier if kind == "clf" else fam.regressor)()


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


def _made(spec: Spec | None, layout: Layout | None) -> tuple[Spec, Layout]:
    """A model's spec and layout: None only until they are given (scikit-learn's constructor
    convention, every parameter with a default)."""
    if spec is None or layout is None:
        raise ValueError("the model has no spec or layout")
    return spec, layout


class SkillModel(BaseEstimator):
    """Chooser + output models of one skill for a non-choice ``spec``."""

    chooser_: Any  # fitted: the operation classifier
    outputs_: list[dict[str, Any] | None]  # fitted: per operation, its output models

    def __init__(self, spec: Spec | None = None, layout: Layout | None = None,
                 learner: str = "hsl"):
        self.spec = spec
        self.layout = layout
        self.learner = learner

    def fit(self, data: SkillData):
        if data.n == 0:
            raise ValueError("no training steps")
        memo = reuse.current()
        if memo is None:
            return self._fit(data)
        key = (self.spec, self.layout, self.learner, reuse.rows_digest(data.X, data.op, data.Y))
        state = memo.get(key)
        if state is None:
            self._fit(data)
            memo.put(key, (self.chooser_, self.outputs_))
        else:  # fitted to these very rows before (hsl.learn.reuse): the same fit
            self.chooser_, self.outputs_ = state
        return self

    def _fit(self, data: SkillData):
        spec, lay = _made(self.spec, self.layout)
        shared = learners.get(self.learner).shared_outputs
        self.chooser_ = component(spec, "clf", lay, self.learner)._fit(data.X, data.op)
        chosen = self.chooser_._predict(data.X) if shared else data.op
        self.outputs_ = []
        for k in range(len(lay.ops)):
            rows = chosen == k
            real, enum = _cols(lay, k)
            if not rows.any() or not (real or enum):
                self.outputs_.append(None)
            elif shared:
                y = _shared_targets(lay, data, k)[rows]
                self.outputs_.append({"all": component(spec, "reg", lay, self.learner)
                                      ._fit(data.X[rows], y)})
            else:
                X = data.X[rows]
                self.outputs_.append({
                    "real": component(spec, "reg", lay, self.learner)._fit(
                        X, data.Y[rows][:, real]) if real else None,
                    "enum": [component(spec, "clf", lay, self.learner)._fit(
                        X, data.Y[rows, j].astype(int)) for j in enum]})
        return self

    def predict_ops(self, X: np.ndarray) -> np.ndarray:
        return np.asarray(self.chooser_._predict(X), int)

    def predict_outputs(self, X: np.ndarray, ops: np.ndarray) -> np.ndarray:
        """Target rows for the given operations (other blocks NaN; enums as indices)."""
        _, lay = _made(self.spec, self.layout)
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
        return _made(self.spec, self.layout)[0].text

    # ---------------------------------------------- a model kind of policy files (.kinds)

    kind = "skill"

    def as_body(self) -> "LearnedBody":
        return LearnedBody(_made(self.spec, self.layout)[1], self)

    def to_state(self) -> dict:
        outs: list[dict | None] = []
        for o in self.outputs_:
            if o is None:
                outs.append(None)
            elif "all" in o:
                outs.append({"all": est_state.to_state(o["all"])})
            else:
                outs.append({"real": None if o["real"] is None else
                             est_state.to_state(o["real"]),
                             "enum": [est_state.to_state(c) for c in o["enum"]]})
        return {"kind": "skill", "spec": S.to_json(_made(self.spec, self.layout)[0]),
                "chooser": est_state.to_state(self.chooser_), "outputs": outs}

    @classmethod
    def from_state(cls, d: Mapping[str, Any], layout: Layout, learner: str) -> "SkillModel":
        """Rebuild and check a fitted model; ValueError on anything inconsistent."""
        spec = S.from_json(d.get("spec"), "model")
        if d.get("kind") != cls.kind or isinstance(spec, S.ChoiceSpec):
            raise ValueError(f"unknown model kind {d.get('kind')!r}")
        m = cls(spec, layout, learner)
        n = layout.n_features
        m.chooser_ = _est(d.get("chooser"), n, range(len(layout.ops)), "the operation chooser")
        outs = d.get("outputs")
        if not isinstance(outs, list) or len(outs) != len(layout.ops):
            raise ValueError(f"expected outputs for {len(layout.ops)} operations")
        shared = learners.get(learner).shared_outputs
        m.outputs_ = [_outputs_from_state(o, layout, k, shared) for k, o in enumerate(outs)]
        return m


def _outputs_from_state(o: Any, layout: Layout, k: int, shared: bool) -> dict | None:
    real, enum = _cols(layout, k)
    n, what = layout.n_features, f"the outputs of {layout.op_name(k)}"
    if o is None:
        return None
    if shared:
        return {"all": _est(o.get("all"), n, None, what, len(real) + len(enum))}
    reg = o.get("real")
    if bool(real) != (reg is not None):
        raise ValueError(f"{what}: real outputs do not match the signature")
    enums = o.get("enum")
    if not isinstance(enums, list) or len(enums) != len(enum):
        raise ValueError(f"{what}: enum outputs do not match the signature")
    return {"real": _est(reg, n, None, what, len(real)) if real else None,
            "enum": [_est(c, n, range(len(layout.out_cols[j].members)), what)
                     for c, j in zip(enums, enum)]}


def _est(d, n_features: int, labels, what: str, n_out: int | None = None):
    est = est_state.from_state(d, n_features)
    if est.n_features_in_ != n_features:
        raise ValueError(f"{what}: expects {est.n_features_in_} features, the skill has "
                         f"{n_features}")
    for e in _leaves(est):
        if labels is not None:
            cl = np.asarray(getattr(e, "classes_", []))
            if cl.dtype.kind not in "iu" or not np.isin(cl, list(labels)).all() or not cl.size:
                raise ValueError(f"{what}: predicts labels outside its range")
        elif n_out is not None and max(1, getattr(e, "n_outputs_", 0)) != n_out:
            raise ValueError(f"{what}: predicts {getattr(e, 'n_outputs_', 0)} values, "
                             f"expected {n_out}")
    return est


def _leaves(est):
    if isinstance(est, Timed):
        for e in est.estimators_:
            yield from _leaves(e)
    else:
        yield est


def cross_scores(model: BaseEstimator, data: SkillData, split, n_jobs: int = 1
                 ) -> metrics.Scores:
    """Pooled held-out scores of clones of ``model`` over the given splits; with ``n_jobs``,
    the folds fitted side by side (the same fits, their scores summed in fold order)."""
    params = model.get_params(deep=False)
    work = [(_clone_score, (type(model), params, data.take(train), data.take(test)))
            for train, test in split]
    total = metrics.zero(model.layout)
    for s in parallel.iter_jobs(work, n_jobs):
        total = total + s
    return total


def _clone_score(kind: type, params: dict, train: SkillData, test: SkillData
                 ) -> metrics.Scores:
    with parallel.single_threaded():  # a fold may run in a worker process of its own
        return fit_score(kind(**params), train, test)  # a shallow clone


def fit_score(model, train: SkillData, test: SkillData) -> metrics.Scores:
    model.fit(train)
    return metrics.score(model.layout, test, model.predict_ops(test.X),
                         model.predict_outputs(test.X, test.op))


class ChoiceModel(BaseEstimator):
    """``A | B | ...``: picked by internal cross-validation on the training data."""

    def __init__(self, spec: ChoiceSpec | None = None, layout: Layout | None = None,
                 learner: str = "hsl", tol: np.ndarray | None = None, folds: int = 20,
                 seed: int = 0, n_jobs: int = 1):
        self.spec = spec
        self.layout = layout
        self.learner = learner
        self.tol = tol
        self.folds = folds
        self.seed = seed
        self.n_jobs = n_jobs  # the internal folds side by side (hsl.learn.parallel)

    def fit(self, data: SkillData):
        spec, lay = _made(self.spec, self.layout)
        tol = self.tol
        if not isinstance(spec, ChoiceSpec) or tol is None:
            raise ValueError("a choice model needs a choice specification and tolerances")
        split = metrics.splits(data, self.folds, learners.get(self.learner).fold_by, self.seed)
        self.scores_ = []
        self.chosen_ = 0
        if split:
            # The first option that validates is taken, so the ones after it need no scores.
            for opt in spec.options:
                self.scores_.append(cross_scores(make_model(opt, lay, self.learner),
                                                 data, split, self.n_jobs))
                if metrics.validated(self.scores_[-1], tol):
                    break
            ok = [i for i, s in enumerate(self.scores_) if metrics.validated(s, tol)]
            self.chosen_ = ok[0] if ok else min(
                range(len(self.scores_)), key=lambda i: (metrics.badness(self.scores_[i],
                                                                         tol), i))
        self.model_ = make_model(spec.options[self.chosen_], lay, self.learner).fit(data)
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

    # ---------------------------------------------- a model kind of policy files (.kinds)

    kind = "choice"

    def as_body(self) -> "LearnedBody":
        return LearnedBody(_made(self.spec, self.layout)[1], self)

    def to_state(self) -> dict:
        return {"kind": "choice", "spec": S.to_json(_made(self.spec, self.layout)[0]), "chosen": self.chosen_,
                "model": self.model_.to_state()}

    @classmethod
    def from_state(cls, d: Mapping[str, Any], layout: Layout, learner: str) -> "ChoiceModel":
        spec = S.from_json(d.get("spec"), "model")
        if not isinstance(spec, S.ChoiceSpec):
            raise ValueError("a choice model needs a choice specification")
        chosen = d.get("chosen")
        if not isinstance(chosen, int) or not 0 <= chosen < len(spec.options):
            raise ValueError(f"bad chosen option {chosen!r}")
        inner = d.get("model")
        if not isinstance(inner, dict):
            raise ValueError("a model must be an object")
        m = cls(spec, layout, learner)
        m.chosen_, m.scores_ = chosen, []
        m.model_ = SkillModel.from_state(inner, layout, learner)
        if m.model_.spec != spec.options[chosen]:
            raise ValueError("the chosen model does not match its option")
        return m


@dataclass(frozen=True)
class LearnedActivation:
    layout: Layout
    model: SkillModel | ChoiceModel
    args: tuple

    def step(self, cnt: int, prev: str | None, ret: tuple) -> tuple:
        x = np.asarray([encode_input(self.layout, self.args, cnt, prev, ret,
                                     f"learned {self.layout.sig.name}")])
        ops, Y = self.model.predict(x)
        return decode(self.layout, int(ops[0]), Y[0])


@dataclass(frozen=True)
class LearnedBody:
    """A skill body whose every step is a prediction of the learned model (Fig. 2)."""

    layout: Layout
    model: SkillModel | ChoiceModel

    def start(self, args: tuple) -> LearnedActivation:
        return LearnedActivation(self.layout, self.model, tuple(args))


def make_model(spec: Spec, layout: Layout, learner: str = "hsl", tol=None, folds: int = 20,
               seed: int = 0, n_jobs: int = 1):
    learners.get(learner)  # refuse an unknown one before any fitting
    if isinstance(spec, ChoiceSpec):
        if tol is None:
            tol = np.full(len(layout.out_cols), 1e-6)
        return ChoiceModel(spec, layout, learner, tol, folds, seed, n_jobs)
    return SkillModel(spec, layout, learner)
