"""hrl_report: the HRL study's summary, table, figures and section from its result alone, and
the numbers its commentary cites."""

from __future__ import annotations

import json
from dataclasses import replace

import pytest

from hsl.experiments import hrl, hrl_report
from hsl.experiments.store import Store
from standin_runs import hrl_result, hrl_run


def test_summary_and_table_compare_transfer_with_scratch():
    size = replace(hrl.SIZES["scaled"], seeds=2, pretrain_seeds=2, variants=("push_gate",))
    pre = [replace(hrl_run("pretrain", "push", s), episodes=300) for s in range(2)]
    runs = [hrl_run("scratch", "push_gate", 0), hrl_run("scratch", "push_gate", 1, 150),
            hrl_run("transfer", "push_gate", 0, 50), hrl_run("transfer", "push_gate", 1, 100)]
    res = hrl_result(size, pre, runs)
    summ = hrl_report.summary(res)["push_gate"]
    assert summ["scratch"] == [None, 150] and summ["transfer"] == [50, 100]
    assert summ["transfer_with_pretraining"] == [350, 400]
    row = next(line for line in hrl_report.table(res) if line.startswith("| push_gate"))
    assert "75 (2/2 seeds)" in row and "150 (1/2 seeds)" in row and "3,300 / 4,900" in row


def test_a_result_survives_json_and_the_section_is_built_from_it_alone(tmp_path):
    size = replace(hrl.SIZES["scaled"], seeds=1, variants=("push_gate",))
    res = hrl_result(size, [hrl_run("pretrain", "push", 0)],
                  [hrl_run("scratch", "push_gate", 0), hrl_run("transfer", "push_gate", 0, 100)])
    back = hrl.HrlResult.from_json(json.loads(json.dumps(res.to_json())))
    assert back == res
    names = hrl_report.figures(back, tmp_path)
    assert names == [hrl_report.FIG5, hrl_report.FIG6]
    assert all((tmp_path / n).stat().st_size > 1000 for n in names)
    text = hrl_report.section(back)
    assert "| push_gate | 150 | 100 (1/1 seeds)" in text and "![](img/hrl_fig6.png)" in text


def test_report_only_rebuilds_the_section_without_training(tmp_path, monkeypatch, capsys):
    from hsl.cli.main import main
    docs = tmp_path / "docs"
    assert main(["experiment", "hrl", "--report-only", "--docs", str(docs)]) == 2
    assert "no results of hsl experiment hrl" in capsys.readouterr().err
    size = replace(hrl.SIZES["scaled"], seeds=1, variants=("push_gate",))
    res = hrl_result(size, [hrl_run("pretrain", "push", 0)],
                  [hrl_run("scratch", "push_gate", 0), hrl_run("transfer", "push_gate", 0, 100)])
    Store(docs / "results").save("hrl", res)
    monkeypatch.setattr(hrl, "study", lambda *a, **k: pytest.fail("--report-only trained"))
    assert main(["experiment", "hrl", "--report-only", "--docs", str(docs)]) == 0
    text = (docs / "results.md").read_text()
    assert "| push_gate | 150 | 100 (1/1 seeds)" in text
    assert "(1.0 s; its runs 7200.0 s, one core each, test)" in text  # what reused runs cost
    assert (docs / "img" / "hrl_fig6.png").exists()


def test_push_gap_counts_are_summed_over_seeds_and_reported():
    one = hrl.GapStudy(20, {"success": 5, "fell": 10, "other": 5},
                       {"bridge": 8, "gap": 1, "not": 11})
    two = hrl.GapStudy(20, {"success": 2, "fell": 3, "other": 15},
                       {"bridge": 4, "gap": 0, "not": 16})
    total = hrl.sum_counts([one, two])
    assert (total.episodes, total.ends, total.crossed) == (
        40, {"success": 7, "fell": 13, "other": 20}, {"bridge": 12, "gap": 1, "not": 27})
    res = hrl_result(replace(hrl.SIZES["scaled"], variants=()), [], [], push_gap=one,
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
    runs = [replace(hrl_run("pretrain", "push", s), history=[
        hrl.Test(n, 0.9 if n == at else 0.1, {}, 0.0) for n in (1000, at)])
        for s, at in enumerate((2100, 2300, 2200))]
    f = hrl_report.facts(hrl_result(size, runs, []))["pretraining"]["push"]
    assert f["within_paper"] == 2 and f["to90_list"] == "2,100, 2,300 and 2,200"
    assert f["to90_mean"] == 2200 and f["vs_paper"] == "about as soon as the paper's agent"


def test_the_variant_facts_compare_the_kinds_early_and_late():
    size = replace(hrl.SIZES["scaled"], seeds=1, pretrain_seeds=1, episodes=250,
                   variants=("push_gate",))

    def run(kind, ok_at, reach):
        h = [hrl.Test(e, 1.0 if e >= ok_at else 0.0, {hrl.LOW: reach}, 0.0)
             for e in (50, 100, 150, 200, 250)]
        return replace(hrl_run(kind, "push_gate", 0), history=h, episodes=250)
    res = hrl_result(size, [replace(hrl_run("pretrain", "push", 0), episodes=300)],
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
    never = hrl_result(size, res.pretrain, [run("scratch", 300, 0.1), run("transfer", 50, 0.4)])
    f = hrl_report.facts(never)["push_gate"]
    assert (f["scratch_best_list"], f["scratch_best_max"]) == ("0%", 0.0)
    assert f["transfer_vs_scratch"] == "where the agents from scratch never did"
