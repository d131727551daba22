"""Results are typed and versioned: every committed file reads back to the same JSON, and a
file of another schema or with fields this hsl does not know is refused, not half read."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from hsl.errors import DataError
from hsl.experiments.base import SCHEMA
from hsl.experiments.registry import EXPERIMENTS
from hsl.experiments.store import Store, dumps

RESULTS = Path(__file__).resolve().parents[2] / "docs" / "results"


@pytest.mark.parametrize("name", [n for n in EXPERIMENTS if (RESULTS / f"{n}.json").exists()])
def test_a_committed_result_reads_back_to_the_same_file(name):
    text = (RESULTS / f"{name}.json").read_text()
    res = Store(RESULTS).load(name, EXPERIMENTS[name].result)
    assert dumps(res.to_json()) == text


def test_another_schema_or_an_unknown_field_is_refused(tmp_path):
    kind = EXPERIMENTS["clear_table"].result
    doc = json.loads((RESULTS / "clear_table.json").read_text())
    store = Store(tmp_path)
    for bad, why in (({**doc, "schema": SCHEMA - 1}, "schema"), ({**doc, "extra": 1}, "extra"),
                     ({k: v for k, v in doc.items() if k != "schema"}, "schema None")):
        (tmp_path / "clear_table.json").write_text(json.dumps(bad))
        with pytest.raises(DataError, match=why):
            store.load("clear_table", kind)
    (tmp_path / "clear_table.json").write_text("{")
    with pytest.raises(DataError, match="not a results file"):
        store.load("clear_table", kind)


def test_rows_inside_results_are_typed():
    """A study's per-skill rows and a training run's tests read back as dataclasses, and a row
    with a field this hsl does not know is refused like any other."""
    from hsl.experiments.hrl import Test
    from hsl.experiments.protocol import SkillFirst
    store = Store(RESULTS)
    study = store.load("set_table", EXPERIMENTS["set_table"].result).runs[0].studies[0]
    assert study.per_skill and all(isinstance(r, SkillFirst) for r in study.per_skill.values())
    hrl = store.load("hrl", EXPERIMENTS["hrl"].result)
    assert hrl.pretrain[0].history
    assert all(isinstance(t, Test) for r in hrl.pretrain + hrl.training for t in r.history)
    doc = json.loads((RESULTS / "hrl.json").read_text())
    doc["pretrain"][0]["history"][0]["extra"] = 1
    with pytest.raises(DataError, match="extra"):
        EXPERIMENTS["hrl"].result.from_json(doc)


@pytest.mark.parametrize("name", [n for n in EXPERIMENTS if (RESULTS / f"{n}.json").exists()])
def test_the_bare_command_runs_the_size_the_report_holds(name):
    """`hsl experiment NAME` (its first size) reproduces the committed result, number for
    number: the report's size is each experiment's default, under the name it is labelled."""
    from hsl.experiments.base import encode
    doc = json.loads((RESULTS / f"{name}.json").read_text())
    e = EXPERIMENTS[name]
    default = next(iter(e.sizes))
    if doc.get("size") is not None:  # a size of fields (the real traces' study has none)
        assert json.loads(json.dumps(encode(e.sizes[default]))) == doc["size"]
    assert doc["size_name"].split(",")[0] == default
