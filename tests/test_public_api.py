"""The public Python API (docs/api.md), used only through ``import hsl``."""

from __future__ import annotations

import subprocess
import sys

import pytest

import hsl

SKETCH = "robot plane\ntask draw = Draw()\nskill Draw() calls Mark model linear {\n" \
         "    let x = Mark(2 m)\n}\n"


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
def draw(plane):
    """The user's robot of tests/conftest.py, and a sketch whose Mark(2 m) meets its bug."""
    (plane.parent / "draw.hsl").write_text(SKETCH)
    return plane.parent / "draw.hsl"


def test_an_exception_in_a_users_adapter_is_their_error_with_the_hsl_stack(plane, draw,
                                                                          plane_raises_at):
    program = hsl.load_program(draw, plane)
    ep = hsl.run_episode(program, "draw", hsl.open_robot("plane", plane))
    assert not ep.success
    assert "robot plane: act('Mark') raised IndexError" in ep.error.message
    assert f"plane.py:{plane_raises_at('act')}" in ep.error.message
    assert "in Draw()" in ep.error.render()


def test_teachers_and_their_options_are_checked(plane, draw):
    program = hsl.load_program(draw, plane)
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
