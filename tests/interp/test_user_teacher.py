"""A user's own teacher is their code: what it raises is reported as their error, with the
hsl call stack, not as a failure of hsl.  The robot is the `plane` fixture (tests/conftest.py)."""

from __future__ import annotations

import pytest

from hsl.check import check_file
from hsl.cli.main import main
from hsl.interp import run_episode
from hsl.robot import open_robot

SKETCH = "robot plane\ntask draw = Top()\nskill Top() calls Draw {\n    Draw()\n}\n" \
         "skill Draw() calls Mark ?\n"


@pytest.fixture
def draw(plane):
    (plane.parent / "draw.hsl").write_text(SKETCH)
    return plane.parent / "draw.hsl"


def _run(plane, draw, fault):
    program = check_file(draw, plane)
    robot = open_robot("plane", plane)
    return run_episode(program, "draw", robot, teacher="oracle", teacher_options={"fault": fault})


def test_a_sound_teacher_demonstrates(plane, draw):
    ep = _run(plane, draw, "")
    assert ep.success and ep.error is None and ep.kinds["Draw"] == "teacher"


@pytest.mark.parametrize("fault, error", [
    ("body", "KeyError: 'Drawbody'"), ("step", "IndexError: list index out of range")])
def test_what_a_teacher_raises_is_the_users_error_with_the_hsl_stack(plane, draw, fault, error,
                                                                    plane_raises_at):
    ep = _run(plane, draw, fault)
    assert not ep.success
    assert ep.error.message == (f"robot plane: teacher 'oracle' raised {error} "
                                f"at plane.py:{plane_raises_at(fault)}")
    text = ep.error.render()
    assert "in Top()" in text and "in Draw [teacher]()" in text
    assert "bug in hsl" not in text


def test_hsl_run_reports_it_as_the_users_error(plane, draw, capsys, plane_raises_at):
    status = main(["run", str(draw), "draw", "--robot", str(plane), "--teacher", "oracle",
                   "--teacher-option", "fault=step"])
    err = capsys.readouterr().err
    assert status == 1
    assert "robot plane: teacher 'oracle' raised IndexError" in err
    assert f"plane.py:{plane_raises_at('step')}" in err and "internal error" not in err
