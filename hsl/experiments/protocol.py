"""One study of the papers' protocol: a curve of demonstrations needed, and success rates.

A *study* is one (learner, mode) on one task: demonstrations of the new task are added in
seeded random orders until every skill validates (``hsl.learn.curve``), and the policy learned
from the demonstrations each order needed is run on held-out seeded episodes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from ..check.program import Program
from ..demos.format import Demo
from ..learn import curve, fit, learn
from ..learn.curve import CurveMemo
from ..seeds import EVAL_SEED
from .base import encode
from .episodes import Rate, success_rate



def sem(values: Sequence[float]) -> float:
    """Standard error of the mean (nan for fewer than two values)."""
    v = [x for x in values if x is not None and not math.isnan(x)]
    if len(v) < 2:
        return math.nan
    return float(np.std(v, ddof=1) / math.sqrt(len(v)))


@dataclass
class SkillFirst:
    """When one skill of a study first validated, over the study's orders."""

    mean_first: float | None  # mean demonstrations until then (orders where it did; None: never)
    sem_first: float  # their standard error (nan for fewer than two)
    never: int  # orders where it never validated
    modes: dict[str, int]  # the data mode it validated with -> in how many orders


@dataclass
class Study:
    label: str  # e.g. "hsl / per-skill"
    learner: str
    mode: str
    rule: str = "pooled"  # the validation rule behind ``counts`` (hsl.learn.rules)
    counts: list[int | None] = field(default_factory=list)
    per_skill: dict[str, SkillFirst] = field(default_factory=dict)
    skills_vs_demos: list[list[float]] = field(default_factory=list)  # [n, mean validated]
    success: Rate | None = None  # policies at each order's count, pooled over episodes
    blockers: dict[str, int] = field(default_factory=dict)
    # The same study judged under other rules in the same run (same orders, same fits).
    also: list["Study"] = field(default_factory=list)

    @property
    def done(self) -> list[int]:
        return [c for c in self.counts if c is not None]

    def to_json(self) -> dict:
        done = self.done
        out = {"label": self.label, "learner": self.learner, "mode": self.mode,
               "rule": self.rule, "counts": self.counts,
               "mean": float(np.mean(done)) if done else None,
               "sem": sem(done) if len(done) > 1 else None,
               "failed_orders": sum(c is None for c in self.counts),
               "per_skill": encode(self.per_skill), "skills_vs_demos": self.skills_vs_demos,
               "success": self.success.to_json() if self.success else None,
               "blockers": self.blockers, "also": [a.to_json() for a in self.also]}
        return out


def run_study(label: str, program: Program, program_ref, task: str, new: Sequence[Demo],
              past: Sequence[Demo] = (), *, learner: str = "hsl", mode: str = "auto",
              orders: int = 10, seed: int = 0, eval_episodes: int = 10, jobs: int = 1,
              learned_all: bool = True, log: Callable[[str], None] = lambda s: None,
              rules: Sequence[str] | None = None, memo: CurveMemo | None = None) -> Study:
    """Curve + success of the policy each order ends with (held-out seeds, all skills learned),
    under each of ``rules`` (default: the learner's own rule; the first is the study, the
    others its ``also``).  Policies are fitted and run once per distinct (count, modes).
    ``memo``: shared by the studies of one set of demonstrations (hsl.learn.curve)."""
    c = curve(program, new, past, mode=mode, orders=orders, seed=seed, learner=learner,
              jobs=jobs, rules=rules, memo=memo)
    rates: dict[tuple, Rate] = {}
    studies = [_judged(label, c.under(r), program, program_ref, task, new, past, learner, mode,
                       seed, eval_episodes, jobs, learned_all, log, rates)
               for r in c.by_rule]
    studies[0].also = studies[1:]
    return studies[0]


def _tally(st: Study, c, n: int) -> None:
    """What curve ``c`` says per skill, what blocked its orders, and how many skills had
    validated after each count of demonstrations (of ``n``)."""
    for s in c.skills:
        firsts = [o.first[s][0] for o in c.orders]
        st.per_skill[s] = SkillFirst(_mean(firsts), sem(firsts), sum(f is None for f in firsts),
                                     c.skill_modes(s))
    for o in c.orders:
        for b in o.blockers:
            st.blockers[b] = st.blockers.get(b, 0) + 1
    for k in range(1, n + 1):
        validated = [sum(1 for s in c.skills if o.first[s][0] is not None and o.first[s][0] <= k)
                     for o in c.orders]
        # [k, mean over orders, standard deviation over orders]: the plots draw the band
        st.skills_vs_demos.append([k, float(np.mean(validated)), float(np.std(validated))])


def _judged(label, c, program, program_ref, task, new, past, learner, mode, seed,
            eval_episodes, jobs, learned_all, log, rates: dict) -> Study:
    """One rule's study of curve ``c``; ``rates`` caches success by (order, count, modes)."""
    st = Study(label, learner, mode, c.rule)
    st.counts = [o.count for o in c.orders]
    n = len(new)
    _tally(st, c, n)
    log(f"{label} [{c.rule}]: {_fmt_counts(st)}")
    if eval_episodes > 0:
        st.success = _success(c, program, program_ref, task, new, past, learner, mode, seed,
                              eval_episodes, jobs, learned_all, rates)
        log(f"{label} [{c.rule}]: success {st.success.successes}/{st.success.episodes} "
            "held-out episodes")
    return st


def _success(c, program, program_ref, task, new, past, learner, mode, seed, eval_episodes,
             jobs, learned_all, rates: dict) -> Rate:
    """The policies each order of ``c`` ends with, on held-out episodes, pooled."""
    by_name = {d.name: d for d in new}
    fallback = mode if mode != "auto" else "new"
    ok = eps = errors = 0
    for i, o in enumerate(c.orders):
        k = o.count if o.count is not None else len(new)
        modes = {s: (o.first[s][1] or fallback) for s in c.skills}
        key = (i, k, tuple(sorted(modes.items())))
        if key not in rates:
            subset = [by_name[name] for name in o.order[:k]]
            policy = fit(program, subset, past, modes, learner=learner, seed=seed, jobs=jobs)
            seeds = range(EVAL_SEED + i * eval_episodes, EVAL_SEED + (i + 1) * eval_episodes)
            rates[key] = success_rate(program_ref, task, seeds, policy=policy,
                                      learned_all=learned_all, jobs=jobs)
        r = rates[key]
        ok, eps, errors = ok + r.successes, eps + r.episodes, errors + r.errors
    return Rate(ok, eps, errors)


def _mean(values) -> float | None:
    v = [x for x in values if x is not None]
    return float(np.mean(v)) if v else None


def _fmt_counts(st: Study) -> str:
    done = st.done
    if not done:
        return f"never validated in {len(st.counts)} orders"
    tail = f", {len(st.counts) - len(done)} orders never validated" if len(done) < len(st.counts) \
        else ""
    return f"{np.mean(done):.1f} ± {sem(done):.1f} demonstrations{tail}"


def success_vs_demos(program: Program, program_ref, task: str, new: Sequence[Demo],
                     past: Sequence[Demo] = (), *, grid: Sequence[int], learner: str = "hsl",
                     mode: str = "auto", episodes: int = 10, seed: int = 0, jobs: int = 1,
                     learned_all: bool = True,
                     max_steps: int | None = None) -> list[list[float]]:
    """Success rate of policies learned from the first n demonstrations (seeded order)."""
    order = np.random.default_rng(seed + 7).permutation(len(new))
    out = []
    for n in grid:
        if n > len(new):
            break
        subset = [new[int(i)] for i in order[:n]]
        if past:  # which data each skill takes is what learn's validation decides
            policy = learn(program, subset, past, mode=mode, learner=learner, jobs=jobs,
                           seed=seed).policy
        else:
            # Without past data every skill ends up trained on the new data whether or not
            # it validates, so the policy needs no cross-validation: only the fits.
            policy = fit(program, subset, (), "new", learner=learner, seed=seed, jobs=jobs)
        seeds = range(EVAL_SEED + 500_000 + n * episodes, EVAL_SEED + 500_000 + (n + 1) * episodes)
        r = success_rate(program_ref, task, seeds, policy=policy, learned_all=learned_all,
                         jobs=jobs, max_steps=max_steps)
        out.append([n, r.rate])
    return out
