"""A user's own teacher is their code: what it raises is reported as their error, with the
hsl call stack, not as a failure of hsl."""

from __future__ import annotations

import textwrap

import pytest

from hsl.check import check_file
from hsl.cli.main import main
from hsl.interp import run_episode
from hsl.robot import open_robot

MANIFEST = textwrap.dedent("""\
    hsl_robot: 1
    name: plane
    adapter: plane.py:Plane
    actions:
      Mark: {args: [{name: x, unit: m}], returns: [{name: x, unit: m}]}
    tasks:
      draw: {max_steps: 100}
    teachers: [oracle]
    """)
ADAPTER = textwrap.dedent("""\
    class Plane:
        def __init__(self, manifest, **options):
            self.manifest, self.sim_time = manifest, 0.0

        def reset(self, task, seed=None):
            self.marks = []

        def act(self, name, args):
            self.marks.append(args[0])
            return args

        def success(self):
            return bool(self.marks)

        def teacher(self, kind, seed=None, fault=""):
            return Oracle(fault)

        def close(self):
            pass


    class Oracle:
        def __init__(self, fault):
            self.fault = fault

        def body(self, skill):
            return {"Draw": self}[skill + self.fault.replace("step", "")]  # raises: body

        def start(self, args):
            return self

        def step(self, cnt, prev, ret):
            if self.fault == "step" and cnt == 1:
                return [][cnt]  # raises: step
            return ("Mark", (0.1,)) if cnt == 0 else (None, ())
    """)
SKETCH = "robot plane\ntask draw = Top()\nskill Top() calls Draw {\n    Draw()\n}\n" \
         "skill Draw() calls Mark ?\n"




def line_of(fault: str) -> int:
    """The line of plane.py where the teacher raises on ``fault``."""
    return next(i for i, text in enumerate(ADAPTER.splitlines(), 1)
                if text.endswith(f"# raises: {fault}"))


@pytest.fixture
def plane(tmp_path):
    folder = tmp_path / "plane"
    folder.mkdir()
    (folder / "robot.yaml").write_text(MANIFEST)
    (folder / "plane.py").write_text(ADAPTER)
    (tmp_path / "draw.hsl").write_text(SKETCH)
    return folder


def _run(plane, fault):
    program = check_file(plane.parent / "draw.hsl", plane)
    robot = open_robot("plane", plane)
    return run_episode(program, "draw", robot, teacher="oracle", teacher_options={"fault": fault})


def test_a_sound_teacher_demonstrates(plane):
    ep = _run(plane, "")
    assert ep.success and ep.error is None and ep.kinds["Draw"] == "teacher"


@pytest.mark.parametrize("fault, error", [
    ("body", "KeyError: 'Drawbody'"), ("step", "IndexError: list index out of range")])
def test_what_a_teacher_raises_is_the_users_error_with_the_hsl_stack(plane, fault, error):
    ep = _run(plane, fault)
    line = line_of(fault)
    assert not ep.success
    assert ep.error.message == f"robot plane: teacher 'oracle' raised {error} at plane.py:{line}"
    text = ep.error.render()
    assert "in Top()" in text and "in Draw [teacher]()" in text
    assert "bug in hsl" not in text


def test_hsl_run_reports_it_as_the_users_error(plane, capsys):
    status = main(["run", str(plane.parent / "draw.hsl"), "draw", "--robot", str(plane),
                   "--teacher", "oracle", "--teacher-option", "fault=step"])
    err = capsys.readouterr().err
    assert status == 1
    assert "robot plane: teacher 'oracle' raised IndexError" in err and f"plane.py:{line_of('step')}" in err
    assert "internal error" not in err
