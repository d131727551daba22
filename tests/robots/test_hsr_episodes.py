"""Whole hsr episodes through the interpreter with the oracle teacher: success, determinism."""

from __future__ import annotations

from pathlib import Path

import pytest

from hsl.check import check_file
from hsl.interp import run_episode
from hsl.robot import open_robot

PROGRAMS = Path(__file__).resolve().parents[2] / "programs"


@pytest.fixture(scope="module")
def robot():
    r = open_robot("hsr")
    yield r
    r.close()


@pytest.fixture(scope="module")
def table():
    return check_file(PROGRAMS / "table.hsl")


@pytest.fixture(scope="module")
def pyramid():
    return check_file(PROGRAMS / "pyramid.hsl")


def test_sketches_check_with_the_papers_skills(table, pyramid):
    assert set(table.skills) == {"MoveDishes", "MoveDish", "PickDish", "PlaceDish",
                                 "MoveToDish", "GraspDish", "MoveHome", "MoveToLoc"}
    assert table.holes == ["MoveToLoc"] and set(table.tasks) == {"clear_table", "set_table"}
    assert len(pyramid.skills) == 10 and pyramid.holes == ["MoveToPos"]
    assert set(pyramid.tasks) == {"pyramid2", "pyramid3", "pyramid4", "pyramid5"}


def test_same_seed_same_trace_and_outcome(table, robot):
    a = run_episode(table, "clear_table", robot, seed=3, teacher="oracle")
    b = run_episode(table, "clear_table", robot, seed=3, teacher="oracle")
    assert a.success and b.success
    assert a.steps == b.steps and a.sim_time == b.sim_time
    c = run_episode(table, "clear_table", robot, seed=4, teacher="oracle")
    assert c.steps != a.steps


def test_set_table_with_the_oracle(table, robot):
    ep = run_episode(table, "set_table", robot, seed=3, teacher="oracle")
    assert ep.error is None and ep.success
    picks = [s.op_args for s in ep.steps if s.skill == "MoveDish" and s.op == "PickDish"]
    assert picks[:2] == [("plate", "blue"), ("cup", "blue")]


def test_pyramid2_with_the_oracle(pyramid, robot):
    ep = run_episode(pyramid, "pyramid2", robot, seed=0, teacher="oracle")
    assert ep.error is None and ep.success
    assert sum(s.op == "MoveToPos" for s in ep.steps) == 9  # three glasses, three motions each


def test_without_a_teacher_the_hole_is_reported(table, robot):
    ep = run_episode(table, "clear_table", robot, seed=0)
    assert not ep.success and "MoveToLoc" in ep.error.message


def test_keyboard_teacher_through_the_interpreter(table, robot):
    import io
    keys = io.StringIO("ww\n" + "\n" * 3)  # jog 2 cm ahead once, then only Enter
    ep = run_episode(table, "set_table", robot, seed=3, teacher="keyboard",
                     teacher_options={"keys": keys, "out": io.StringIO()})
    # two dishes, two motions each: every Enter became one recorded MoveBaseRel
    moves = [s for s in ep.steps if s.skill == "MoveToLoc" and s.op == "MoveBaseRel"]
    assert len(moves) == 4 and ep.error is None
    assert moves[0].op_args[0] == pytest.approx(0.02, abs=3e-3)
    assert moves[1].op_args == pytest.approx((0.0, 0.0, 0.0), abs=1e-3)
    assert not ep.success  # nobody drove to the dishes
