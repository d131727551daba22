"""Stand-ins for the runs of an imitation study and of the HRL study, for the tests of their
records, of `hsl experiment --runs` and of `--progress`: what a run function returns or records,
without learning anything."""

from __future__ import annotations

# What each stand-in run records as its own duration: a constant, so no clock is read and a
# study's run_seconds is checked as the sum of its runs' records.
RECORDED_SECONDS = 2.0


def study_doc() -> dict:
    """One study of a run: hsl's learner, validated after 3 and 4 demonstrations."""
    return {"label": "hsl", "learner": "hsl", "mode": "auto", "rule": "pooled",
            "counts": [3, 4], "mean": 3.5, "sem": 0.5, "failed_orders": 0, "per_skill": {},
            "skills_vs_demos": [], "success": None, "blockers": {}, "also": []}


def task_run(task: str, *, program: str = "table.hsl", new_demos: int = 5,
             seconds: float = RECORDED_SECONDS) -> dict:
    """A run's result as the run functions return it (a TaskRun, as JSON)."""
    return {"program": program, "task": task, "past_task": None, "new_demos": new_demos,
            "past_demos": 0, "studies": [study_doc()], "success_vs_demos": [],
            "seconds": seconds}


def hrl_record(job, code: str, rates: list[float], *, every: int = 100,
               seconds: float = RECORDED_SECONDS, error: str | None = None,
               cpu_seconds: float | None = None, resumed_at: int | None = None,
               platform: dict | None = None) -> dict:
    """The record of one HRL training run (`hsl experiment hrl`'s RUN.json) of ``job``, made
    with code digest ``code``: a test after every ``every`` episodes with these success
    rates (the action level reaching its subgoals as often)."""
    from hsl.experiments.base import encode
    history = [{"episode": every * (i + 1), "success": r, "subgoal": {"MoveCube": r, "Top": r},
                "wall": 0.0} for i, r in enumerate(rates)]
    run = {"kind": job.kind, "task": job.task, "seed": job.seed, "init": [],
           "program": job.program, "policy": f"{job.key}.policy.json",
           "episodes": every * len(rates), "history": history, "error": error,
           "seconds": seconds, "reused": False}
    if cpu_seconds is not None:  # records made since runs count their CPU time
        run["cpu_seconds"] = cpu_seconds
    if resumed_at is not None:  # a run trained on from its checkpoint in a later sitting
        run["resumed_at"] = resumed_at
    if platform is not None:  # what computed it (records made since runs say)
        run["platform"] = platform
    return {"job": encode(job), "code": code, "run": run}


TRAINING_SECONDS = 3.5  # what each training attempt costs on the stand-in clock


def standin_clock(monkeypatch) -> None:
    """hsl.experiments.hrl_train's clocks as stand-ins: they read 1.0 and move on by
    TRAINING_SECONDS each time a Trainer starts training, and not otherwise, so a run's
    recorded seconds and CPU seconds are known exactly (no real clock is read)."""
    from types import SimpleNamespace

    from hsl.experiments import hrl_train
    from hsl.rl.trainer import Trainer
    state = {"now": 1.0}
    real = Trainer.train

    def train(self, *a, **k):
        state["now"] += TRAINING_SECONDS
        return real(self, *a, **k)

    monkeypatch.setattr(Trainer, "train", train)
    clock = SimpleNamespace(perf_counter=lambda: state["now"],
                            process_time=lambda: state["now"])
    monkeypatch.setattr(hrl_train, "time", clock)


def hrl_run(kind: str, task: str, seed: int, ok_at: int | None = None, episodes: int = 150):
    """An HRL training run (hrl.Run) with tests at 50, 100 and 150 episodes: 0% before
    ``ok_at`` and 100% from it (never, without it), the action level at 50% throughout."""
    from hsl.experiments import hrl
    h = [hrl.Test(e, 1.0 if ok_at and e >= ok_at else 0.0, {hrl.LOW: 0.5}, 0.0)
         for e in (50, 100, 150)]
    return hrl.Run(kind, task, seed, [], "fetch_push.hsl", "p.json", episodes, h, None, 1.0)


def hrl_result(size, pre, training, **extra):
    """An HRL study's result (hrl.HrlResult) of these runs: 7,200 s of runs in all."""
    from hsl.experiments import hrl
    return hrl.HrlResult(experiment="hrl", title="5. HAC", command="hsl experiment hrl",
                         size_name="test", seconds=1.0, run_seconds=7200.0, size=size,
                         pretrain=pre, training=training, **extra)


def hrl_context(tmp_path, size_name: str = "scaled"):
    """A study's context with its working folder and records under ``tmp_path``."""
    from hsl.experiments.base import Context
    return Context(tmp_path / "out", 1, results=tmp_path / "results", size_name=size_name)
