"""The study's runs and their records (:class:`Runs`): a run is reused from its record where
the record is of the same job and code, else trained (:func:`~.hrl_train.train`, one task
each) and recorded as soon as it ends; a pretraining's policy is kept beside its record, and
one that is lost is trained again (:meth:`Runs.all`, ``again``)."""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterable
from dataclasses import replace
from typing import Any

from ..errors import UsageError
from . import provenance
from .base import Context, decode, run_each
from .gap import GapStudy, classifier, gap_study
from .hrl_jobs import Job, Run, line
from .hrl_train import Task, but_cap, code_digest, reached, train
from .store import Records


def same_run(a: dict, b: dict) -> bool:
    """Whether two runs (:class:`Run` as JSON) are one training run: the same length, end and
    tests, rate for rate; only the time they took may differ."""
    def tests(doc: dict) -> list:
        return [doc.get("episodes"), doc.get("error"),
                [{k: v for k, v in t.items() if k != "wall"} if isinstance(t, dict) else t
                 for t in doc.get("history") or []]]
    return tests(a) == tests(b)


def recorded(records: Records, j: Job) -> tuple[dict | None, str | None]:
    """The record of run ``j`` and why a record that is there is not it (Records.check):
    also the record of a job that differs only in its episode cap, if its run is ``j``'s run
    too: it met ``j``'s rate within ``j``'s cap, or ended at ``j``'s cap.  Training does not
    depend on the cap, so raising a study's cap keeps the runs that met their rate, and a run
    cut off at the old cap trains on from its checkpoint (hrl_train._Mark.read)."""
    rec, why = records.check(j.key, j, but_cap)
    if rec is None or rec["job"].get("episodes") == j.episodes:
        return rec, why
    run: Any = rec.get("run")
    n: int | None = None
    try:
        n = int(run["episodes"])
        if n == j.episodes or (n < j.episodes and reached(j, list(run["history"]))):
            return rec, None
    except (TypeError, KeyError, ValueError, AttributeError):
        pass  # a record of another shape: the run reruns
    cap = rec["job"].get("episodes")
    more = (" (cut off at its cap: it trains on from its checkpoint, where there is one)"
            if n is not None and n == cap and n < j.episodes else "")
    return None, f"other settings: episodes {cap!r}, now {j.episodes!r}{more}"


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

    def _run_of(self, key: str) -> dict | None:
        """The run the record of run ``key`` holds, whatever job and code it was made by."""
        store = self.records.store
        rec = store.load_run(self.records.folder, key) if store else None
        run = rec.get("run") if isinstance(rec, dict) else None
        return run if isinstance(run, dict) else None

    def _trained(self, key: str) -> str:
        """Which run the record of run ``key`` holds: a hash of its tests ("unrecorded")."""
        run = self._run_of(key)
        if run is None:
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
        run = self._run_of(key)
        return not isinstance(mark, dict) or run is None or \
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
        tasks = [Task(j, out, self.records.code_of(j)) for j in todo]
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
