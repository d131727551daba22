"""The paper's protocol: add new demonstrations one at a time, in seeded random orders, until
every skill validates; report how many that took (per order and per skill).

Work is saved where the answer cannot change: a skill's result depends only on which of the
demonstrations so far call it (cached on that set); the past-data model is fitted once and
scored per demonstration; and once a skill has validated it is only re-checked when every
skill still pending validates, since only then can the count stop.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Mapping, Sequence

import numpy as np

from ..check.program import Program
from ..demos.format import Demo
from . import metrics
from .data import Problem, problems
from .features import SkillData
from .learner import check_options
from .parallel import iter_jobs, workers as n_workers
from .skillmodel import make_model
from .validate import ModeResult, evaluate, modes_for, past_scores_by_demo, result


@dataclass(frozen=True)
class OrderResult:
    """One random order: the demonstrations in it and the count at which all validated."""

    order: tuple[str, ...]
    count: int | None  # None: not every skill validated even with all demonstrations
    first: Mapping[str, tuple[int | None, str | None]]  # skill -> (first count, its mode)
    blockers: tuple[str, ...] = ()  # skills not validated with all demonstrations


@dataclass(frozen=True)
class CurveResult:
    orders: tuple[OrderResult, ...]
    n_demos: int
    mode: str
    learner: str
    skills: tuple[str, ...]  # the skills that must validate
    skipped: tuple[str, ...] = ()  # skills no new demonstration calls

    @property
    def counts(self) -> list[int]:
        return [o.count for o in self.orders if o.count is not None]

    @property
    def mean(self) -> float:
        c = self.counts
        return float(np.mean(c)) if c else math.nan

    @property
    def std(self) -> float:
        c = self.counts
        return float(np.std(c)) if c else math.nan

    @property
    def failed(self) -> int:
        return sum(1 for o in self.orders if o.count is None)

    def skill_mean(self, skill: str) -> float:
        c = [o.first[skill][0] for o in self.orders if o.first[skill][0] is not None]
        return float(np.mean(c)) if c else math.nan

    def skill_modes(self, skill: str) -> dict[str, int]:
        out: dict[str, int] = {}
        for o in self.orders:
            m = o.first[skill][1]
            if m:
                out[m] = out.get(m, 0) + 1
        return out


class _Oracle:
    """Validation of a skill on a subset of new demonstrations, cached and incremental."""

    def __init__(self, probs: dict[str, Problem], mode: str, learner: str, folds: int,
                 seed: int, jobs: int):
        self.probs, self.modes = probs, modes_for(mode)
        self.learner, self.folds, self.seed, self.jobs = learner, folds, seed, jobs
        self.cache: dict[tuple, ModeResult] = {}
        self.past_scores: dict[str, dict] = {}
        self.groups = {s: set(np.unique(p.new.group).tolist()) for s, p in probs.items()}

    def _past(self, s: str, groups: frozenset) -> ModeResult:
        p = self.probs[s].subset(groups)
        if s not in self.past_scores:
            full = self.probs[s]
            model = make_model(full.spec, full.layout, self.learner, full.tol, self.folds,
                               self.seed).fit(full.past)
            self.past_scores[s] = past_scores_by_demo(full, model)
        sc = metrics.zero(p.layout)
        for g in groups:
            sc = sc + self.past_scores[s][g]
        why = metrics.conflict(p.layout, SkillData.concat([p.past, p.new], p.layout), p.tol,
                               p.name)
        if why:
            return ModeResult("past", False, f"past and new data disagree: {why}", sc,
                              len(groups), p.past.n_groups, True)
        return result(p, "past", sc)

    def check(self, skills: Sequence[str], prefix: set[int]) -> dict[str, ModeResult]:
        out, todo = {}, {}
        for s in skills:
            key = (s, frozenset(self.groups[s] & prefix))
            if key in self.cache:
                out[s] = self.cache[key]
                continue
            if not key[1]:
                out[s] = self.cache[key] = ModeResult("new", False, "not called yet")
                continue
            if "past" in self.modes and self.probs[s].past.n:
                r = self._past(s, key[1])
                if r.validated or self.modes == ("past",):
                    out[s] = self.cache[key] = r
                    continue
            todo[s] = key
        rest = [m for m in self.modes if m != "past"]
        if todo and rest:
            sub = {s: self.probs[s].subset(k[1]) for s, k in todo.items()}
            tried = evaluate(sub, rest, learner=self.learner, folds=self.folds, seed=self.seed,
                             jobs=self.jobs)
            for s, key in todo.items():
                ok = [r for r in tried[s] if r.validated]
                out[s] = self.cache[key] = ok[0] if ok else (tried[s][-1] if tried[s] else
                                                              ModeResult("new", False, ""))
        return out


def curve(program: Program, new_demos: Sequence[Demo], past_demos: Sequence[Demo] = (),
          mode: str = "auto", orders: int = 10, seed: int = 0, learner: str = "hsl",
          jobs: int = 1, folds: int = 20, skills: Sequence[str] | None = None,
          progress: Callable[[str], None] | None = None) -> CurveResult:
    """Demonstrations needed until every skill validates, over ``orders`` seeded orders."""
    check_options(mode, learner, folds, jobs)
    probs = problems(program, new_demos, past_demos, learner, skills)
    need = tuple(s for s, p in probs.items() if p.new.n)
    skipped = tuple(s for s in probs if s not in need)
    rng = np.random.default_rng(seed)
    n = len(new_demos)
    perms = [[int(i) for i in rng.permutation(n)] for _ in range(orders)]
    names = [d.name for d in new_demos]
    sub = {s: probs[s] for s in need}
    workers = min(orders, n_workers(jobs))
    results: list[OrderResult] = []
    if workers <= 1:
        oracle = _Oracle(sub, mode, learner, folds, seed, jobs)
        for perm in perms:
            results.append(_one_order(oracle, need, perm, names))
            _report(progress, len(results), orders, results[-1], n)
    else:
        # Orders are independent: one worker per chunk of orders (each with its own cache)
        # keeps both cores busy, where fold-level jobs leave one idle between small fits.
        chunks = [perms[i::workers] for i in range(workers)]
        gen = iter_jobs([(_run_orders, (sub, need, mode, learner, folds, seed, chunk, names))
                         for chunk in chunks], workers)
        by_perm: dict[int, OrderResult] = {}
        for w, chunk_results in enumerate(gen):
            for j, r in enumerate(chunk_results):
                by_perm[w + j * workers] = r
                _report(progress, len(by_perm), orders, r, n)
        results = [by_perm[i] for i in range(orders)]
    return CurveResult(tuple(results), n, mode, learner, need, skipped)


def _run_orders(probs, need, mode, learner, folds, seed, perms, names) -> list[OrderResult]:
    oracle = _Oracle(probs, mode, learner, folds, seed, 1)
    return [_one_order(oracle, need, perm, names) for perm in perms]


def _report(progress, done: int, orders: int, r: OrderResult, n: int) -> None:
    if progress:
        progress(f"order {done}/{orders}: "
                 + (f"{r.count} demonstrations" if r.count else
                    f"not learned with all {n} ({', '.join(r.blockers)})"))


def _one_order(oracle: _Oracle, need: tuple[str, ...], perm: list[int],
               names: list[str]) -> OrderResult:
    first: dict[str, tuple[int | None, str | None]] = {s: (None, None) for s in need}
    failing = set(need)  # skills whose latest check failed (or never checked)
    count, last = None, {}
    for k in range(1, len(perm) + 1):
        prefix = set(perm[:k])
        res = oracle.check(sorted(failing), prefix)
        last.update(res)
        for s, r in res.items():
            if r.validated and first[s][0] is None:
                first[s] = (k, r.mode)
        failing = {s for s, r in res.items() if not r.validated}
        if failing:
            continue
        others = [s for s in need if s not in res]
        res2 = oracle.check(others, prefix)
        last.update(res2)
        failing = {s for s, r in res2.items() if not r.validated}
        if not failing:
            count = k
            break
    blockers = tuple(sorted(s for s in need if not last.get(s, ModeResult("", False, ""))
                            .validated)) if count is None else ()
    return OrderResult(tuple(names[i] for i in perm), count, first, blockers)
