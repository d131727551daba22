"""`hsl experiment hrl`: the transfer experiment of *Transfer of Hierarchical Reinforcement
Learning Structures for Robotic Manipulation Tasks* with HAC (hsl train).

Protocol (paper §III-IV): pretrain both levels on each base task (push, pick_and_place) until
90% test success; transfer the action level (MoveCube) to each variant of it and train on,
and train each variant from scratch; every ``test_every`` training episodes,
``test_episodes`` held-out test runs give the success rate; several seeds per scenario.

A study is a list of training runs, each one task (on this machine's cores or one task per
run on a cluster).  Every finished run is recorded in the results folder
(results/hrl/SIZE/RUN.json, with the settings, the agent and the scenes it ran with), so a
study stopped part-way is resumed run by run from what is committed, and the report is
rebuilt from those records without any checkpoint.  A transfer
run starts from its pretraining's policy file in the working folder (``--out``); a copy of
it is kept beside the pretraining's record (results/hrl/SIZE/kept/), so a later sitting on
another machine restores it instead of training the pretraining again.
"""

from __future__ import annotations

import hashlib
import json
import time
from collections.abc import Iterable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, NamedTuple, cast

from ..bundled import sketch
from ..errors import UsageError
from . import provenance
from .base import Context, Result, decode, encode, run_each
# crossing and cube_path: hrl.crossing as well, where the study's commentary names it
from .gap import GapStudy, classifier, crossing, cube_path, gap_study  # noqa: F401
from .store import ROBOT_FILES, Records, digest, sources

SCENARIOS = (("push_gate", "push"), ("push_gap", "push"),
             ("pick_and_place_wall", "pick_and_place"), ("pick_and_place_table", "pick_and_place"))
LOW = "MoveCube"  # the action level: what is transferred


class Agent(NamedTuple):
    """Which agent a study trains: its sketch per base task (programs/rl, its variants share
    it) and whether it runs hsl train's defaults of before (hsl.rl.config.BEFORE)."""

    sketches: dict
    before: bool


AGENTS = {
    # hsl train's defaults, the transfer paper's code's settings, Top's budget 10
    "default": Agent({"push": "fetch_push.hsl", "pick_and_place": "fetch_pick.hsl"}, False),
    # what the stored scaled study ran: the defaults of before and Top's budget 5
    "before": Agent({"push": "fetch_push_top5.hsl", "pick_and_place": "fetch_pick_top5.hsl"},
                    True),
}
KINDS = ("transfer", "scratch")


@dataclass(frozen=True)
class HrlSize:
    seeds: int  # runs per scenario and kind (scratch, transfer)
    pretrain_seeds: int  # pretraining runs per base task; transfer seed s starts from s % this
    pretrain: int  # at most this many episodes of both levels on a base task ...
    until: float  # ... stopped at this test success rate ...
    criterion: str  # ... of the task ("task") or of the action level reaching its subgoals
    episodes: int  # training episodes per variant run
    test_every: int
    test_episodes: int
    # minibatch, updates per level and episode, warm-up: 0 is hsl train's default (HacConfig)
    batch: int
    updates: int
    warmup: int
    variants: tuple[str, ...]
    pretrain_caps: tuple[tuple[str, int], ...] = ()  # base tasks whose cap is not ``pretrain``
    agent: str = "default"  # a key of AGENTS

    def __post_init__(self):
        # fewer seeds than pretrainings (--seeds 1): one pretraining per transfer seed at most
        object.__setattr__(self, "pretrain_seeds", min(self.pretrain_seeds, self.seeds))

    def cap(self, base: str) -> int:
        """The pretraining's episode cap on base task ``base``."""
        return dict(self.pretrain_caps).get(base, self.pretrain)


ALL = tuple(s[0] for s in SCENARIOS)
PUSH = ("push_gate", "push_gap")
# paper (the default: what docs/results.md holds, a study under way): the paper's protocol
# (Figs. 5-6) on all four variants with hsl train's defaults (the paper's code's settings):
# 5 seeds, a pretraining per seed and base task to 90% test success (at most 4,000 episodes
# on push, 12,000 on pick and place: the paper's agent needed 2,200 and 5,500; hsl's passed
# 90% at 6,200-9,200, four seeds of five after the 8,000 of before, which would have sent a
# MoveCube short of the protocol's 90% into their transfer runs), 5,000 episodes per
# variant run, tests of 50 episodes every 100.
# scaled: the study docs/results.md held before, what fitted two cores in about 2 hours:
# push variants, one 10,000-episode pretraining for every transfer seed, 3,000 episodes per
# variant run, minibatch 256, with hsl train's defaults of before and Top's budget 5.
SIZES = {
    "paper": HrlSize(5, 5, 4000, 0.9, "task", 5000, 100, 50, 0, 0, 0, ALL,
                     pretrain_caps=(("pick_and_place", 12000),)),
    "scaled": HrlSize(5, 1, 10000, 0.9, "task", 3000, 250, 20, 256, 40, 1024, PUSH,
                      agent="before"),
    "quick": HrlSize(1, 1, 300, 0.9, LOW, 0, 50, 10, 64, 10, 256, ()),
}


@dataclass(frozen=True)
class Job:
    """One training run: everything that decides its result (a finished run of an equal job
    is reused, not rerun)."""

    kind: str  # pretrain, scratch or transfer
    program: str  # a sketch of programs/rl
    task: str
    seed: int
    episodes: int
    batch: int  # these three: 0 is hsl train's default
    updates: int
    warmup: int
    test_every: int
    test_episodes: int
    init: tuple[str, ...] = ()  # the pretraining runs (keys) whose action level it starts from
    until: float | None = None
    until_skill: str | None = None
    robot_dir: str | None = None
    agent: str = "default"  # a key of AGENTS

    @property
    def key(self) -> str:
        return f"{self.kind}_{self.task}_{self.seed}"


@dataclass
class Test:
    """One test of a training run (a row of hsl train's history)."""

    episode: int  # training episodes before it
    success: float  # the task's success rate on the held-out test episodes
    subgoal: dict[str, float]  # per level: how often it reached the subgoals it was given
    wall: float  # seconds since the run started


NO_TEST = Test(0, 0.0, {}, 0.0)  # what a run that was never tested reports


@dataclass
class Run:
    """What one training run recorded: its test history and what it cost."""

    kind: str
    task: str
    seed: int
    init: list[str]  # the policy files it started from, their names in the working folder
    program: str
    policy: str  # the policy file it wrote, its name in the working folder
    episodes: int
    history: list[Test]
    error: str | None
    seconds: float
    reused: bool = False
    cpu_seconds: float | None = None  # the worker process's CPU time (records before: none)
    resumed_at: int | None = None  # the episode of the checkpoint it continued from, if any
    # what computed it (provenance.platform: packages, vector instructions; records before:
    # none): the same seed elsewhere is not always the same run
    platform: dict[str, str] | None = None

    @property
    def last(self) -> Test:
        return self.history[-1] if self.history else NO_TEST


@dataclass(kw_only=True)
class HrlResult(Result):
    size: HrlSize
    pretrain: list[Run]
    training: list[Run]
    push_gap: GapStudy | None = None  # seed 0's transferred agent, with its critic
    push_gap_ends: dict[str, GapStudy] = field(default_factory=dict)  # summed over seeds


def jobs(size: HrlSize, robot_dir=None) -> tuple[list[Job], list[Job], list[Job]]:
    """The pretraining runs (one per base task and seed), the scratch and the transfer runs;
    transfer seed s starts from the pretraining of its base task with seed s % pretrain_seeds."""
    unknown = [v for v in size.variants if v not in ALL]
    if unknown:
        raise UsageError(f"variants: {', '.join(unknown)} is not a variant of the study "
                         f"({', '.join(ALL)})")
    if size.agent not in AGENTS:
        raise UsageError(f"agent: {size.agent} is not an agent of the study "
                         f"({', '.join(AGENTS)})")
    sketches = AGENTS[size.agent].sketches
    common = dict(batch=size.batch, updates=size.updates, warmup=size.warmup,
                  test_every=size.test_every, test_episodes=size.test_episodes,
                  robot_dir=robot_dir, agent=size.agent)
    bases = sorted({b for v, b in SCENARIOS if v in size.variants}) or ["push"]
    pre = [Job("pretrain", sketches[b], b, s, size.cap(b), until=size.until,
               until_skill=None if size.criterion == "task" else size.criterion, **common)
           for b in bases for s in range(size.pretrain_seeds)]
    variant = {kind: [Job(kind, sketches[b], v, s, size.episodes,
                          init=(f"pretrain_{b}_{s % size.pretrain_seeds}",)
                          if kind == "transfer" else (), **common)
                      for v, b in SCENARIOS if v in size.variants
                      for s in range(size.seeds)] for kind in KINDS}
    return pre, variant["scratch"], variant["transfer"]


@dataclass(frozen=True)
class _Task:
    """A job as it is sent to a worker: with the folder it writes its policy into and the
    code digest its record will carry (a checkpoint of other code is not resumed)."""

    job: Job
    out: str
    code: str = ""


def train(task: _Task) -> dict:
    """One training run (in a worker): its :class:`Run` as JSON.  A run stopped part-way (the
    sitting ended, Ctrl-C) continues from its last test's checkpoint when the study is run
    again, if the checkpoint's mark says it was made for this very job by this code."""
    from ..check import check_file
    from ..rl.trainer import TrainFailed
    from ..robot import open_robot
    j, out = task.job, Path(task.out)
    program = check_file(sketch(f"rl/{j.program}"), j.robot_dir)
    robot = open_robot(program.robot_name, j.robot_dir)
    policy = out / f"{j.key}.policy.json"
    init = [str(out / f"{k}.policy.json") for k in j.init]
    mark = _Mark.of(out, j, task.code)
    error = None
    try:
        tr, before = _trainer(j, program, robot, policy, init, mark)
        try:
            if not _reached(j, tr.history):  # else it stopped there before being recorded
                res = tr.train(j.episodes, j.test_every, j.test_episodes, j.until,
                               j.until_skill)
                if res.stopped == "interrupted":  # Ctrl-C: not a finished run, no record;
                    raise KeyboardInterrupt       # the checkpoint and its mark are kept
            episodes, history = tr.episode, tr.history
        except TrainFailed as e:  # one diverged run is a result, not the end of the study
            episodes, history, error = tr.episode, tr.history, e.message
    finally:
        robot.close()
    seconds, cpu = mark.spent()
    # the record names its policy files inside the working folder, not where that folder
    # was on the machine that ran it (records are committed)
    return encode(Run(j.kind, j.task, j.seed, [Path(i).name for i in init], j.program,
                      policy.name, episodes,
                      decode(list[Test], history), error, seconds, cpu_seconds=cpu,
                      resumed_at=before["episode"] or None, platform=provenance.platform()))


def _reached(j: Job, history: list[dict]) -> bool:
    """Whether the last test met the job's stopping rate (a resumed run's last test can)."""
    if j.until is None or not history:
        return False
    row = history[-1]
    rate = row["success"] if j.until_skill is None else row["subgoal"].get(j.until_skill, 0.0)
    return rate >= j.until


def same_run(a: dict, b: dict) -> bool:
    """Whether two runs (:class:`Run` as JSON) are one training run: the same length, end and
    tests, rate for rate; only the time they took may differ."""
    def tests(doc: dict) -> list:
        return [doc.get("episodes"), doc.get("error"),
                [{k: v for k, v in t.items() if k != "wall"} if isinstance(t, dict) else t
                 for t in doc.get("history") or []]]
    return tests(a) == tests(b)


def _but_cap(recorded: dict, wanted: dict) -> bool:
    """Whether two jobs (as they read from JSON) differ at most in their episode cap."""
    return {**recorded, "episodes": 0} == {**wanted, "episodes": 0}


def recorded(records: Records, j: Job) -> tuple[dict | None, str | None]:
    """The record of run ``j`` and why a record that is there is not it (Records.check):
    also the record of a job that differs only in its episode cap, if its run is ``j``'s run
    too: it met ``j``'s rate within ``j``'s cap, or ended at ``j``'s cap.  Training does not
    depend on the cap, so raising a study's cap keeps the runs that met their rate, and a run
    cut off at the old cap trains on from its checkpoint (_Mark.read)."""
    rec, why = records.check(j.key, j, _but_cap)
    if rec is None or rec["job"].get("episodes") == j.episodes:
        return rec, why
    run: Any = rec.get("run")
    n: int | None = None
    try:
        n = int(run["episodes"])
        if n == j.episodes or (n < j.episodes and _reached(j, list(run["history"]))):
            return rec, None
    except (TypeError, KeyError, ValueError, AttributeError):
        pass  # a record of another shape: the run reruns
    cap = rec["job"].get("episodes")
    more = (" (cut off at its cap: it trains on from its checkpoint, where there is one)"
            if n is not None and n == cap and n < j.episodes else "")
    return None, f"other settings: episodes {cap!r}, now {j.episodes!r}{more}"


def _trainer(j: Job, program, robot, policy: Path, init: list[str], mark: "_Mark"):
    """The run's Trainer, resumed from its checkpoint where the mark allows, and what the
    attempts before this one recorded (episode, seconds, CPU seconds)."""
    from ..errors import DataError
    from ..rl.config import BEFORE, HacConfig
    from ..rl.trainer import Trainer
    # the size's settings at every level, as hsl train's options; 0 leaves the default
    old = cast("dict[str, Any]", BEFORE) if AGENTS[j.agent].before else {}
    cfg = HacConfig(**old).everywhere(
        **{k: getattr(j, k) for k in ("batch", "updates", "warmup") if getattr(j, k)})

    def make() -> Trainer:
        t = Trainer(program, j.task, robot, cfg, seed=j.seed, init=tuple(init),
                    init_skills=(LOW,) if init else (), out=policy)
        # after every test, right after its checkpoint: the episode the checkpoint holds
        # and its last test's rate (what --progress shows of a run under way)
        t.progress = lambda _line: mark.write(t.history[-1] if t.history else None)
        return t

    tr, before = make(), mark.read()
    tried = resumed = False
    if before["episode"] and tr.ckpt_path().exists():
        tried = True
        try:
            tr.resume()
            resumed = tr.episode == before["episode"]  # the checkpoint the mark describes
        except DataError:  # a damaged checkpoint: the run starts again
            pass
    if not resumed:  # a trainer a failed resume may have changed is not trained on
        tr, before = (make() if tried else tr), _Mark.NONE
    mark.start(before)
    return tr, before


class _Mark:
    """What a run's checkpoint was made for (the job and the code digest) and what the run
    had cost by then, written beside the checkpoint after every test."""

    NONE = {"episode": 0, "seconds": 0.0, "cpu_seconds": 0.0}

    def __init__(self, path: Path, job: dict, code: str):
        self.path, self.job, self.code = path, job, code
        self.t0, self.c0, self.base = time.perf_counter(), time.process_time(), self.NONE

    @classmethod
    def of(cls, work: Path, j: Job, code: str) -> "_Mark":
        """The mark of run ``j`` in the working folder ``work``; it compares the job as it
        reads from JSON (tuples as lists)."""
        return cls(work / f"{j.key}.job.json", json.loads(json.dumps(encode(j))), code)

    def read(self) -> dict:
        try:
            doc = json.loads(self.path.read_text())
        except (OSError, ValueError):
            return self.NONE
        if not isinstance(doc, dict) or not isinstance(doc.get("job"), dict) or \
                not _but_cap(doc["job"], self.job) or doc.get("code") != self.code or \
                not self.code:
            return self.NONE
        try:
            # a mark of before the rate was kept has none
            rate = None if doc.get("success") is None else float(doc["success"])
            got: dict[str, Any] = {"episode": int(doc["episode"]),
                                   "seconds": float(doc["seconds"]),
                                   "cpu_seconds": float(doc["cpu_seconds"]), "success": rate}
        except (KeyError, TypeError, ValueError):
            return self.NONE
        # a checkpoint made under another cap is this run's while it is within this cap
        return got if got["episode"] <= self.job["episodes"] else self.NONE

    def start(self, before: dict) -> None:
        self.t0, self.c0, self.base = time.perf_counter(), time.process_time(), before

    def spent(self) -> tuple[float, float]:
        """Seconds and CPU seconds of the run so far, its earlier attempts' included."""
        return (round(self.base["seconds"] + time.perf_counter() - self.t0, 1),
                round(self.base["cpu_seconds"] + time.process_time() - self.c0, 1))

    def write(self, last: dict | None) -> None:
        """After the test ``last`` (a row of hsl train's history; None: before any)."""
        from ..demos.format import write_atomic
        seconds, cpu = self.spent()
        doc = {"job": self.job, "code": self.code, "episode": last["episode"] if last else 0,
               "seconds": seconds, "cpu_seconds": cpu,
               "success": last["success"] if last else None}
        write_atomic(self.path, (json.dumps(doc) + "\n").encode())


def under_way(work: Path, j: Job, code: str) -> dict | None:
    """Where run ``j`` stands if it is being trained or was stopped part-way (and will train
    on from its checkpoint in the working folder ``work``): its mark's episode, seconds, CPU
    seconds and last rate."""
    got = _Mark.of(work, j, code).read()
    # the checkpoint hsl train writes beside the policy file (Trainer.ckpt_path)
    ckpt = work / f"{j.key}.policy.json.train.npz"
    return got if got["episode"] and ckpt.exists() else None


def code_digest(robot_dir: str | None = None, program: str | None = None) -> str:
    """Which version of the agent and the scenes a run was trained with (hsl.rl, what a
    reinforce clause means, the seeds; the robot folder's scenes, simulation and sketches,
    the bundled one unless ``robot_dir``; the run's sketch of programs/rl, or every one of
    them without ``program``): a record made by other code is not reused.  A run's own sketch
    only, so that a changed pick-and-place sketch leaves the push runs' records standing."""
    from .. import rl
    from ..bundled import programs_dir, robots_dir
    root = Path(rl.__file__).parent
    files = sorted([*root.glob("*.py"), root.parent / "rlspec.py", root.parent / "seeds.py"])
    named = [(f.name, f) for f in files if f.exists()]
    robots = Path(robot_dir) if robot_dir else robots_dir()
    named += sources("robots", robots, ROBOT_FILES)
    programs = programs_dir()
    named += sources("programs/rl", programs / "rl" if programs else None,
                     (program,) if program else ("*.hsl",))
    return digest(named)


def line(r: Run) -> str:
    last = r.last
    return (f"{r.kind} {r.task} seed {r.seed}: {r.episodes} episodes, test success "
            f"{100 * last.success:.0f}%, {LOW} {100 * last.subgoal.get(LOW, 0):.0f}% "
            f"({r.seconds} s)" + (f"; {r.error}" if r.error else ""))


class Runs:
    """The study's runs: reused from their records (store.Records: same job, same
    :func:`code_digest`) where there is one, else run (one task each) and recorded as soon
    as they end."""

    def __init__(self, ctx: Context, name: str = "hrl"):
        self.ctx = ctx
        self.work = ctx.out / name  # the policies
        codes: dict[str, str] = {}  # per sketch: its runs' digest, computed once

        def code(j: Job) -> str:
            if j.program not in codes:
                codes[j.program] = code_digest(ctx.robot_dir, j.program)
            # a transfer run is made of the pretraining it starts from too: its record is
            # not reused once that pretraining's record holds another run (rerun, or
            # trained on past a raised cap)
            return codes[j.program] + "".join(f"; {k} {self._trained(k)}" for k in j.init)
        self.records = Records(ctx, name, code)

    def _trained(self, key: str) -> str:
        """Which run the record of run ``key`` holds: a hash of its tests ("unrecorded")."""
        store = self.records.store
        rec = store.load_run(self.records.folder, key) if store else None
        run = rec.get("run") if isinstance(rec, dict) else None
        if not isinstance(run, dict):
            return "unrecorded"
        tests = json.dumps([run.get("episodes"), run.get("history")], sort_keys=True)
        return hashlib.sha256(tests.encode()).hexdigest()[:12]

    def reused(self, j: Job) -> Run | None:
        rec = recorded(self.records, j)[0]
        run = rec.get("run") if rec else None
        if not isinstance(run, dict) or run.get("error"):
            return None
        try:
            return replace(decode(Run, run), reused=True)
        except (AttributeError, TypeError, KeyError, ValueError):
            return None  # a record of another shape (edited by hand): the run reruns

    def has_policy(self, key: str) -> bool:
        """Whether recorded run ``key``'s policy is kept beside its record or in the working
        folder (:meth:`_own_policy`)."""
        return self.records.is_kept(f"{key}.policy.json") or self._own_policy(key)

    def _own_policy(self, key: str) -> bool:
        """Whether the working folder holds the policy recorded run ``key`` made, not a
        part-way one: a run of it trained again (or on) writes its policy at every test, so
        after a sitting stopped before that run's end the file is the stopped run's.  Its
        mark, written after every test, then stands at another episode than the record."""
        if not (self.work / f"{key}.policy.json").exists():
            return False
        try:
            mark = json.loads((self.work / f"{key}.job.json").read_text())
        except (OSError, ValueError):
            return True  # no mark: recorded before marks were written
        store = self.records.store
        rec = store.load_run(self.records.folder, key) if store else None
        run = rec.get("run") if isinstance(rec, dict) else None
        return not isinstance(mark, dict) or not isinstance(run, dict) or \
            mark.get("episode") == run.get("episodes")

    def lost(self, pre: list[Job], transfer: list[Job]) -> list[Job]:
        """The recorded pretrainings whose policy a transfer run still to run needs, but which
        is neither in the working folder nor kept (recorded before policies were kept, in a
        folder that is gone): the study trains them again (:meth:`all`, ``again``)."""
        wanted = {k for t in transfer if self.reused(t) is None for k in t.init}
        return [j for j in pre if j.key in wanted and self.reused(j) is not None
                and not self.has_policy(j.key)]

    def all(self, js: list[Job], again: Iterable[Job] = ()) -> list[Run]:
        """Each job's run, reused from its record or trained; the jobs in ``again`` (lost
        pretrainings) are trained though they are recorded (:meth:`_trained_again`)."""
        again = set(again)
        done: dict[Job, Run] = {}
        for j in js:
            r = None if j in again else self.reused(j)
            if r is not None:
                self.ctx.log(line(r) + " (reused)")
                done[j] = r
                if j.kind == "pretrain" and not self.records.is_kept(f"{j.key}.policy.json") \
                        and self._own_policy(j.key):
                    self._keep_policy(j.key)  # recorded before copies were kept
        todo = [j for j in js if j not in done]
        self._check_inits(todo)
        out = str(self.work)
        tasks = [_Task(j, out, self.records.code_of(j)) for j in todo]
        for i, doc in run_each(train, tasks, self.ctx.jobs):
            j = todo[i]
            if j in again:
                doc = self._trained_again(j, doc)
            else:
                self.records.put(j.key, j, run=doc)  # at once: a stopped study keeps what ended
            r = decode(Run, doc)
            if j.kind == "pretrain":
                self._keep_policy(j.key)
            self.ctx.log(line(r))
            done[j] = r
        return [done[j] for j in js]

    def recorded_gap(self, j: Job, critic: bool) -> GapStudy | None:
        """The recorded Push-Gap study of run ``j``'s policy, if there is one."""
        rec = self.records.get("gap_" + j.key, j)
        if not rec or rec.get("critic") != critic or rec.get("classifier") != classifier():
            return None
        return decode(GapStudy, rec["gap"])

    def gap(self, j: Job, critic: bool) -> GapStudy:
        """The Push-Gap study of run ``j``'s policy, reused from its record like a run."""
        g = self.recorded_gap(j, critic)
        if g is None:
            self.ctx.log(f"{j.key}: studying its policy on Push-Gap")
            g = gap_study(self.work / f"{j.key}.policy.json", j.robot_dir, critic=critic,
                          program=j.program)
            self.records.put("gap_" + j.key, j, critic=critic, classifier=classifier(), gap=g)
        return g

    def _trained_again(self, j: Job, doc: dict) -> dict:
        """The run of pretraining ``j``, trained again for its lost policy.  Training is
        seeded: where it is the run of its record (same code, packages and processor), the
        record stays, and so do the transfer runs recorded from it (their digest holds its
        tests, :meth:`_trained`).  A run that differs replaces the record, and the transfer
        runs recorded from the old one, made from a policy that is gone, run again."""
        rec = self.records.get(j.key, j)
        if rec is not None and same_run(rec["run"], doc):
            self.ctx.log(f"{j.key}: trained again for its lost policy: the same run as its "
                         "record (every test equal, the time it took aside); the record stays")
            return rec["run"]
        self.records.put(j.key, j, run=doc)
        was = provenance.differences((rec or {}).get("run", {}).get("platform"),
                                     doc.get("platform"))
        self.ctx.log(f"{j.key}: trained again for its lost policy, but its tests differ from "
                     f"its record's ({was or 'on the same packages and processor'}): the new "
                     "run replaces the record, and the transfer runs recorded from the old one "
                     "run again")
        return doc

    def _keep_policy(self, key: str) -> None:
        """A copy of pretraining ``key``'s policy beside its record (Records.keep)."""
        f = self.work / f"{key}.policy.json"
        if f.exists():  # on a cluster it may be on the worker's disk only
            self.records.keep(f.name, f.read_bytes())

    def _check_inits(self, todo: list[Job]) -> None:
        """Every policy a transfer run starts from, in the working folder: restored from
        the copy kept beside its record where the folder lacks it (or holds a part-way one,
        :meth:`_own_policy`)."""
        from ..demos.format import write_atomic
        for j in todo:
            for k in j.init:
                f = self.work / f"{k}.policy.json"
                if self._own_policy(k):
                    continue
                data = self.records.kept(f.name)
                if data is None:
                    raise UsageError(f"{j.key} starts from the policy of {k}, which is not in "
                                     f"{self.work} nor kept beside its record (copy {f.name} "
                                     f"there from where it was trained)")
                write_atomic(f, data)
                self.ctx.log(f"{k}: its policy restored from the copy kept with its record")


def study(ctx: Context, size: HrlSize, name: str = "hrl") -> dict:
    """Every run of the study, then the Push-Gap studies of its policies."""
    pre, scratch, transfer = jobs(size, ctx.robot_dir)
    runs = Runs(ctx, name)
    runs.work.mkdir(parents=True, exist_ok=True)
    if "push_gap" in size.variants:
        early_gaps(scratch, transfer, runs)
    again = runs.lost(pre, transfer)
    first, then = rounds(pre, scratch, transfer, runs, again)
    got = dict(zip(first, runs.all(first, again)))
    got.update(zip(then, runs.all(then)))
    pretrained = sorted((got[j] for j in pre), key=lambda r: (r.task, r.seed))
    # in the order of jobs(), whichever order they ran in
    res = {"size": size, "pretrain": pretrained, "training": [got[j] for j in scratch + transfer]}
    if "push_gap" in size.variants:
        res.update(gaps(scratch, transfer, runs.gap))
    return res


def rounds(pre: list[Job], scratch: list[Job], transfer: list[Job],
           runs: Runs, again: Iterable[Job] = ()) -> tuple[list[Job], list[Job]]:
    """The study's two rounds of runs.  The first: the pretrainings, the scratch runs (which
    need none: a worker is not idle while another pretrains) and the transfer runs whose
    pretraining is recorded already (a study in a later sitting), variant by variant, the
    seeds of scratch and transfer side by side, so each variant's comparison is complete as
    early as it can be; the second: the transfer runs that wait for a pretraining of the
    first (one to train, or one trained ``again`` for its lost policy)."""
    again = set(again)
    ready = {j.key for j in pre if runs.reused(j) is not None and j not in again}
    now = [t for t in transfer if all(k in ready for k in t.init)]
    # the variants' order, seed by seed; the scratch run of a seed first
    pair = {p: i for i, p in enumerate(dict.fromkeys((j.task, j.seed) for j in scratch + now))}
    side = sorted(scratch + now, key=lambda j: (pair[j.task, j.seed], j.kind != "scratch"))
    return pre + side, [t for t in transfer if t not in now]


def early_gaps(scratch: list[Job], transfer: list[Job], runs: Runs) -> None:
    """The Push-Gap studies, recorded at once where a later sitting finds every Push-Gap run
    recorded and its policy in the working folder: the report (``--partial-report`` too) shows
    the cube paths and the heat map while the other variants still train, not only after the
    whole study.  The end of the study reuses them."""
    js = [j for j in scratch + transfer if j.task == "push_gap"]
    if all(runs.reused(j) is not None and (runs.work / f"{j.key}.policy.json").exists()
           for j in js):
        gaps(scratch, transfer, runs.gap)


def gaps(scratch: list[Job], transfer: list[Job], study) -> dict:
    """The result's Push-Gap fields from ``study(job, critic)`` of every Push-Gap run; none
    where a study is missing (``study`` returned None: the progress of an unfinished study)."""
    studies = {kind: [study(j, critic=(kind, j.seed) == ("transfer", 0))
                      for j in (scratch if kind == "scratch" else transfer)
                      if j.task == "push_gap"] for kind in KINDS}
    if not studies["transfer"] or any(g is None for gs in studies.values() for g in gs):
        return {}
    # transfer seed 0's critic is the heat map; how the cubes end and cross, summed over
    # every seed of both kinds
    return {"push_gap": studies["transfer"][0],
            "push_gap_ends": {kind: sum_counts(gs) for kind, gs in studies.items()}}


def sum_counts(studies: list[GapStudy]) -> GapStudy:
    by = [g.success_by for g in studies if g.success_by is not None]
    return GapStudy(sum(g.episodes for g in studies),
                    {c: sum(g.ends[c] for g in studies) for c in studies[0].ends},
                    {c: sum(g.crossed[c] for g in studies) for c in studies[0].crossed},
                    # none where a study's record predates it
                    {c: sum(b[c] for b in by) for c in by[0]} if len(by) == len(studies)
                    else None)


def episodes_to(history: list[Test], rate: float = 0.5, shift: int = 0) -> int | None:
    """Training episodes until the test success rate first reaches ``rate``."""
    for row in history:
        if row.success >= rate:
            return row.episode + shift
    return None
