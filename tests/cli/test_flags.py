"""Library errors say what is wrong in their own terms and name the option that would change
the outcome; only the command line names flags, each option's from one table (hsl.cli.flags)."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

from hsl.cli.flags import FLAGS, with_flags
from hsl.cli.main import main
from hsl.errors import HslError

HSL = Path(__file__).resolve().parents[2] / "hsl"
FLAG = re.compile(r"(?<![\w-])--[a-z][a-z-]*")


def _calls():
    """(file, call) for every call of an error class or FileResult in library code."""
    for f in sorted(HSL.rglob("*.py")):
        rel = f.relative_to(HSL).as_posix()
        if rel.startswith("cli/"):
            continue
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, ast.Call):
                fn = node.func
                name = getattr(fn, "id", None) or getattr(fn, "attr", "")
                if name.endswith("Error") or name in ("FileResult", "Refused"):
                    yield rel, node


def test_library_errors_name_no_flag():
    found = [f"{rel}:{s.lineno}: {s.value[:60]!r}" for rel, call in _calls()
             for s in ast.walk(call)
             if isinstance(s, ast.Constant) and isinstance(s.value, str) and FLAG.search(s.value)]
    assert not found, "name the option (option=...) instead of the flag:\n" + "\n".join(found)


def test_every_option_a_library_error_names_has_a_flag():
    named = set()
    for _, call in _calls():
        for kw in call.keywords:
            if kw.arg in ("option", "options"):
                named |= {c.value for c in ast.walk(kw.value)
                          if isinstance(c, ast.Constant) and isinstance(c.value, str)}
    assert "robot_dir" in named and "max_steps" in named  # the scan sees them
    assert named <= set(FLAGS), sorted(named - set(FLAGS))


def _raised(fn) -> HslError:
    with pytest.raises(HslError) as e:
        fn()
    return e.value


def _cases(tmp_path):
    from hsl.render import Recorder
    from hsl.robot import find_robot
    from hsl.server.client import Client, token_from
    from hsl.teach.viewer import viewed
    (tmp_path / "r").mkdir()
    (tmp_path / "r" / "robot.yaml").write_text("name: r\n")
    return {
        "a manifest for a folder": (lambda: find_robot("r", tmp_path / "r" / "robot.yaml"),
                                    "robot_dir"),
        "an unknown robot": (lambda: find_robot("no_such_robot"), "robot_dir"),
        "a video file name": (lambda: Recorder(None, tmp_path / "v.txt"), "render"),
        "no token": (lambda: token_from(None), "token"),
        "no server": (lambda: Client.connect(None, "t"), "server"),
        "no display for a viewer": (lambda: viewed(None), "viewer"),
    }


def test_a_library_call_names_the_option_and_the_command_line_its_flag(tmp_path, monkeypatch):
    for var in ("HSL_TOKEN", "HSL_SERVER", "HSL_ROBOT_PATH", "DISPLAY", "WAYLAND_DISPLAY"):
        monkeypatch.delenv(var, raising=False)
    monkeypatch.setattr("sys.platform", "linux")
    for what, (call, option) in _cases(tmp_path).items():
        e = _raised(call)
        assert e.options == (option,) and not FLAG.search(e.message), what
        assert with_flags(e).render().endswith(f"({FLAGS[option]})"), what
        assert with_flags(e).message.count(FLAGS[option]) == 1, what  # added once


def test_the_command_line_says_the_flag(tmp_path, capsys):
    (tmp_path / "r").mkdir()
    yaml = tmp_path / "r" / "robot.yaml"
    yaml.write_text("name: r\n")
    (tmp_path / "d.hsl").write_text("robot r\ntask draw = D()\nskill D() calls Mark ?\n")
    assert main(["check", str(tmp_path / "d.hsl"), "--robot", str(yaml)]) == 2
    err = capsys.readouterr().err
    assert "that is a robot's robot.yaml" in err and "(--robot DIR)" in err


def test_leaf_rows_without_a_skill_say_so_without_flags():
    from hsl.datasets.rebuild import leaf_problem
    why = leaf_problem({}, None, None, {})
    assert why is not None and "name the skill and the action" in why and not FLAG.search(why)
