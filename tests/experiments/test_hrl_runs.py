"""hrl_runs.Runs: a study's runs reused from their records, a pretraining's policy kept with its
record and trained again where it is lost, each run recorded as it ends."""

from __future__ import annotations

import json
from dataclasses import replace

import pytest

from hsl.experiments import hrl, hrl_runs
from hsl.experiments.base import encode
from hsl.experiments.store import Store
from standin_runs import hrl_context, hrl_run


def test_finished_runs_are_reused_from_their_records_and_the_rest_run(tmp_path, monkeypatch):
    size = replace(hrl.SIZES["scaled"], seeds=3, variants=("push_gap",))
    _, scratch, _ = hrl.jobs(size)
    store = Store(tmp_path / "results")
    store.save_run("hrl/scaled", scratch[1].key,
                   {"job": encode(scratch[1]), "code": hrl.code_digest(None, scratch[1].program),
                    "run": encode(hrl_run("scratch", "push_gap", 1))})
    ran = []

    def train(task):
        ran.append(task.job)
        return encode(hrl_run(task.job.kind, task.job.task, task.job.seed))

    monkeypatch.setattr(hrl_runs, "train", train)
    runs = hrl.Runs(hrl_context(tmp_path))
    out = runs.all(scratch)
    assert [j.seed for j in ran] == [0, 2] and [r.seed for r in out] == [0, 1, 2]
    assert out[1].reused and not out[0].reused
    # each run's record is written as it ends, so the next sitting reuses all three
    assert sorted(p.name for p in (tmp_path / "results" / "hrl" / "scaled").iterdir()) == \
        [f"{j.key}.json" for j in scratch]
    ran.clear()
    assert [r.reused for r in hrl.Runs(hrl_context(tmp_path)).all(scratch)] == [True] * 3 and not ran
    # a record of other settings, or of another version of the agent, is not this run's
    other = [replace(j, episodes=j.episodes + 1) for j in scratch]
    hrl.Runs(hrl_context(tmp_path)).all(other)
    assert len(ran) == 3
    ran.clear()
    monkeypatch.setattr(hrl_runs, "code_digest", lambda robot_dir=None, program=None: "other")
    hrl.Runs(hrl_context(tmp_path)).all(scratch)
    assert len(ran) == 3


def test_a_raised_cap_keeps_the_runs_that_met_their_rate_and_trains_on_the_rest(
        tmp_path, monkeypatch):
    from hsl.experiments import hrl_progress
    from standin_runs import hrl_record
    size = replace(hrl.SIZES["paper"], seeds=2, variants=("push_gate",))
    pre, _, _ = hrl.jobs(size)  # push pretraining, seeds 0 and 1: to 90%, at most 4,000
    store = Store(tmp_path / "results")
    code = hrl.code_digest(None, pre[0].program)
    # seed 0 met its rate at 2,000 episodes; seed 1 ended at its cap at 60%
    met = hrl_record(pre[0], code, [0.5, 0.95], every=1000)
    cut = hrl_record(pre[1], code, [0.3, 0.5, 0.6, 0.6], every=1000)
    for j, rec in zip(pre, (met, cut)):
        store.save_run("hrl/paper", j.key, rec)
    ran = []

    def train(task):
        ran.append(task.job)
        return encode(hrl_run(task.job.kind, task.job.task, task.job.seed, episodes=6000))

    monkeypatch.setattr(hrl_runs, "train", train)
    raised = [replace(j, episodes=6000) for j in pre]
    ctx = hrl_context(tmp_path, "paper")
    _, why = hrl.recorded(hrl.Runs(ctx).records, raised[1])
    assert why is not None and "episodes 4000, now 6000" in why and "trains on" in why
    entries = {e.key: e for e in hrl_progress.progress(ctx, replace(size, pretrain=6000))[0].runs}
    assert [entries[j.key].state for j in pre] == [hrl_progress.RECORDED, hrl_progress.STALE]
    out = hrl.Runs(ctx).all(raised)
    assert [j.seed for j in ran] == [1] and out[0].reused and out[0].episodes == 2000
    # a cap below where seed 0 met its rate: its run would have been cut off before
    ran.clear()
    hrl.Runs(ctx).all([replace(pre[0], episodes=1500)])
    assert [j.seed for j in ran] == [0]


def test_a_transfer_run_is_not_reused_once_its_pretraining_holds_another_run(
        tmp_path, monkeypatch):
    from standin_runs import hrl_record
    size = replace(hrl.SIZES["paper"], seeds=1, variants=("push_gate",))
    pre, _, transfer = hrl.jobs(size)
    store, ctx = Store(tmp_path / "results"), hrl_context(tmp_path, "paper")
    code = hrl.code_digest(None, pre[0].program)
    store.save_run("hrl/paper", pre[0].key, hrl_record(pre[0], code, [0.5, 0.95], every=1000))
    work = hrl.Runs(ctx).work
    work.mkdir(parents=True)
    (work / f"{pre[0].key}.policy.json").write_text("{}")
    ran = []

    def train(task):
        ran.append(task.job)
        return encode(hrl_run(task.job.kind, task.job.task, task.job.seed))

    monkeypatch.setattr(hrl_runs, "train", train)
    hrl.Runs(ctx).all(transfer)
    hrl.Runs(ctx).all(transfer)
    assert ran == transfer  # recorded once, then reused
    # the pretraining trained on past a raised cap: its policy is another one now
    store.save_run("hrl/paper", pre[0].key,
                   hrl_record(pre[0], code, [0.5, 0.8, 0.95], every=1000))
    _, why = hrl.recorded(hrl.Runs(ctx).records, transfer[0])
    assert why is not None and why.startswith("other code") and pre[0].key in why
    hrl.Runs(ctx).all(transfer)
    assert ran == transfer * 2


def test_a_transfer_run_without_its_pretrained_policy_says_what_to_do(tmp_path, capsys):
    from hsl.errors import UsageError
    size = replace(hrl.SIZES["scaled"], seeds=1, variants=("push_gate",))
    _, _, transfer = hrl.jobs(size)
    with pytest.raises(UsageError, match="pretrain_push_0"):
        hrl.Runs(hrl_context(tmp_path)).all(transfer)


def test_a_pretrainings_policy_is_kept_with_its_record_for_a_later_sitting_elsewhere(
        tmp_path, monkeypatch):
    """The working folder is gone (another machine): the transfer run still starts from the
    very policy its pretraining made, restored from the copy kept beside the record."""
    import shutil
    size = replace(hrl.SIZES["paper"], seeds=1, variants=("push_gate",))
    pre, _, transfer = hrl.jobs(size)
    ctx = hrl_context(tmp_path, "paper")
    policy = b'{"skills": {"MoveCube": "trained"}}'
    seen = []

    def train(task):
        work = tmp_path / "out" / "hrl"
        if task.job.kind == "pretrain":
            (work / f"{task.job.key}.policy.json").write_bytes(policy)
        for k in task.job.init:
            seen.append((work / f"{k}.policy.json").read_bytes())
        return encode(hrl_run(task.job.kind, task.job.task, task.job.seed))

    monkeypatch.setattr(hrl_runs, "train", train)
    (tmp_path / "out" / "hrl").mkdir(parents=True)
    hrl.Runs(ctx).all(pre)
    shutil.rmtree(tmp_path / "out")
    hrl.Runs(ctx).all(transfer)
    assert seen == [policy]
    # a pretraining recorded before copies were kept: kept when a sitting finds its policy
    (tmp_path / "results" / "hrl" / "paper" / "kept" / f"{pre[0].key}.policy.json.xz").unlink()
    hrl.Runs(ctx).all(pre)
    assert hrl.Runs(ctx).records.kept(f"{pre[0].key}.policy.json") == policy


@pytest.mark.parametrize("again_the_same", [True, False])
def test_a_pretraining_whose_policy_is_lost_is_trained_again_before_its_transfer_runs(
        tmp_path, monkeypatch, again_the_same):
    """Recorded before policies were kept, on a machine whose working folder is gone: the
    study trains the pretraining again before the transfer runs that need it.  Training is
    seeded, so it is the run of its record (its wall times aside): the record, and the
    transfer run recorded from it, stay; a run that differs replaces the record, and that
    transfer run, made from a policy that is gone, runs again."""
    size = replace(hrl.SIZES["paper"], seeds=1, variants=("push_gate", "push_gap"))
    pre, scratch, transfer = hrl.jobs(size)
    ctx = hrl_context(tmp_path, "paper")
    runs = hrl.Runs(ctx)
    runs.records.put(pre[0].key, pre[0], run=encode(hrl_run("pretrain", "push", 0, ok_at=150)))
    gate = next(t for t in transfer if t.task == "push_gate")
    runs.records.put(gate.key, gate, run=encode(hrl_run("transfer", "push_gate", 0)))
    record = runs.records.store.run_path(runs.records.folder, pre[0].key)
    before = record.read_bytes()
    ran: list[str] = []

    def train(task):
        j, work = task.job, tmp_path / "out" / "hrl"
        ran.append(j.key)
        for k in j.init:
            assert (work / f"{k}.policy.json").read_text() == "trained"
        if j.kind != "pretrain":
            return encode(hrl_run(j.kind, j.task, j.seed))
        (work / f"{j.key}.policy.json").write_text("trained")
        r = hrl_run("pretrain", "push", 0, ok_at=150 if again_the_same else 100)
        return encode(replace(r, history=[replace(t, wall=t.episode / 10) for t in r.history],
                              policy="again.json"))

    monkeypatch.setattr(hrl_runs, "train", train)
    monkeypatch.setattr(hrl_runs, "gap_study", lambda *a, **k: hrl.GapStudy(
        1, {"success": 1, "fell": 0, "other": 0}, {"bridge": 1, "gap": 0, "not": 0}))
    assert hrl.Runs(ctx).lost(pre, transfer) == pre
    # a sitting stopped while it trained it again left a part-way policy: not the record's,
    # so neither kept nor started from
    work = tmp_path / "out" / "hrl"
    work.mkdir(parents=True)
    (work / f"{pre[0].key}.policy.json").write_text("part-way")
    (work / f"{pre[0].key}.job.json").write_text(json.dumps({"episode": 50}))
    hrl.Runs(ctx).all(pre)
    assert not hrl.Runs(ctx).records.is_kept(f"{pre[0].key}.policy.json")
    assert hrl.Runs(ctx).lost(pre, transfer) == pre
    said: list[str] = []
    res = hrl.study(replace(ctx, log=said.append), size)
    assert any(("the same run as its record" if again_the_same else
                "its tests differ from its record's (the record does not say what computed "
                "it)") in s for s in said)
    gap = next(t for t in transfer if t.task == "push_gap")
    assert ran[0] == pre[0].key and ran[-1] == gap.key
    assert (gate.key in ran) == (not again_the_same)
    assert (record.read_bytes() == before) == again_the_same
    # the result holds the recorded run, or the new one that replaced it
    assert res["pretrain"][0].policy == ("p.json" if again_the_same else "again.json")
    assert hrl.Runs(ctx).records.kept(f"{pre[0].key}.policy.json") == b"trained"
    assert hrl.Runs(ctx).lost(pre, transfer) == []


def test_same_run_sets_wall_times_aside():
    a = encode(hrl_run("pretrain", "push", 0, ok_at=100))
    b = encode(replace(hrl_run("pretrain", "push", 0, ok_at=100), seconds=7.0))
    b["history"][1]["wall"] = 12.5
    assert hrl.same_run(a, b)
    b["history"][2]["success"] = 0.9
    assert not hrl.same_run(a, b)
    assert not hrl.same_run(a, {**a, "episodes": 200})


def test_each_run_is_recorded_as_it_ends_so_a_stopped_round_keeps_it(tmp_path, monkeypatch):
    """Runs come back in the order they end (the second job first here); the round is
    stopped after that one: its record is kept, the unfinished run has none."""
    js = [hrl.Job("scratch", "toy_reach.hsl", "reach", seed, 4, 16, 2, 8, 2, 2) for seed in (0, 1)]
    done = encode(replace(hrl_run("scratch", "reach", 1), program="toy_reach.hsl"))

    def second_then_stop(fn, items, jobs):
        assert [t.job for t in items] == js
        yield 1, done
        raise KeyboardInterrupt

    monkeypatch.setattr(hrl_runs, "run_each", second_then_stop)
    runs = hrl.Runs(hrl_context(tmp_path))
    with pytest.raises(KeyboardInterrupt):
        runs.all(js)
    assert runs.reused(js[1]) is not None and runs.reused(js[0]) is None


def test_a_push_gap_study_recorded_by_another_classifier_is_made_again(tmp_path,
                                                                      monkeypatch):
    size = replace(hrl.SIZES["paper"], seeds=1, variants=("push_gap",))
    _, scratch, _ = hrl.jobs(size)
    runs = hrl.Runs(hrl_context(tmp_path, "paper"))
    made = []

    def gap_study(*a, **k):
        made.append(1)
        return hrl.GapStudy(1, {"success": 1, "fell": 0, "other": 0},
                            {"bridge": 0, "gap": 1, "not": 0})
    monkeypatch.setattr(hrl_runs, "gap_study", gap_study)
    runs.gap(scratch[0], critic=False)
    runs.gap(scratch[0], critic=False)
    assert len(made) == 1  # recorded, then reused
    monkeypatch.setattr(hrl_runs, "classifier", lambda: "another")
    runs.gap(scratch[0], critic=False)
    assert len(made) == 2
