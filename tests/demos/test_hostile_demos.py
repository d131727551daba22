"""Hostile demonstration files: every reader (hsl trace show, hsl learn) refuses them cleanly."""

from __future__ import annotations

import json

import pytest

from hsl.check import check_file
from hsl.cli.main import main
from hsl.demos import format as F
from hsl.demos.record import save_episode
from hsl.errors import DataError
from hsl.interp import run_episode

REACH = "programs/examples/reach.hsl"
KINDS = ["integer 10**309 in args", "integer of 4301 digits", "depth 1e400", "cnt 10**4000",
         "args 1e308", "args NaN", "args -Infinity", "nested 100000 deep"]


@pytest.fixture
def good(tmp_path, toy):
    prog = check_file(REACH)
    ep = run_episode(prog, "reach", toy, seed=0, teacher="oracle")
    return save_episode(tmp_path / "good", prog, ep, "oracle")


def _hostile(good, tmp_path, hostile_steps, kind, where="step"):
    lines = good.read_text().splitlines()
    if where == "step":
        lines[1] = hostile_steps(lines[1])[kind]
    else:  # the same literal inside the header's outcome
        bad = hostile_steps(json.dumps({"args": [0], "cnt": 0, "depth": 0}))[kind]
        lines[0] = lines[0][:-1] + ', "extra": ' + bad + "}"
    path = tmp_path / "bad" / "reach-0-bad.jsonl"
    path.parent.mkdir(exist_ok=True)
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.mark.parametrize("kind", KINDS)
def test_hostile_steps_are_refused_naming_the_line(good, tmp_path, hostile_steps, kind):
    path = _hostile(good, tmp_path, hostile_steps, kind)
    with pytest.raises(DataError) as e:
        F.load(path)
    assert e.value.message.startswith(f"{path}:2: "), e.value.message
    assert len(e.value.message) < 300


@pytest.mark.parametrize("kind", ["integer of 4301 digits", "depth 1e400", "args NaN",
                                  "nested 100000 deep"])
def test_hostile_headers_are_refused_naming_the_line(good, tmp_path, hostile_steps, kind):
    path = _hostile(good, tmp_path, hostile_steps, kind, where="header")
    with pytest.raises(DataError) as e:
        F.load(path)
    assert e.value.message.startswith(f"{path}:1: "), e.value.message


@pytest.mark.parametrize("kind", KINDS)
def test_trace_show_and_learn_report_bad_data_not_an_internal_error(good, tmp_path,
                                                                     hostile_steps, kind, capsys):
    path = _hostile(good, tmp_path, hostile_steps, kind)
    assert main(["trace", "show", str(path)]) == 1
    err = capsys.readouterr().err
    assert "internal error" not in err and f"{path}:2:" in err
    out = tmp_path / "p.policy.json"
    assert main(["learn", REACH, "--demos", str(path.parent), "-o", str(out)]) == 1
    err = capsys.readouterr().err
    assert "internal error" not in err and f"{path}:2:" in err
    assert not out.exists()


def test_values_at_the_bounds_are_kept(good, tmp_path):
    lines = good.read_text().splitlines()
    step = json.loads(lines[1])
    step["args"][0] = F.MAX_REAL
    step["cnt"], step["depth"] = F.MAX_COUNT - 1, F.MAX_DEPTH - 1
    lines[1] = json.dumps(step)
    path = tmp_path / "edge.jsonl"
    path.write_text("\n".join(lines) + "\n")
    s = F.load(path).steps[0]
    assert (s.args[0], s.cnt, s.depth) == (F.MAX_REAL, F.MAX_COUNT - 1, F.MAX_DEPTH - 1)
