"""`hsl experiment hilmt_real --data DIR`: the real-trace study as an experiment, on small
traces generated the way the authors' agent wrote them (the real ones are never committed)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from hsl.cli.main import main
from hsl.experiments.base import Context
from hsl.experiments.real import RealResult, RealSize, RealTraces
from hsl.experiments.store import Store

HERE = Path(__file__).resolve().parent


def _traces():
    """The authors' trace format, as tests/demos writes it."""
    spec = importlib.util.spec_from_file_location("hilmt_traces",
                                                  HERE.parent / "demos" / "test_hilmt.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def data(tmp_path_factory) -> Path:
    t = _traces()
    root = tmp_path_factory.mktemp("hilmt") / "data"
    rng = np.random.default_rng(0)
    for i in range(4):
        found = [(1 + i % 2, 1 + i % 3, np.float64(500 + rng.normal(0, 5)),
                  np.float64(350 + rng.normal(0, 5)))]
        t.write(root / "dishes" / "ClearTable" / f"c{i}.pkl", t.py2_pickle(t.dishes_trace(0, found)))
        t.write(root / "dishes" / "SetTable" / f"s{i}.pkl", t.py2_pickle(t.dishes_trace(1, found)))
    for h in (2, 3):
        t.write(root / "pyramid" / f"Pyramid{h}" / "p.pkl", t.py2_pickle(t.pyramid_trace(h)))
    return root


def test_the_study_runs_its_rows_on_the_folder_given(data, tmp_path):
    size = RealSize(2, 2, 0, ("hsl",), ("numeric",), ("clear_table",))
    res = RealTraces().run(Context(tmp_path, 1, data=data), size)
    assert [r["experiment"] for r in res.results] == ["clear_table"]
    row = res.results[0]
    assert row["new_demos"] == 4 and len(row["counts"]) == 2 and row["orders"] == 2
    assert res.traces["dishes"] == 8 and res.learner_digest == row["digest"]
    back = RealResult.from_json(res.to_json())
    assert back == res
    assert "| clear_table | dishes_numeric.hsl | hsl | 4 | 2 |" in RealTraces().section(back)


def test_the_command_needs_the_folder_and_never_records_where_it_was(data, tmp_path, capsys):
    docs = tmp_path / "docs"
    assert main(["experiment", "hilmt_real", "--docs", str(docs)]) == 2
    assert "needs the authors' traces: the data/ folder" in capsys.readouterr().err
    assert main(["experiment", "hilmt_real", "--data", str(tmp_path), "--docs", str(docs)]) == 2
    assert "expected the authors' data/ folder" in capsys.readouterr().err
    assert main(["experiment", "hilmt_real", "--quick", "--set", "only=clear_table",
                 "--data", str(data), "--out", str(tmp_path / "out"),
                 "--docs", str(docs)]) == 0
    res = Store(docs / "results").load("hilmt_real", RealResult)
    assert res.command == ("hsl experiment hilmt_real --quick --set only=clear_table "
                           "--data DATA_DIR --jobs 1")
    assert str(data) not in (docs / "results" / "hilmt_real.json").read_text()
    capsys.readouterr()
