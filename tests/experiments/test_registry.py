"""An experiment is one record: its name, title, notes and run function."""

from __future__ import annotations

import json

from hsl.cli.main import main
from hsl.experiments import suite


def test_a_new_experiment_is_one_entry(tmp_path, monkeypatch, capsys):
    def tiny(ctx):
        return {"runs": []}
    entry = suite.Experiment("tiny", "9. A tiny experiment", tiny, "**Tiny.** Nothing to see.")
    monkeypatch.setitem(suite.EXPERIMENTS, "tiny", entry)
    docs = tmp_path / "docs"
    assert main(["experiment", "tiny", "--out", str(tmp_path / "out"), "--docs", str(docs)]) == 0
    res = json.loads((docs / "results" / "tiny.json").read_text())
    assert res["title"] == "9. A tiny experiment"
    text = (docs / "results.md").read_text()
    assert "## 9. A tiny experiment" in text and "**Tiny.** Nothing to see." in text
    capsys.readouterr()
