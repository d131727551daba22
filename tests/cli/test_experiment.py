"""`hsl experiment --orders N / --set FIELD=VALUE`: a stated smaller study, named in the JSON
and the report; `--jobs` defaults to 1, which a cluster turns into every worker."""

from __future__ import annotations

import json
from dataclasses import replace

from hsl.cli.main import main
from hsl.experiments import imitation, registry
from hsl.experiments.prose import words
from standin_runs import RECORDED_SECONDS, task_run


def test_orders_sets_the_study_size_and_is_named_in_the_results(tmp_path, monkeypatch,
                                                                capsys):
    seen = {}

    def tiny(sized):  # stands in for an experiment's studies: records the size it was given
        seen["size"] = sized.size
        return {"runs": []}

    fetch = registry.EXPERIMENTS["fetch"]
    monkeypatch.setitem(registry.EXPERIMENTS, "fetch", replace(fetch, study=tiny))
    docs = tmp_path / "docs"
    assert main(["experiment", "fetch", "--orders", "3", "--out", str(tmp_path / "out"),
                 "--docs", str(docs)]) == 0
    full = imitation.SIZES["full"]
    assert seen["size"].orders == 3 and seen["size"].pool == full.pool
    res = json.loads((docs / "results" / "fetch.json").read_text())
    assert res["command"] == "hsl experiment fetch --orders 3 --jobs 1"
    assert res["size"]["orders"] == 3 and res["size_name"] == "scaled, 3 orders"
    # the default size's own value is no change: the bare command, the default's name
    assert main(["experiment", "fetch", "--orders", "2", "--out", str(tmp_path / "out"),
                 "--docs", str(docs)]) == 0
    res = json.loads((docs / "results" / "fetch.json").read_text())
    assert res["command"] == "hsl experiment fetch --jobs 1" and res["size_name"] == "scaled"
    assert main(["experiment", "fetch", "--size", "full", "--out", str(tmp_path / "out"),
                 "--docs", str(docs)]) == 0
    assert seen["size"] == full
    assert main(["experiment", "fetch", "--set", "pool=12", "--set", "grid=2,5",
                 "--out", str(tmp_path / "out"), "--docs", str(docs)]) == 0
    assert seen["size"].pool == 12 and seen["size"].grid == (2, 5)
    res = json.loads((docs / "results" / "fetch.json").read_text())
    assert res["command"] == "hsl experiment fetch --set pool=12 --set grid=2,5 --jobs 1"


def test_orders_below_one_is_a_usage_error(tmp_path, capsys):
    code = main(["experiment", "fetch", "--orders", "0", "--docs", str(tmp_path)])
    assert code != 0
    err = capsys.readouterr().err
    assert "--orders must be at least 1" in err and "Traceback" not in err
    assert not (tmp_path / "results" / "fetch.json").exists()


def test_a_size_field_the_experiment_lacks_is_a_usage_error(tmp_path, capsys):
    assert main(["experiment", "fetch", "--seeds", "3", "--docs", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "has no seeds" in err and "orders" in err and "Traceback" not in err
    assert main(["experiment", "hrl", "--set", "seeds=x", "--docs", str(tmp_path)]) == 2
    assert "--set seeds=x: expected an integer" in capsys.readouterr().err
    assert main(["experiment", "hrl", "--set", "variants=push_gat", "--out",
                 str(tmp_path / "out"), "--docs", str(tmp_path)]) == 2
    assert "push_gat is not a variant of the study" in capsys.readouterr().err


def test_jobs_defaults_to_one_and_a_cluster_widens_it_to_every_worker():
    from hsl.cli.main import build_parser
    from hsl.learn.parallel import cluster_jobs
    args = build_parser("experiment").parse_args(["experiment", "hrl"])
    assert args.jobs == 1
    assert cluster_jobs(args.jobs, object()) == -1 and cluster_jobs(args.jobs, None) == 1


def _tiny_fetch(monkeypatch, ran: list, new_demos: int):
    """The fetch experiment with stand-in runs: each records its name and ``new_demos``."""
    def one(sized, task):
        ran.append(task)
        return task_run(task, program=f"{task}.hsl", new_demos=new_demos)

    def tiny(sized):
        return {"runs": [sized.run(name, one, name) for name in imitation.FETCH_RUNS]}

    fetch = registry.EXPERIMENTS["fetch"]
    monkeypatch.setitem(registry.EXPERIMENTS, "fetch", replace(fetch, study=tiny))


def test_runs_reruns_the_named_runs_and_keeps_the_others_from_the_stored_result(
        tmp_path, monkeypatch, capsys):
    docs, ran = tmp_path / "docs", []
    args = ["experiment", "fetch", "--orders", "3", "--out", str(tmp_path / "out"),
            "--docs", str(docs)]
    _tiny_fetch(monkeypatch, ran, new_demos=5)
    assert main(args) == 0
    _tiny_fetch(monkeypatch, ran := [], new_demos=7)
    # the named runs' records are of the same settings and code: reused, not rerun ...
    assert main([*args, "--runs", "push_gap,push"]) == 0 and ran == []
    # ... until the code changes (as the stand-in runs did)
    monkeypatch.setattr(imitation, "code_digest", lambda: "changed")
    assert main([*args, "--runs", "push_gap,push"]) == 0
    assert ran == ["push", "push_gap"]
    res = json.loads((docs / "results" / "fetch.json").read_text())
    demos = {r["task"]: r["new_demos"] for r in res["runs"]}
    assert demos == {t: 7 if t in ("push", "push_gap") else 5 for t in imitation.FETCH_RUNS}
    assert [r["task"] for r in res["runs"]] == list(imitation.FETCH_RUNS)
    assert res["command"] == "hsl experiment fetch --orders 3 --runs push,push_gap --jobs 1"
    assert "taken from the result of `hsl experiment fetch --orders 3 --jobs 1`" in res["ran_as"]
    # the records' sum: kept runs and rerun ones alike
    assert res["run_seconds"] == RECORDED_SECONDS * len(imitation.FETCH_RUNS)
    assert "It ran as a rerun of push and push_gap only" in (docs / "results.md").read_text()

    # A rerun of a rerun names each kept run's own command, not the earlier sentence nested.
    monkeypatch.setattr(imitation, "code_digest", lambda: "changed again")
    assert main([*args, "--runs", "push"]) == 0
    said = json.loads((docs / "results" / "fetch.json").read_text())["ran_as"]
    others = [t for t in imitation.FETCH_RUNS if t not in ("push", "push_gap")]
    assert said == (f"a rerun of push only; {words(others)} are taken from the result of "
                    "`hsl experiment fetch --orders 3 --jobs 1`; push_gap is taken from the "
                    "result of `hsl experiment fetch --orders 3 --runs push,push_gap --jobs 1`")


def test_runs_refuses_an_unknown_run_another_size_or_an_experiment_without_named_runs(
        tmp_path, monkeypatch, capsys):
    docs = tmp_path / "docs"
    args = ["experiment", "fetch", "--out", str(tmp_path / "out"), "--docs", str(docs)]
    _tiny_fetch(monkeypatch, ran := [], new_demos=5)
    assert main([*args, "--orders", "2"]) == 0
    capsys.readouterr()
    for extra, said in ((["--orders", "2", "--runs", "push_gapp"], "has no run of that name"),
                        (["--orders", "3", "--runs", "push"], "are of size scaled, not"),
                        (["--runs", "push", "--report-only"], "runs nothing")):
        assert main([*args, *extra]) != 0
        assert said in capsys.readouterr().err
    assert main(["experiment", "pyramid", "--runs", "pyramid2", "--docs", str(docs)]) != 0
    assert "whose runs are named (fetch)" in capsys.readouterr().err
    assert ran == list(imitation.FETCH_RUNS)  # nothing ran after the first command
