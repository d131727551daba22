"""The paper's protocol: add new demonstrations one at a time, in seeded random orders, until
every skill validates; report how many that took (per order and per skill).

Work is saved where the answer cannot change: a skill's result depends only on which of the
demonstrations so far call it (cached on that set); the past-data model is fitted once and
scored per demonstration; and once a skill has validated it is only re-checked when every
skill still pending validates, since only then can the count stop.  A skill model fitted to
rows it was fitted to before (the folds of one prefix and of the next share most training
sets) takes that fit again (hsl.learn.reuse).  Curves of other data modes of the same problems
(an experiment's per-skill, new-only and joint studies) take each other's validation results
of a skill on a set of demonstrations in a mode through a :class:`CurveMemo`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Callable, Mapping, Sequence

import numpy as np

from ..check.program import Program
from ..demos.format import Demo
from . import metrics, reuse, rules as rules_mod
from .data import Problem, problems
from .features import SkillData
from .learner import check_options
from .parallel import iter_jobs, workers as n_workers
from .skillmodel import make_model
from .validate import ModeResult, evaluate, modes_for, past_scores_by_demo, result, rules_for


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
    rule: str = "pooled"  # the validation rule of ``orders``
    by_rule: Mapping[str, tuple[OrderResult, ...]] = field(default_factory=dict)  # every rule

    def under(self, rule: str) -> "CurveResult":
        """The same curve with the counts of another rule judged in the same run."""
        return replace(self, orders=self.by_rule[rule], rule=rule)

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
        c = [n for o in self.orders if (n := o.first[skill][0]) is not None]
        return float(np.mean(c)) if c else math.nan

    def skill_modes(self, skill: str) -> dict[str, int]:
        out: dict[str, int] = {}
        for o in self.orders:
            m = o.first[skill][1]
            if m:
                out[m] = out.get(m, 0) + 1
        return out


@dataclass
class CurveMemo:
    """Validation results of curves, by what they depend on: the problems (their rows, layouts,
    families, tolerances), learner, folds, seed and rules; then by (skill, demonstrations,
    mode).  Give one to the curves of several data modes of the same demonstrations: the
    results one found, another takes instead of fitting again (the same results)."""

    results: dict[tuple, dict[tuple, tuple[ModeResult, ...]]] = field(default_factory=dict)

    def of(self, probs: Mapping[str, Problem], learner: str, folds: int, seed: int,
           rules: Sequence[str]) -> dict[tuple, tuple[ModeResult, ...]]:
        key = (learner, folds, seed, tuple(rules)) + tuple(
            (s, p.layout, p.spec, reuse.rows_digest(p.tol, p.new.X, p.new.op, p.new.Y,
                                                     p.new.group, p.past.X, p.past.op,
                                                     p.past.Y, p.past.group))
            for s, p in sorted(probs.items()))
        return self.results.setdefault(key, {})


class _Oracle:
    """Validation of a skill on a subset of new demonstrations, cached and incremental.

    Every check judges under all of ``rules`` at once (the same fits), so curves of several
    rules cost little more than one."""

    def __init__(self, probs: dict[str, Problem], mode: str, learner: str, folds: int,
                 seed: int, jobs: int, rules: Sequence[str],
                 shared: dict[tuple, tuple[ModeResult, ...]] | None = None):
        self.probs, self.modes = probs, modes_for(mode)
        # (skill, demonstrations, mode) -> what evaluate() found: shared with other curves
        self.shared = {} if shared is None else shared
        self.learner, self.folds, self.seed, self.jobs = learner, folds, seed, jobs
        self.rules = tuple(rules)
        self.determined = any(rules_mod.get(r).determined for r in self.rules)
        self.cache: dict[tuple, tuple[ModeResult, ...]] = {}
        self.past_scores: dict[str, dict] = {}
        self.groups = {s: set(np.unique(p.new.group).tolist()) for s, p in probs.items()}
        self.fits = reuse.FitMemo()  # the fits of every check, for those that come back

    def _past(self, s: str, groups: frozenset) -> ModeResult:
        p = self.probs[s].subset(groups)
        if s not in self.past_scores:
            full = self.probs[s]
            model = make_model(full.spec, full.layout, self.learner, full.tol, self.folds,
                               self.seed).fit(full.past)
            self.past_scores[s] = past_scores_by_demo(full, model, self.determined)
        sc = metrics.zero(p.layout)
        for g in groups:
            sc = sc + self.past_scores[s][g]
        why = metrics.conflict(p.layout, SkillData.concat([p.past, p.new], p.layout), p.tol,
                               p.name)
        if why:
            return ModeResult("past", False, f"past and new data disagree: {why}", sc,
                              len(groups), p.past.n_groups, True)
        return result(p, "past", sc, rules=self.rules)

    def _tried(self, s: str, key: frozenset) -> tuple[ModeResult, ...] | None:
        """What is known without fitting (cached, or nothing to fit); None: to evaluate."""
        if (s, key) in self.cache:
            return self.cache[(s, key)]
        if not key:
            return self.cache.setdefault((s, key), (ModeResult("new", False, "not called yet"),))
        return None

    def _evaluate(self, todo: dict[str, frozenset], modes: Sequence[str]) -> dict[str, list]:
        """:func:`evaluate` of the ``todo`` skills on their demonstrations, mode by mode as it
        goes (a skill stops at the first mode that passes under every rule), taking the
        results of a (skill, demonstrations, mode) that ``shared`` holds."""
        tried: dict[str, list[ModeResult]] = {s: [] for s in todo}
        pending = list(todo)
        for m in modes:
            need = [s for s in pending if (s, todo[s], m) not in self.shared]
            if need:
                got = evaluate({s: self.probs[s].subset(todo[s]) for s in need}, [m],
                               learner=self.learner, folds=self.folds, seed=self.seed,
                               jobs=self.jobs, rules=self.rules)
                for s in need:
                    self.shared[(s, todo[s], m)] = tuple(got[s])
            for s in pending:
                tried[s].extend(self.shared[(s, todo[s], m)])
            pending = [s for s in pending if not all(any(r.ok(rule) for r in tried[s])
                                                     for rule in self.rules)]
        return tried

    def _past_first(self, skills: Sequence[str], prefix: set[int]) -> tuple[dict, dict]:
        """The skills whose result on ``prefix`` is not known yet, each with its key, after
        past data alone was tried for them (its results, per skill, in the second dict); a
        skill past data settles is cached and left out."""
        todo: dict[str, frozenset] = {}
        early: dict[str, list[ModeResult]] = {}
        for s in skills:
            key = frozenset(self.groups[s] & prefix)
            if self._tried(s, key) is not None:
                continue
            early[s] = []
            if "past" in self.modes and self.probs[s].past.n:
                r = self._past(s, key)
                early[s] = [r]
                if all(r.ok(x) for x in self.rules) or self.modes == ("past",):
                    self.cache[(s, key)] = (r,)
                    continue
            todo[s] = key
        return todo, early

    def check(self, skills: Sequence[str], prefix: set[int],
              rule: str | None = None) -> dict[str, ModeResult]:
        """Per skill, its result under ``rule`` (default: the first) on the demonstrations of
        ``prefix``: the first mode validated under it, else the last tried."""
        with reuse.reusing(self.fits):
            self._check(skills, prefix)
        rule = rule or self.rules[0]
        out = {}
        for s in skills:
            tried_s = self.cache[(s, frozenset(self.groups[s] & prefix))]
            ok = [r for r in tried_s if r.ok(rule)]
            out[s] = _as(ok[0] if ok else tried_s[-1], rule)
        return out

    def _check(self, skills: Sequence[str], prefix: set[int]) -> None:
        """Fill the cache for ``skills`` on ``prefix``."""
        todo, early = self._past_first(skills, prefix)
        rest = [m for m in self.modes if m != "past"]
        if todo and rest:
            tried = self._evaluate(todo, rest)
            for s, key in todo.items():
                self.cache[(s, key)] = tuple(early[s] + tried[s]) or \
                    (ModeResult("new", False, ""),)
        elif todo:
            for s, key in todo.items():
                self.cache[(s, key)] = tuple(early[s]) or (ModeResult("new", False, ""),)


def _as(r: ModeResult, rule: str) -> ModeResult:
    """``r`` with ``validated``/``reason`` of ``rule``."""
    if rule not in r.verdicts:
        return r
    ok, why = r.verdicts[rule]
    return replace(r, validated=ok, reason=why)


def curve(program: Program, new_demos: Sequence[Demo], past_demos: Sequence[Demo] = (),
          mode: str = "auto", orders: int = 10, seed: int = 0, learner: str = "hsl",
          jobs: int = 1, folds: int = 20, skills: Sequence[str] | None = None,
          progress: Callable[[str], None] | None = None,
          rules: Sequence[str] | None = None, memo: CurveMemo | None = None) -> CurveResult:
    """Demonstrations needed until every skill validates, over ``orders`` seeded orders,
    under each of ``rules`` (default: the learner's rule; the first gives ``orders``).
    ``memo``: shared with curves of other modes of the same demonstrations."""
    check_options(mode, learner, folds, jobs)
    rules = rules_for(learner, rules)
    probs = problems(program, new_demos, past_demos, learner, skills)
    need = tuple(s for s, p in probs.items() if p.new.n)
    skipped = tuple(s for s in probs if s not in need)
    rng = np.random.default_rng(seed)
    n = len(new_demos)
    perms = [[int(i) for i in rng.permutation(n)] for _ in range(orders)]
    names = [d.name for d in new_demos]
    sub = {s: probs[s] for s in need}
    shared = (memo or CurveMemo()).of(sub, learner, folds, seed, rules)
    workers = min(orders, n_workers(jobs))
    results: list[dict[str, OrderResult]] = []
    if workers <= 1:
        oracle = _Oracle(sub, mode, learner, folds, seed, jobs, rules, shared)
        for perm in perms:
            results.append({r: _one_order(oracle, need, perm, names, r) for r in rules})
            _report(progress, len(results), orders, results[-1][rules[0]], n)
    else:
        # Orders are independent: one worker per chunk of orders (each with its own cache)
        # keeps both cores busy, where fold-level jobs leave one idle between small fits.
        chunks = [perms[i::workers] for i in range(workers)]
        gen = iter_jobs([(_run_orders, (sub, need, mode, learner, folds, seed, chunk, names,
                                        rules, shared)) for chunk in chunks], workers)
        by_perm: dict[int, dict[str, OrderResult]] = {}
        for w, (chunk_results, found) in enumerate(gen):
            shared.update(found)
            for j, r in enumerate(chunk_results):
                by_perm[w + j * workers] = r
                _report(progress, len(by_perm), orders, r[rules[0]], n)
        results = [by_perm[i] for i in range(orders)]
    by_rule = {r: tuple(res[r] for res in results) for r in rules}
    return CurveResult(by_rule[rules[0]], n, mode, learner, need, skipped, rules[0], by_rule)


def _run_orders(probs, need, mode, learner, folds, seed, perms, names, rules,
                shared) -> tuple[list[dict[str, OrderResult]], dict]:
    """The orders of one worker, and the validation results it found (for ``shared``)."""
    known = dict(shared)
    oracle = _Oracle(probs, mode, learner, folds, seed, 1, rules, known)
    out = [{r: _one_order(oracle, need, perm, names, r) for r in rules} for perm in perms]
    return out, {k: v for k, v in known.items() if k not in shared}


def _report(progress, done: int, orders: int, r: OrderResult, n: int) -> None:
    if progress:
        progress(f"order {done}/{orders}: "
                 + (f"{r.count} demonstrations" if r.count else
                    f"not learned with all {n} ({', '.join(r.blockers)})"))


def _one_order(oracle: _Oracle, need: tuple[str, ...], perm: list[int],
               names: list[str], rule: str) -> OrderResult:
    first: dict[str, tuple[int | None, str | None]] = {s: (None, None) for s in need}
    failing = set(need)  # skills whose latest check failed (or never checked)
    count, last = None, {}
    for k in range(1, len(perm) + 1):
        prefix = set(perm[:k])
        res = oracle.check(sorted(failing), prefix, rule)
        last.update(res)
        for s, r in res.items():
            if r.validated and first[s][0] is None:
                first[s] = (k, r.mode)
        failing = {s for s, r in res.items() if not r.validated}
        if failing:
            continue
        others = [s for s in need if s not in res]
        res2 = oracle.check(others, prefix, rule)
        last.update(res2)
        failing = {s for s, r in res2.items() if not r.validated}
        if not failing:
            count = k
            break
    blockers = tuple(sorted(s for s in need if not last.get(s, ModeResult("", False, ""))
                            .validated)) if count is None else ()
    return OrderResult(tuple(names[i] for i in perm), count, first, blockers)
