"""hsl installed from its wheel (not editable) works from any directory."""

from __future__ import annotations

import json
import subprocess


def hsl(installed_hsl, *args, cwd):
    return subprocess.run([str(installed_hsl), *args], cwd=cwd, capture_output=True, text=True,
                          timeout=600)


def test_the_wheel_ships_robots_and_sketches_under_hsl(installed_hsl, tmp_path):
    python = installed_hsl.parent / "python"
    code = ("import importlib.util, json, hsl.bundled as b; print(json.dumps(["
            "str(b.robots_dir()), str(b.programs_dir()), importlib.util.find_spec('robots') is "
            "None]))")
    out = subprocess.run([str(python), "-c", code], cwd=tmp_path, capture_output=True, text=True,
                         check=True).stdout
    robots, programs, no_top_level = json.loads(out)
    env = str(installed_hsl.parent.parent)
    assert robots.startswith(env) and robots.endswith("hsl/robots")
    assert programs.startswith(env) and programs.endswith("hsl/programs")
    assert no_top_level  # no package of the generic name `robots`


def test_the_installed_hsl_runs_a_bundled_sketch_from_another_directory(installed_hsl, tmp_path):
    r = hsl(installed_hsl, "run", "programs/examples/reach.hsl", "reach", "--teacher", "oracle",
            "--episodes", "2", "--trace", "demos", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "2/2 episodes succeeded" in r.stdout
    assert len(list((tmp_path / "demos").glob("reach-*.jsonl"))) == 2
    r = hsl(installed_hsl, "check", "programs/table.hsl", cwd=tmp_path)
    assert r.returncode == 0, r.stderr


def test_the_wheel_ships_the_pages_scripts(installed_hsl, tmp_path):
    """The viewer's and the teaching page's scripts, their common part included."""
    python = installed_hsl.parent / "python"
    code = ("from hsl.teach.page import page; from hsl.view.page import render; "
            "print(all('function el(' in p for p in (page('t'), render({}, 't'))))")
    out = subprocess.run([str(python), "-c", code], cwd=tmp_path, capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "True"
