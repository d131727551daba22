"""Recording demonstrations and measuring success rates over seeded episodes, in parallel."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

from joblib import Parallel, delayed

from ..check import check_file, check_source
from ..demos.format import Demo, load, load_set
from ..demos.record import save_episode
from ..errors import HslError
from ..interp import run_episode
from ..robot import open_robot
from ..signature import program_hash


def load_program(ref):
    """A program from a path, or from (source text, path) for generated sketches."""
    if isinstance(ref, tuple):
        return check_source(ref[0], ref[1])
    return check_file(ref)


def _chunks(seq: Sequence[int], n: int) -> list[list[int]]:
    n = max(1, min(n, len(seq)))
    return [list(seq[i::n]) for i in range(n)]


def _record_chunk(program_path: str, task: str, seeds: list[int], folder: str,
                  teacher: str, options: dict) -> list[tuple[int, str, bool]]:
    program = check_file(program_path)
    robot = open_robot(program.robot_name)
    out = []
    try:
        for seed in seeds:
            ep = run_episode(program, task, robot, seed=seed, teacher=teacher,
                             teacher_options=options)
            path = save_episode(folder, program, ep, teacher, {"command": "hsl experiment"})
            out.append((seed, str(path), ep.success))
    finally:
        robot.close()
    return out


def record(program_path: str | Path, task: str, seeds: Sequence[int], folder: str | Path, *,
           teacher: str = "oracle", options: dict | None = None, jobs: int = 1) -> list[Demo]:
    """Demonstrations of ``task`` for each seed, recorded once and reused from ``folder``.

    A seed already in the folder (same task, same teacher, recorded with the sketch's
    current signatures) is not recorded again, so an interrupted experiment resumes where it
    stopped, and a sketch whose interfaces changed is demonstrated anew.  Failed episodes are
    kept on disk (their header says so) but not returned: a teacher's failure is not a
    demonstration.
    """
    folder = Path(folder)
    have: dict[int, Demo] = {}
    current = program_hash(load_program(program_path).signatures)
    if folder.is_dir():
        for d in load_set(folder, task=task):
            if d.header.teacher == teacher and d.header.seed is not None \
                    and d.header.signature_hash == current:
                have[int(d.header.seed)] = d
    todo = [s for s in seeds if s not in have]
    if todo:
        results = Parallel(n_jobs=jobs)(
            delayed(_record_chunk)(str(program_path), task, chunk, str(folder), teacher,
                                   options or {})
            for chunk in _chunks(todo, jobs))
        for chunk in results:
            for seed, path, _ok in chunk:
                have[seed] = load(path)
    demos = [have[s] for s in seeds]
    return [d for d in demos if d.header.outcome.get("success")]


@dataclass(frozen=True)
class Rate:
    successes: int
    episodes: int
    errors: int

    @property
    def rate(self) -> float:
        return self.successes / self.episodes if self.episodes else float("nan")

    def to_json(self) -> dict:
        return {"successes": self.successes, "episodes": self.episodes, "errors": self.errors,
                "rate": self.rate}


def _eval_chunk(program_path, task: str, seeds: list[int], policy_json: str | None,
                learned_all: bool, teacher: str | None, options: dict,
                max_steps: int | None) -> tuple[int, int]:
    import json

    from ..learn import Policy
    program = load_program(program_path)
    robot = open_robot(program.robot_name)
    policy = Policy.from_json(json.loads(policy_json), program) if policy_json else None
    ok = errors = 0
    try:
        for seed in seeds:
            try:
                ep = run_episode(program, task, robot, seed=seed, policy=policy,
                                 learned_all=learned_all, teacher=teacher, trace=False,
                                 teacher_options=options, max_steps=max_steps)
            except HslError:  # e.g. the policy lacks a skill: every episode fails alike
                errors += 1
                continue
            ok += ep.success
            errors += ep.error is not None
    finally:
        robot.close()
    return ok, errors


def success_rate(program_path, task: str, seeds: Sequence[int], *, policy=None,
                 learned_all: bool = False, teacher: str | None = None,
                 options: dict | None = None, jobs: int = 1,
                 max_steps: int | None = None) -> Rate:
    """How many of the seeded episodes succeed with a policy (or a teacher); ``max_steps``
    overrides the task's step budget."""
    import json
    text = json.dumps(policy.to_json()) if policy is not None else None
    results = Parallel(n_jobs=jobs)(
        delayed(_eval_chunk)(program_path if isinstance(program_path, tuple)
                             else str(program_path), task, chunk, text, learned_all, teacher,
                             options or {}, max_steps)
        for chunk in _chunks(list(seeds), jobs))
    return Rate(sum(r[0] for r in results), len(seeds), sum(r[1] for r in results))
