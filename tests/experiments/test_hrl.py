"""`hsl experiment hrl`: the study's jobs, its rounds (which run when), the Push-Gap cube's
crossing, --quick end to end (CI).  Reusing and keeping runs: test_hrl_runs.py; the section
and its facts: test_hrl_report.py."""

from __future__ import annotations

import json
from dataclasses import replace

import pytest

from hsl.experiments import hrl, hrl_runs
from hsl.experiments.base import encode
from standin_runs import TRAINING_SECONDS, hrl_context, hrl_run, standin_clock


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


def test_a_later_sitting_runs_each_variants_transfer_runs_beside_its_scratch_runs(
        tmp_path, monkeypatch):
    """With a pretraining recorded, its transfer runs need not wait for every scratch run:
    each variant's runs go seed by seed, scratch then transfer, so a variant's comparison is
    complete early; those waiting for a pretraining still to train come after it.  The
    result lists the runs in the order of hrl.jobs() however they ran."""
    size = replace(hrl.SIZES["paper"], seeds=2, variants=("push_gate", "push_gap"))
    pre, scratch, transfer = hrl.jobs(size)
    ctx = hrl_context(tmp_path, "paper")
    runs = hrl.Runs(ctx)
    runs.records.put(pre[0].key, pre[0], run=encode(hrl_run("pretrain", "push", 0)))
    ran: list[str] = []

    def train(task):
        ran.append(task.job.key)
        (tmp_path / "out" / "hrl" / f"{task.job.key}.policy.json").write_text("{}")
        return encode(hrl_run(task.job.kind, task.job.task, task.job.seed))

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
    ctx = hrl_context(tmp_path, "paper")
    runs = hrl.Runs(ctx)
    (tmp_path / "out" / "hrl").mkdir(parents=True)
    for j in pre + [j for j in scratch + transfer if j.task == "push_gap"]:
        runs.records.put(j.key, j, run=encode(hrl_run(j.kind, j.task, j.seed)))
        (tmp_path / "out" / "hrl" / f"{j.key}.policy.json").write_text("{}")
    studied: list[tuple[str, bool]] = []

    def gap_study(policy, *a, critic, **k):
        studied.append((policy.name, critic))
        return hrl.GapStudy(1, {"success": 1, "fell": 0, "other": 0},
                            {"bridge": 1, "gap": 0, "not": 0})

    def train(task):
        assert sorted(studied) == [("scratch_push_gap_0.policy.json", False),
                                   ("transfer_push_gap_0.policy.json", True)]
        return encode(hrl_run(task.job.kind, task.job.task, task.job.seed))

    monkeypatch.setattr(hrl_runs, "gap_study", gap_study)
    monkeypatch.setattr(hrl_runs, "train", train)
    res = hrl.study(ctx, size)
    assert len(studied) == 2  # the study's end reused the recorded studies
    assert res["push_gap_ends"]["transfer"].crossed["bridge"] == 1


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


def test_cube_path_reads_the_observations_of_a_trace():
    from hsl.demos.format import Step
    obs = tuple(float(i) for i in range(10))
    steps = [Step("Top", (), 0, None, (), "Observe", ()),
             Step("Top", (), 1, "Observe", obs, "MoveCube", (1.0, 2.0, 3.0)),
             Step("MoveCube", (1.0, 2.0, 3.0), 0, None, (), "Observe", ()),
             Step("MoveCube", (1.0, 2.0, 3.0), 1, "Observe", obs[::-1], "Move", (0, 0, 0, 0))]
    path = hrl.cube_path(steps, "Observe", (3, 4, 5))
    assert [p.tolist() for p in path] == [[3.0, 4.0, 5.0], [6.0, 5.0, 4.0]]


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
