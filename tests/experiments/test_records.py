"""The imitation studies resume run by run: each finished run's record (store.Records) is
written as it ends and reused by the next command while its settings and the code digest are
the same; anything else runs it anew."""

from __future__ import annotations

import json
from dataclasses import replace

import pytest

from hsl.experiments import imitation, registry
from hsl.experiments.base import Context
from hsl.experiments.store import Records, Store
from standin_runs import RECORDED_SECONDS, task_run

SIZE = imitation.SIZES["quick"]


class Counted:
    """Stand-ins for two runs: how often each ran; the second raises while ``fail`` is set."""

    def __init__(self):
        self.calls = {"first": 0, "second": 0}
        self.fail = False

    def first(self, sized, task):
        self.calls["first"] += 1
        return task_run(task)

    def second(self, sized, task):
        self.calls["second"] += 1
        if self.fail:
            raise RuntimeError("stopped")
        return task_run(task)

    def study(self, sized):
        return {"runs": [sized.run("first", self.first, "clear_table"),
                         sized.run("second", self.second, "set_table")]}


def _ctx(tmp_path) -> Context:
    return Context(tmp_path / "out", 1, results=tmp_path / "results", size_name="quick")


def test_a_study_stopped_after_its_first_run_keeps_it_and_the_next_command_reuses_it(tmp_path):
    runs = Counted()
    e = imitation.Imitation("clear_table", "1. Clear Table", runs.study)
    runs.fail = True
    with pytest.raises(RuntimeError):
        e.run(_ctx(tmp_path), SIZE)
    folder = tmp_path / "results" / "clear_table" / "quick"
    assert sorted(p.name for p in folder.iterdir()) == ["first.json"]  # no half a record
    runs.fail = False
    res = e.run(_ctx(tmp_path), SIZE)
    assert runs.calls == {"first": 1, "second": 2}  # the first was not run again
    assert [r.task for r in res.runs] == ["clear_table", "set_table"]
    assert res.ran_as.startswith("a resumption: first is reused from its record")
    assert res.run_seconds == 2 * RECORDED_SECONDS  # the two records' sum, reused or not
    # both recorded now: a third command runs nothing and says so
    res = e.run(_ctx(tmp_path), SIZE)
    assert runs.calls == {"first": 1, "second": 2} and "first and second are reused" in res.ran_as
    # another size (here one more order) is another job: both run anew
    e.run(_ctx(tmp_path), replace(SIZE, orders=SIZE.orders + 1))
    assert runs.calls == {"first": 2, "second": 3}


def test_other_code_or_an_unreadable_record_runs_anew(tmp_path, monkeypatch):
    runs = Counted()
    e = imitation.Imitation("clear_table", "1. Clear Table", runs.study)
    e.run(_ctx(tmp_path), SIZE)
    monkeypatch.setattr(imitation, "code_digest", lambda: "other")
    res = e.run(_ctx(tmp_path), SIZE)
    assert runs.calls == {"first": 2, "second": 2} and res.ran_as is None
    (tmp_path / "results" / "clear_table" / "quick" / "second.json").write_text("{")
    e.run(_ctx(tmp_path), SIZE)
    assert runs.calls == {"first": 2, "second": 3}


def test_a_record_holds_what_the_run_depends_on(tmp_path):
    runs = Counted()
    imitation.Imitation("clear_table", "1. Clear Table", runs.study).run(_ctx(tmp_path), SIZE)
    rec = json.loads((tmp_path / "results" / "clear_table" / "quick" / "first.json").read_text())
    assert rec["code"] == imitation.code_digest()
    job = rec["job"]
    assert job["run"] == "first" and job["args"] == ["clear_table"]
    assert job["size"]["orders"] == SIZE.orders and job["size"]["pool"] == SIZE.pool
    assert job["seeds"] == {"clear_table": 0} and job["rules"] == list(imitation.HSL_RULES)
    assert rec["run"] == task_run("clear_table")
    # a Records object reads it back only for the same job and code
    records = Records(_ctx(tmp_path), "clear_table", imitation.code_digest())
    assert records.get("first", job) == rec
    assert records.get("first", {**job, "eval_seed": job["eval_seed"] + 1}) is None
    assert Records(_ctx(tmp_path), "clear_table", "other").get("first", job) is None


@pytest.mark.parametrize("name", ["clear_table", "set_table", "pyramid", "fetch"])
def test_every_run_of_every_imitation_study_is_recorded_and_reused(name, tmp_path, monkeypatch):
    """The studies themselves: each of their runs goes through its record (run functions
    stand in, counting calls), so a second command runs none of them."""
    calls: list[str] = []

    def stand_in(kind):
        def run(sized, *args, **kwargs):
            calls.append(kind)
            if kind == "_zero_shot":
                return {"train_demos": 3, "task": "pyramid5", "not_validated": [],
                        "success": {"successes": 1, "episodes": 2, "errors": 0, "rate": 0.5}}
            task = next(a for a in args if a in imitation.TASK_INDEX)
            return task_run(task)
        run.__name__ = kind
        return run

    for fn in ("_base", "_fetch_transfer", "_zero_shot"):
        monkeypatch.setattr(imitation, fn, stand_in(fn))
    e = registry.EXPERIMENTS[name]
    first = e.run(_ctx(tmp_path), SIZE)
    n = len(calls)
    assert n == len(first.runs) + (first.zero_shot is not None) > 0
    again = e.run(_ctx(tmp_path), SIZE)
    assert len(calls) == n and again.runs == first.runs and again.zero_shot == first.zero_shot
    assert len(list((tmp_path / "results" / name / "quick").iterdir())) == n


@pytest.mark.parametrize("study", ["imitation", "hrl"])
def test_the_code_digest_covers_the_robot_folder_but_not_its_docs(study, tmp_path, monkeypatch):
    from hsl.experiments import hrl
    robots = tmp_path / "robots"
    (robots / "arm").mkdir(parents=True)
    (robots / "arm" / "sim.py").write_text("G = 9.81\n")
    if study == "imitation":
        monkeypatch.setattr(imitation, "robots_dir", lambda: robots)
        code = imitation.code_digest
    else:  # the HRL study's robot folder (--robot; the bundled one by default)
        def code():
            return hrl.code_digest(str(robots))
    before = code()
    (robots / "arm" / "README.md").write_text("notes\n")
    assert code() == before
    (robots / "arm" / "sim.py").write_text("G = 9.8\n")
    assert code() != before


def test_a_record_is_written_whole_or_not_at_all(tmp_path, monkeypatch):
    store = Store(tmp_path)
    store.save_run("s/quick", "a", {"run": 1})
    write_text = type(tmp_path).write_text

    def stopped_half_way(self, text, *args, **kwargs):  # the command killed mid-write
        write_text(self, text[:len(text) // 2])
        raise KeyboardInterrupt

    monkeypatch.setattr(type(tmp_path), "write_text", stopped_half_way)
    with pytest.raises(KeyboardInterrupt):
        store.save_run("s/quick", "a", {"run": 2})
    monkeypatch.undo()
    assert store.load_run("s/quick", "a") == {"run": 1}


def test_an_hrl_run_s_digest_covers_its_own_sketch_not_the_others(tmp_path, monkeypatch):
    """A changed pick-and-place sketch makes the pick runs' records stale, not the push
    runs'; the study gives each record its own sketch's digest."""
    from hsl import bundled
    from hsl.experiments import hrl
    (tmp_path / "rl").mkdir()
    for name in ("fetch_push.hsl", "fetch_pick.hsl"):
        (tmp_path / "rl" / name).write_text(f"# {name}\n")
    monkeypatch.setattr(bundled, "programs_dir", lambda: tmp_path)
    push, pick = (hrl.code_digest(None, n) for n in ("fetch_push.hsl", "fetch_pick.hsl"))
    assert push != pick
    (tmp_path / "rl" / "fetch_pick.hsl").write_text("# fetch_pick.hsl, changed\n")
    assert hrl.code_digest(None, "fetch_push.hsl") == push
    assert hrl.code_digest(None, "fetch_pick.hsl") != pick
    # the study's records: each job's own sketch's digest
    runs = hrl.Runs(_ctx(tmp_path / "out"))
    pre, _, _ = hrl.jobs(hrl.SIZES["paper"])
    by_task = {j.task: runs.records.code_of(j) for j in pre}
    assert by_task == {"push": push, "pick_and_place": hrl.code_digest(None, "fetch_pick.hsl")}


def test_a_kept_file_reads_back_whole_and_a_damaged_or_oversized_one_is_refused(tmp_path,
                                                                              monkeypatch):
    ctx = Context(tmp_path / "out", 1, results=tmp_path / "results", size_name="paper")
    records = Records(ctx, "hrl", "code")
    assert records.kept("p.policy.json") is None and not records.is_kept("p.policy.json")
    data = json.dumps({"W0": [[0.125] * 64] * 64}).encode()
    records.keep("p.policy.json", data)
    path = tmp_path / "results" / "hrl" / "paper" / "kept" / "p.policy.json.xz"
    assert records.is_kept("p.policy.json") and path.stat().st_size < len(data)
    assert records.kept("p.policy.json") == data
    # not a record: the study's run list does not see it
    assert records.keys() == []
    path.write_bytes(path.read_bytes()[:-20])  # cut short
    assert records.kept("p.policy.json") is None
    records.keep("p.policy.json", data)
    monkeypatch.setattr(Records, "KEPT_MAX", len(data) - 1)  # a bomb, as far as it can tell
    assert records.kept("p.policy.json") is None
