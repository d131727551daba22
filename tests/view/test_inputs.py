"""`hsl view`'s inputs: what it reads, and the clear errors for what it cannot show."""

from __future__ import annotations

import json

import pytest

from hsl.cli.main import main
from hsl.demos import frames
from hsl.demos.format import load
from hsl.errors import DataError
from hsl.view import page_for
from hsl.view.inputs import collect
from hsl.view.learning import curve_points


def _data(page: str) -> dict:
    start = page.index('<script id="hsl-data" type="application/json">') + 46
    return json.loads(page[start:page.index("</script>", start)])


def test_a_demonstration_becomes_columns_with_signatures(reach_demo):
    page, bundle = page_for([str(reach_demo)])
    (run,) = _data(page)["runs"]
    demo = load(reach_demo)
    assert run["n"] == len(demo.steps) and run["task"] == "reach"
    names = run["names"]
    assert [names[k] for k in run["steps"]["skill"]] == [s.skill for s in demo.steps]
    assert run["steps"]["args"] == [list(s.args) for s in demo.steps]
    assert run["signatures"]["Step"]["params"] == [["x", "m", "real"], ["goal", "m", "real"]]
    assert run["frames"] is None


def test_the_page_is_self_contained_and_locked_to_no_network(reach_demo):
    page, _ = page_for([str(reach_demo)])
    assert "default-src 'none'" in page and "img-src data:" in page
    for ref in ("src=\"http", "href=\"http", "src=\"//", "@import", "url(http"):
        assert ref not in page


def test_markup_in_data_cannot_close_the_data_script(reach_demo, tmp_path):
    text = reach_demo.read_text().replace('"teacher": "oracle"',
                                          '"teacher": "</script><script>alert(1)</script>"')
    bad = tmp_path / "x.jsonl"
    bad.write_text(text)
    page, _ = page_for([str(bad)])
    assert page.count("</script>") == 2  # the data's own and the viewer's
    assert _data(page)["runs"][0]["teacher"].startswith("</script>")


@pytest.mark.parametrize("text, message", [
    ('{"hello": 1}\n', "not an hsl demonstration"),
    ('{"hsl_demo": 7, "program": "p"}\n', "demonstration format 7 is not supported"),
    ("", "empty file"),
    ("\x00\x01binary", "not JSON"),
])
def test_bad_demonstrations_are_refused_naming_the_file(tmp_path, text, message):
    p = tmp_path / "bad.jsonl"
    p.write_text(text)
    with pytest.raises(DataError, match=message) as e:
        collect([str(p)])
    assert str(p) in e.value.message


def test_truncated_demonstrations_are_refused(reach_demo, tmp_path):
    lines = reach_demo.read_text().splitlines(keepends=True)
    cut_in_line = tmp_path / "a.jsonl"
    cut_in_line.write_text("".join(lines[:-1]) + lines[-1][:10])
    with pytest.raises(DataError, match=r"a.jsonl:\d+: not JSON"):
        collect([str(cut_in_line)])
    cut_at_line = tmp_path / "b.jsonl"
    cut_at_line.write_text("".join(lines[:-2]))
    with pytest.raises(DataError, match="truncated demonstration: its header records"):
        collect([str(cut_at_line)])


def test_impossible_call_depths_are_refused(reach_demo, tmp_path):
    lines = reach_demo.read_text().splitlines(keepends=True)
    deep = tmp_path / "deep.jsonl"
    deep.write_text("".join(lines[:2]) + lines[2].replace('"depth":0', '"depth":1000000000')
                    .replace('"depth":1', '"depth":1000000000') + "".join(lines[3:]))
    with pytest.raises(DataError, match=r"deep.jsonl:3: .*depth"):
        collect([str(deep)])


def test_cli_reports_bad_input_as_an_error_and_writes_no_page(tmp_path, capsys):
    bad = tmp_path / "notes.json"
    bad.write_text('{"some": "thing"}')
    out = tmp_path / "page.html"
    assert main(["view", str(bad), "-o", str(out)]) == 1
    err = capsys.readouterr().err
    assert "error:" in err and "not a result hsl view knows" in err and "Traceback" not in err
    assert not out.exists()
    assert main(["view", str(tmp_path / "missing.jsonl")]) == 2
    assert "no such file or folder" in capsys.readouterr().err
    (tmp_path / "x.txt").write_text("hello")
    assert main(["view", str(tmp_path / "x.txt"), "-o", str(out)]) == 1
    assert "neither a demonstration" in capsys.readouterr().err


def test_learning_outputs_are_recognised(tmp_path):
    report = {"skill": "Step", "hole": True, "spec": "linear", "family": "linear",
              "mode": "new", "new_demos": 4, "past_demos": 0, "steps": 12, "op_accuracy": 1.0,
              "columns": [{"name": "Move.x", "rmse": 0.002, "tolerance": 0.01, "unit": "m"}],
              "enum_errors": 0, "validated": True, "reason": "", "tried": [], "notes": []}
    (tmp_path / "learn.json").write_text(json.dumps({"Step": report}))
    curve = {"mode": "auto", "learner": "hsl", "demos": 3, "mean": 2.0, "std": 0.0,
             "failed": False, "skills": ["A", "B"], "skipped": [], "per_skill": {},
             "orders": [{"count": 2, "blockers": [], "order": [0, 1, 2],
                         "first": {"A": {"count": 1, "mode": "new"},
                                   "B": {"count": 2, "mode": "new"}}}]}
    (tmp_path / "curve.json").write_text(json.dumps(curve))
    (tmp_path / "other.json").write_text("[1, 2]")
    policy = {"hsl_policy": 1, "skills": {"Step": {"validated": False, "mode": "joint",
                                                     "report": report, "model": {}}}}
    (tmp_path / "p.policy.json").write_text(json.dumps(policy))
    b = collect([str(tmp_path)])
    assert [r["name"] for r in b.reports] == ["learn.json", "p.policy.json"]
    assert b.reports[1]["skills"][0]["mode"] == "joint"
    assert b.reports[1]["skills"][0]["validated"] is False  # the policy's word, not the report's
    assert b.reports[0]["skills"][0]["columns"][0]["tolerance"] == 0.01
    assert b.curves[0]["series"][0]["points"] == [[1, 1.0], [2, 2.0], [3, 2.0]]
    assert any("other.json" in n for n in b.notes)  # skipped in a folder, said why


def test_experiment_results_give_one_chart_per_task():
    b = collect(["docs/results/set_table.json"])
    (c,) = b.curves
    assert "set_table after clear_table" in c["title"] and c["skills"] == 8
    assert [s["label"] for s in c["series"]][0] == "hsl / per-skill"


def test_curve_points_count_skills_validated_by_then():
    orders = [{"first": {"A": {"count": 1}, "B": {"count": None}}},
              {"first": {"A": {"count": 2}, "B": {"count": 2}}}]
    assert curve_points(orders, ["A", "B"], 2) == [[1, 0.5], [2, 1.5]]


def test_frames_are_embedded_by_step_and_checked(reach_demo, tmp_path):
    import numpy as np
    img = np.zeros((24, 32, 3), np.uint8)
    demo = tmp_path / reach_demo.name
    demo.write_bytes(reach_demo.read_bytes())
    assert frames.save(demo, [img, img], [0, 3]) is not None
    assert frames.save(demo, [img], [0]) is None  # the same episode again: kept as it was
    (run,) = collect([str(demo)]).runs
    assert run["frames"]["steps"] == [0, 3]
    assert run["frames"]["images"][0].startswith("data:image/jpeg;base64,")
    index = frames.folder_for(demo) / frames.INDEX
    doc = json.loads(index.read_text())
    doc["frames"][0]["file"] = "../../etc/passwd"
    index.write_text(json.dumps(doc))
    with pytest.raises(DataError, match="not a file of this folder"):
        collect([str(demo)])
