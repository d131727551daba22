"""A user's own robot folder (the `plane` fixture, tests/conftest.py): found, checked and
refused with the reason."""

from __future__ import annotations

import re

import pytest

from hsl.check import check_source
from hsl.cli.main import main
from hsl.errors import DataError, UsageError
from hsl.robot import find_robot, load_manifest, open_robot

@pytest.mark.parametrize("what, reason", [
    ("missing", "no such robot folder"), ("empty", "an empty folder"),
    ("yaml", "that is a robot's robot.yaml")])
def test_a_bad_robot_dir_is_refused_with_the_reason(tmp_path, plane, what, reason):
    arg = {"missing": tmp_path / "nope", "empty": tmp_path / "empty",
           "yaml": plane / "robot.yaml"}[what]
    (tmp_path / "empty").mkdir()
    with pytest.raises(UsageError, match=reason):
        find_robot("plane", arg)
    (tmp_path / "d.hsl").write_text("robot plane\ntask draw = D()\nskill D() calls Mark ?\n")
    assert main(["check", str(tmp_path / "d.hsl"), "--robot", str(arg)]) == 2


def test_a_sketch_naming_another_robot_than_the_manifest_is_refused(plane):
    with pytest.raises(Exception, match="the manifest in .* is robot 'plane'"):
        check_source("robot planar\ntask draw = D()\nskill D() calls Mark ?\n", "d.hsl",
                     plane)


def test_the_search_path_finds_a_users_robots_by_name(plane, monkeypatch):
    monkeypatch.setenv("HSL_ROBOT_PATH", str(plane.parent))
    assert find_robot("plane") == plane
    check_source("robot plane\ntask draw = D()\nskill D() calls Mark ?\n", "d.hsl")
    assert find_robot("toy").name == "toy"  # the bundled robots come after it


@pytest.mark.parametrize("line, edit, message", [
    (3, ("adapter:", "adaptr:"), "unknown key 'adaptr'; did you mean 'adapter'?"),
    (7, ("max_steps", "max_step"), "unknown key 'max_step' in tasks.draw"),
    (4, ("actions:", "actoins:"), "unknown key 'actoins'")])
def test_a_misspelled_manifest_key_is_refused_with_file_and_line(plane, line, edit, message):
    (plane / "robot.yaml").write_text((plane / "robot.yaml").read_text().replace(*edit))
    with pytest.raises(DataError) as e:
        load_manifest(plane)
    assert re.search(rf"robot.yaml:{line}:\d+: error: {re.escape(message)}", e.value.message)


def test_an_adapter_that_fails_to_load_is_the_users_error(plane):
    (plane / "plane.py").write_text("import nonexistent_module\n")
    with pytest.raises(Exception, match="robot plane: loading plane.py raised "
                                        "ModuleNotFoundError.* at plane.py:1"):
        open_robot("plane", plane)
