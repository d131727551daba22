"""Stand-ins for an imitation study's runs, for the tests of its records and of
`hsl experiment --runs`: what a run function returns, without learning anything."""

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
