"""`hsl experiment --orders N`: a stated smaller study, named in the JSON and the report."""

from __future__ import annotations

import json

from hsl.cli.main import main
from hsl.experiments import suite


def test_orders_sets_the_study_size_and_is_named_in_the_results(tmp_path, monkeypatch,
                                                                capsys):
    seen = {}

    def tiny(ctx):  # stands in for an experiment's run: records the size it was given
        seen["size"] = ctx.size
        return {"runs": []}

    fetch = suite.EXPERIMENTS["fetch"]
    monkeypatch.setitem(suite.EXPERIMENTS, "fetch",
                        suite.Experiment(fetch.name, fetch.title, tiny, fetch.notes))
    docs = tmp_path / "docs"
    assert main(["experiment", "fetch", "--orders", "3", "--jobs", "1",
                 "--out", str(tmp_path / "out"), "--docs", str(docs)]) == 0
    assert seen["size"].orders == 3 and seen["size"].pool == suite.FULL.pool
    res = json.loads((docs / "results" / "fetch.json").read_text())
    assert res["command"] == "hsl experiment fetch --orders 3 --jobs 1"
    assert res["size"]["orders"] == 3 and res["size_name"] == "full, 3 orders"


def test_orders_below_one_is_a_usage_error(tmp_path, capsys):
    code = main(["experiment", "fetch", "--orders", "0", "--docs", str(tmp_path)])
    assert code != 0
    err = capsys.readouterr().err
    assert "--orders must be at least 1" in err and "Traceback" not in err
    assert not (tmp_path / "results" / "fetch.json").exists()
