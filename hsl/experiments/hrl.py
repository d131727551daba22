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

The study's parts: :mod:`.hrl_jobs` (sizes, jobs, what a run records), :mod:`.hrl_train` (one
run, in a worker), :mod:`.hrl_runs` (the runs reused from their records or trained).
"""

from __future__ import annotations

from collections.abc import Iterable

from .base import Context
# crossing and cube_path: hrl.crossing as well, where the study's commentary names it
from .gap import GapStudy, classifier, crossing, cube_path, gap_study
from .hrl_jobs import (AGENTS, ALL, KINDS, LOW, PUSH, SCENARIOS, SIZES, Agent, HrlResult,
                       HrlSize, Job, Run, Test, episodes_to, jobs, line)
from .hrl_runs import Runs, recorded, same_run
from .hrl_train import Task, code_digest, train, under_way

__all__ = ["AGENTS", "ALL", "KINDS", "LOW", "PUSH", "SCENARIOS", "SIZES", "Agent", "GapStudy",
           "HrlResult", "HrlSize", "Job", "Run", "Runs", "Task", "Test", "classifier",
           "code_digest", "crossing", "cube_path", "early_gaps", "episodes_to", "gap_study",
           "gaps", "jobs", "line", "recorded", "rounds", "same_run", "study", "sum_counts",
           "train", "under_way"]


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
