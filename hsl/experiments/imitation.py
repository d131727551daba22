"""HIL-MT's experiments rerun in simulation (Clear Table, Set Table, the pyramids, and
the same protocol on the Fetch arm): demonstrations until every skill validates, and the
success of the policies learned, against baselines.  Each is one :class:`Imitation` entry of
the registry.

A study is a few named runs (one task's studies each, or the zero-shot test).  Every finished
run is recorded in the results folder (results/NAME/SIZE/RUN.json, store.Records) and reused
by the next command while its settings (:meth:`_Sized.job`) and :func:`code_digest` are the
same, so a study stopped part-way resumes run by run.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from importlib import metadata
from pathlib import Path
from typing import Callable

from ..bundled import programs_dir, robots_dir, sketch
from ..check import check_file
from ..errors import UsageError
from ..learn import learn
from ..learn.curve import CurveMemo
from ..learn.rules import RULES
from . import imitation_report
from .base import Context, Result, encode
from .episodes import record, success_rate
from .flat import flat_program, flatten
from .protocol import SkillFirst
from ..seeds import EVAL_SEED, TASK_SEED
from .prose import words
from .protocol import run_study, success_vs_demos
from .store import ROBOT_FILES, Records, Store, digest, sources


@dataclass(frozen=True)
class Size:
    """How much of everything an experiment does (see :data:`SIZES`)."""

    pool: int  # demonstrations recorded per task
    orders: int  # random orders per curve
    eval_episodes: int  # held-out episodes per order's policy
    zero_shot: int  # episodes of the zero-shot Pyramid5 test
    grid: tuple[int, ...]  # demonstration counts for success-vs-demonstrations curves
    flat_grid: tuple[int, ...]


# full: the papers' protocol (HIL-MT's ten random orders per curve); quick: a smoke test of
# minutes.  An experiment whose full study did not fit the shared two-core machine's time
# was reported at a scaled size (:func:`scaled`): the same study with fewer orders.
SIZES = {
    "full": Size(pool=30, orders=10, eval_episodes=5, zero_shot=100, grid=(2, 5, 10, 20, 30),
                 flat_grid=(5, 10, 20, 30)),
    "quick": Size(pool=8, orders=2, eval_episodes=2, zero_shot=4, grid=(8,), flat_grid=(8,)),
}


def scaled(orders: int) -> dict[str, Size]:
    """An experiment's sizes when docs/results.md was made with ``orders`` orders of the full
    study: that size, ``scaled``, first (the default: a bare ``hsl experiment NAME`` reruns
    what the report holds), then ``full`` and ``quick``."""
    return {"scaled": replace(SIZES["full"], orders=orders), **SIZES}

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


# What a run's numbers are made of, besides its settings: the learner, the seeds, the
# protocol's modules here, the bundled robots (scenes, simulation, oracle) and sketches, and
# the libraries that simulate and fit.  Not the language's implementation (parse, check,
# interp), the command line or the reports: their changes must keep every result (the
# machine's tests and the recorded-demonstration pins say so), and a digest over them would
# void every record at nearly every commit.
_PROTOCOL = ("imitation.py", "protocol.py", "episodes.py", "flat.py")
_LIBRARIES = ("numpy", "scipy", "scikit-learn", "mujoco", "gymnasium", "gymnasium-robotics")


def code_digest() -> str:
    """Which version of what an imitation run depends on (see above) it was made with."""
    hsl = Path(__file__).resolve().parents[1]
    files = [*sorted((hsl / "learn").rglob("*.py")), hsl / "seeds.py", hsl / "modelspec.py",
             *(hsl / "experiments" / f for f in _PROTOCOL)]
    named = [(str(f.relative_to(hsl.parent)), f) for f in files]
    named += sources("robots", robots_dir(), ROBOT_FILES)
    named += sources("programs", programs_dir(), ("*.hsl",))
    return digest(named, [f"{lib} {_version(lib)}" for lib in _LIBRARIES])


def _version(lib: str) -> str:
    try:
        return metadata.version(lib)
    except metadata.PackageNotFoundError:
        return "absent"


@dataclass
class _Sized:
    """A context at one size: what the studies below read."""

    ctx: Context
    size: Size
    # the stored result's runs by name (JSON, as the studies return them), where the command
    # reruns only some of a study's named runs
    kept: dict[str, dict] | None = None
    records: Records | None = None  # finished runs' records, reused and written by run()
    reused: list[str] = field(default_factory=list)  # the runs taken from their records

    def run(self, name: str, fn: Callable[..., dict], *args, **kwargs) -> dict:
        """Named run ``name``, ``fn(self, *args, **kwargs)``: taken from the stored result if
        the command reruns other runs only, else from its record if one of this job is
        there, else run and recorded as soon as it ends."""
        if self.kept is not None and name in self.kept:
            return self.kept[name]
        job = self.job(fn, args, kwargs)
        rec = self.records.get(name, job) if self.records else None
        if rec is not None:
            self.log(f"{name}: reused from its record")
            self.reused.append(name)
            return rec["run"]
        out = fn(self, *args, **kwargs)
        if self.records:
            self.records.put(name, job, run=out)
        return out

    def job(self, fn: Callable, args: tuple, kwargs: dict) -> dict:
        """Everything a run's numbers depend on but the code: which study with which
        arguments, the whole size, the first seed of each task it records demonstrations of
        and of its held-out episodes, the validation rules and the flat baseline's budget."""
        values = [*args, *kwargs.values()]
        values += [v for a in values if isinstance(a, tuple) for v in a]
        tasks = sorted({a for a in values if isinstance(a, str) and a in TASK_INDEX})
        return {"run": fn.__name__, "args": args, "kwargs": kwargs, "size": self.size,
                "seeds": {t: TASK_SEED * TASK_INDEX[t] for t in tasks},
                "eval_seed": EVAL_SEED, "rules": HSL_RULES, "flat_budget": FLAT_BUDGET}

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
    out: dict = {"program": program, "task": task, "past_task": past_task,
                 "new_demos": len(new), "past_demos": len(past),
           "studies": [s.to_json() for s in studies], "success_vs_demos": vs}
    if baselines:
        target = main.success.rate if main.success else None
        out["flat"] = _flat(ctx, prog, program, task, new, target)
    out["seconds"] = round(time.perf_counter() - t0, 1)
    return out


def clear_table(ctx: _Sized) -> dict:
    return {"runs": [ctx.run("clear_table", _base, "table.hsl", "clear_table")]}


def set_table(ctx: _Sized) -> dict:
    return {"runs": [ctx.run("set_table", _base, "table.hsl", "set_table", "clear_table",
                             modes=("auto", "past", "new", "joint"))]}


def pyramid(ctx: _Sized) -> dict:
    runs = [ctx.run(t, _base, "pyramid.hsl", t, baselines=t == "pyramid3")
            for t in ("pyramid2", "pyramid3", "pyramid4")]
    runs.append(ctx.run("pyramid4_after_pyramid3", _base, "pyramid.hsl", "pyramid4", "pyramid3",
                        modes=("auto", "joint", "new"), baselines=False))
    zero = ctx.run("zero_shot", _zero_shot, ("pyramid2", "pyramid3", "pyramid4"), "pyramid5")
    return {"runs": runs, "zero_shot": zero}


def _zero_shot(ctx: _Sized, train: tuple[str, ...], task: str) -> dict:
    """Every skill trained on all demonstrations of the ``train`` tasks, run on ``task``."""
    prog = check_file(sketch("pyramid.hsl"))
    demos = [d for t in train for d in ctx.demos("pyramid.hsl", t)]
    res = learn(prog, demos, jobs=ctx.jobs)
    rate = success_rate(sketch("pyramid.hsl"), task,
                        range(EVAL_SEED, EVAL_SEED + ctx.size.zero_shot), policy=res.policy,
                        learned_all=True, jobs=ctx.jobs)
    not_validated = [s for s, r in res.reports.items() if not r.validated]
    ctx.log(f"zero-shot {task}: {rate.successes}/{rate.episodes}")
    return {"train_demos": len(demos), "task": task, "success": rate.to_json(),
            "not_validated": not_validated}


# The fetch variants and the base task whose demonstrations each reuses.
FETCH_VARIANTS = {"push_gate": "push", "push_gap": "push", "pick_and_place_wall": "pick_and_place",
                  "pick_and_place_table": "pick_and_place"}
FETCH_RUNS = ("push", "pick_and_place", *FETCH_VARIANTS)  # named by task (hsl experiment --runs)


def fetch(ctx: _Sized) -> dict:
    runs = [ctx.run("push", _base, "push.hsl", "push", baselines=True),
            ctx.run("pick_and_place", _base, "pick_and_place.hsl", "pick_and_place",
                    baselines=False)]
    runs += [ctx.run(variant, _fetch_transfer, variant, base)
             for variant, base in FETCH_VARIANTS.items()]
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
    per_skill: dict[str, SkillFirst]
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
    # Where each run this command did not run comes from ("the result of `COMMAND`"), so a
    # rerun of a rerun names each run's own command instead of nesting the earlier sentence.
    origins: dict[str, str] = field(default_factory=dict)


def _decoded(doc: dict) -> tuple[list[TaskRun], ZeroShot | None]:
    """The run functions above return JSON-ready dicts; the result holds them typed."""
    from .base import decode
    return (decode(list[TaskRun], doc["runs"]),
            decode(ZeroShot | None, doc.get("zero_shot")))


def _origins(kept: dict, prev: ImitationResult) -> dict[str, str]:
    """Where each kept run comes from: its origin in ``prev``, or ``prev``'s own command for
    the runs ``prev`` ran (a result stored before origins were recorded says how it ran)."""
    own = f"the result of `{prev.command}`"
    if prev.ran_as and not prev.origins:
        own += f", which ran as {prev.ran_as}"
    return {name: prev.origins.get(name, own) for name in kept}


def _grouped(origins: dict[str, str]) -> dict[str, list[str]]:
    out: dict[str, list[str]] = {}
    for name, origin in origins.items():
        out.setdefault(origin, []).append(name)
    return out


@dataclass(frozen=True)
class Imitation:
    """One experiment of HIL-MT's protocol (the :class:`~.base.Experiment` shape)."""

    name: str
    title: str
    study: Callable[[_Sized], dict]
    facts: Callable[[ImitationResult], dict] = lambda r: {}
    sizes: dict = field(default_factory=lambda: dict(SIZES))
    result: type[ImitationResult] = ImitationResult
    alone: bool = False
    runs: tuple[str, ...] = ()  # the names of the runs ``--runs`` may choose (none: all run)

    def run(self, ctx: Context, size: Size) -> ImitationResult:
        t0 = time.perf_counter()
        kept, prev = self._kept(ctx, size)
        sized = _Sized(ctx, size, kept, Records(ctx, self.name, code_digest()))
        runs, zero = _decoded(self.study(sized))
        res = ImitationResult(experiment=self.name, title=self.title, command="",
                              size_name="", seconds=round(time.perf_counter() - t0, 1),
                              size=size, runs=runs, zero_shot=zero)
        said = []
        if kept:
            origins = _origins(kept, prev)
            res.origins = origins
            rerun = [name for name in self.runs if name not in kept]
            said.append(f"a rerun of {words(rerun)} only; " + "; ".join(
                f"{words(names)} {'is' if len(names) == 1 else 'are'} taken from {origin}"
                for origin, names in _grouped(origins).items()))
        if sized.reused:
            n = len(sized.reused)
            reused = (f"{words(sized.reused)} {'is' if n == 1 else 'are'} reused from "
                      f"{'its record' if n == 1 else 'their records'} of an earlier command "
                      "with the same settings and code")
            said.append(reused if kept else "a resumption: " + reused)
        if not said:  # every run ran
            return res
        return replace(res, ran_as="; ".join(said),
                       run_seconds=round(sum(r.seconds for r in runs), 1))

    def _kept(self, ctx: Context, size: Size):
        """The stored result's records of the runs this command does not rerun."""
        if ctx.runs is None:
            return None, None
        unknown = sorted(set(ctx.runs) - set(self.runs))
        if unknown:
            raise UsageError(f"{unknown[0]}: experiment {self.name} has no run of that "
                             "name" + (f" (runs: {', '.join(self.runs)})" if self.runs else
                                       " (its runs are not named: rerun it whole)"),
                             option="runs")
        if ctx.results is None:
            raise UsageError("no results folder to take the runs not rerun from", option="runs")
        prev = Store(ctx.results).load(self.name, self.result)
        if prev.size != size:
            raise UsageError(f"the stored results of {self.name} are of size "
                             f"{prev.size_name}, not this command's (rerun it whole)",
                             option="runs")
        stored = {r.task: r for r in prev.runs}
        kept: dict[str, dict] = {}
        for name in self.runs:
            if name in ctx.runs:
                continue
            if name not in stored:
                raise UsageError(f"the stored results of {self.name} have no run {name} to "
                                 "keep (rerun it too)", option="runs")
            kept[name] = encode(stored[name])
        return kept, prev

    def figures(self, result: ImitationResult, img: Path) -> list[str]:
        return imitation_report.figures(result, img)

    def section(self, result: ImitationResult) -> str:
        return imitation_report.section(self.name, result, self.facts(result))
