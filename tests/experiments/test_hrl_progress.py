"""`hsl experiment hrl --progress / --partial-report`: a study under way, read from its run
records alone (stand-in records, nothing trains): what is recorded, still to run or stale and
why, its cost and an estimate of the rest; the report of what is complete, the rest marked
not recorded yet; a finished study's report unchanged."""

from __future__ import annotations

import json
from pathlib import Path
from dataclasses import replace

import pytest

from hsl.cli.main import main
from hsl.experiments import hrl, hrl_report, hrl_runs, hrl_train
from hsl.experiments.base import Context
from hsl.experiments.store import Store
from standin_runs import RECORDED_SECONDS, hrl_record, standin_clock

# --size paper --seeds 2: both base tasks, all four variants, two seeds each (20 runs)
SIZE = replace(hrl.SIZES["paper"], seeds=2)
PRE, SCRATCH, TRANSFER = hrl.jobs(SIZE)
ARGS = ["experiment", "hrl", "--size", "paper", "--seeds", "2"]
RATES = [0.2, 0.5, 0.7, 0.9]  # 50% at 200 episodes, 90% at 400


@pytest.fixture(autouse=True)
def no_training(monkeypatch, tmp_path):
    # the working folder (--out) defaults to one under the current directory: not the one a
    # study may be training in beside the tests
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(hrl_runs, "train", lambda task: pytest.fail("--progress trained"))
    monkeypatch.setattr(hrl_runs, "gap_study", lambda *a, **k: pytest.fail("--progress ran"))


def _record(docs, job, rates=RATES, code=None, policy=True, **kw) -> None:
    """A record of ``job``, by default with the code a record of it must carry now (a
    transfer run's: made from its pretraining's record, so record that one first); a
    pretraining's policy in the working folder of --progress (--out's default, under the
    current directory), unless not ``policy``."""
    if code is None:
        ctx = Context(docs / "out", 1, results=docs / "results", size_name="paper")
        code = hrl.Runs(ctx).records.code_of(job)
    Store(docs / "results").save_run("hrl/paper", job.key, hrl_record(job, code, rates, **kw))
    if job.kind == "pretrain" and policy:
        work = Path("out", "experiments", "paper", "hrl")
        work.mkdir(parents=True, exist_ok=True)
        (work / f"{job.key}.policy.json").write_text("{}")


def _progress(docs, capsys, *extra) -> dict:
    assert main([*ARGS, "--progress", "--json", "--docs", str(docs), *extra]) == 0
    return json.loads(capsys.readouterr().out)


def test_progress_of_a_study_not_started_lists_every_run_to_run(tmp_path, capsys):
    docs = tmp_path / "docs"
    assert main([*ARGS, "--progress", "--docs", str(docs)]) == 0
    out = capsys.readouterr().out
    assert "0 of 20 runs recorded" in out
    for j in PRE + SCRATCH + TRANSFER:
        assert f"{j.key} " in out
    assert out.count("to run") == 20
    assert "no recorded run to estimate their time from" in out
    # at most: pretraining at its cap, each variant run its budget
    caps = 2 * SIZE.cap("push") + 2 * SIZE.cap("pick_and_place")  # per base task
    assert f"at most {caps + 16 * SIZE.episodes:,} training episodes" in out
    assert not docs.exists()  # it wrote nothing


def test_progress_lists_the_recorded_runs_their_cost_and_what_remains(tmp_path, capsys):
    docs = tmp_path / "docs"
    for j in PRE[2:] + SCRATCH[:1]:  # push's two pretrainings, one scratch run
        _record(docs, j)
    doc = _progress(docs, capsys)
    by = {e["key"]: e for e in doc["runs"]}
    done = [j.key for j in PRE[2:] + SCRATCH[:1]]
    assert [k for k, e in by.items() if e["state"] == "recorded"] == done
    e = by[SCRATCH[0].key]
    assert (e["episodes"], e["to50"], e["to90"], e["final"], e["seconds"]) == \
        (400, 200, 400, 0.9, RECORDED_SECONDS)
    assert by[PRE[0].key]["state"] == "to run" and by[PRE[0].key]["episodes"] is None
    assert doc["recorded_seconds"] == 3 * RECORDED_SECONDS and doc["recorded_episodes"] == 1200
    # what remains: pick and place's pretrainings at their cap (none recorded), 15 variant
    # runs at their budget, at the recorded runs' cost per episode
    left = 2 * SIZE.cap("pick_and_place") + 15 * SIZE.episodes
    assert doc["remaining_episodes"] == left
    assert doc["remaining_seconds"] == pytest.approx(left * 3 * RECORDED_SECONDS / 1200, 0.01)
    assert main([*ARGS, "--progress", "--docs", str(docs)]) == 0
    out = capsys.readouterr().out
    assert "3 of 20 runs recorded" in out and "estimate" in out
    assert f"{SCRATCH[0].key:32} recorded       400     200     400    90%" in out
    assert doc["remaining_cpu_seconds"] is None  # these records have no CPU seconds


def test_a_pretraining_whose_policy_is_lost_says_the_study_trains_it_again(tmp_path,
                                                                          capsys):
    """A later sitting on another machine: the record is there, the policy file is not, in
    the working folder nor kept with the record; in the folder or kept, nothing trains."""
    docs = tmp_path / "docs"
    _record(docs, PRE[0], policy=False)
    key = PRE[0].key
    lost = _progress(docs, capsys)
    assert "nor kept with its record: the study trains it again" in lost["runs"][0]["why"]
    assert lost["runs"][0]["lost"] and lost["runs"][0]["state"] == "recorded"
    # the working folder of --progress: --out's default, under the current directory
    ctx = Context(tmp_path / "out" / "experiments" / "paper", 1, results=docs / "results",
                  size_name="paper")
    runs = hrl.Runs(ctx)
    # a sitting stopped while it trained it again: how far it got
    runs.work.mkdir(parents=True)
    mark = hrl_train._Mark.of(runs.work, PRE[0], runs.records.code_of(PRE[0]))
    mark.start({"episode": 0, "seconds": 0.0, "cpu_seconds": 0.0})
    mark.write({"episode": 300, "success": 0.4})
    (runs.work / f"{key}.policy.json.train.npz").write_bytes(b"a checkpoint")
    assert _progress(docs, capsys)["runs"][0]["why"].endswith("last checkpoint at 300 episodes")
    runs.records.keep(f"{key}.policy.json", b"{}")
    kept = _progress(docs, capsys)
    assert kept["runs"][0]["why"] is None
    # lost, it trains again: its episodes count in what remains
    assert lost["remaining_episodes"] - kept["remaining_episodes"] == kept["runs"][0]["episodes"]
    runs.records.keep(f"{key}.policy.json", b"{}")
    (docs / "results" / "hrl" / "paper" / "kept" / f"{key}.policy.json.xz").unlink()
    # the policy of the run stopped at 300 episodes is not the record's; at its end it is
    (runs.work / f"{key}.policy.json").write_text("{}")
    assert _progress(docs, capsys)["runs"][0]["lost"]
    mark.write({"episode": kept["runs"][0]["episodes"], "success": 0.9})
    assert _progress(docs, capsys)["runs"][0]["why"] is None
    # a transfer run recorded from it would run again, were it not the same run
    (runs.work / f"{key}.policy.json").unlink()
    froms = [j for j in TRANSFER if key in j.init]
    _record(docs, froms[0])
    assert "and the 1 run recorded from it runs again" in _progress(docs, capsys)["runs"][0]["why"]
    # once every transfer run from it is recorded, its policy is not needed
    for j in froms[1:]:
        _record(docs, j)
    assert _progress(docs, capsys)["runs"][0]["why"] is None


def test_the_estimate_is_in_cpu_time_where_every_record_has_it(tmp_path, capsys):
    """Runs that shared cores took longer in wall time than one core's work: with CPU
    seconds in every record, the estimate counts those."""
    docs = tmp_path / "docs"
    for j in PRE[2:] + SCRATCH[:1]:
        _record(docs, j, seconds=2 * RECORDED_SECONDS, cpu_seconds=RECORDED_SECONDS)
    doc = _progress(docs, capsys)
    left = 2 * SIZE.cap("pick_and_place") + 15 * SIZE.episodes
    assert doc["recorded_cpu_seconds"] == 3 * RECORDED_SECONDS
    assert doc["remaining_cpu_seconds"] == pytest.approx(left * 3 * RECORDED_SECONDS / 1200, 0.01)
    assert doc["remaining_seconds"] == pytest.approx(2 * doc["remaining_cpu_seconds"], 0.01)
    assert main([*ARGS, "--progress", "--docs", str(docs)]) == 0
    out = capsys.readouterr().out
    assert f"estimate {doc['remaining_cpu_seconds']:,} CPU s" in out
    assert f"{3 * RECORDED_SECONDS:,} CPU s" in out


def test_the_estimate_also_goes_at_the_pace_of_the_runs_recorded_on_this_platform(
        tmp_path, capsys, monkeypatch):
    """A study of several sittings meets machines of different pace: beside the estimate at
    every recorded run's pace, one at the pace of the runs recorded with this process's
    packages and processor, where there are any."""
    from hsl.experiments import provenance
    here = {"machine": "this one", "simd": "avx avx2"}
    monkeypatch.setattr(provenance, "platform", lambda *a: here)
    docs = tmp_path / "docs"
    for j in PRE[2:]:  # elsewhere, at one cost per 400 episodes
        _record(docs, j, cpu_seconds=RECORDED_SECONDS, platform={**here, "simd": "avx512f"})
    assert _progress(docs, capsys)["remaining_here_cpu_seconds"] is None
    _record(docs, SCRATCH[0], cpu_seconds=3 * RECORDED_SECONDS, platform=here)  # here, slower
    doc = _progress(docs, capsys)
    assert doc["here_runs"] == 1
    assert doc["here_cpu_per_episode"] == pytest.approx(3 * RECORDED_SECONDS / 400)
    assert doc["remaining_here_cpu_seconds"] == pytest.approx(
        doc["remaining_episodes"] * 3 * RECORDED_SECONDS / 400, 0.01)
    assert main([*ARGS, "--progress", "--docs", str(docs)]) == 0
    out = capsys.readouterr().out
    assert (f"at this machine's pace (1 run recorded with its packages and processor: "
            f"{3 * RECORDED_SECONDS / 400:.3f} CPU s per training episode): "
            f"{doc['remaining_here_cpu_seconds']:,} CPU s") in out


def test_a_run_stopped_part_way_is_shown_as_far_as_its_checkpoint(tmp_path, capsys,
                                                                  monkeypatch):
    """A run with no record but a checkpoint of its job and code (its mark says so): its
    checkpoint's episodes, cost and last rate, and only the rest of it is still to do."""
    docs, out = tmp_path / "docs", tmp_path / "out"
    for j in PRE[2:]:
        _record(docs, j, cpu_seconds=RECORDED_SECONDS)
    work = out / "paper" / "hrl"  # the working folder of --out OUT --size paper
    work.mkdir(parents=True)
    for j in PRE[2:]:
        (work / f"{j.key}.policy.json").write_text("{}")
    code = hrl.Runs(Context(out / "paper", 1, results=docs / "results",
                            size_name="paper")).records.code_of(SCRATCH[0])
    standin_clock(monkeypatch)  # the mark's seconds are those it started from
    for j, c in ((SCRATCH[0], code), (SCRATCH[1], "other code"), (SCRATCH[2], code)):
        mark = hrl_train._Mark.of(work, j, c)
        mark.start({"episode": 0, "seconds": 30.0, "cpu_seconds": 20.0})
        mark.write({"episode": 1500, "success": 0.62})
        if j is not SCRATCH[2]:  # its checkpoint is gone: it starts again
            (work / f"{j.key}.policy.json.train.npz").write_bytes(b"a checkpoint")
    doc = _progress(docs, capsys, "--out", str(out))
    by = {e["key"]: e for e in doc["runs"]}
    e = by[SCRATCH[0].key]
    assert (e["state"], e["episodes"], e["final"], e["why"], e["seconds"], e["cpu_seconds"]) \
        == ("training", 1500, 0.62, "last checkpoint at 1,500 episodes", 30.0, 20.0)
    # a checkpoint of other code is not resumed, and one that is gone cannot be
    assert by[SCRATCH[1].key]["state"] == by[SCRATCH[2].key]["state"] == "to run"
    assert doc["training_episodes"] == 1500
    left = 2 * SIZE.cap("pick_and_place") + 16 * SIZE.episodes - 1500
    assert doc["remaining_episodes"] == left
    assert doc["recorded_episodes"] == 800  # a run under way is not recorded
    assert main([*ARGS, "--progress", "--docs", str(docs), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "2 of 20 runs recorded" in text and "under way: 1 run being" in text
    assert f"{SCRATCH[0].key:32} training     1,500" in text


def test_a_record_of_other_code_settings_or_a_failed_run_is_stale_and_says_why(tmp_path,
                                                                               capsys):
    docs = tmp_path / "docs"
    _record(docs, SCRATCH[0], code="0123456789ab")
    _record(docs, replace(SCRATCH[1], episodes=SCRATCH[1].episodes + 1))
    _record(docs, SCRATCH[2], error="diverged")
    _record(docs, SCRATCH[3])
    doc = _progress(docs, capsys)
    by = {e["key"]: e for e in doc["runs"]}
    assert by[SCRATCH[0].key]["state"] == "stale"
    now = hrl.code_digest(None, SCRATCH[0].program)  # its own sketch's, one of doc["code"]
    assert by[SCRATCH[0].key]["why"] == f"other code: digest 0123456789ab, now {now}"
    assert f"{SCRATCH[0].program} {now}" in doc["code"]
    assert by[SCRATCH[1].key]["state"] == "stale"
    assert by[SCRATCH[1].key]["why"] == (f"other settings: episodes {SIZE.episodes + 1}, "
                                         f"now {SIZE.episodes}")
    assert by[SCRATCH[2].key]["state"] == "failed" and "diverged" in by[SCRATCH[2].key]["why"]
    assert by[SCRATCH[3].key]["state"] == "recorded"
    assert doc["recorded_episodes"] == 400  # the stale ones are not counted
    # a file that is no record, or a record without a run, is stale too (it reruns)
    folder = docs / "results" / "hrl" / "paper"
    (folder / f"{SCRATCH[3].key}.json").write_text("{not json")
    (folder / f"{SCRATCH[4].key}.json").write_text('{"job": %s, "code": "%s", "run": 3}' % (
        json.dumps(hrl_record(SCRATCH[4], "", [])["job"]),
        hrl.code_digest(None, SCRATCH[4].program)))
    broken = hrl_record(SCRATCH[5], hrl.code_digest(None, SCRATCH[5].program), [0.5])
    broken["run"]["history"] = [{"episode": 100}]  # a test without its rates
    (folder / f"{SCRATCH[5].key}.json").write_text(json.dumps(broken))
    by = {e["key"]: e for e in _progress(docs, capsys)["runs"]}
    assert by[SCRATCH[3].key]["why"] == "unreadable"
    assert by[SCRATCH[4].key]["why"] == "not a run record (no run in it)"
    assert by[SCRATCH[5].key]["why"].startswith("not a run record (TypeError")
    runs = hrl.Runs(Context(tmp_path / "out", 1, results=docs / "results", size_name="paper"))
    # and the study reruns them, without a traceback
    assert runs.reused(SCRATCH[4]) is None and runs.reused(SCRATCH[5]) is None
    # a record of no run of this size (a third seed) is named, not counted
    _record(docs, replace(SCRATCH[0], seed=2))
    assert _progress(docs, capsys)["others"] == [replace(SCRATCH[0], seed=2).key]


def test_the_partial_report_shows_what_is_complete_and_marks_the_rest(tmp_path, capsys,
                                                                      monkeypatch):
    docs = tmp_path / "docs"
    gate = [j for j in SCRATCH + TRANSFER if j.task == "push_gate"]
    push = [j for j in PRE if j.task == "push"]
    _record(docs, push[0])
    _record(docs, push[1], resumed_at=200)  # trained in two sittings
    for j in gate:  # after the pretrainings: a transfer record names its pretraining's
        _record(docs, j)
    _record(docs, next(j for j in SCRATCH if j.task == "push_gap"))  # 1 of push_gap's 4
    marked = []
    mark = hrl_report._mark_not_run
    monkeypatch.setattr(hrl_report, "_mark_not_run",
                        lambda ax, what: (marked.append((ax.get_title(), what)),
                                          mark(ax, what)))
    assert main([*ARGS, "--partial-report", "--docs", str(docs)]) == 0
    assert "7 of 20 runs recorded" in capsys.readouterr().out
    for fig in (hrl_report.FIG5, hrl_report.FIG6):
        assert (docs / "img" / fig).stat().st_size > 1000
    # Fig. 5: push's curves, pick and place marked; Fig. 6: push_gate's panels (both rows),
    # the other three variants' marked
    assert sorted(set(marked)) == [
        ("Fig. 5: pretraining on pick_and_place", "not recorded yet (0 of 2 runs recorded)"),
        ("pick_and_place_table", "not recorded yet (0 of 4 runs recorded)"),
        ("pick_and_place_wall", "not recorded yet (0 of 4 runs recorded)"),
        ("push_gap", "not recorded yet (1 of 4 runs recorded)")]
    assert len(marked) == 1 + 2 * 3
    text = (docs / "results.md").read_text()
    for part in ("**The study is under way: 7 of 20 runs recorded.**",
                 "It ran as a study under way, 7 of its 20 runs recorded so far",
                 "| push_gate | 400; 400 | 200 (2/2 seeds) | 600 (2/2 seeds) | 200 (2/2 seeds)",
                 "| push_gap | not recorded yet (1 of 4 runs recorded) |",
                 "| pick_and_place_wall | not recorded yet (0 of 4 runs recorded) |",
                 "- pretraining pick_and_place seed 1: not recorded yet",
                 "- pretraining push seed 0: 400 episodes, test success 90%",
                 "(paper: 2,200; 2.0 s)\n- pretraining push seed 1: 400 episodes",
                 "(paper: 2,200; 2.0 s, trained on from its checkpoint at 200 episodes)",
                 "Push-Gap's cube paths and Top's critic: not recorded yet"):
        assert part in text
    doc = json.loads((docs / "results" / "hrl.json").read_text())
    assert doc["command"] == "hsl experiment hrl --size paper --seeds 2"
    # its time is what the recorded runs took (the stand-ins' seconds), not the reading's
    runs = [r["run"] for r in map(json.loads, map(Path.read_text, sorted(
        (docs / "results" / "hrl" / "paper").glob("*.json"))))]
    assert doc["seconds"] == round(sum(r["seconds"] for r in runs), 1) > 0


def test_a_finished_study_read_from_its_records_reports_as_the_finished_study(tmp_path,
                                                                              capsys,
                                                                              monkeypatch):
    """Every run recorded: the section is the one the study itself gives (no mark of a study
    under way), and its figures have no panel marked."""
    docs = tmp_path / "docs"
    size = replace(hrl.SIZES["paper"], seeds=1, variants=("push_gate",))
    pre, scratch, transfer = hrl.jobs(size)
    for j in pre + scratch + transfer:
        _record(docs, j)
    args = ["experiment", "hrl", "--size", "paper", "--seeds", "1", "--set",
            "variants=push_gate", "--docs", str(docs)]
    assert main([*args, "--partial-report"]) == 0
    assert "remaining: nothing; the study is complete" in capsys.readouterr().out
    stored = Store(docs / "results").load("hrl", hrl.HrlResult)
    assert not hrl_report.pending(stored)
    text = hrl_report.section(stored)
    assert "not recorded yet" not in text and "under way" not in text
    # the commentary's place: notes/hrl.md is the paper size's, written from all four
    # variants, so for this study of one variant it says it has none
    assert text.startswith("*No commentary for this result (notes/hrl.md cites a number this "
                           "result does not have")
    assert "| push_gate | 400 | 200 (1/1 seeds) | 600 (1/1 seeds) | 200 (1/1 seeds)" in text
    assert text.endswith("![](img/hrl_fig5.png)\n![](img/hrl_fig6.png)")
    marked = []
    monkeypatch.setattr(hrl_report, "_mark_not_run", lambda ax, what: marked.append(what))
    assert hrl_report.figures(stored, tmp_path / "img") == [hrl_report.FIG5, hrl_report.FIG6]
    assert not marked


def test_progress_names_one_experiment_with_run_records(tmp_path, capsys):
    assert main(["experiment", "fetch", "--progress", "--docs", str(tmp_path)]) == 2
    assert "--progress: name one experiment whose runs are recorded one by one (hrl)" in \
        capsys.readouterr().err
    assert main(["experiment", "hrl", "--json", "--docs", str(tmp_path)]) == 2
    assert "add --progress" in capsys.readouterr().err


def test_the_push_gap_studies_are_reported_once_every_one_is_recorded(tmp_path, capsys):
    from hsl.experiments.base import encode
    docs = tmp_path / "docs"
    size = replace(hrl.SIZES["paper"], seeds=1, variants=("push_gap",))
    pre, scratch, transfer = hrl.jobs(size)
    for j in pre + scratch + transfer:
        _record(docs, j)
    args = ["experiment", "hrl", "--size", "paper", "--seeds", "1", "--set",
            "variants=push_gap", "--docs", str(docs)]
    study = hrl.GapStudy(20, {"success": 5, "fell": 10, "other": 5},
                         {"bridge": 8, "gap": 1, "not": 11})
    store = Store(docs / "results")
    runs = hrl.Runs(Context(docs / "out", 1, results=docs / "results", size_name="paper"))

    def gap(j, critic):
        store.save_run("hrl/paper", "gap_" + j.key, {
            "job": encode(j), "code": runs.records.code_of(j), "critic": critic,
            "classifier": hrl.classifier(), "gap": encode(study)})

    gap(transfer[0], True)  # the scratch run's study is missing
    assert main([*args, "--partial-report"]) == 0
    assert "Push-Gap's cube paths and Top's critic: not recorded yet" in \
        (docs / "results.md").read_text()
    gap(scratch[0], False)
    assert main([*args, "--partial-report"]) == 0
    capsys.readouterr()
    text = (docs / "results.md").read_text()
    assert "not recorded yet" not in text
    assert "Push-Gap, every agent from scratch (20 held-out episodes in all): 5 on the goal" \
        in text


def test_fig5_holds_a_stopped_run_and_marks_the_90_percent_and_the_papers_episodes(
        tmp_path, monkeypatch):
    import matplotlib.figure
    from hsl.experiments.base import Context
    docs = tmp_path / "docs"
    push = [j for j in PRE if j.task == "push"]
    _record(docs, push[0], RATES)  # stopped at 90% after 400 episodes
    _record(docs, push[1], [0.1, 0.2, 0.4, 0.6, 0.8, 0.9])  # after 600
    ctx = Context(tmp_path / "out", 1, results=docs / "results", size_name="paper")
    _, res = hrl_report.Hrl().progress(ctx, SIZE)
    saved = {}
    monkeypatch.setattr(matplotlib.figure.Figure, "savefig",
                        lambda fig, path, **kw: saved.setdefault(path.name, fig))
    hrl_report.figures(res, tmp_path / "img")
    push_ax = next(ax for ax in saved[hrl_report.FIG5].axes if ax.get_title().endswith("push"))
    lines = {ln.get_label(): (list(ln.get_xdata()), list(ln.get_ydata()))
             for ln in push_ax.get_lines()}
    x, y = lines["test success"]
    assert x == [100, 200, 300, 400, 500, 600]  # to the longer run's end ...
    assert y[-2:] == pytest.approx([0.85, 0.9])  # ... the shorter one held at its 90%
    assert lines["90%: pretraining stops"][1] == [0.9, 0.9]
    assert lines["paper: 90% at 2,200"][0] == [2200, 2200]
