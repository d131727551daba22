"""Which held-out predictions the training data of a fold determine.

A fitted least-squares model predicts the same at an input ``z`` for every coefficient vector
that fits its training rows exactly when ``z`` lies in the (affine) span of those rows, in the
model's own feature space (standardised, expanded); anywhere else, part of the prediction is
the solver's choice (the minimum-norm solution sets the unseen direction's weight to zero),
not something the data said.  A logistic chooser is in the same position, and a table knows
only the rows it saw; a timed model only the counter values it saw.  A held-out step that
agrees with the demonstrator there agrees by luck, so it is no evidence that the decision
generalises: measured on the bundled tasks, the validated policies that failed on held-out
episodes were exactly these (MoveToPos fitted from one Pyramid2 demonstration: 9 rows in
20 dimensions; a detector miss no training demonstration had).

:func:`gaps` counts, for one fold, the held-out steps for which some decision the step goes
through (the operation chooser, and the output models of the step's own operation) was
asked about an input its training rows do not span, and names the first one;
:func:`unseen`, the bool input values no held-out step had at all (a case no fold can show
unless the interface declares it: a bool takes both values).
"""

from __future__ import annotations

import numpy as np

from .estimators import CUTOFF, FLAT, PolyClassifier, PolyRegressor, Timed, _Table, _quantise, \
    monomials
from .features import Layout, SkillData
from .metrics import Gaps
from .skillmodel import ChoiceModel, SkillModel, _cols


def gaps(model, layout: Layout, train: SkillData, test: SkillData, names) -> Gaps:
    """The held-out steps of ``test`` some decision of ``model`` (fitted on ``train``) saw
    outside its training inputs; ``names(group)`` names a demonstration."""
    bad, why = _flags(model, layout, train, test)
    return _summary(bad, why, np.arange(test.n), layout, test, names)


def gaps_by_group(model, layout: Layout, train: SkillData, test: SkillData,
                  names) -> dict[int, Gaps]:
    """:func:`gaps` for each demonstration of ``test`` alone, from one pass: every row is
    judged against the same training rows (past data checked on each new demonstration),
    so their span is computed once rather than once per demonstration."""
    bad, why = _flags(model, layout, train, test)
    return {int(g): _summary(bad, why, np.nonzero(test.group == g)[0], layout, test, names)
            for g in np.unique(test.group)}


def _flags(model, layout: Layout, train: SkillData, test: SkillData):
    """Per held-out step: undetermined or not, and why (each step is judged alone)."""
    if isinstance(model, ChoiceModel):
        model = model.model_
    bad = np.zeros(test.n, bool)
    why = [""] * test.n
    if not isinstance(model, SkillModel) or not test.n:
        return bad, why
    _mark(bad, why, np.arange(test.n), model.chooser_, train.X, test.X, layout, "operation")
    for k, out in enumerate(model.outputs_):
        rows = np.nonzero(test.op == k)[0]
        if not rows.size:
            continue
        real, enum = _cols(layout, k)
        if not (real or enum):
            continue
        what = f"{layout.op_name(k)} arguments" if k else "returned values"
        tr = train.X[train.op == k]
        if out is None or "all" in out:  # no training step chose it / the authors' models
            if out is None:
                bad[rows] = True
                for i in rows:
                    why[i] = why[i] or f"{what}: no training step chose {layout.op_name(k)}"
            continue
        ests = ([out["real"]] if out["real"] is not None else []) + list(out["enum"])
        for est in ests[:1]:  # every output model of an operation sees the same rows
            _mark(bad, why, rows, est, tr, test.X[rows], layout, what)
    return bad, why


def _summary(bad, why, rows: np.ndarray, layout: Layout, test: SkillData, names) -> Gaps:
    idx = rows[bad[rows]]
    if not idx.size:
        return Gaps()
    i = idx[0]
    cnt = int(round(float(test.X[i, layout.cnt_col])))
    return Gaps(int(idx.size), f"{names(int(test.group[i]))}:{int(test.line[i])} "
                               f"(counter {cnt}): {why[i]}")


def unseen(layout: Layout, test: SkillData) -> frozenset:
    """The bool input values (one-hot columns such as ``LocateMarkers.found=false``) that
    no step of ``test`` has.  A bool is declared to take both values, so a value no
    demonstration shows is a case the data say nothing about, which no fold can catch."""
    return frozenset(layout.columns[j] for j in layout.bool_cols
                     if not np.any(test.X[:, j] != 0)) if test.n else \
        frozenset(layout.columns[j] for j in layout.bool_cols)


def _mark(bad, why, rows, est, Xtr, Xte, layout: Layout, what: str) -> None:
    """Flag ``rows`` (indices into the held-out set, ``Xte`` their inputs) that ``est``
    cannot determine from ``Xtr``."""
    for j, reason in _undetermined(est, Xtr, Xte, layout):
        i = rows[j]
        bad[i] = True
        why[i] = why[i] or f"{what}: {reason}"


def _undetermined(est, Xtr: np.ndarray, Xte: np.ndarray, layout: Layout):
    """(held-out row index, reason) for every row ``est`` cannot determine."""
    if isinstance(est, Timed):
        ktr, kte = est._keys(Xtr), est._keys(Xte)
        for key in np.unique(kte):
            m = np.nonzero(kte == key)[0]
            if key not in ktr:
                for i in m:
                    yield int(i), f"no training step had counter {int(key)}"
                continue
            inner = est.estimators_[int(np.searchsorted(est.keys_, key))]
            for j, r in _undetermined(inner, Xtr[ktr == key], Xte[m], layout):
                yield int(m[j]), r
        return
    if isinstance(est, _Table):
        seen = {r.tobytes() for r in _quantise(Xtr)}
        for j, r in enumerate(_quantise(Xte)):
            if r.tobytes() not in seen:
                yield j, "inputs no training step had"
        return
    if isinstance(est, (PolyRegressor, PolyClassifier)):
        yield from _outside_span(est, Xtr, Xte, layout)


def _outside_span(est, Xtr: np.ndarray, Xte: np.ndarray, layout: Layout):
    """Rows of ``Xte`` off the affine span of ``Xtr`` in ``est``'s feature space by more
    than FLAT (scaled units, relative to the training rows' size): the least-squares
    prediction there is not determined by the data (its definition of a direction too small
    to learn from, FLAT, is the estimator's own)."""
    if not len(Xtr):
        for j in range(len(Xte)):
            yield j, "no training steps"
        return
    Xu = np.unique(Xtr, axis=0)
    Ztr, Zte = est._expand(Xu), est._expand(Xte)
    mu = Ztr.mean(axis=0)
    A, B = Ztr - mu, Zte - mu
    size = max(1.0, float(np.sqrt(np.mean(np.sum(A * A, axis=1)))) if len(A) else 1.0)
    if len(A) > 1 and np.any(A):
        _, s, vt = np.linalg.svd(A, full_matrices=False)
        basis = vt[s > s[0] * CUTOFF]  # the least-squares solver's own cut-off
        R = B - (B @ basis.T) @ basis
    else:
        R = B
    off = np.sqrt(np.sum(R * R, axis=1)) > FLAT * size
    if not off.any():
        return
    labels = _feature_names(est, layout)
    for i in np.nonzero(off)[0]:
        yield int(i), f"{labels[int(np.argmax(np.abs(R[i])))]} outside what training varied"


def _feature_names(est, layout: Layout) -> list[str]:
    cols = list(layout.columns)
    names = ["1"] if getattr(est, "bias_column", False) else []
    names += cols
    for idx in monomials(len(cols), est.degree)[1:]:
        names += ["*".join(cols[i] for i in t) for t in idx]
    return names
