"""`hsl experiment hrl --progress`: what a study that takes several sittings has recorded so
far, from its run records and the marks beside its checkpoints (nothing runs, nothing
trains): per run whether it is recorded (and its numbers), under way (being trained or
stopped part-way; its checkpoint's numbers), still to run, or recorded by other settings or
code (and why); what the recorded runs cost and an estimate of what remains; and the study's
result made of the recorded runs, from which the report shows what is complete
(hrl_report)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field, replace

from . import provenance
from .base import Context, decode
from .hrl import gaps
from .hrl_jobs import Job, Run, episodes_to, jobs
from .hrl_runs import Runs, recorded
from .hrl_train import under_way

RECORDED, TO_RUN, STALE, FAILED = "recorded", "to run", "stale", "failed"
# not recorded, with a checkpoint of its job and code: being trained now, or stopped part-way
# (the study, run again, trains it on from there)
TRAINING = "training"


@dataclass
class Entry:
    """One run of the study and what its record says."""

    key: str
    kind: str
    task: str
    seed: int
    state: str  # RECORDED, TO_RUN, STALE (a record of other settings or code), FAILED or
    # TRAINING (its numbers are its checkpoint's: episodes so far, their cost, the last rate)
    why: str | None = None  # STALE, FAILED: why the record is not used (the run reruns)
    episodes: int | None = None
    to50: int | None = None  # training episodes to 50% test success (None: not reached)
    to90: int | None = None
    final: float | None = None  # the last test's success rate
    seconds: float | None = None
    cpu_seconds: float | None = None  # where the record has it
    lost: bool = False  # RECORDED, but its policy, which a transfer run to run needs, is gone


@dataclass
class Progress:
    size_name: str
    code: str  # the digests of the agent, scenes and sketch a record must match, per sketch
    folder: str  # where the records are
    runs: list[Entry]
    others: list[str] = field(default_factory=list)  # records of no run of this size
    recorded_seconds: float = 0.0
    recorded_episodes: int = 0
    # an estimate: the runs still to run (stale and failed ones included) at the recorded
    # runs' seconds per training episode; a pretraining at its recorded seeds' mean length,
    # or at its cap where none of its base task is recorded
    remaining_episodes: int = 0
    remaining_seconds: float | None = None  # None: nothing recorded to estimate from
    # the same in CPU time, where every recorded run has its CPU seconds: runs that shared
    # cores took longer in wall time than one core's work
    recorded_cpu_seconds: float | None = None
    remaining_cpu_seconds: float | None = None
    # the runs under way (TRAINING): episodes and CPU seconds their checkpoints hold
    training_episodes: int = 0
    training_cpu_seconds: float = 0.0
    # the same CPU time at the pace of the runs recorded on this platform (the same packages
    # and vector instructions, provenance.platform), where there are any: the machines of a
    # study in several sittings may differ twofold in their pace
    here_runs: int = 0
    here_cpu_per_episode: float | None = None
    remaining_here_cpu_seconds: float | None = None

    def text(self) -> str:
        return text(self)

    @property
    def recorded(self) -> int:
        return sum(e.state == RECORDED for e in self.runs)


def _entry(j: Job, runs: Runs) -> tuple[Entry, Run | None]:
    rec, why = recorded(runs.records, j)
    e = Entry(j.key, j.kind, j.task, j.seed, TO_RUN if why is None else STALE, why)
    if rec is None:
        mark = under_way(runs.work, j, runs.records.code_of(j))
        if mark is not None:  # the study, run again, trains it on from there
            e.state, e.why = TRAINING, f"last checkpoint at {mark['episode']:,} episodes"
            e.episodes, e.final = mark["episode"], mark["success"]
            e.seconds, e.cpu_seconds = mark["seconds"], mark["cpu_seconds"]
        return e, None
    doc = rec.get("run")
    if not isinstance(doc, dict):
        e.state, e.why = STALE, "not a run record (no run in it)"
        return e, None
    if doc.get("error"):
        e.state, e.why = FAILED, f"the run failed: {doc['error']}"
        return e, None
    known = {f.name for f in dataclasses.fields(Run)}  # a field a newer record adds is shown
    try:  # a record of another shape (hand-edited, truncated by hand) reruns, as in the study
        run = replace(decode(Run, {k: v for k, v in doc.items() if k in known}), reused=True)
        e.to50, e.to90 = episodes_to(run.history, 0.5), episodes_to(run.history, 0.9)
    except (TypeError, KeyError, ValueError) as err:
        e.state, e.why = STALE, f"not a run record ({type(err).__name__}: {err})"
        return e, None
    e.state, e.episodes, e.seconds = RECORDED, run.episodes, run.seconds
    e.final, e.cpu_seconds = run.last.success, doc.get("cpu_seconds")
    return e, run


def _remaining(runs: list[Entry], planned: list[Job], done: list[Run]) -> int:
    """The training episodes still to run: a pretraining at the mean length of its base
    task's recorded ones (else at its cap), a variant run at its budget, a run under way less
    the episodes its checkpoint holds."""
    lengths: dict[str, list[int]] = {}
    for r in done:
        if r.kind == "pretrain":
            lengths.setdefault(r.task, []).append(r.episodes)
    job = {j.key: j for j in planned}

    def left(e: Entry) -> int:
        j = job[e.key]
        whole = round(sum(lengths[e.task]) / len(lengths[e.task])) \
            if e.kind == "pretrain" and e.task in lengths else j.episodes
        if e.state != TRAINING:
            return whole
        # past its base task's mean length, a pretraining still needs one more test
        ran = e.episodes or 0
        return max(whole - ran, min(j.test_every, j.episodes - ran))

    # a pretraining whose policy is lost trains again, as long as it did
    return sum(left(e) for e in runs if e.state != RECORDED) + \
        sum(e.episodes or 0 for e in runs if e.lost)


def _estimate(p: Progress, planned: list[Job], done: list[Run], here: dict | None) -> None:
    """The recorded runs' cost and the estimate of the rest, also at the pace of the runs
    recorded on platform ``here`` (this process's)."""
    p.recorded_seconds = round(sum(r.seconds for r in done), 1)
    p.recorded_episodes = sum(r.episodes for r in done)
    p.remaining_episodes = _remaining(p.runs, planned, done)
    under = [e for e in p.runs if e.state == TRAINING]
    p.training_episodes = sum(e.episodes or 0 for e in under)
    p.training_cpu_seconds = round(sum(e.cpu_seconds or 0.0 for e in under), 1)
    if p.recorded_episodes:
        p.remaining_seconds = round(p.remaining_episodes * p.recorded_seconds
                                    / p.recorded_episodes, 1)
    cpu = [e.cpu_seconds for e in p.runs if e.state == RECORDED]
    known = [c for c in cpu if c is not None]
    if p.recorded_episodes and len(known) == len(cpu):
        p.recorded_cpu_seconds = round(sum(known), 1)
        p.remaining_cpu_seconds = round(p.remaining_episodes * p.recorded_cpu_seconds
                                        / p.recorded_episodes, 1)
    _at_this_pace(p, done, here)


def _at_this_pace(p: Progress, done: list[Run], here: dict | None) -> None:
    """The estimate at the pace of the runs recorded on platform ``here``, where any were."""
    mine = [r for r in done if here and r.platform == here and r.cpu_seconds is not None]
    episodes = sum(r.episodes for r in mine)
    if episodes:
        p.here_runs = len(mine)
        p.here_cpu_per_episode = round(sum(r.cpu_seconds or 0.0 for r in mine) / episodes, 4)
        p.remaining_here_cpu_seconds = round(p.remaining_episodes * p.here_cpu_per_episode, 1)


def _note_lost_policies(entries: list[Entry], pre: list[Job], transfer: list[Job],
                        runs: Runs) -> None:
    """A recorded pretraining whose policy a transfer run still to run needs, but which is
    neither in the working folder nor kept beside its record (Runs.lost): say on its row that
    the study trains it again, and how far a stopped sitting got with that."""
    row = {e.key: e for e in entries}
    for j in runs.lost(pre, transfer):
        e = row[j.key]
        mark = under_way(runs.work, j, runs.records.code_of(j))
        made = sum(j.key in t.init and row[t.key].state == RECORDED for t in transfer)
        also = (f", and the {_runs(made)} recorded from it "
                f"{'runs' if made == 1 else 'run'} again") if made else ""
        e.lost, e.why = True, (
            "its policy is neither in the working folder nor kept with its record: the study "
            "trains it again before the transfer runs from it (seeded: on a machine like the "
            "one that recorded it, the same run, and its record stays; where it differs, it "
            f"replaces the record{also})"
            + (f"; last checkpoint at {mark['episode']:,} episodes" if mark is not None
               else ""))


def progress(ctx: Context, size, name: str = "hrl") -> tuple[Progress, dict]:
    """The study's progress, and the fields of its result made of the recorded runs (the
    Push-Gap studies only once every one of them is recorded)."""
    pre, scratch, transfer = jobs(size, ctx.robot_dir)
    runs = Runs(ctx, name)
    entries, done = [], []
    for j in pre + scratch + transfer:
        e, run = _entry(j, runs)
        entries.append(e)
        if run is not None:
            done.append(run)
    _note_lost_policies(entries, pre, transfer, runs)
    planned = {j.key for j in pre + scratch + transfer}
    others = [k for k in runs.records.keys()
              if k not in planned and k.removeprefix("gap_") not in planned]
    folder = runs.records.store.folder / runs.records.folder if runs.records.store else ""
    # the digest a record must carry: one per sketch (hrl_train.code_digest; a transfer run's adds
    # its pretraining's, which its row's "why" shows where it differs)
    codes = sorted({(j.program, runs.records.code_of(j)) for j in pre + scratch})
    p = Progress(ctx.size_name, ", ".join(f"{s} {c}" for s, c in codes), str(folder),
                 entries, others)
    _estimate(p, pre + scratch + transfer, done, provenance.platform())
    fields = {"size": size,
              "pretrain": sorted((r for r in done if r.kind == "pretrain"),
                                 key=lambda r: (r.task, r.seed)),
              "training": [r for r in done if r.kind != "pretrain"]}
    if "push_gap" in size.variants:
        fields.update(gaps(scratch, transfer, runs.recorded_gap))
    return p, fields


# ----------------------------------------------------------------------------- text

def _pct(x: float | None) -> str:
    return "-" if x is None else f"{100 * x:.0f}%"


def _num(x) -> str:
    return "-" if x is None else f"{x:,}" if isinstance(x, int) else str(x)


def _hours(s: float) -> str:
    return f"{s / 3600:.2f} h"


def _runs(n: int) -> str:
    return f"{n} run" if n == 1 else f"{n} runs"


def text(p: Progress) -> str:
    """The progress as plain text: one line per run, then the totals."""
    counts = {s: sum(e.state == s for e in p.runs)
              for s in (RECORDED, TO_RUN, STALE, FAILED, TRAINING)}
    out = [f"hrl --size {p.size_name}: {counts[RECORDED]} of {_runs(len(p.runs))} recorded "
           f"(records in {p.folder}; code digests: {p.code})", "",
           f"{'run':32} {'state':9} {'episodes':>8} {'to 50%':>7} {'to 90%':>7} "
           f"{'final':>6} {'seconds':>9} {'CPU s':>9}"]
    for e in p.runs:
        out.append(f"{e.key:32} {e.state:9} {_num(e.episodes):>8} {_num(e.to50):>7} "
                   f"{_num(e.to90):>7} {_pct(e.final):>6} {_num(e.seconds):>9} "
                   f"{_num(e.cpu_seconds):>9}" + (f"  ({e.why})" if e.why else ""))
    out.append("")
    if p.others:
        out.append(f"records of no run of this size (other seeds or variants): "
                   f"{', '.join(p.others)}")
    cpu = p.recorded_cpu_seconds
    out.append(f"recorded: {_runs(counts[RECORDED])}, {p.recorded_episodes:,} training "
               f"episodes, {p.recorded_seconds:,} s ({_hours(p.recorded_seconds)}) of one "
               f"core each" + (f", {cpu:,} CPU s ({_hours(cpu)})" if cpu is not None else ""))
    if counts[TRAINING]:
        out.append(f"under way: {_runs(counts[TRAINING])} being trained or stopped part-way, "
                   f"{p.training_episodes:,} training episodes and "
                   f"{p.training_cpu_seconds:,} CPU s at their last checkpoints (a stopped "
                   "one trains on from there when the study is run again)")
    left = counts[TO_RUN] + counts[STALE] + counts[FAILED] + counts[TRAINING] + \
        sum(e.lost for e in p.runs)
    if not left:
        out.append("remaining: nothing; the study is complete")
    elif p.remaining_seconds is None:
        out.append(f"remaining: {_runs(left)}, at most {p.remaining_episodes:,} training "
                   "episodes (no recorded run to estimate their time from)")
    else:
        # CPU time where known: the wall time of runs that shared cores overstates the work
        left_s, what = (p.remaining_seconds, "s") if p.remaining_cpu_seconds is None else \
            (p.remaining_cpu_seconds, "CPU s")
        per = (p.recorded_seconds if cpu is None else cpu) / p.recorded_episodes
        out.append(f"remaining: {_runs(left)}, about {p.remaining_episodes:,} training "
                   f"episodes; estimate {left_s:,} {what} "
                   f"({_hours(left_s)}) of one core each, at the recorded "
                   f"runs' {per:.3f} {what} per training episode (tests included; a pretraining "
                   "counted at its base task's recorded mean length, else at its cap)")
        if p.remaining_here_cpu_seconds is not None:
            here = p.remaining_here_cpu_seconds
            out.append(f"  at this machine's pace ({_runs(p.here_runs)} recorded with its "
                       f"packages and processor: {p.here_cpu_per_episode:.3f} CPU s per "
                       f"training episode): {here:,} CPU s ({_hours(here)}) of one core")
    return "\n".join(out)

