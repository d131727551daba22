"""`learn()`: validate and fit every skill, choosing its data mode, and build the policy."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Callable, Mapping, Sequence

from ..check.program import Program
from ..demos.format import Demo
from ..errors import UsageError
from . import metrics
from .data import Problem, problems
from .evidence import evidence
from .policy import Entry, Policy
from . import learners
from .validate import MODES, ModeResult, choose, evaluate, final_fits, modes_for, rules_for


@dataclass(frozen=True)
class Column:
    """A real output's held-out RMSE against its tolerance (SI units)."""

    name: str  # "MoveBaseRel.dx" or "return.x"
    rmse: float
    tolerance: float
    unit: str = ""


@dataclass(frozen=True)
class SkillReport:
    """How one skill was learned."""

    skill: str
    hole: bool
    spec: str  # the model clause, e.g. "table | quadratic"
    family: str  # the family finally fitted, e.g. "table"
    mode: str | None  # past | new | joint, None when nothing could be fitted
    new_demos: int  # demonstrations of the new task that call this skill
    past_demos: int  # past demonstrations used (0 unless mode is past or joint)
    steps: int  # training steps of the final model
    op_accuracy: float  # held-out, in the chosen mode (nan: not validated at all)
    columns: tuple[Column, ...]
    enum_errors: int
    validated: bool
    reason: str  # why not validated ("" when it is)
    tried: tuple[ModeResult, ...] = ()
    notes: tuple[str, ...] = ()
    rule: str = ""  # the validation rule judged by (hsl.learn.rules)
    evidence: str = ""  # the weakest evidence behind a yes (hsl.learn.evidence)

    def to_json(self) -> dict:
        """Strict JSON: a value that is not a finite number (not scored) becomes null."""
        return {"skill": self.skill, "hole": self.hole, "spec": self.spec,
                "family": self.family, "mode": self.mode, "new_demos": self.new_demos,
                "past_demos": self.past_demos, "steps": self.steps,
                "op_accuracy": _finite(self.op_accuracy),
                "columns": [{"name": c.name, "rmse": _finite(c.rmse),
                             "tolerance": _finite(c.tolerance), "unit": c.unit}
                            for c in self.columns],
                "enum_errors": self.enum_errors, "validated": self.validated,
                "reason": self.reason,
                "tried": [{"mode": r.mode, "validated": r.validated, "reason": r.reason}
                          for r in self.tried],
                "notes": list(self.notes), "rule": self.rule, "evidence": self.evidence}


def _finite(x: float) -> float | None:
    return x if math.isfinite(x) else None


@dataclass(frozen=True)
class LearnResult:
    policy: Policy
    reports: Mapping[str, SkillReport] = field(default_factory=dict)

    @property
    def failed_holes(self) -> list[str]:
        return [s for s, r in self.reports.items() if r.hole and not r.validated]

    @property
    def ok(self) -> bool:
        """Every hole validated (coded skills may still fail: they have their code)."""
        return not self.failed_holes


def check_options(mode: str, learner: str, folds: int, jobs: int) -> None:
    if mode not in MODES:
        raise UsageError(f"unknown mode '{mode}' (one of {', '.join(MODES)})")
    learners.get(learner)
    if folds < 2:
        raise UsageError(f"folds must be at least 2, got {folds}")
    if jobs == 0 or jobs < -1:
        raise UsageError(f"jobs must be a positive number or -1 (all cores), got {jobs}")


def learn(program: Program, new_demos: Sequence[Demo], past_demos: Sequence[Demo] = (),
          mode: str = "auto", learner: str = "hsl", jobs: int = 1, folds: int = 20,
          seed: int = 0, skills: Sequence[str] | None = None,
          progress: Callable[[str], None] | None = None, rule: str | None = None) -> LearnResult:
    """Learn every skill of ``program`` (or ``skills``) from demonstrations.

    ``mode``: ``auto`` (per skill, the first of past, new, joint that validates), or one of
    them for every skill.  ``learner``: ``hsl``, or ``hilmt`` for the authors' method.
    ``rule``: the validation rule (hsl.learn.rules; default: the learner's own).
    """
    check_options(mode, learner, folds, jobs)
    rules = rules_for(learner, [rule] if rule else None)
    probs = problems(program, new_demos, past_demos, learner, skills)
    tried = evaluate(probs, modes_for(mode), learner=learner, folds=folds, seed=seed, jobs=jobs,
                     progress=progress, rules=rules, gaps=True)  # for the evidence
    picks = {s: choose(probs[s], tried[s]) for s in probs}
    chosen = {s: (r.mode if r else _fallback(probs[s], mode)) for s, r in picks.items()}
    if progress:
        progress(f"fitting {sum(1 for m in chosen.values() if m)} final models")
    models = final_fits(probs, chosen, learner=learner, folds=folds, seed=seed, jobs=jobs)
    reports, entries = {}, {}
    for s, p in probs.items():
        rep = replace(report(p, tried[s], picks[s], chosen[s], models.get(s)), rule=rules[0])
        reports[s] = rep
        if s in models:
            entries[s] = Entry(p.layout.sig, p.layout, models[s], rep.validated, rep.mode,
                               rep.to_json())
    return LearnResult(Policy(program.name, learner, entries), reports)


def fit(program: Program, new_demos: Sequence[Demo], past_demos: Sequence[Demo] = (),
        modes: Mapping[str, str | None] | str = "new", learner: str = "hsl", folds: int = 20,
        seed: int = 0, jobs: int = 1) -> Policy:
    """A policy fitted without validating: each skill on the data of its given mode, with
    ``jobs`` side by side (the same policy whatever ``jobs``).

    For when the modes are already known, e.g. from the curve that found them; ``learn``
    is the way to find out whether the models are any good.
    """
    check_options("auto", learner, folds, jobs)
    probs = problems(program, new_demos, past_demos, learner, None)
    chosen = {}
    for s, p in probs.items():
        m = modes if isinstance(modes, str) else modes.get(s)
        if m not in ("past", "new", "joint") or (m == "new" and not p.new.n) \
                or (m == "past" and not p.past.n):
            m = _fallback(p, "auto")
        chosen[s] = m
    models = final_fits(probs, chosen, learner=learner, folds=folds, seed=seed, jobs=jobs)
    entries = {s: Entry(p.layout.sig, p.layout, models[s], False, chosen[s], {})
               for s, p in probs.items() if s in models}
    return Policy(program.name, learner, entries)


def _fallback(p: Problem, mode: str) -> str | None:
    """Data to fit an unvalidated model on when no mode could even be scored."""
    if mode in ("new", "auto") and p.new.n:
        return "new"
    if mode in ("past", "auto") and p.past.n:
        return "past"
    if mode == "joint" and (p.new.n or p.past.n):
        return "joint"
    return None


def report(p: Problem, tried: list[ModeResult], pick: ModeResult | None, mode: str | None,
           model) -> SkillReport:
    s = pick.scores if pick else None
    cols = []
    if s is not None:
        for j, col in enumerate(p.layout.out_cols):
            if not col.is_enum and s.count[j]:
                cols.append(Column(metrics.column_name(p.layout, j), float(s.rmse[j]),
                                   float(p.tol[j]), col.field.unit))
    validated = bool(pick and pick.validated)
    reason = "" if validated else _reason(p, tried)
    past_used = p.past.n_groups if mode in ("past", "joint") else 0
    steps = (p.past.n if mode in ("past", "joint") else 0) + \
        (p.new.n if mode in ("new", "joint") else 0)
    return SkillReport(
        p.skill, p.hole, p.spec.text, getattr(model, "family", p.spec.text) if model else
        p.spec.text, mode, p.new.n_groups, past_used, steps,
        s.op_accuracy if s is not None else float("nan"), tuple(cols),
        int(s.wrong.sum()) if s is not None else 0, validated, reason, tuple(tried), p.notes,
        evidence=evidence(p, pick) if validated else "")


def _reason(p: Problem, tried: list[ModeResult]) -> str:
    if not p.new.n and not p.past.n:
        return "no demonstrations call this skill"
    never = [r for r in tried if r.never and r.mode == "new"]
    if never:
        return never[0].reason
    for m in ("new", "joint", "past"):
        for r in tried:
            if r.mode == m and (r.scores is not None or m == "new"):
                return r.reason
    return tried[0].reason if tried else "not validated"
