"""`hsl experiment hrl`: the study's runs (resumed run by run from their records), its summary
and section, --quick end to end (CI)."""

from __future__ import annotations

import json
from dataclasses import replace

import pytest

from hsl.experiments import hrl, hrl_report, hrl_runs
from hsl.experiments.base import Context, encode
from hsl.experiments.store import Store
from standin_runs import TRAINING_SECONDS, standin_clock


def test_episodes_to_fifty_percent():
    hist = [hrl.Test(e, rate, {}, 0.0) for e, rate in ((100, 0.2), (200, 0.5), (300, 0.9))]
    assert hrl.episodes_to(hist) == 200
    assert hrl.episodes_to(hist, shift=2200) == 2400
    assert hrl.episodes_to(hist[:1]) is None


def test_the_paper_size_is_the_full_protocol_on_all_four_variants():
    size = hrl.SIZES["paper"]
    pre, scratch, transfer = hrl.jobs(size)
    assert {j.task for j in pre} == {"push", "pick_and_place"}
    assert len(pre) == 2 * size.pretrain_seeds and size.seeds == size.pretrain_seeds == 5
    assert all(j.until == 0.9 and j.until_skill is None for j in pre)
    # to 90% with a cap per base task (the paper's agent: 2,200 and 5,500 episodes)
    assert {(j.task, j.episodes) for j in pre} == {("push", 4000), ("pick_and_place", 12000)}
    for kind in (scratch, transfer):
        assert {j.task for j in kind} == set(hrl.ALL) and len(kind) == 4 * size.seeds
        assert all(j.episodes == 5000 for j in kind)
    assert (size.test_episodes, size.test_every) == (50, 100)
    # hsl train's defaults (the paper's settings) on its sketches, nothing overridden
    assert all((j.batch, j.updates, j.warmup, j.agent) == (0, 0, 0, "default") and
               j.program in ("fetch_push.hsl", "fetch_pick.hsl") for j in pre + transfer)
    # every transfer run starts from its own base task's pretraining of its seed
    gate = next(j for j in transfer if j.task == "pick_and_place_wall" and j.seed == 3)
    assert gate.init == ("pretrain_pick_and_place_3",)
    # one seed of pick and place alone: one pretraining, not the size's five
    one = replace(size, seeds=1, variants=("pick_and_place_wall", "pick_and_place_table"))
    pre, scratch, transfer = hrl.jobs(one)
    assert [j.key for j in pre] == ["pretrain_pick_and_place_0"] and len(transfer) == 2


def _run(kind, task, seed, ok_at=None, episodes=150):
    h = [hrl.Test(e, 1.0 if ok_at and e >= ok_at else 0.0, {hrl.LOW: 0.5}, 0.0)
         for e in (50, 100, 150)]
    return hrl.Run(kind, task, seed, [], "fetch_push.hsl", "p.json", episodes, h, None, 1.0)


def _result(size, pre, training, **extra) -> hrl.HrlResult:
    return hrl.HrlResult(experiment="hrl", title="5. HAC", command="hsl experiment hrl",
                         size_name="test", seconds=1.0, run_seconds=7200.0, size=size,
                         pretrain=pre, training=training, **extra)


def test_summary_and_table_compare_transfer_with_scratch():
    size = replace(hrl.SIZES["scaled"], seeds=2, pretrain_seeds=2, variants=("push_gate",))
    pre = [replace(_run("pretrain", "push", s), episodes=300) for s in range(2)]
    runs = [_run("scratch", "push_gate", 0), _run("scratch", "push_gate", 1, 150),
            _run("transfer", "push_gate", 0, 50), _run("transfer", "push_gate", 1, 100)]
    res = _result(size, pre, runs)
    summ = hrl_report.summary(res)["push_gate"]
    assert summ["scratch"] == [None, 150] and summ["transfer"] == [50, 100]
    assert summ["transfer_with_pretraining"] == [350, 400]
    row = next(line for line in hrl_report.table(res) if line.startswith("| push_gate"))
    assert "75 (2/2 seeds)" in row and "150 (1/2 seeds)" in row and "3,300 / 4,900" in row


def test_a_result_survives_json_and_the_section_is_built_from_it_alone(tmp_path):
    size = replace(hrl.SIZES["scaled"], seeds=1, variants=("push_gate",))
    res = _result(size, [_run("pretrain", "push", 0)],
                  [_run("scratch", "push_gate", 0), _run("transfer", "push_gate", 0, 100)])
    back = hrl.HrlResult.from_json(json.loads(json.dumps(res.to_json())))
    assert back == res
    names = hrl_report.figures(back, tmp_path)
    assert names == [hrl_report.FIG5, hrl_report.FIG6]
    assert all((tmp_path / n).stat().st_size > 1000 for n in names)
    text = hrl_report.section(back)
    assert "| push_gate | 150 | 100 (1/1 seeds)" in text and "![](img/hrl_fig6.png)" in text


def _ctx(tmp_path, size_name="scaled"):
    return Context(tmp_path / "out", 1, results=tmp_path / "results", size_name=size_name)


def test_finished_runs_are_reused_from_their_records_and_the_rest_run(tmp_path, monkeypatch):
    size = replace(hrl.SIZES["scaled"], seeds=3, variants=("push_gap",))
    _, scratch, _ = hrl.jobs(size)
    store = Store(tmp_path / "results")
    store.save_run("hrl/scaled", scratch[1].key,
                   {"job": encode(scratch[1]), "code": hrl.code_digest(None, scratch[1].program),
                    "run": encode(_run("scratch", "push_gap", 1))})
    ran = []

    def train(task):
        ran.append(task.job)
        return encode(_run(task.job.kind, task.job.task, task.job.seed))

    monkeypatch.setattr(hrl_runs, "train", train)
    runs = hrl.Runs(_ctx(tmp_path))
    out = runs.all(scratch)
    assert [j.seed for j in ran] == [0, 2] and [r.seed for r in out] == [0, 1, 2]
    assert out[1].reused and not out[0].reused
    # each run's record is written as it ends, so the next sitting reuses all three
    assert sorted(p.name for p in (tmp_path / "results" / "hrl" / "scaled").iterdir()) == \
        [f"{j.key}.json" for j in scratch]
    ran.clear()
    assert [r.reused for r in hrl.Runs(_ctx(tmp_path)).all(scratch)] == [True] * 3 and not ran
    # a record of other settings, or of another version of the agent, is not this run's
    other = [replace(j, episodes=j.episodes + 1) for j in scratch]
    hrl.Runs(_ctx(tmp_path)).all(other)
    assert len(ran) == 3
    ran.clear()
    monkeypatch.setattr(hrl_runs, "code_digest", lambda robot_dir=None, program=None: "other")
    hrl.Runs(_ctx(tmp_path)).all(scratch)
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
        return encode(_run(task.job.kind, task.job.task, task.job.seed, episodes=6000))

    monkeypatch.setattr(hrl_runs, "train", train)
    raised = [replace(j, episodes=6000) for j in pre]
    ctx = _ctx(tmp_path, "paper")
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
    store, ctx = Store(tmp_path / "results"), _ctx(tmp_path, "paper")
    code = hrl.code_digest(None, pre[0].program)
    store.save_run("hrl/paper", pre[0].key, hrl_record(pre[0], code, [0.5, 0.95], every=1000))
    work = hrl.Runs(ctx).work
    work.mkdir(parents=True)
    (work / f"{pre[0].key}.policy.json").write_text("{}")
    ran = []

    def train(task):
        ran.append(task.job)
        return encode(_run(task.job.kind, task.job.task, task.job.seed))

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


def test_a_later_sitting_runs_each_variants_transfer_runs_beside_its_scratch_runs(
        tmp_path, monkeypatch):
    """With a pretraining recorded, its transfer runs need not wait for every scratch run:
    each variant's runs go seed by seed, scratch then transfer, so a variant's comparison is
    complete early; those waiting for a pretraining still to train come after it.  The
    result lists the runs in the order of hrl.jobs() however they ran."""
    size = replace(hrl.SIZES["paper"], seeds=2, variants=("push_gate", "push_gap"))
    pre, scratch, transfer = hrl.jobs(size)
    ctx = _ctx(tmp_path, "paper")
    runs = hrl.Runs(ctx)
    runs.records.put(pre[0].key, pre[0], run=encode(_run("pretrain", "push", 0)))
    ran: list[str] = []

    def train(task):
        ran.append(task.job.key)
        (tmp_path / "out" / "hrl" / f"{task.job.key}.policy.json").write_text("{}")
        return encode(_run(task.job.kind, task.job.task, task.job.seed))

    monkeypatch.setattr(hrl_runs, "train", train)
    monkeypatch.setattr(hrl_runs, "gap_study", lambda *a, **k: hrl.GapStudy(
        1, {"success": 1, "fell": 0, "other": 0}, {"bridge": 1, "gap": 0, "not": 0}))
    (tmp_path / "out" / "hrl").mkdir(parents=True)
    (tmp_path / "out" / "hrl" / "pretrain_push_0.policy.json").write_text("{}")
    res = hrl.study(ctx, size)
    assert ran == ["pretrain_push_1",
                   "scratch_push_gate_0", "transfer_push_gate_0", "scratch_push_gate_1",
                   "scratch_push_gap_0", "transfer_push_gap_0", "scratch_push_gap_1",
                   # these two start from pretrain_push_1, trained in the first round
                   "transfer_push_gate_1", "transfer_push_gap_1"]
    assert [(r.kind, r.task, r.seed) for r in res["training"]] == \
        [(j.kind, j.task, j.seed) for j in scratch + transfer]
    assert [r.seed for r in res["pretrain"]] == [0, 1] and res["pretrain"][0].reused


def test_a_later_sitting_studies_push_gaps_policies_before_the_rest_trains(
        tmp_path, monkeypatch):
    """Every Push-Gap run recorded and its policy at hand: the cube paths and the critic are
    recorded before the first other run trains, so a partial report has them."""
    size = replace(hrl.SIZES["paper"], seeds=1, variants=("push_gap", "push_gate"))
    pre, scratch, transfer = hrl.jobs(size)
    ctx = _ctx(tmp_path, "paper")
    runs = hrl.Runs(ctx)
    (tmp_path / "out" / "hrl").mkdir(parents=True)
    for j in pre + [j for j in scratch + transfer if j.task == "push_gap"]:
        runs.records.put(j.key, j, run=encode(_run(j.kind, j.task, j.seed)))
        (tmp_path / "out" / "hrl" / f"{j.key}.policy.json").write_text("{}")
    studied: list[tuple[str, bool]] = []

    def gap_study(policy, *a, critic, **k):
        studied.append((policy.name, critic))
        return hrl.GapStudy(1, {"success": 1, "fell": 0, "other": 0},
                            {"bridge": 1, "gap": 0, "not": 0})

    def train(task):
        assert sorted(studied) == [("scratch_push_gap_0.policy.json", False),
                                   ("transfer_push_gap_0.policy.json", True)]
        return encode(_run(task.job.kind, task.job.task, task.job.seed))

    monkeypatch.setattr(hrl_runs, "gap_study", gap_study)
    monkeypatch.setattr(hrl_runs, "train", train)
    res = hrl.study(ctx, size)
    assert len(studied) == 2  # the study's end reused the recorded studies
    assert res["push_gap_ends"]["transfer"].crossed["bridge"] == 1


def test_a_transfer_run_without_its_pretrained_policy_says_what_to_do(tmp_path, capsys):
    from hsl.errors import UsageError
    size = replace(hrl.SIZES["scaled"], seeds=1, variants=("push_gate",))
    _, _, transfer = hrl.jobs(size)
    with pytest.raises(UsageError, match="pretrain_push_0"):
        hrl.Runs(_ctx(tmp_path)).all(transfer)


def test_a_pretrainings_policy_is_kept_with_its_record_for_a_later_sitting_elsewhere(
        tmp_path, monkeypatch):
    """The working folder is gone (another machine): the transfer run still starts from the
    very policy its pretraining made, restored from the copy kept beside the record."""
    import shutil
    size = replace(hrl.SIZES["paper"], seeds=1, variants=("push_gate",))
    pre, _, transfer = hrl.jobs(size)
    ctx = _ctx(tmp_path, "paper")
    policy = b'{"skills": {"MoveCube": "trained"}}'
    seen = []

    def train(task):
        work = tmp_path / "out" / "hrl"
        if task.job.kind == "pretrain":
            (work / f"{task.job.key}.policy.json").write_bytes(policy)
        for k in task.job.init:
            seen.append((work / f"{k}.policy.json").read_bytes())
        return encode(_run(task.job.kind, task.job.task, task.job.seed))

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
    ctx = _ctx(tmp_path, "paper")
    runs = hrl.Runs(ctx)
    runs.records.put(pre[0].key, pre[0], run=encode(_run("pretrain", "push", 0, ok_at=150)))
    gate = next(t for t in transfer if t.task == "push_gate")
    runs.records.put(gate.key, gate, run=encode(_run("transfer", "push_gate", 0)))
    record = runs.records.store.run_path(runs.records.folder, pre[0].key)
    before = record.read_bytes()
    ran: list[str] = []

    def train(task):
        j, work = task.job, tmp_path / "out" / "hrl"
        ran.append(j.key)
        for k in j.init:
            assert (work / f"{k}.policy.json").read_text() == "trained"
        if j.kind != "pretrain":
            return encode(_run(j.kind, j.task, j.seed))
        (work / f"{j.key}.policy.json").write_text("trained")
        r = _run("pretrain", "push", 0, ok_at=150 if again_the_same else 100)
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
    a = encode(_run("pretrain", "push", 0, ok_at=100))
    b = encode(replace(_run("pretrain", "push", 0, ok_at=100), seconds=7.0))
    b["history"][1]["wall"] = 12.5
    assert hrl.same_run(a, b)
    b["history"][2]["success"] = 0.9
    assert not hrl.same_run(a, b)
    assert not hrl.same_run(a, {**a, "episodes": 200})


def test_each_run_is_recorded_as_it_ends_so_a_stopped_round_keeps_it(tmp_path, monkeypatch):
    """Runs come back in the order they end (the second job first here); the round is
    stopped after that one: its record is kept, the unfinished run has none."""
    js = [hrl.Job("scratch", "toy_reach.hsl", "reach", seed, 4, 16, 2, 8, 2, 2) for seed in (0, 1)]
    done = encode(replace(_run("scratch", "reach", 1), program="toy_reach.hsl"))

    def second_then_stop(fn, items, jobs):
        assert [t.job for t in items] == js
        yield 1, done
        raise KeyboardInterrupt

    monkeypatch.setattr(hrl_runs, "run_each", second_then_stop)
    runs = hrl.Runs(_ctx(tmp_path))
    with pytest.raises(KeyboardInterrupt):
        runs.all(js)
    assert runs.reused(js[1]) is not None and runs.reused(js[0]) is None


def test_report_only_rebuilds_the_section_without_training(tmp_path, monkeypatch, capsys):
    from hsl.cli.main import main
    docs = tmp_path / "docs"
    assert main(["experiment", "hrl", "--report-only", "--docs", str(docs)]) == 2
    assert "no results of hsl experiment hrl" in capsys.readouterr().err
    size = replace(hrl.SIZES["scaled"], seeds=1, variants=("push_gate",))
    res = _result(size, [_run("pretrain", "push", 0)],
                  [_run("scratch", "push_gate", 0), _run("transfer", "push_gate", 0, 100)])
    Store(docs / "results").save("hrl", res)
    monkeypatch.setattr(hrl, "study", lambda *a, **k: pytest.fail("--report-only trained"))
    assert main(["experiment", "hrl", "--report-only", "--docs", str(docs)]) == 0
    text = (docs / "results.md").read_text()
    assert "| push_gate | 150 | 100 (1/1 seeds)" in text
    assert "(1.0 s; its runs 7200.0 s, one core each, test)" in text  # what reused runs cost
    assert (docs / "img" / "hrl_fig6.png").exists()


@pytest.mark.slow
def test_quick_trains_the_push_action_level(tmp_path, capsys, monkeypatch):
    pytest.importorskip("jax")
    from hsl.cli.main import main
    standin_clock(monkeypatch)
    assert main(["experiment", "hrl", "--quick", "--out", str(tmp_path),
                 "--docs", str(tmp_path / "docs")]) == 0
    # --quick is the pretraining on push alone: both levels of fetch_push.hsl
    doc = json.loads((tmp_path / "quick" / "hrl" / "pretrain_push_0.policy.json").read_text())
    for skill in ("Top", "MoveCube"):
        rep = doc["skills"][skill]["report"]
        # trained by HAC: each level has been updated, and its test rate is recorded
        assert rep["updates"] > 0 and 0.0 <= rep["reached"] <= 1.0
    assert rep["episodes"] == hrl.SIZES["quick"].pretrain or rep["reached"] >= 0.9
    rec = json.loads((tmp_path / "docs" / "results" / "hrl" / "quick" /
                      "pretrain_push_0.json").read_text())
    assert rec["run"]["history"] and rec["job"]["episodes"] == hrl.SIZES["quick"].pretrain
    # what the run cost: its worker's clocks (stand-ins) across its training
    assert rec["run"]["cpu_seconds"] == rec["run"]["seconds"] == TRAINING_SECONDS
    # and what computed it, should it not repeat elsewhere
    assert rec["run"]["platform"]["jax"] and "numpy" in rec["run"]["platform"]
    assert "pretraining push seed 0" in (tmp_path / "docs" / "results.md").read_text()


def test_crossing_tells_the_bridge_from_a_skip_over_the_gap():
    start, goal = (1.45, 0.62, 0.425), (1.40, 0.86, 0.425)
    bridge = [start, (1.45, 0.72, 0.425), (1.44, 0.78, 0.43), goal]
    skip = [start, (1.30, 0.68, 0.43), (1.28, 0.74, 0.50), (1.30, 0.82, 0.44), goal]
    fell = [start, (1.30, 0.72, 0.41), (1.29, 0.75, 0.03)]
    gap = (0.70, 0.80, 1.36, 0.40)
    assert hrl.crossing(bridge, gap) == "bridge"
    assert hrl.crossing(skip, gap) == "gap"
    assert hrl.crossing(fell, gap) == "not" and hrl.crossing([start], gap) == "not"
    # the cube half a cube short of the bridge's start still rests on it
    assert hrl.crossing([start, (1.34, 0.75, 0.425), goal], gap) == "bridge"
    # a skip at 1 m/s, observed every 4 cm: it dips 1.1 cm over the hole, lands tilted on
    # the far side (a trained agent's, Push-Gap's first held-out episode); and a dip that
    # ends in the hole is a fall
    dipped = [(1.33, 0.67, 0.425), (1.326, 0.711, 0.427), (1.327, 0.748, 0.423),
              (1.328, 0.774, 0.414), (1.337, 0.8, 0.433)]
    gap2 = (0.7175, 0.7825, 1.42, 0.40)
    assert hrl.crossing(dipped, gap2) == "gap"
    assert hrl.crossing(dipped[:-1] + [(1.33, 0.76, 0.39)], gap2) == "not"


def test_a_push_gap_study_recorded_by_another_classifier_is_made_again(tmp_path,
                                                                      monkeypatch):
    size = replace(hrl.SIZES["paper"], seeds=1, variants=("push_gap",))
    _, scratch, _ = hrl.jobs(size)
    runs = hrl.Runs(_ctx(tmp_path, "paper"))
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


def test_cube_path_reads_the_observations_of_a_trace():
    from hsl.demos.format import Step
    obs = tuple(float(i) for i in range(10))
    steps = [Step("Top", (), 0, None, (), "Observe", ()),
             Step("Top", (), 1, "Observe", obs, "MoveCube", (1.0, 2.0, 3.0)),
             Step("MoveCube", (1.0, 2.0, 3.0), 0, None, (), "Observe", ()),
             Step("MoveCube", (1.0, 2.0, 3.0), 1, "Observe", obs[::-1], "Move", (0, 0, 0, 0))]
    path = hrl.cube_path(steps, "Observe", (3, 4, 5))
    assert [p.tolist() for p in path] == [[3.0, 4.0, 5.0], [6.0, 5.0, 4.0]]


def test_push_gap_counts_are_summed_over_seeds_and_reported():
    one = hrl.GapStudy(20, {"success": 5, "fell": 10, "other": 5},
                       {"bridge": 8, "gap": 1, "not": 11})
    two = hrl.GapStudy(20, {"success": 2, "fell": 3, "other": 15},
                       {"bridge": 4, "gap": 0, "not": 16})
    total = hrl.sum_counts([one, two])
    assert (total.episodes, total.ends, total.crossed) == (
        40, {"success": 7, "fell": 13, "other": 20}, {"bridge": 12, "gap": 1, "not": 27})
    res = _result(replace(hrl.SIZES["scaled"], variants=()), [], [], push_gap=one,
                  push_gap_ends={"transfer": total, "scratch": two})
    md = "\n".join(hrl_report._gap(res))
    assert "over the bridge in 8, skipped over the gap beside it in 1" in md
    assert "every transferred agent (40 held-out episodes in all): 7 on the goal" in md
    assert "on the goal all the same" not in md  # studies recorded before it was counted
    held = [replace(g, success_by={"bridge": 1, "gap": 0, "not": n}) for g, n in
            ((one, 3), (two, 1))]
    assert hrl.sum_counts(held).success_by == {"bridge": 2, "gap": 0, "not": 4}
    assert hrl.sum_counts([held[0], two]).success_by is None
    res = replace(res, push_gap=held[0])
    assert "not at all in 11 (3 of them on the goal all the same: the cube held on the " \
        "gap's far edge" in "\n".join(hrl_report._gap(res))


def test_each_size_trains_the_agent_it_names(monkeypatch, tmp_path):
    """paper: hsl train's defaults; scaled: the defaults of before (hsl.rl.config.BEFORE) and
    Top's budget 5, what produced the stored result; quick: the defaults, cheaper."""
    pytest.importorskip("jax")
    import hsl.rl.trainer as T
    from hsl.rl.config import BEFORE, HacConfig
    seen = {}

    class Fake:
        def __init__(self, program, task, robot, cfg, **kw):
            seen[name] = (cfg, program.path)
            self.episode, self.history = 0, []

        def train(self, *args, **kw):
            return T.TrainResult(0)
    monkeypatch.setattr(T, "Trainer", Fake)
    for name in ("paper", "scaled", "quick"):
        push = next(j for j in hrl.jobs(hrl.SIZES[name])[0] if j.task == "push")
        hrl.train(hrl.Task(push, str(tmp_path)))
    assert seen["paper"][0] == HacConfig() and seen["paper"][1].endswith("fetch_push.hsl")
    assert seen["scaled"][0] == HacConfig(**{**BEFORE, "batch": 256})
    assert seen["scaled"][1].endswith("fetch_push_top5.hsl")
    assert seen["quick"][0] == HacConfig().everywhere(batch=64, updates=10, warmup=256)


def test_the_commentarys_comparisons_are_said_from_the_numbers():
    say = hrl_report._times_as
    assert say(520, 1940, "the agents from scratch") == \
        "3.7 times sooner than the agents from scratch"
    assert say(2700, 1940, "them") == "1.4 times later than them"
    assert say(2180, 2200, "the paper's agent") == "about as soon as the paper's agent"
    assert say(None, 1940, "them") == "never, where them did"
    assert say(500, None, "them") == "where them never did"


def test_the_pretraining_facts_count_the_seeds_within_the_papers_episodes():
    size = replace(hrl.SIZES["paper"], seeds=3, variants=())
    runs = [replace(_run("pretrain", "push", s), history=[
        hrl.Test(n, 0.9 if n == at else 0.1, {}, 0.0) for n in (1000, at)])
        for s, at in enumerate((2100, 2300, 2200))]
    f = hrl_report.facts(_result(size, runs, []))["pretraining"]["push"]
    assert f["within_paper"] == 2 and f["to90_list"] == "2,100, 2,300 and 2,200"
    assert f["to90_mean"] == 2200 and f["vs_paper"] == "about as soon as the paper's agent"


def test_the_variant_facts_compare_the_kinds_early_and_late():
    size = replace(hrl.SIZES["scaled"], seeds=1, pretrain_seeds=1, episodes=250,
                   variants=("push_gate",))

    def run(kind, ok_at, reach):
        h = [hrl.Test(e, 1.0 if e >= ok_at else 0.0, {hrl.LOW: reach}, 0.0)
             for e in (50, 100, 150, 200, 250)]
        return replace(_run(kind, "push_gate", 0), history=h, episodes=250)
    res = _result(size, [replace(_run("pretrain", "push", 0), episodes=300)],
                  [run("scratch", 200, 0.8), run("transfer", 50, 0.4)])
    f = hrl_report.facts(res)["push_gate"]
    # a fifth of 250 episodes: the test at 50; the last fifth: the test at 250
    assert (f["early"], f["transfer_early"], f["scratch_early"]) == (50, "100%", "0%")
    assert (f["transfer_late_mean"], f["scratch_late_mean"]) == (100.0, 100.0)
    assert f["transfer_vs_scratch"] == "4.0 times sooner than the agents from scratch"
    assert f["counted_vs_scratch"] == "1.8 times later than the agents from scratch"
    assert (f["early_reach_transfer_mean"], f["early_reach_scratch_mean"]) == (40.0, 80.0)
    assert (f["transfer_best_list"], f["scratch_best_list"]) == ("100%", "100%")
    # a kind that never reaches 50%: each run's best test
    never = _result(size, res.pretrain, [run("scratch", 300, 0.1), run("transfer", 50, 0.4)])
    f = hrl_report.facts(never)["push_gate"]
    assert (f["scratch_best_list"], f["scratch_best_max"]) == ("0%", 0.0)
    assert f["transfer_vs_scratch"] == "where the agents from scratch never did"
