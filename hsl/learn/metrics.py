"""Validation arithmetic: folds, pooled scores, the validated test, data that never validates."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..units import show
from .features import Layout, SkillData

# scikit-learn (here and through .estimators) is imported where it is used: hsl.learn.rules
# reads this module's Scores, and `hsl learn --help` lists those rules, so a top-level import
# would cost every help text and argument error of `learn` and `curve` a second or more.

@dataclass(frozen=True)
class Gaps:
    """Held-out steps whose prediction the training data of their fold did not determine
    (hsl.learn.support), and the first of them in words."""

    steps: int = 0
    first: str = ""  # e.g. "a.jsonl:12 (counter 1): MoveBaseRel arguments: ..."

    def __add__(self, other: "Gaps") -> "Gaps":
        return Gaps(self.steps + other.steps, self.first or other.first)


@dataclass(frozen=True)
class Scores:
    """Held-out errors pooled over folds; one entry per target column of the layout."""

    n: int  # held-out steps
    op_errors: int
    sse: np.ndarray  # squared error of real columns (over steps whose true op owns the column)
    count: np.ndarray  # steps per column
    wrong: np.ndarray  # enum columns: mispredicted values
    gaps: Gaps = Gaps()
    folds: int = 1  # folds pooled
    fold_demos: int = 0  # held-out demonstrations of the smallest fold (0: not counted)
    # Bool input values (e.g. "LocateMarkers.found=false") no held-out step had; None: not
    # looked for.  Pooled over folds, a value is unseen when no fold held it out.
    unseen: frozenset | None = None

    def __add__(self, other: "Scores") -> "Scores":
        small = [d for d in (self.fold_demos, other.fold_demos) if d]
        unseen = other.unseen if self.unseen is None else self.unseen if other.unseen is None \
            else self.unseen & other.unseen
        return Scores(self.n + other.n, self.op_errors + other.op_errors, self.sse + other.sse,
                      self.count + other.count, self.wrong + other.wrong,
                      self.gaps + other.gaps, self.folds + other.folds,
                      min(small) if small else 0, unseen)

    @property
    def rmse(self) -> np.ndarray:
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.sqrt(self.sse / self.count)

    @property
    def op_accuracy(self) -> float:
        return 1.0 - self.op_errors / self.n if self.n else float("nan")


def zero(layout: Layout) -> Scores:
    m = len(layout.out_cols)
    return Scores(0, 0, np.zeros(m), np.zeros(m, int), np.zeros(m, int), folds=0)


def score(layout: Layout, data: SkillData, op_pred: np.ndarray, Y_pred: np.ndarray) -> Scores:
    """Compare predictions with the truth; ``Y_pred`` holds outputs for the TRUE operations."""
    m = len(layout.out_cols)
    sse, count, wrong = np.zeros(m), np.zeros(m, int), np.zeros(m, int)
    for j, col in enumerate(layout.out_cols):
        rows = data.op == col.op
        count[j] = int(rows.sum())
        if not count[j]:
            continue
        t, p = data.Y[rows, j], Y_pred[rows, j]
        if col.is_enum:
            wrong[j] = int(np.sum(np.rint(p) != t))
        else:
            sse[j] = float(np.sum((p - t) ** 2))
    return Scores(data.n, int(np.sum(op_pred != data.op)), sse, count, wrong)


def tolerance_vector(layout: Layout, tolerance) -> np.ndarray:
    """Per target column: its tolerance (``tolerance(callee_or_None)``), 0 for enums."""
    out = np.zeros(len(layout.out_cols))
    for k, op in enumerate(layout.ops):
        start, stop = layout.blocks[k]
        tols = tuple(tolerance(op))
        for i in range(start, stop):
            out[i] = 0.0 if layout.out_cols[i].is_enum else float(tols[i - start])
    return out


def validated(s: Scores, tol: np.ndarray) -> bool:
    if s.n == 0 or s.op_errors or np.any(s.wrong):
        return False
    real = s.count > 0
    return bool(np.all(s.rmse[real] <= tol[real]))


def badness(s: Scores, tol: np.ndarray) -> tuple:
    """Sort key: fewer wrong choices first, then the worst RMSE relative to its tolerance."""
    real = s.count > 0
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = s.rmse[real] / np.maximum(tol[real], 1e-300)
    worst = float(np.max(ratio)) if ratio.size else 0.0
    return (s.op_errors + int(np.sum(s.wrong)), worst)


def worst_column(layout: Layout, s: Scores, tol: np.ndarray) -> int | None:
    """The real column furthest beyond its tolerance, if any is beyond."""
    best, which = 1.0, None
    for j, col in enumerate(layout.out_cols):
        if col.is_enum or not s.count[j]:
            continue
        r = s.rmse[j] / max(tol[j], 1e-300)
        if r > best:
            best, which = r, j
    return which


def column_name(layout: Layout, j: int) -> str:
    col = layout.out_cols[j]
    return f"{layout.op_name(col.op)}.{col.field.name}"


def describe_failure(layout: Layout, s: Scores, tol: np.ndarray) -> str:
    """Why held-out predictions fail, in the words of a skill report."""
    parts = []
    if s.op_errors:
        parts.append(f"{s.op_errors} of {s.n} operations wrong")
    for j in np.nonzero(s.wrong)[0]:
        parts.append(f"{s.wrong[j]} of {s.count[j]} {column_name(layout, int(j))} wrong")
    w = worst_column(layout, s, tol)
    if w is not None:
        unit = layout.out_cols[w].field.unit
        parts.append(f"RMSE {show(float(s.rmse[w]), unit)} > {show(float(tol[w]), unit)} "
                     f"({column_name(layout, w)})")
    return ", ".join(parts) or "no held-out steps"


def noise_floor(layout: Layout, own: Scores, tol: np.ndarray) -> str | None:
    """When even a fit on all the data misses its own training steps by more than the
    tolerance, the demonstrations themselves vary more than that (the teacher's noise, or a
    family too simple for the skill): more of them will not lower the held-out error."""
    if own.op_errors or own.wrong.any():
        return None
    j = worst_column(layout, own, tol)
    if j is None or own.rmse[j] <= tol[j]:
        return None
    unit = layout.out_cols[j].field.unit
    return (f"fitted on all of them it still misses its own data by RMSE "
            f"{show(float(own.rmse[j]), unit)} ({column_name(layout, j)}): the demonstrations "
            f"vary more than the tolerance (the teacher's own noise, or a model family too "
            f"simple for the skill), so more of them will not help; loosen the tolerance, "
            f"reduce the teacher's noise or give the skill a richer model")


def splits(data: SkillData, folds: int, by: str = "demo", seed: int = 0) -> list:
    """k-fold splits, k = min(folds, demonstrations) (or steps when folding by step)."""
    from sklearn.model_selection import GroupKFold, KFold
    if by == "demo":
        k = min(folds, data.n_groups)
        if k < 2:
            return []
        return list(GroupKFold(n_splits=k).split(data.X, groups=data.group))
    k = min(folds, data.n)
    if k < 2:
        return []
    return list(KFold(n_splits=k, shuffle=True, random_state=seed).split(data.X))


def conflict(layout: Layout, data: SkillData, tol: np.ndarray, names) -> str | None:
    """Why no function of the inputs can fit ``data``, or None.

    Identical input rows with different operations or enum outputs cannot both be predicted;
    for reals, the spread around each input row's mean bounds the RMSE from below.
    """
    from .estimators import unique_rows
    if data.n < 2:
        return None
    _, inv = unique_rows(data.X)
    order = np.lexsort((data.op, inv))
    g, ops = inv[order], data.op[order]
    clash = np.nonzero((g[1:] == g[:-1]) & (ops[1:] != ops[:-1]))[0]
    if clash.size:
        a, b = order[clash[0]], order[clash[0] + 1]
        return (f"inputs do not determine the choice: {_where(data, a, names)} chose "
                f"{layout.op_name(data.op[a])} and {_where(data, b, names)} chose "
                f"{layout.op_name(data.op[b])} with the same inputs")
    key = inv * len(layout.ops) + data.op  # same inputs and same operation
    for j, col in enumerate(layout.out_cols):
        rows = np.nonzero(data.op == col.op)[0]
        if rows.size < 2:
            continue
        y, kk = data.Y[rows, j], key[rows]
        if col.is_enum:
            o = np.lexsort((y, kk))
            bad = np.nonzero((kk[o][1:] == kk[o][:-1]) & (y[o][1:] != y[o][:-1]))[0]
            if bad.size:
                a, b = rows[o[bad[0]]], rows[o[bad[0] + 1]]
                return (f"inputs do not determine {column_name(layout, j)}: "
                        f"{_where(data, a, names)} and {_where(data, b, names)} have the same "
                        f"inputs but {col.members[int(data.Y[a, j])]} and "
                        f"{col.members[int(data.Y[b, j])]}")
            continue
        _, ki, kc = np.unique(kk, return_inverse=True, return_counts=True)
        means = np.bincount(ki, weights=y) / kc
        floor = float(np.sqrt(np.sum((y - means[ki]) ** 2) / len(y)))
        if floor > tol[j] and np.any(kc > 1):
            unit = col.field.unit
            return (f"inputs do not determine {column_name(layout, j)}: steps with the same "
                    f"inputs differ so much that no model gets an RMSE below "
                    f"{show(floor, unit)} (tolerance {show(float(tol[j]), unit)})")
    return None


def lone_values(layout: Layout, data: SkillData, names, most: int = 2) -> str:
    """Enum values (and callees) that only one demonstration shows, e.g. "only a.jsonl has
    colour=done": held out by its fold, such a demonstration is beyond what the rest teach."""
    if layout.encoding != "onehot" or data.n_groups < 2:
        return ""
    out = []
    for j, name in enumerate(layout.columns):
        if "=" not in name:
            continue
        groups = np.unique(data.group[data.X[:, j] != 0])
        if len(groups) == 1:
            out.append(f"{name} is only in {names(int(groups[0]))}")
    if len(out) > most:
        out = out[:most] + [f"{len(out) - most} more"]
    return "; ".join(out)


def _where(data: SkillData, i: int, names) -> str:
    return f"{names(int(data.group[i]))}:{int(data.line[i])}"
