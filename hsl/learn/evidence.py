"""What a skill's "validated" rests on, in words: the weakest evidence behind a yes.

A yes from cross-validation is only as strong as its thinnest part: few held-out
demonstrations, an argument close to its tolerance, an input value (an enum member, a counter
value of a timed model) that only two demonstrations show, or, under a rule that does not
ask for it, held-out steps the training data could not determine.
"""

from __future__ import annotations

import numpy as np

from ..modelspec import ChoiceSpec, TimedSpec
from ..units import show
from . import metrics
from .data import Problem
from .validate import ModeResult, train_data


# An argument's held-out RMSE below this fraction of its tolerance is not worth naming.
NOTABLE = 0.01


def evidence(p: Problem, pick: ModeResult | None) -> str:
    """The weakest evidence behind ``pick`` (a validated result), "" when there is none."""
    if pick is None or pick.scores is None or not pick.validated:
        return ""
    s = pick.scores
    parts = [_held_out(pick, s)]
    j = _closest(p, s)
    if j is not None and s.rmse[j] >= NOTABLE * p.tol[j]:
        unit = p.layout.out_cols[j].field.unit
        parts.append(f"closest {metrics.column_name(p.layout, j)} RMSE "
                     f"{show(float(s.rmse[j]), unit)} of {show(float(p.tol[j]), unit)}")
    rare = _rarest(p, train_data(p, pick.mode))
    if rare:
        parts.append(rare)
    if s.unseen:
        parts.append(f"{' and '.join(sorted(s.unseen))} never held out")
    if s.gaps.steps:
        parts.append(f"{s.gaps.steps} held-out step{'s' * (s.gaps.steps != 1)} not determined "
                     f"by their folds' training data, e.g. {s.gaps.first}")
    return "; ".join(parts)


def _held_out(pick: ModeResult, s: metrics.Scores) -> str:
    if pick.mode == "past":
        return (f"past data ({pick.past_demos} demonstrations) checked on "
                f"{pick.new_demos} new")
    folds = f" in {s.folds} folds" if s.folds > 1 else ""
    return f"validated on {pick.new_demos} held-out demonstrations{folds}"


def _closest(p: Problem, s: metrics.Scores) -> int | None:
    best, which = -1.0, None
    for j, col in enumerate(p.layout.out_cols):
        if col.is_enum or not s.count[j] or p.tol[j] <= 0:
            continue
        r = float(s.rmse[j] / p.tol[j])
        if r > best:
            best, which = r, j
    return which


def _timed(spec) -> TimedSpec | None:
    if isinstance(spec, TimedSpec):
        return spec
    if isinstance(spec, ChoiceSpec):
        return next((o for o in spec.options if isinstance(o, TimedSpec)), None)
    return None


def _rarest(p: Problem, data) -> str:
    """The enum input value or timed counter value seen in the fewest demonstrations."""
    if not data.n or data.n_groups < 2:
        return ""
    seen: list[tuple[int, str]] = []
    for j, name in enumerate(p.layout.columns):
        if "=" in name:
            g = len(np.unique(data.group[data.X[:, j] != 0]))
            if g:
                seen.append((g, name))
    t = _timed(p.spec)
    if t is not None:
        cnt = np.floor(data.X[:, p.layout.cnt_col]).astype(int)
        if t.cap is not None:
            cnt = np.minimum(cnt, t.cap)
        for c in np.unique(cnt):
            label = f"counter {c}" + ("+" if t.cap is not None and c == t.cap else "")
            seen.append((len(np.unique(data.group[cnt == c])), label))
    if not seen:
        return ""
    g, name = min(seen)
    if g == data.n_groups:  # every demonstration shows every value: nothing is rare
        return ""
    return f"rarest input {name} in {g} of {data.n_groups} demonstrations"
