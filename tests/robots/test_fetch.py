"""The fetch robot: manifest, Move and its observation, the variants' physics, success, determinism."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco is imported, for the GL test

import mujoco  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from hsl.check import check_file, check_source  # noqa: E402
from hsl.errors import HslError, UsageError  # noqa: E402
from hsl.interp import run_episode  # noqa: E402
from hsl.bundled import programs_dir, robots_dir  # noqa: E402
from hsl.robot import ActionError, load_manifest, open_robot  # noqa: E402
from hsl.robots.fetch import adapter as A  # noqa: E402
from hsl.robots.fetch.tasks import TASKS  # noqa: E402

PROGRAMS = programs_dir()
TASK_NAMES = ["push", "push_gate", "push_gap", "pick_and_place", "pick_and_place_wall",
              "pick_and_place_table"]


@pytest.fixture(scope="module")
def fetch():
    robot = open_robot("fetch")
    yield robot
    robot.close()


def obs(robot) -> np.ndarray:
    return np.asarray(robot.act("Observe", ()))


def hold(robot, n: int = 3, grip: float = 1.0) -> np.ndarray:
    out = None
    for _ in range(n):
        out = np.asarray(robot.act("Move", (0.0, 0.0, 0.0, grip)))
    return out


def reach(robot, target, grip: float = 1.0, n: int = 12) -> np.ndarray:
    """A proportional reach, as the oracle does it."""
    o = obs(robot)
    for _ in range(n):
        d = (np.asarray(target) - o[:3]) / A.STEP
        o = np.asarray(robot.act("Move", (*d, grip)))
    return o


def place_cube(robot, x, y, z=0.425):
    d = robot.data
    d.qpos[robot._oq:robot._oq + 7] = (x, y, z, 1, 0, 0, 0)
    d.qvel[:] = 0
    mujoco.mj_forward(robot.model, d)


def test_manifest_declares_move_observe_and_the_six_tasks():
    m = load_manifest(robots_dir() / "fetch")
    assert set(m.actions) == {"Move", "Observe"}
    move = m.actions["Move"]
    assert [a.name for a in move.args] == ["dx", "dy", "dz", "gripper"]
    assert len(move.returns) == A.OBS_SIZE == 28
    assert [r.name for r in move.returns] == [r.name for r in m.actions["Observe"].returns]
    assert [r.name for r in move.returns][25:] == ["goal_x", "goal_y", "goal_z"]
    assert set(m.tasks) == set(TASK_NAMES) == set(TASKS)
    assert m.teachers == ("oracle",)
    assert sum(A.CHUNKS) == A.N_SUBSTEPS == 20


def test_move_shifts_the_gripper_5_cm_per_unit_and_saturates(fetch):
    fetch.reset("pick_and_place", 0)
    start = obs(fetch)[:3]
    fetch.act("Move", (0.5, 0.0, 0.0, 1.0))
    after = hold(fetch, 2)[:3]
    assert after[0] - start[0] == pytest.approx(0.025, abs=1e-3)
    assert np.abs(after[1:] - start[1:]).max() < 1e-3
    fetch.act("Move", (0.0, -1.0, 1.0, 1.0))
    moved = hold(fetch, 2)[:3] - after
    assert moved == pytest.approx([0.0, -0.05, 0.05], abs=1e-3)
    fetch.act("Move", (0.0, 0.0, 7.0, 1.0))  # saturates at 1 unit, like gymnasium's clip
    assert hold(fetch, 2)[2] - after[2] - 0.05 == pytest.approx(0.05, abs=1e-3)
    assert fetch.sim_time == pytest.approx(9 * 0.04)  # 9 Moves of 20 x 2 ms


def test_observation_layout_follows_gymnasium_fetch(fetch):
    fetch.reset("push", 3)
    o = obs(fetch)
    d = fetch.data
    grip, cube = d.site_xpos[fetch._grip], d.site_xpos[fetch._object]
    assert o[0:3] == pytest.approx(grip)
    assert o[3:6] == pytest.approx(cube)
    assert o[6:9] == pytest.approx(cube - grip)
    assert o[9:11] == pytest.approx([A.FINGER_OPEN] * 2, abs=2e-3)  # finger openings
    assert o[11:14] == pytest.approx([0, 0, 0], abs=1e-3)  # the cube starts square
    assert np.abs(o[14:25]).max() < 1e-3  # everything at rest
    assert o[25:28] == pytest.approx(fetch.goal)
    assert o[5] == pytest.approx(0.425, abs=1e-3)
    o = np.asarray(fetch.act("Move", (1.0, 0.0, 0.0, 1.0)))
    assert 0 < o[20] <= 0.05 + 1e-3  # gripper velocity x 0.04 s: metres per action
    assert o[14] == pytest.approx(-o[20], abs=1e-3)  # cube velocity is relative to the gripper


def test_mat2euler_inverts_static_xyz_rotations():
    for angles in ([0.3, -0.2, 1.1], [-1.0, 0.5, -2.5], [0.0, 0.0, 0.0]):
        m = np.zeros(9)
        rx, ry, rz = angles
        # R = Rz Ry Rx, composed from quaternions
        qs = [np.array([np.cos(a / 2), *(np.sin(a / 2) * e)]) for a, e in
              ((rz, np.array([0, 0, 1.0])), (ry, np.array([0, 1.0, 0])),
               (rx, np.array([1.0, 0, 0])))]
        q = qs[0]
        for p in qs[1:]:
            out = np.zeros(4)
            mujoco.mju_mulQuat(out, q, p)
            q = out
        mujoco.mju_quat2Mat(m, q)
        assert A.mat2euler(m.reshape(3, 3)) == pytest.approx(angles, abs=1e-9)


def test_push_tasks_hold_the_fingers_open(fetch):
    fetch.reset("push", 1)
    o = hold(fetch, 4, grip=-1.0)
    assert o[9:11] == pytest.approx([A.FINGER_OPEN] * 2, abs=2e-3)
    fetch.reset("pick_and_place", 1)
    o = hold(fetch, 4, grip=-1.0)
    assert o[9:11].max() < 2e-3  # closed on nothing


def test_the_gate_sinks_only_when_the_cube_presses_the_button(fetch):
    fetch.reset("push_gate", 0)
    gate = fetch.model.jnt_qposadr[fetch._id("joint", "gate")]
    top = fetch.landmarks["gate_top"][0]
    assert top == pytest.approx(0.48)
    hold(fetch, 5)
    assert not fetch.gate_open and fetch.data.qpos[gate] == pytest.approx(0, abs=1e-3)
    bx, by = fetch.landmarks["button"][:2]
    place_cube(fetch, bx, by)  # test set-up: the cube put down on the green button
    hold(fetch, 3)
    assert fetch.gate_open
    assert fetch.data.qpos[gate] < -0.09  # the slide joint drove the barrier into the table


def test_the_closed_gate_stops_the_cube(fetch):
    fetch.reset("push_gate", 2)
    o = obs(fetch)
    x = o[3]
    reach(fetch, (x, o[4], 0.52))
    reach(fetch, (x, o[4], 0.425))
    o = reach(fetch, (x, 0.95, 0.425))  # drag it straight at the barrier
    assert not fetch.gate_open
    assert o[4] < 0.74 - 0.025 + 2e-3  # the cube is still on its own half


def test_the_gap_makes_the_cube_fall(fetch):
    fetch.reset("push_gap", 0)
    place_cube(fetch, 1.2, 0.6)
    reach(fetch, (1.2, 0.6, 0.52), n=6)
    reach(fetch, (1.2, 0.6, 0.425), n=4)
    o = reach(fetch, (1.2, 0.75, 0.425), n=6)  # into the gap
    o = hold(fetch, 10)
    assert o[5] < 0.3  # fell below the table top (0.4 m)
    assert not fetch.success()


def test_success_is_the_cube_within_5_cm_of_the_goal(fetch):
    fetch.reset("push", 5)
    assert not fetch.success()
    gx, gy, gz = fetch.goal
    place_cube(fetch, gx + 0.03, gy + 0.03, gz)
    assert fetch.success()
    place_cube(fetch, gx + 0.04, gy + 0.04, gz)
    assert not fetch.success()


def test_the_51st_move_is_refused(fetch):
    fetch.reset("push", 0)
    for _ in range(50):
        fetch.act("Move", (0.0, 0.0, 0.0, 1.0))
    fetch.act("Observe", ())  # costs nothing
    with pytest.raises(ActionError, match="action limit"):
        fetch.act("Move", (0.0, 0.0, 0.0, 1.0))


def test_bad_requests_are_hsl_errors(fetch):
    with pytest.raises(UsageError, match="no task"):
        fetch.reset("juggle", 0)
    with pytest.raises(UsageError, match="teacher"):
        fetch.teacher("keyboard")
    with pytest.raises(UsageError, match="option"):
        fetch.teacher("oracle", seed=0, eror=1)
    with pytest.raises(UsageError, match="numbers"):
        fetch.teacher("oracle", seed=0, move_error="wide")
    with pytest.raises(UsageError, match=">= 0"):
        fetch.teacher("oracle", seed=0, subgoal_error=-1)
    fetch.reset("push", 0)
    with pytest.raises(ActionError, match="no action"):
        fetch.act("Jump", ())
    fresh = open_robot("fetch")
    with pytest.raises(ActionError, match="reset"):
        fresh.act("Move", (0, 0, 0, 1))


def test_a_sketch_the_oracle_does_not_know_ends_with_an_hsl_error(fetch):
    program = check_source("robot fetch\ntask push = Push()\n"
                           "skill Push() calls Reach model linear ?\n"
                           "skill Reach(x: real m) calls Observe, Move ?\n", "odd.hsl")
    ep = run_episode(program, "push", fetch, seed=0, teacher="oracle")
    assert not ep.success and isinstance(ep.error, HslError)  # not a traceback
    assert "Where" in ep.error.message  # the oracle's Push looks first: not in this sketch


def test_a_reach_without_a_budget_ends_with_an_hsl_error(fetch):
    program = check_source(
        (PROGRAMS / "push.hsl").read_text().replace(
            "skill Push()\n    calls Where, Reach\n    model timed linear\n"
            "    tolerance Reach (1 cm, 1 cm, 1 cm, 0.01, 0.01)\n    ?",
            "skill Push()\n    calls Where, Reach\n{\n    Reach(1.3, 0.7, 0.5, 1, 0)\n}"),
        "zero.hsl")
    assert program.holes == ["Reach"]
    ep = run_episode(program, "push", fetch, seed=0, teacher="oracle")
    assert not ep.success and "at least one" in ep.error.message


SHARED = ("Reach", "Where", "Step")


def test_every_sketch_checks_and_shares_its_low_level_skills():
    sigs = []
    for task in TASK_NAMES:
        program = check_file(str(PROGRAMS / f"{task}.hsl"))
        assert task in program.tasks
        assert set(program.holes) == {program.tasks[task].root, "Reach"}
        assert set(program.skills) == {program.tasks[task].root, *SHARED}
        sigs.append(tuple(program.signatures[s].hash for s in SHARED))
    assert len(set(sigs)) == 1  # one set of low-level skills: demonstrations count for all


def test_reach_decides_from_its_budget_and_steps_to_its_target(fetch):
    """Learnability: without error, Reach's operation is a function of cnt - moves alone
    (Step before the budget is spent, then Where, then return), its Step arguments are its
    own, and it returns what Where returned: all exactly linear in what it sees."""
    seen = set()
    for task, seed in (("push", 1), ("pick_and_place", 2), ("push_gap", 3),
                       ("pick_and_place_wall", 4), ("push_gate", 5)):
        program = check_file(str(PROGRAMS / f"{task}.hsl"))
        ep = run_episode(program, task, fetch, seed=seed, teacher="oracle",
                         teacher_options={"error_scale": 0})
        for s in ep.steps:
            if s.skill != "Reach":
                continue
            left = s.args[4] - s.cnt
            assert s.op == ("Step" if left > 0 else "Where" if left == 0 else None)
            if s.op == "Step":
                assert s.op_args == s.args[:4]
            elif s.op is None:
                assert s.prev == "Where" and s.op_args == s.ret
            seen.add(s.args[4])
    assert {1, 2, 3, 4, 6, 7, 8, 10} <= seen  # the budgets of every plan


@pytest.mark.parametrize("task", TASK_NAMES)
def test_the_oracle_solves_every_task(fetch, task):
    program = check_file(str(PROGRAMS / f"{task}.hsl"))
    for seed in (11, 12):
        ep = run_episode(program, task, fetch, seed=seed, teacher="oracle")
        assert ep.error is None and ep.success
        assert fetch.n_actions <= A.ACTION_LIMIT
        for s in ep.steps:  # every budget suffices: the last Step is never saturated
            if s.skill == "Reach" and s.op is None:
                assert np.abs(np.subtract(s.args[:3], s.ret[:3])).max() < 0.02


def test_same_seed_same_outcome_and_trace(fetch):
    program = check_file(str(PROGRAMS / "push_gate.hsl"))
    a = run_episode(program, "push_gate", fetch, seed=7, teacher="oracle")
    b = run_episode(program, "push_gate", fetch, seed=7, teacher="oracle")
    assert a.steps == b.steps and a.success == b.success and a.sim_time == b.sim_time
    c = run_episode(program, "push_gate", fetch, seed=8, teacher="oracle")
    assert c.steps != a.steps


def test_without_error_the_oracle_decides_the_same_from_the_same_state(fetch):
    program = check_file(str(PROGRAMS / "push.hsl"))
    a = run_episode(program, "push", fetch, seed=3, teacher="oracle",
                    teacher_options={"error_scale": 0})
    b = run_episode(program, "push", fetch, seed=3, teacher="oracle",
                    teacher_options={"error_scale": 0, "subgoal_error": 0.02})
    assert a.steps == b.steps  # error_scale 0 switches every error off


@pytest.mark.gl
def test_render_shows_the_scene(fetch):
    fetch.reset("push_gate", 0)
    try:
        image = fetch.render(160, 120)
    except Exception as e:  # no GL context on this machine
        pytest.skip(f"no OpenGL context: {e}")
    assert image.shape == (120, 160, 3) and image.dtype == np.uint8
    assert image.std() > 10  # not a blank frame
    with pytest.raises(UsageError, match="camera"):
        fetch.render(160, 120, camera="nose")
