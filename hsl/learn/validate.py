"""Cross-validation of skill models in the three data modes, run through joblib.

* ``past``: one model from all past-task data, validated on every new demonstration.
* ``new``: k-fold over the new demonstrations (folds by demonstration; by step for the
  authors' learner).
* ``joint``: k-fold over the new demonstrations with all past data always in training.

Per skill, ``auto`` takes the first of past, new, joint that validates (HIL-MT §IV-B).
Fold fits are independent jobs, so ``jobs`` > 1 (or any joblib backend set with
``joblib.parallel_config``) spreads them without changing any result.
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass, field, replace
from typing import Callable, Mapping, Sequence

import numpy as np

from . import learners
from . import metrics, rules as rules_mod, support
from .data import Problem
from .features import SkillData
from .metrics import Scores
from .parallel import run_jobs, single_threaded, workers
from .skillmodel import fit_score, make_model

MODES = ("auto", "past", "new", "joint")
ORDER = ("past", "new", "joint")


@dataclass(frozen=True)
class ModeResult:
    """The validation of one skill in one data mode: ``validated``/``reason`` under the
    first rule asked for, ``verdicts`` under each (rule -> (validated, why not))."""

    mode: str
    validated: bool
    reason: str  # why not (empty when validated)
    scores: Scores | None = None
    new_demos: int = 0
    past_demos: int = 0
    never: bool = False  # the data can never validate (inputs do not determine outputs)
    verdicts: Mapping[str, tuple[bool, str]] = field(default_factory=dict)

    def ok(self, rule: str) -> bool:
        return self.verdicts[rule][0] if rule in self.verdicts else self.validated

    def why(self, rule: str) -> str:
        return self.verdicts[rule][1] if rule in self.verdicts else self.reason


def rules_for(learner: str, rules: Sequence[str] | None) -> tuple[str, ...]:
    """The rules to judge by: those given (the first decides), else the learner's own."""
    out = tuple(rules) if rules else (learners.get(learner).rule,)
    for r in out:
        rules_mod.get(r)
    return out


def modes_for(mode: str) -> tuple[str, ...]:
    if mode not in MODES:
        raise ValueError(f"unknown mode {mode!r} (one of {', '.join(MODES)})")
    return ORDER if mode == "auto" else (mode,)


def fold_by(learner: str) -> str:
    return learners.get(learner).fold_by


def train_data(p: Problem, mode: str) -> SkillData:
    if mode == "past":
        return p.past
    if mode == "new":
        return p.new
    return SkillData.concat([p.past, p.new], p.layout)


def _plural(n: int, what: str = "demonstration") -> str:
    return f"{n} {what}{'' if n == 1 else 's'}"


def plan(p: Problem, mode: str, folds: int, learner: str, seed: int):
    """(train, test) pairs for ``mode``, or a ModeResult saying why there are none."""
    n_new, n_past = p.new.n_groups, p.past.n_groups
    fail = lambda why, never=False: ModeResult(mode, False, why, None, n_new, n_past, never)  # noqa
    if mode in ("past", "joint") and not p.past.n:
        return fail("no past demonstrations call this skill")
    if not p.new.n:
        return fail("no new demonstrations call this skill" if mode != "past" else
                    "no new demonstrations to validate the past data against")
    if mode == "past":
        why = metrics.conflict(p.layout, SkillData.concat([p.past, p.new], p.layout), p.tol,
                               p.name)
        if why:
            return fail(f"past and new data disagree: {why}", True)
        return [(p.past, p.new)]
    why = metrics.conflict(p.layout, train_data(p, mode), p.tol, p.name)
    if why:
        return fail(why if mode == "new" else f"past and new data disagree: {why}",
                    mode == "new")
    split = metrics.splits(p.new, folds, fold_by(learner), seed)
    if not split:
        return fail(f"{_plural(n_new)}: cross-validation needs at least 2")
    extra = [p.past] if mode == "joint" else []
    return [(SkillData.concat(extra + [p.new.take(tr)], p.layout), p.new.take(te))
            for tr, te in split]


def _fold(spec, layout, learner, tol, folds, seed, train: SkillData, test: SkillData,
          names=None, keep: bool = False):
    """Held-out scores of one fold (with ``keep``: and the fitted model); with ``names``
    (demonstration names by group), the held-out steps its training data cannot determine
    are for :func:`_gaps` to find, given the model."""
    with single_threaded():
        model = make_model(spec, layout, learner, tol, folds, seed)
        s = fit_score(model, train, test)
    s = replace(s, fold_demos=test.n_groups,
                unseen=support.unseen(layout, test) if names else None)
    return (s, model) if keep else s


def _gaps(models: list, layout, plan: list, names) -> metrics.Gaps:
    """The held-out steps undetermined over a skill's folds (``plan``: their (train, test)
    pairs, ``models`` their fitted models), pooled in fold order (the first one is named)."""
    with single_threaded():
        found = [support.gaps(m, layout, train, test, names.__getitem__)
                 for m, (train, test) in zip(models, plan)]
    out = found[0]
    for g in found[1:]:
        out = out + g
    return out


def _fit(spec, layout, learner, tol, folds, seed, data: SkillData, jobs: int = 1):
    with single_threaded():
        return make_model(spec, layout, learner, tol, folds, seed, jobs).fit(data)


def _run(work: list, jobs: int, tick=None) -> list:
    """:func:`run_jobs`; jobs that run here, in this process, share one BLAS limit."""
    with single_threaded() if workers(jobs) == 1 or len(work) <= 1 else \
            contextlib.nullcontext():
        return run_jobs(work, jobs, tick)


def result(p: Problem, mode: str, s: Scores, own: Scores | None = None,
           rules: Sequence[str] = ("pooled",)) -> ModeResult:
    """``s``: held-out scores; ``own``: scores of a fit on all the data, on that data itself,
    which tell the teacher's noise (more data will not help) from too few demonstrations.
    Judged under each of ``rules``; the first gives ``validated`` and ``reason``."""
    n_new, n_past = p.new.n_groups, p.past.n_groups
    verdicts = {r: _verdict(p, mode, s, own, rules_mod.get(r)) for r in rules}
    ok, why = verdicts[rules[0]]
    return ModeResult(mode, ok, why, s, n_new, n_past, False, verdicts)


def _verdict(p: Problem, mode: str, s: Scores, own: Scores | None, rule) -> tuple[bool, str]:
    n_new, n_past = p.new.n_groups, p.past.n_groups
    if rule.validated(s, p.tol):
        return True, ""
    if metrics.validated(s, p.tol):  # only the determination is missing
        what = f"past data ({_plural(n_past)})" if mode == "past" else _plural(n_new)
        if not s.gaps.steps:
            return False, (f"{what}: {' and '.join(sorted(s.unseen or ()))} never held out: "
                           "needs demonstrations that show it")
        return False, (f"{what}: {_plural(s.gaps.steps, 'held-out step')} the training "
                       f"demonstrations of their folds cannot determine, e.g. "
                       f"{s.gaps.first}: needs demonstrations that show it")
    why = metrics.describe_failure(p.layout, s, p.tol)
    noise = metrics.noise_floor(p.layout, own, p.tol) if own is not None else None
    if mode == "past":
        why = f"past data ({_plural(n_past)}) do not fit the new ones: {why}"
    elif noise:
        why = f"{_plural(n_new)}, {why}; {noise}"
    else:
        why = f"{_plural(n_new)}, {why}: needs more demonstrations"
        lone = metrics.lone_values(p.layout, p.new, p.name)
        if lone:
            why += f" ({lone}: held out, no other demonstration teaches it)"
    return False, why


def evaluate(probs: dict[str, Problem], modes: Sequence[str] = ORDER, *, learner: str = "hsl",
             folds: int = 20, seed: int = 0, jobs: int = 1,
             progress: Callable[[str], None] | None = None,
             rules: Sequence[str] | None = None,
             gaps: bool = False) -> dict[str, list[ModeResult]]:
    """Validate every problem in ``modes`` in turn, stopping per skill at the first mode that
    passes under every one of ``rules`` (default: the learner's own rule).  The held-out
    steps their folds cannot determine are found when a rule asks, or with ``gaps``."""
    rules = rules_for(learner, rules)
    determined = gaps or any(rules_mod.get(r).determined for r in rules)
    tried: dict[str, list[ModeResult]] = {s: [] for s in probs}
    pending = list(probs)
    for m in modes:
        work, owners, plans = _mode_work(probs, pending, m, tried, learner, folds, seed,
                                         determined)
        if work and progress:
            progress(f"{m} data: {len(work)} fits for {len(set(owners))} skills")
        tick = _ticker(progress, m) if progress else None
        pooled = _pooled(owners, _run(work, jobs, tick), probs, plans, determined, jobs)
        own = _own_scores(probs, [s for s, sc in pooled.items()
                                  if m != "past" and not metrics.validated(sc, probs[s].tol)],
                          m, learner, folds, seed, jobs)
        for s, sc in pooled.items():
            tried[s].append(result(probs[s], m, sc, own.get(s), rules))
        pending = [s for s in pending if not all(any(r.ok(rule) for r in tried[s])
                                                 for rule in rules)]
    return tried


def _mode_work(probs: dict[str, Problem], pending: list[str], m: str,
               tried: dict[str, list[ModeResult]], learner: str, folds: int, seed: int,
               determined: bool) -> tuple[list, list[str], dict]:
    """The fold fits of data mode ``m`` for the skills still pending, whose each is, and each
    skill's folds; a skill the mode cannot be tried for gets its result in ``tried`` at once."""
    work, owners, plans = [], [], {}
    for s in pending:
        p = probs[s]
        pl = plan(p, m, folds, learner, seed)
        if isinstance(pl, ModeResult):
            tried[s].append(pl)
            continue
        plans[s] = pl
        for train, test in pl:
            work.append((_fold, (p.spec, p.layout, learner, p.tol, folds, seed, train,
                                 test, p.names if determined else None, determined)))
            owners.append(s)
    return work, owners, plans


def _pooled(owners: list[str], done: list, probs: dict[str, Problem], plans: dict,
            determined: bool, jobs: int) -> dict[str, Scores]:
    """Per skill, its folds' scores pooled; with ``determined``, ``done`` holds (scores,
    model) pairs and the held-out steps undetermined are then found for the skills whose
    pooled scores pass, only: the rules, reasons and evidence read them of no other (a
    failing skill's scores keep none), and finding them costs more than the fits."""
    pooled: dict[str, Scores] = {}
    models: dict[str, list] = {}
    for s, out in zip(owners, done):
        sc, model = out if determined else (out, None)
        pooled[s] = pooled[s] + sc if s in pooled else sc
        models.setdefault(s, []).append(model)
    if not determined:
        return pooled
    ok = [s for s, sc in pooled.items() if metrics.validated(sc, probs[s].tol)]
    work = [(_gaps, (models[s], probs[s].layout, plans[s], probs[s].names)) for s in ok]
    found = dict(zip(ok, _run(work, jobs)))
    return {s: replace(sc, gaps=found[s]) if s in found else sc for s, sc in pooled.items()}


def _own_scores(probs: dict[str, Problem], names: list[str], mode: str, learner: str,
                folds: int, seed: int, jobs: int) -> dict[str, Scores]:
    """Per skill, a fit on all its data of ``mode`` scored on that same data."""
    work = []
    for s in names:
        p, data = probs[s], train_data(probs[s], mode)
        work.append((_fold, (p.spec, p.layout, learner, p.tol, folds, seed, data, data)))
    return dict(zip(names, _run(work, jobs)))


def _ticker(progress, mode):
    last = [-1]

    def tick(done, total):
        step = max(1, total // 10)
        if done == total or done // step != last[0]:
            last[0] = done // step
            progress(f"{mode} data: {done}/{total} fits")
    return tick


def choose(p: Problem, tried: list[ModeResult], rule: str | None = None) -> ModeResult | None:
    """The mode to keep: the first that validated (under ``rule``; default: the first rule
    judged), else the least bad one scored."""
    for r in tried:
        if (r.ok(rule) if rule else r.validated):
            return r
    scored = [(metrics.badness(r.scores, p.tol), i) for i, r in enumerate(tried)
              if r.scores is not None]
    return tried[min(scored)[1]] if scored else None  # the first of the least bad


def final_fits(probs: dict[str, Problem], chosen: Mapping[str, str | None], *, learner: str,
               folds: int, seed: int, jobs: int) -> dict:
    """Fit each skill on all the data of its chosen mode (none: not fitted)."""
    data = {s: d for s in probs if (m := chosen.get(s)) and (d := train_data(probs[s], m)).n}
    # One skill to fit (a flat policy): its choice model's internal folds take the jobs.
    inner = jobs if len(data) == 1 else 1
    work = [(_fit, (probs[s].spec, probs[s].layout, learner, probs[s].tol, folds, seed, d,
                    inner)) for s, d in data.items()]
    return dict(zip(data, _run(work, jobs)))


def past_scores_by_demo(p: Problem, model, determined: bool = False) -> dict[int, Scores]:
    """Held-out scores of a past-data model on each new demonstration separately (with the
    steps the past data cannot determine when ``determined``)."""
    out = {}
    gaps = support.gaps_by_group(model, p.layout, p.past, p.new, p.name) if determined else {}
    for g in np.unique(p.new.group):
        d = p.new.take(p.new.group == g)
        s = metrics.score(p.layout, d, model.predict_ops(d.X), model.predict_outputs(d.X, d.op))
        out[int(g)] = replace(s, gaps=gaps.get(int(g), metrics.Gaps()), fold_demos=1,
                              unseen=support.unseen(p.layout, d) if determined else None)
    return out
