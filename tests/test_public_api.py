"""The public Python API (docs/api.md), used only through ``import hsl``."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest

import hsl

ROBOT = textwrap.dedent("""\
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
            return (self.marks[5],)  # a bug in the adapter: IndexError

        def success(self):
            return True

        def teacher(self, kind, seed=None, error=0.0):
            return None

        def close(self):
            pass
    """)
SKETCH = "robot plane\ntask draw = Draw()\nskill Draw() calls Mark model linear {\n" \
         "    let x = Mark(2 cm)\n}\n"


def test_the_documented_names_are_the_public_surface():
    assert set(hsl.__all__) == {"__version__", *hsl._API}
    for name in hsl._API:
        assert getattr(hsl, name) is not None


def test_import_hsl_is_cheap():
    code = "import sys, hsl; print(sorted(m for m in ('sklearn', 'mujoco', 'numpy') " \
           "if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_record_learn_and_run_through_the_api(tmp_path):
    program = hsl.load_program("programs/examples/reach.hsl")
    robot = hsl.open_robot("toy")
    for seed in range(6):
        ep = hsl.run_episode(program, "reach", robot, seed=seed, teacher="oracle")
        assert ep.success
        hsl.save_episode(tmp_path, program, ep, "oracle")
    demos = hsl.load_demos(tmp_path, program)
    assert len(demos) == 6
    res = hsl.learn_skills(program, demos)
    assert res.ok
    ep = hsl.run_episode(program, "reach", robot, hsl.RunOptions(seed=99, policy=res.policy))
    assert isinstance(ep, hsl.Episode) and ep.success


@pytest.fixture
def plane(tmp_path):
    folder = tmp_path / "plane"
    folder.mkdir()
    (folder / "robot.yaml").write_text(ROBOT)
    (folder / "plane.py").write_text(ADAPTER)
    (tmp_path / "draw.hsl").write_text(SKETCH)
    return folder


def test_an_exception_in_a_users_adapter_is_their_error_with_the_hsl_stack(plane):
    program = hsl.load_program(plane.parent / "draw.hsl", plane)
    ep = hsl.run_episode(program, "draw", hsl.open_robot("plane", plane))
    assert not ep.success
    assert "robot plane: act('Mark') raised IndexError" in ep.error.message
    assert "plane.py:9" in ep.error.message
    assert "in Draw()" in ep.error.render()


def test_teachers_and_their_options_are_checked(plane):
    program = hsl.load_program(plane.parent / "draw.hsl", plane)
    robot = hsl.open_robot("plane", plane)
    with pytest.raises(hsl.HslError, match="robot plane has no teacher 'human'"):
        hsl.run_episode(program, "draw", robot, teacher="human")
    with pytest.raises(hsl.HslError, match="oracle teacher of robot plane has no option 'eror'"):
        hsl.run_episode(program, "draw", robot, teacher="oracle",
                        teacher_options={"eror": 0.02})


def test_the_call_stack_shows_arguments_in_display_units(sketch, toy):
    program = sketch("task reach = Go(0.25)\nskill Go(d: real m) calls Move {\n"
                     "    let x = Move(d * 1000)\n}\n")
    ep = hsl.run_episode(program, "reach", toy)
    assert "in Go(25cm)" in ep.error.render()
