"""The fetch robot: gymnasium-robotics' Fetch arm through the gym robot kind, and its oracle."""

from __future__ import annotations

import os
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco is imported, for the GL test

import numpy as np  # noqa: E402
import pytest  # noqa: E402

pytest.importorskip("gymnasium_robotics")

from hsl.check import check_file, check_source  # noqa: E402
from hsl.errors import HslError, UsageError  # noqa: E402
from hsl.interp import run_episode  # noqa: E402
from hsl.bundled import robots_dir  # noqa: E402
from hsl.robot import ActionError, load_manifest, open_robot  # noqa: E402

PROGRAMS = Path(__file__).resolve().parents[2] / "programs"
TASK_NAMES = ["push", "push_gate", "push_gap", "pick_and_place", "pick_and_place_wall",
              "pick_and_place_table"]
ENVS = {"push": "FetchPush-v4", "pick_and_place": "FetchPickAndPlace-v4",
        "push_gate": "hsl/FetchPushGate-v0", "push_gap": "hsl/FetchPushGap-v0",
        "pick_and_place_wall": "hsl/FetchPickAndPlaceWall-v0",
        "pick_and_place_table": "hsl/FetchPickAndPlaceTable-v0"}


@pytest.fixture(scope="module")
def fetch():
    robot = open_robot("fetch")
    yield robot
    robot.close()


def test_manifest_is_gymnasiums_fetch_with_named_values():
    m = load_manifest(robots_dir() / "fetch")
    move = m.actions["Move"]
    assert [a.name for a in move.args] == ["dx", "dy", "dz", "gripper"]
    assert len(move.returns) == 28 and m.actions["Observe"].returns == move.returns
    names = [r.name for r in move.returns]
    assert names[:3] == ["grip_x", "grip_y", "grip_z"] and names[25:] == ["goal_x", "goal_y",
                                                                          "goal_z"]
    assert set(m.tasks) == set(TASK_NAMES)
    assert {t: s["env"] for t, s in m.extra["gym"]["tasks"].items()} == ENVS


def test_move_is_one_environment_step_and_returns_its_observation(fetch):
    fetch.reset("pick_and_place", 3)
    u = fetch.env.unwrapped
    before = np.asarray(fetch.act("Observe", ()))
    out = np.asarray(fetch.act("Move", (100.0, 0.0, 0.0, 1.0)))  # clipped to 1: 5 cm
    o = u._get_obs()
    np.testing.assert_allclose(out, np.r_[o["observation"], o["desired_goal"]])
    assert 0.01 < out[0] - before[0] <= 0.05
    assert fetch.sim_time == pytest.approx(0.04) and fetch.n_steps == 1


def test_push_gap_publishes_where_its_gap_is(fetch):
    """The gap landmark (y from, y to, the bridge's x, the table top) that hsl experiment hrl
    reads: a ray cast down meets the table top beside the gap and on the bridge, not in it."""
    import mujoco
    fetch.reset("push_gap", 0)
    y0, y1, bridge_x, top = fetch.landmarks["gap"]
    env = fetch.env.unwrapped
    start = top + 0.01

    def drop(x, y):  # how far down from just above the table top the first geom lies
        geom = np.zeros(1, np.int32)
        return mujoco.mj_ray(env.model, env.data, np.array([x, y, start]),
                             np.array([0.0, 0.0, -1.0]), None, 1, -1, geom)

    mid = (y0 + y1) / 2
    assert drop(bridge_x - 0.1, mid) > 0.1  # in the gap: nothing near
    assert drop(bridge_x + 0.05, mid) == pytest.approx(0.01, abs=1e-3)  # the bridge
    assert drop(bridge_x - 0.1, y0 - 0.05) == pytest.approx(0.01, abs=1e-3)  # beside it


def test_the_episode_ends_cleanly_after_50_moves(fetch):
    class Mover:
        def body(self, skill):
            class Run:
                def start(self, args):
                    return self

                def step(self, cnt, prev, ret):
                    return ("Reach", (1.3, 0.75, 0.6, 1.0, 100.0)) if skill == "Push" \
                        else ("Step", (1.3, 0.75, 0.6, 1.0))
            return Run() if skill in ("Push", "Reach") else None
    rest = ", ".join(["_"] * 25)
    program = check_source(
        "robot fetch\ntask push = Push()\n"
        "skill Push() calls Reach model linear ?\n"
        "skill Reach(x: real m, y: real m, z: real m, grip: real, moves: real) calls Step ?\n"
        "skill Step(x: real m, y: real m, z: real m, grip: real) calls Observe, Move {\n"
        f"    let (gx, gy, gz, {rest}) = Observe()\n"
        "    Move((x - gx) / 5 cm, (y - gy) / 5 cm, (z - gz) / 5 cm, grip)\n}\n", "moves.hsl")
    ep = run_episode(program, "push", fetch, seed=0, teacher=Mover())
    assert ep.error is None and fetch.n_steps == 50 and fetch.truncated


def test_success_is_gymnasiums_is_success(fetch):
    fetch.reset("push", 0)
    fetch.act("Move", (0.0, 0.0, 0.0, 0.0))
    assert fetch.success() == bool(fetch.info["is_success"])
    u = fetch.env.unwrapped
    q = u._utils.get_joint_qpos(u.model, u.data, "object0:joint")
    q[:3] = u.goal
    u._utils.set_joint_qpos(u.model, u.data, "object0:joint", q)
    fetch.act("Move", (0.0, 0.0, 0.0, 0.0))
    assert fetch.success()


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


SHARED = ("Reach", "Where", "Step")
SHOVES = ("ShoveX", "ShoveY")


def test_every_sketch_checks_and_shares_its_low_level_skills():
    sigs, shoves = [], []
    for task in TASK_NAMES:
        program = check_file(str(PROGRAMS / f"{task}.hsl"))
        root = program.tasks[task].root
        push = task.startswith("push")
        assert set(program.holes) == {root, "Reach", *(SHOVES if push else ())}
        sigs.append(tuple(program.signatures[s].hash for s in SHARED))
        if push:
            shoves.append(tuple(program.signatures[s].hash for s in SHOVES))
    assert len(set(sigs)) == 1 and len(set(shoves)) == 1  # demonstrations count for all


def test_reach_decides_from_its_budget_and_steps_to_its_target(fetch):
    """Learnability: without error, Reach's operation is a function of cnt - moves alone
    (Step before the budget is spent, then Where, then return), its Step arguments are its
    own, and it returns what Where returned: all exactly linear in what it sees."""
    for task, seed in (("push", 1), ("pick_and_place", 2)):
        program = check_file(str(PROGRAMS / f"{task}.hsl"))
        ep = run_episode(program, task, fetch, seed=seed, teacher="oracle",
                         teacher_options={"error_scale": 0})
        assert ep.error is None
        for s in ep.steps:
            if s.skill != "Reach":
                continue
            left = s.args[4] - s.cnt
            assert s.op == ("Step" if left > 0 else "Where" if left == 0 else None)
            if s.op == "Step":
                assert s.op_args == s.args[:4]
            elif s.op is None:
                assert s.prev == "Where" and s.op_args == s.ret


def test_shoves_push_towards_the_side_the_target_lies_on(fetch):
    program = check_file(str(PROGRAMS / "push.hsl"))
    ep = run_episode(program, "push", fetch, seed=4, teacher="oracle",
                     teacher_options={"error_scale": 0})
    aims = [s for s in ep.steps if s.skill == "Push" and s.op == "Aim"]
    calls = [s for s in ep.steps if s.skill == "Push" and s.op in SHOVES]
    assert [s.op for s in calls] == ["ShoveY", "ShoveX"] and len(aims) == 2
    for aim, shove in zip(aims, calls):
        i = SHOVES.index(shove.op)
        to, at = aim.op_args
        assert at == aim.ret[3 + i]  # the cube's coordinate, from the positions before
        assert shove.prev == "Aim" and shove.op_args[:2] == (to, "plus" if to > at else "minus")


@pytest.mark.parametrize("task", TASK_NAMES)
def test_the_oracle_solves_every_task(fetch, task):
    program = check_file(str(PROGRAMS / f"{task}.hsl"))
    ep = run_episode(program, task, fetch, seed=11, teacher="oracle")
    assert ep.error is None and ep.success
    assert fetch.n_steps <= 50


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
    frames = []
    fetch.set_frame_hook(frames.append, fps=100.0, size=(64, 48))
    fetch.act("Move", (0.0, 0.0, 0.0, 0.0))  # 0.04 s: a frame every 0.01 s within it
    fetch.set_frame_hook(None)
    fetch.act("Move", (0.0, 0.0, 0.0, 0.0))
    assert len(frames) == 4 and frames[0].shape == (48, 64, 3)
