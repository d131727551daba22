"""`hsl experiment hrl`: --quick end to end (CI), and the summary of a study."""

from __future__ import annotations

import pytest

from hsl.experiments import hrl


def test_episodes_to_fifty_percent():
    hist = [{"episode": 100, "success": 0.2}, {"episode": 200, "success": 0.5},
            {"episode": 300, "success": 0.9}]
    assert hrl.episodes_to(hist) == 200
    assert hrl.episodes_to(hist, shift=2200) == 2400
    assert hrl.episodes_to(hist[:1]) is None


def test_summary_and_table_compare_transfer_with_scratch():
    size = hrl.SIZES["scaled"]
    pre = [{"task": "push", "seed": s, "episodes": 300, "history": [], "seconds": 1.0}
           for s in range(2)]

    def run(kind, s, ok_at):
        h = [{"episode": e, "success": 1.0 if ok_at and e >= ok_at else 0.0, "subgoal": {}}
             for e in (50, 100, 150)]
        return {"kind": kind, "task": "push_gate", "seed": s, "history": h}

    runs = [run("scratch", 0, None), run("scratch", 1, 150), run("transfer", 0, 50),
            run("transfer", 1, 100)]
    from dataclasses import replace
    size = replace(size, seeds=2, variants=("push_gate",))
    summ = hrl._summary(size, pre, runs)["push_gate"]
    assert summ["scratch"] == [None, 150] and summ["transfer"] == [50, 100]
    assert summ["transfer_with_pretraining"] == [350, 400]
    md = hrl.markdown({"size": size.__dict__, "paper": hrl.PAPER, "pretrain": pre,
                       "scenarios": {"push_gate": summ}, "plots": []}, "hsl experiment hrl")
    row = next(line for line in md.splitlines() if line.startswith("| push_gate"))
    assert "75 (2/2 seeds)" in row and "150 (1/2 seeds)" in row and "3300 / 4900" in row


@pytest.mark.slow
def test_quick_trains_the_push_action_level(tmp_path, capsys):
    pytest.importorskip("jax")
    from hsl.cli.main import main
    assert main(["experiment", "hrl", "--quick", "--jobs", "1", "--out", str(tmp_path),
                 "--docs", str(tmp_path / "docs")]) == 0
    out = capsys.readouterr().out
    assert "push's MoveCube reached" in out
    import json
    # --quick is the pretraining on push alone: both levels of fetch_push.hsl
    doc = json.loads((tmp_path / "hrl_quick" / "pretrain_push_0.policy.json").read_text())
    for skill in ("Top", "MoveCube"):
        rep = doc["skills"][skill]["report"]
        # trained by HAC: each level has been updated, and its test rate is recorded
        assert rep["updates"] > 0 and 0.0 <= rep["reached"] <= 1.0
    assert rep["episodes"] == hrl.SIZES["quick"].pretrain or rep["reached"] >= 0.9


def test_a_finished_run_is_reused_only_with_the_same_settings(tmp_path):
    job = {"kind": "pretrain", "task": "push", "seed": 0, "init": [], "episodes": 200,
           "out": str(tmp_path / "pretrain_push_0.policy.json")}
    rec = {"kind": "pretrain", "task": "push", "seed": 0, "episodes": 150, "history": [],
           "error": None}
    import json
    hrl._record(job).write_text(json.dumps({**rec, "job": job}))
    assert hrl._reuse(job)["episodes"] == 150
    assert hrl._reuse({**job, "episodes": 300}) is None
    hrl._record(job).write_text(json.dumps({**rec, "error": "diverged", "job": job}))
    assert hrl._reuse(job) is None


def test_only_runs_without_a_record_are_run(tmp_path, monkeypatch):
    import json
    jobs = [{"kind": "scratch", "task": "push_gap", "seed": s, "init": [],
             "out": str(tmp_path / f"scratch_push_gap_{s}.policy.json")} for s in range(3)]
    hrl._record(jobs[1]).write_text(json.dumps({"seed": 1, "error": None, "history": [],
                                                "kind": "scratch", "task": "push_gap",
                                                "episodes": 5, "seconds": 1, "job": jobs[1]}))
    ran = []
    monkeypatch.setattr(hrl, "_parallel", lambda js, n, log: ran.extend(js) or
                        [{"seed": j["seed"]} for j in js])
    out = hrl._run_all(jobs, 2, lambda s: None)
    assert [j["seed"] for j in ran] == [0, 2] and [r["seed"] for r in out] == [0, 1, 2]
    assert out[1]["reused"]


def test_report_only_rebuilds_the_section_without_training(tmp_path, monkeypatch, capsys):
    import json
    from dataclasses import replace
    from hsl.cli.main import main
    docs = tmp_path / "docs"
    assert main(["experiment", "hrl", "--report-only", "--docs", str(docs)]) == 2
    assert "no results of hsl experiment hrl" in capsys.readouterr().err
    size = replace(hrl.SIZES["scaled"], seeds=1, variants=("push_gate",))
    pre = [{"task": "push", "seed": 0, "episodes": 100, "history": [], "seconds": 1.0}]
    runs = [{"kind": k, "task": "push_gate", "seed": 0,
             "history": [{"episode": 100, "success": s, "subgoal": {hrl.LOW: 0.5}}]}
            for k, s in (("scratch", 0.0), ("transfer", 0.6))]
    res = {"size": size.__dict__, "paper": hrl.PAPER, "pretrain": pre, "training": runs,
           "scenarios": hrl._summary(size, pre, runs), "experiment": "hrl",
           "command": "hsl experiment hrl --scale scaled", "title": "5. HAC", "seconds": 1.0,
           "run_seconds": 7200.0}
    (docs / "results").mkdir(parents=True)
    (docs / "results" / "hrl.json").write_text(json.dumps(res))
    monkeypatch.setattr(hrl, "run", lambda *a, **k: pytest.fail("--report-only trained"))
    assert main(["experiment", "hrl", "--report-only", "--docs", str(docs)]) == 0
    text = (docs / "results.md").read_text()
    assert "| push_gate | 100 | 100 (1/1 seeds)" in text
    assert "(1.0 s; its runs 7200.0 s, one core each, " in text  # what reused runs cost
    assert (docs / "img" / "hrl_push_gate.png").exists()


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
    one = {"episodes": 20, "ends": {"success": 5, "fell": 10, "other": 5},
           "crossed": {"bridge": 8, "gap": 1, "not": 11}}
    two = {"episodes": 20, "ends": {"success": 2, "fell": 3, "other": 15},
           "crossed": {"bridge": 4, "gap": 0, "not": 16}}
    total = hrl._sum_counts([one, two])
    assert total == {"episodes": 40, "ends": {"success": 7, "fell": 13, "other": 20},
                     "crossed": {"bridge": 12, "gap": 1, "not": 27}}
    size = hrl.SIZES["scaled"]
    md = hrl.markdown({"size": size.__dict__, "paper": hrl.PAPER, "pretrain": [],
                       "scenarios": {}, "push_gap": one,
                       "push_gap_ends": {"transfer": total}}, "hsl experiment hrl")
    assert "over the bridge in 8, skipped over the gap beside it in 1" in md
    assert "every transferred agent (40 held-out episodes in all): 7 on the goal" in md
