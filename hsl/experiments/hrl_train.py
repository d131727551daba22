"""One training run of the transfer study, as a worker trains it (:func:`train`): resumed from
its checkpoint where the checkpoint's mark (:class:`_Mark`) says it was made for this very job
by this code (:func:`code_digest`), and its record's :class:`~.hrl_jobs.Run` made of it."""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, cast

from ..bundled import sketch
from . import provenance
from .base import decode, encode
from .hrl_jobs import AGENTS, LOW, Job, Run, Test
from .store import ROBOT_FILES, digest, sources


@dataclass(frozen=True)
class Task:
    """A job as it is sent to a worker: with the folder it writes its policy into and the
    code digest its record will carry (a checkpoint of other code is not resumed)."""

    job: Job
    out: str
    code: str = ""


def train(task: Task) -> dict:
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
            if not reached(j, tr.history):  # else it stopped there before being recorded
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


def reached(j: Job, history: list[dict]) -> bool:
    """Whether the last test met the job's stopping rate (a resumed run's last test can)."""
    if j.until is None or not history:
        return False
    row = history[-1]
    rate = row["success"] if j.until_skill is None else row["subgoal"].get(j.until_skill, 0.0)
    return rate >= j.until


def but_cap(recorded: dict, wanted: dict) -> bool:
    """Whether two jobs (as they read from JSON) differ at most in their episode cap."""
    return {**recorded, "episodes": 0} == {**wanted, "episodes": 0}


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
                not but_cap(doc["job"], self.job) or doc.get("code") != self.code or \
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
