"""The first paper's experiments rerun in simulation (Clear Table, Set Table, the pyramids, and
the same protocol on the Fetch arm): demonstrations until every skill validates, and the
success of the policies learned, against baselines.  Each is one :class:`Imitation` record in
:data:`IMITATION`."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from ..bundled import sketch
from ..check import check_file
from ..learn import learn
from ..learn.curve import CurveMemo
from ..learn.rules import RULES
from . import imitation_report
from .base import Context, Result
from .episodes import record, success_rate
from .flat import flat_program, flatten
from ..seeds import EVAL_SEED, TASK_SEED
from .protocol import run_study, success_vs_demos


@dataclass(frozen=True)
class Size:
    """How much of everything an experiment does (full: the report; quick: a smoke test)."""

    pool: int  # demonstrations recorded per task
    orders: int  # random orders per curve
    eval_episodes: int  # held-out episodes per order's policy
    zero_shot: int  # episodes of the zero-shot Pyramid5 test
    grid: tuple[int, ...]  # demonstration counts for success-vs-demonstrations curves
    flat_grid: tuple[int, ...]


SIZES = {
    "full": Size(pool=30, orders=10, eval_episodes=5, zero_shot=100, grid=(2, 5, 10, 20, 30),
                 flat_grid=(5, 10, 20, 30)),
    "quick": Size(pool=8, orders=2, eval_episodes=2, zero_shot=4, grid=(8,), flat_grid=(8,)),
}

# hsl's studies are judged under every validation rule in one run (the default rule first),
# so the report sets each rule beside the others; the authors' learner keeps its own.
HSL_RULES = tuple(RULES)

FLAT_BUDGET = 4  # flat episodes end after this many times the longest demonstration's steps

# demonstrations of task i use seeds TASK_SEED * i + k (hsl.seeds), so tasks never share an
# initial state
TASK_INDEX = {t: i for i, t in enumerate(
    ["clear_table", "set_table", "pyramid2", "pyramid3", "pyramid4", "pyramid5", "push",
     "pick_and_place", "push_gate", "push_gap", "pick_and_place_wall", "pick_and_place_table",
     "reach"])}


@dataclass
class _Sized:
    """A context at one size: what the studies below read."""

    ctx: Context
    size: Size

    @property
    def jobs(self) -> int:
        return self.ctx.jobs

    def log(self, line: str) -> None:
        self.ctx.log(line)

    def demos(self, program: str, task: str, n: int | None = None):
        n = self.size.pool if n is None else n
        base = TASK_SEED * TASK_INDEX.get(task, 99)
        return record(sketch(program), task, range(base, base + n),
                      self.ctx.out / "demos" / Path(program).stem, jobs=self.jobs)


def _flat(ctx: _Sized, prog, program: str, task: str, demos, target: float | None) -> dict:
    fprog, text = flat_program(prog)
    flat = [flatten(d, prog, fprog) for d in demos]
    ref = (text, f"{prog.name}_flat.hsl")
    # A flat policy that loses its way would otherwise wander for the task's whole budget
    # (20,000 steps on hsr); 4x the longest demonstration is ample for one that does not.
    budget = FLAT_BUDGET * max(len(d.steps) for d in flat)
    curve = success_vs_demos(fprog, ref, task, flat, grid=ctx.size.flat_grid,
                             episodes=ctx.size.eval_episodes * 2, jobs=ctx.jobs,
                             max_steps=budget)
    needed = None
    if target is not None:
        needed = next((n for n, r in curve if r >= target), None)
    ctx.log(f"flat BC on {task}: {curve}")
    return {"success_vs_demos": curve, "target_rate": target, "needed": needed,
            "max_steps": budget}


def _base(ctx: _Sized, program: str, task: str, past_task: str | None = None,
          modes=("auto",), baselines: bool = True) -> dict:
    t0 = time.perf_counter()
    prog = check_file(sketch(program))
    ref = str(sketch(program))
    new = ctx.demos(program, task)
    past = ctx.demos(program, past_task) if past_task else []
    studies = []
    memo = CurveMemo()  # the studies' curves share their validation results
    for mode in modes:
        label = "hsl / " + {"auto": "per-skill", "new": "new only", "past": "past only",
                            "joint": "joint"}[mode] if past_task else "hsl"
        studies.append(run_study(label, prog, ref, task, new, past, mode=mode,
                                 orders=ctx.size.orders, eval_episodes=ctx.size.eval_episodes,
                                 jobs=ctx.jobs, log=ctx.log, rules=HSL_RULES, memo=memo))
    if baselines:
        studies.append(run_study("HIL-MT learner", prog, ref, task, new, past, learner="hilmt",
                                 mode="auto", orders=ctx.size.orders,
                                 eval_episodes=ctx.size.eval_episodes, jobs=ctx.jobs,
                                 log=ctx.log))
    main = studies[0]
    vs = success_vs_demos(prog, ref, task, new, past, grid=ctx.size.grid,
                          episodes=ctx.size.eval_episodes * 2, jobs=ctx.jobs)
    out = {"program": program, "task": task, "past_task": past_task,
           "new_demos": len(new), "past_demos": len(past),
           "studies": [s.to_json() for s in studies], "success_vs_demos": vs}
    if baselines:
        target = main.success.rate if main.success else None
        out["flat"] = _flat(ctx, prog, program, task, new, target)
    out["seconds"] = round(time.perf_counter() - t0, 1)
    return out


def clear_table(ctx: _Sized) -> dict:
    return {"runs": [_base(ctx, "table.hsl", "clear_table")]}


def set_table(ctx: _Sized) -> dict:
    return {"runs": [_base(ctx, "table.hsl", "set_table", "clear_table",
                           modes=("auto", "past", "new", "joint"))]}


def pyramid(ctx: _Sized) -> dict:
    runs = [_base(ctx, "pyramid.hsl", t, baselines=t == "pyramid3")
            for t in ("pyramid2", "pyramid3", "pyramid4")]
    runs.append(_base(ctx, "pyramid.hsl", "pyramid4", "pyramid3", modes=("auto", "joint", "new"),
                      baselines=False))
    # Zero-shot: every skill trained on all demonstrations of Pyramid2-4, run on Pyramid5.
    prog = check_file(sketch("pyramid.hsl"))
    demos = [d for t in ("pyramid2", "pyramid3", "pyramid4") for d in ctx.demos("pyramid.hsl", t)]
    res = learn(prog, demos, jobs=ctx.jobs)
    rate = success_rate(sketch("pyramid.hsl"), "pyramid5",
                        range(EVAL_SEED, EVAL_SEED + ctx.size.zero_shot), policy=res.policy,
                        learned_all=True, jobs=ctx.jobs)
    not_validated = [s for s, r in res.reports.items() if not r.validated]
    ctx.log(f"zero-shot pyramid5: {rate.successes}/{rate.episodes}")
    return {"runs": runs, "zero_shot": {"train_demos": len(demos), "task": "pyramid5",
                                        "success": rate.to_json(),
                                        "not_validated": not_validated}}


def fetch(ctx: _Sized) -> dict:
    runs = [_base(ctx, "push.hsl", "push", baselines=True),
            _base(ctx, "pick_and_place.hsl", "pick_and_place", baselines=False)]
    for variant, base in (("push_gate", "push"), ("push_gap", "push"),
                          ("pick_and_place_wall", "pick_and_place"),
                          ("pick_and_place_table", "pick_and_place")):
        runs.append(_fetch_transfer(ctx, variant, base))
    return {"runs": runs}


def _fetch_transfer(ctx: _Sized, variant: str, base: str) -> dict:
    """Low-level skills reused from the base task (per-skill selection) vs learned anew."""
    t0 = time.perf_counter()
    program = f"{variant}.hsl"
    prog = check_file(sketch(program))
    ref = str(sketch(program))
    new = ctx.demos(program, variant)
    past = ctx.demos(f"{base}.hsl", base)
    studies = [run_study("hsl / reuse (per-skill)", prog, ref, variant, new, past, mode="auto",
                         orders=ctx.size.orders, eval_episodes=ctx.size.eval_episodes,
                         jobs=ctx.jobs, log=ctx.log, rules=HSL_RULES),
               run_study("hsl / no reuse", prog, ref, variant, new, (), mode="new",
                         orders=ctx.size.orders, eval_episodes=ctx.size.eval_episodes,
                         jobs=ctx.jobs, log=ctx.log, rules=HSL_RULES)]
    # The success panel: every skill learned from the first n demonstrations (with the base
    # task's as past data), on held-out episodes.
    vs = success_vs_demos(prog, ref, variant, new, past, grid=ctx.size.grid,
                          episodes=ctx.size.eval_episodes * 2, jobs=ctx.jobs)
    return {"program": program, "task": variant, "past_task": base, "new_demos": len(new),
            "past_demos": len(past), "studies": [s.to_json() for s in studies],
            "success_vs_demos": vs, "seconds": round(time.perf_counter() - t0, 1)}




# ----------------------------------------------------------------------------- results

@dataclass
class RateDoc:
    """episodes.Rate as recorded."""

    successes: int
    episodes: int
    errors: int
    rate: float


@dataclass
class StudyDoc:
    """protocol.Study as recorded: one learner and mode, judged under one rule."""

    label: str
    learner: str
    mode: str
    rule: str
    counts: list[int | None]  # demonstrations until every skill validated, per order
    mean: float | None
    sem: float | None
    failed_orders: int
    per_skill: dict[str, dict]  # mean_first, sem_first, never, modes
    skills_vs_demos: list[list[float]]  # [n, mean validated, sd]
    success: RateDoc | None
    blockers: dict[str, int]
    also: list["StudyDoc"]  # the same study under the other rules


@dataclass
class Flat:
    success_vs_demos: list[list[float]]  # [n, rate]
    target_rate: float | None  # hsl's success rate, which the baseline is asked to reach
    needed: int | None  # demonstrations it needed for that (None: not within the grid)
    max_steps: int  # its episodes' step budget


@dataclass
class TaskRun:
    """One task's studies: the learners and data modes, success against demonstrations."""

    program: str
    task: str
    past_task: str | None
    new_demos: int
    past_demos: int
    studies: list[StudyDoc]  # the main study first
    success_vs_demos: list[list[float]]
    seconds: float
    flat: Flat | None = None


@dataclass
class ZeroShot:
    train_demos: int
    task: str
    success: RateDoc
    not_validated: list[str]


@dataclass(kw_only=True)
class ImitationResult(Result):
    size: Size
    runs: list[TaskRun]
    zero_shot: ZeroShot | None = None


def _decoded(doc: dict) -> tuple[list[TaskRun], ZeroShot | None]:
    """The run functions above return JSON-ready dicts; the result holds them typed."""
    from .base import decode
    return (decode(list[TaskRun], doc["runs"]),
            decode(ZeroShot | None, doc.get("zero_shot")))


@dataclass(frozen=True)
class Imitation:
    """One experiment of the first paper's protocol (the :class:`~.base.Experiment` shape)."""

    name: str
    title: str
    study: Callable[[_Sized], dict]
    facts: Callable[[ImitationResult], dict] = lambda r: {}
    sizes: dict = field(default_factory=lambda: dict(SIZES))
    result: type = ImitationResult
    alone: bool = False

    def run(self, ctx: Context, size: Size) -> ImitationResult:
        t0 = time.perf_counter()
        runs, zero = _decoded(self.study(_Sized(ctx, size)))
        return ImitationResult(experiment=self.name, title=self.title, command="",
                               size_name="", seconds=round(time.perf_counter() - t0, 1),
                               size=size, runs=runs, zero_shot=zero)

    def figures(self, result: ImitationResult, img: Path) -> list[str]:
        return imitation_report.figures(result, img)

    def section(self, result: ImitationResult) -> str:
        return imitation_report.section(self.name, result, self.facts(result))
