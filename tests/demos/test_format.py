"""Demonstration files: header checks, signature refusal, atomic writes, malformed input."""

from __future__ import annotations

import json
import os

import pytest

from hsl.check import check_file, check_source
from hsl.demos import format as F
from hsl.demos.record import save_episode
from hsl.errors import DataError
from hsl.interp import run_episode


@pytest.fixture
def recorded(tmp_path, toy):
    prog = check_file("programs/examples/reach.hsl")
    paths = []
    for seed in range(3):
        ep = run_episode(prog, "reach", toy, seed=seed, teacher="oracle")
        paths.append(save_episode(tmp_path, prog, ep, "oracle"))
    return prog, paths


def test_round_trip_keeps_every_step_and_the_header(recorded, toy):
    prog, paths = recorded
    demos = F.load_set(paths[0].parent, expect=prog.signatures)
    assert len(demos) == 3
    again = run_episode(prog, "reach", toy, seed=demos[0].header.seed, teacher="oracle")
    assert demos[0].steps == again.steps
    h = demos[0].header
    assert h.robot == "toy" and h.task == "reach" and h.teacher == "oracle"
    assert h.outcome["success"] is True and h.outcome["steps"] == len(demos[0].steps)
    assert {"python", "hsl", "numpy"} <= set(h.versions)
    assert h.signature_hash == F.program_hash(prog.signatures)


def test_saving_the_same_recording_twice_stores_it_once(recorded, toy):
    prog, paths = recorded
    ep = run_episode(prog, "reach", toy, seed=0, teacher="oracle")
    assert save_episode(paths[0].parent, prog, ep, "oracle") == paths[0]
    assert len(list(paths[0].parent.iterdir())) == 3


def test_a_changed_signature_is_refused_naming_the_skill(recorded):
    _, paths = recorded
    src = open("programs/examples/reach.hsl").read().replace(
        "skill Step(x: real m, goal: real m)", "skill Step(x: real m, goal: real px)")
    changed = check_source(src, "reach.hsl")
    with pytest.raises(DataError, match=r"skill Step changed: arguments were \(x: real m, goal: "
                       r"real m\), now \(x: real m, goal: real px\)"):
        F.load_set(paths[0].parent, expect=changed.signatures)


def test_a_crash_while_writing_leaves_no_partial_file_and_keeps_old_ones(recorded, toy,
                                                                      monkeypatch):
    prog, paths = recorded
    before = {p: p.read_bytes() for p in paths}
    ep = run_episode(prog, "reach", toy, seed=9, teacher="oracle")

    def boom(*a, **k):
        raise KeyboardInterrupt
    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(KeyboardInterrupt):
        save_episode(paths[0].parent, prog, ep, "oracle")
    monkeypatch.undo()
    assert sorted(paths[0].parent.iterdir()) == sorted(paths)  # no temp file left behind
    assert all(p.read_bytes() == b for p, b in before.items())


@pytest.mark.parametrize("content, message", [
    ("", "empty file"),
    ("not json\n", "1: not JSON"),
    ('{"x": 1}\n', "not an hsl demonstration"),
    ('{"hsl_demo": 99}\n', "format 99 is not supported"),
])
def test_malformed_files_get_clear_errors(tmp_path, content, message):
    p = tmp_path / "bad.jsonl"
    p.write_text(content)
    with pytest.raises(DataError, match=message):
        F.load(p)


def test_bad_step_lines_name_the_line(recorded, tmp_path):
    _, paths = recorded
    lines = paths[0].read_text().splitlines()
    step = json.loads(lines[1])
    step["cnt"] = -1
    bad = tmp_path / "bad.jsonl"
    bad.write_text("\n".join([lines[0], json.dumps(step)]) + "\n")
    with pytest.raises(DataError, match=r"bad.jsonl:2: malformed step .*non-negative"):
        F.load(bad)
    bad.write_bytes(b"\xff\xfe")
    with pytest.raises(DataError, match="not a text file"):
        F.load(bad)


def test_non_finite_values_are_never_written(tmp_path):
    h = F.Header("p", {}, "toy", "reach", 0)
    with pytest.raises(ValueError):
        F.save(tmp_path, h, [F.Step("A", (float("inf"),), 0, None, (), None, (), 0)])
    assert list(tmp_path.iterdir()) == []


def test_a_misspelled_header_key_is_refused_with_file_and_line(tmp_path):
    import hsl
    program = hsl.load_program("programs/examples/reach.hsl")
    ep = hsl.run_episode(program, "reach", hsl.open_robot("toy"), teacher="oracle")
    path = hsl.save_episode(tmp_path, program, ep, "oracle")
    first, rest = path.read_text().split("\n", 1)
    path.write_text(first.replace('"teacher"', '"teachr"') + "\n" + rest)
    with pytest.raises(DataError, match=r":1: error: header: unknown key 'teachr'; did you "
                                        r"mean 'teacher'\?"):
        hsl.load_demos(tmp_path, program)
