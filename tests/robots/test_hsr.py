"""The simulated HSR: manifest, actions, grasping, perception, tasks, teachers, determinism."""

from __future__ import annotations

import io
import math
import os

import numpy as np
import pytest

os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco is imported, for the GL test

from hsl.bundled import robots_dir
from hsl.robot import ActionError, load_manifest, open_robot
from hsl.robots.hsr import tasks as T
from hsl.robots.hsr.sim import REACH, TABLE_TOP

DOWN = (-math.pi / 2, 0.0, -math.pi / 2, 0.0)  # arm ahead, hand pointing down


@pytest.fixture(scope="module")
def robot():
    r = open_robot("hsr")
    yield r
    r.close()


@pytest.fixture(scope="module")
def exact():
    """A robot without perception noise, misses or motion slip."""
    r = open_robot("hsr", miss_rate=0.0, pixel_noise=0.0, marker_noise=0.0, base_slip=0.0,
                   turn_slip=0.0, localisation=0.0)
    yield r
    r.close()


def test_manifest_loads_with_si_units():
    m = load_manifest(robots_dir() / "hsr")
    assert m.name == "hsr" and m.adapter == "adapter.py:HsrRobot"
    assert set(m.tasks) == set(T.TASKS)
    assert m.enums["Dish"] == ("none", "any", "plate", "cup")
    flex = m.actions["MoveArm"].args[1]
    assert flex.unit == "rad" and flex.min == pytest.approx(-150 * math.pi / 180)
    assert [a.name for a in m.actions["LocateDish"].returns] == ["type", "color", "px", "py"]
    assert len(m.actions["LocateMarkers"].returns) == 17
    assert m.actions["LocateMarkers"].returns[-1].type == "bool"
    assert set(m.teachers) == {"oracle", "keyboard"}


def test_base_moves_in_current_and_initial_frames(exact):
    exact.reset("set_table", 3)
    x0, y0, t0 = exact.base_pose()
    exact.act("MoveBaseRel", (0.2, 0.1, math.radians(30)))
    x1, y1, t1 = exact.base_pose()
    c, s = math.cos(t0), math.sin(t0)
    assert (x1, y1) == pytest.approx((x0 + c * 0.2 - s * 0.1, y0 + s * 0.2 + c * 0.1), abs=2e-3)
    assert t1 - t0 == pytest.approx(math.radians(30), abs=3e-3)
    exact.act("MoveBaseAbs", (0.0, 0.0, 0.0))
    assert exact.base_pose() == pytest.approx(np.array([x0, y0, t0]), abs=2e-3)
    assert exact.sim_time > 0


def test_arm_reaches_its_targets(exact):
    exact.reset("clear_table", 0)
    q = (0.3, -1.2, 0.4, -0.8, 0.5)
    exact.act("MoveArm", q)
    assert exact.sim.arm_pose() == pytest.approx(np.array(q), abs=6e-3)


def test_feeder_hands_a_glass_and_the_grasp_holds_it(exact):
    exact.reset("pyramid2", 0)
    exact.act("MoveBaseRel", (0.0, 0.0, math.radians(90)))  # face the left table
    rolled = DOWN[:3] + (math.radians(90),)
    exact.act("MoveArm", (0.4,) + rolled)
    exact.act("MoveGripper", (1,))
    assert exact.sim.held() is None and exact.fed == 0  # no glass for a hand held high
    exact.act("MoveGripper", (0,))
    exact.act("MoveArm", (0.242,) + rolled)
    exact.act("MoveGripper", (1,))  # the person stands a glass between the fingers
    assert exact.fed == 1 and exact.sim.held() == "glass0"
    exact.act("MoveArm", (0.6,) + DOWN)
    exact.act("MoveBaseRel", (0.0, 0.0, math.radians(90)))
    exact.act("MoveBaseRel", (-0.1, 0.1, 0.0))
    rel = exact.sim.object_pos("glass0") - exact.sim.grasp_point()
    assert np.linalg.norm(rel[:2]) < 5e-3 and exact.sim.object_pos("glass0")[2] > 0.7
    exact.act("MoveGripper", (0,))
    assert exact.sim.held() is None


def test_gripper_closing_on_nothing_holds_nothing(exact):
    exact.reset("clear_table", 0)
    exact.act("MoveGripper", (1,))
    assert exact.sim.held() is None


def test_locate_dish_projects_and_finds_the_nearest(exact):
    exact.reset("clear_table", 6)
    seen = exact.visible_dishes()
    assert len(seen) == len(exact.scenario.dishes)
    kind, colour, px, py = exact.act("LocateDish", ("any", "any"))
    nearest = max(seen, key=lambda t: t[2])
    assert f"{kind}_{colour}" == nearest[0] and (px, py) == pytest.approx(nearest[1:], abs=0.01)
    # the ray through the reported pixel passes through the dish centre
    cam = exact.camera()
    p = exact.sim.object_pos(nearest[0])
    hit = cam.unproject_to_plane(px, py, p[2])
    assert np.linalg.norm(hit[:2] - p[:2]) < 1e-3


def test_locate_dish_none_and_bad_requests(exact):
    exact.reset("set_table", 3)  # a blue plate and a blue cup only
    assert exact.act("LocateDish", ("plate", "red")) == ("none", "none", 0.0, 0.0)
    with pytest.raises(ActionError):
        exact.act("LocateDish", ("none", "any"))
    with pytest.raises(ActionError):
        exact.act("Teleport", ())


def test_occluded_dish_is_not_seen(exact):
    exact.reset("set_table", 3)
    cam = exact.camera()
    p = exact.sim.object_pos("plate_blue")
    # stand the cup on the line of sight from the camera to the plate's centre
    t = (TABLE_TOP + 0.05 - cam.pos[2]) / (p[2] - cam.pos[2])
    block = cam.pos + t * (p - cam.pos)
    exact.sim.place("cup_blue", block[0], block[1], TABLE_TOP + 0.05)
    exact.sim.forward()
    names = [n for n, _, _ in exact.visible_dishes()]
    assert "cup_blue" in names and "plate_blue" not in names


def test_miss_rate_is_about_five_percent(robot):
    robot.reset("set_table", 5)
    misses = sum(robot.act("LocateDish", ("plate", "blue"))[0] == "none" for _ in range(600))
    assert 12 <= misses <= 55  # 30 expected


def test_a_missed_marker_call_reads_zeros_and_not_found(robot):
    robot.reset("pyramid3", 1)
    robot.act("MoveHead", (0.0, math.radians(-31)))
    calls = [robot.act("LocateMarkers", ()) for _ in range(400)]
    missed = [c for c in calls if not c[-1]]
    assert 5 <= len(missed) <= 40  # 20 expected
    assert all(c[:16] == (0.0,) * 16 for c in missed)
    assert all(all(v > 0 for v in c[:16]) for c in calls if c[-1])


def test_markers_seen_from_the_standby_pose(exact):
    exact.reset("pyramid3", 1)
    exact.act("MoveHead", (0.0, math.radians(-31)))
    *px, found = exact.act("LocateMarkers", ())
    assert len(px) == 16 and all(v > 0 for v in px) and found is True
    left_u = [px[i] for i in range(0, 8, 2)]
    right_u = [px[i] for i in range(8, 16, 2)]
    assert max(left_u) < min(right_u)  # the left marker is left in the image


@pytest.mark.gl
def test_projection_matches_a_segmentation_render(exact):
    exact.reset("clear_table", 4)
    try:
        seg = exact.render(640, 480, camera="head_cam", segmentation=True)
    except Exception as e:  # no GL context on this machine
        pytest.skip(f"no OpenGL context: {e}")
    ids = seg[:, :, 0]
    for name, u, v in exact.visible_dishes():
        ys, xs = np.nonzero(ids == exact.sim.obj_geom[name])
        assert len(xs) > 50
        # the projected centre lies inside the dish's silhouette, near its middle
        assert abs(np.median(xs) - u) < 6 and abs(np.median(ys) - v) < 8


def test_success_tests_read_the_final_state(exact):
    exact.reset("clear_table", 2)
    assert not exact.success()
    for k, name in enumerate(exact.scenario.dishes):
        exact.sim.place(name, T.BIN_POS[0] - 0.1 + 0.1 * k, T.BIN_POS[1], TABLE_TOP + 0.05)
    exact.sim.run(200)
    assert exact.success()

    exact.reset("set_table", 3)
    assert not exact.success()
    gx, gy = T.set_table_goal(exact.scenario.start, "blue")
    exact.sim.place("plate_blue", gx, gy, TABLE_TOP + 0.0125)
    exact.sim.place("cup_blue", gx + 0.005, gy, TABLE_TOP + 0.025 + 0.05)
    exact.sim.run(200)
    assert exact.success()

    exact.reset("pyramid2", 0)
    assert not exact.success()
    for k, (L, i) in enumerate(T.pyramid_slots(2)):
        s = T.slot_world(exact.sim, L, i)
        exact.sim.place(f"glass{k}", s[0], s[1], s[2] + 0.03 + 0.001)
    exact.sim.run(300)
    assert exact.success()


def test_oracle_move_to_loc_puts_the_dish_under_the_gripper(exact):
    exact.reset("set_table", 3)
    teacher = exact.teacher("oracle", seed=0, error=0.0, rot_error=0.0)
    for _ in range(2):
        found = exact.act("LocateDish", ("cup", "blue"))
        act = teacher.body("MoveToLoc").start(found)
        op = act.step(0, None, ())
        assert op[0] == "MoveBaseRel"
        exact.act(*op)
        assert act.step(1, "MoveBaseRel", ()) == (None, ("cup", "blue"))
    base = exact.base_pose()
    g = base[:2] + REACH * np.array([math.cos(base[2]), math.sin(base[2])])
    assert np.linalg.norm(exact.sim.object_pos("cup_blue")[:2] - g) < 3e-3
    assert teacher.body("GraspDish") is None


def test_keyboard_teacher_records_the_jogged_pose_change(exact):
    exact.reset("set_table", 3)
    out = io.StringIO()
    teacher = exact.teacher("keyboard", keys=io.StringIO("wwxWa\x1b[Dq\n"), out=out)
    start = exact.base_pose()
    act = teacher.body("MoveToLoc").start(("plate", "blue", 300.0, 200.0))
    name, args, ret = act.step(0, None, ())
    assert name == "MoveBaseRel" and ret == ()
    # w w W = 7 cm ahead; a, left arrow = 2 cm left; q = 1 degree
    assert args[0] == pytest.approx(0.07, abs=3e-3) and args[1] == pytest.approx(0.02, abs=3e-3)
    assert math.degrees(args[2]) == pytest.approx(1.0, abs=0.3)
    moved = exact.base_pose() - start
    assert np.hypot(moved[0], moved[1]) == pytest.approx(math.hypot(0.07, 0.02), abs=3e-3)
    assert act.step(1, "MoveBaseRel", ()) == (None, ("plate", "blue"))
    assert "Enter records" in out.getvalue()


def test_keyboard_teacher_input_ending_early_is_an_hsl_error(exact):
    from hsl.errors import HslRuntimeError
    exact.reset("pyramid2", 0)
    teacher = exact.teacher("keyboard", keys=io.StringIO("w"), out=io.StringIO())
    act = teacher.body("MoveToPos").start((0.0, 0.0, 0.0, 0.0))
    assert act.step(0, None, ()) == ("LocateMarkers", ())
    with pytest.raises(HslRuntimeError):
        act.step(1, "LocateMarkers", (0.0,) * 16 + (0.0,))


def test_blocked_base_is_an_action_error(exact):
    exact.reset("clear_table", 0)
    with pytest.raises(ActionError, match="blocked"):
        exact.act("MoveBaseAbs", (0.75, 0.28, 0.0))  # straight into a leg of the front table


def test_unknown_task_or_teacher_is_a_usage_error(exact):
    from hsl.errors import UsageError
    with pytest.raises(UsageError):
        exact.reset("juggle", 0)
    exact.reset("clear_table", 0)
    with pytest.raises(UsageError):
        exact.teacher("puppet")


@pytest.mark.gl
def test_frames_are_offered_during_the_physics(exact):
    frames = []
    exact.reset("pyramid2", 0)
    try:
        exact.set_frame_hook(frames.append, fps=10.0, size=(64, 48))
        exact.act("MoveArm", (0.4,) + DOWN)  # about a second of motion
    except Exception as e:  # no GL context on this machine
        exact.set_frame_hook(None)
        pytest.skip(f"no OpenGL context: {e}")
    exact.set_frame_hook(None)
    assert len(frames) >= 3 and frames[0].shape == (48, 64, 3)


def test_key_reader_names_keys_from_a_stream_and_a_terminal():
    from hsl.interp.keyboard import KeyReader
    r = KeyReader(io.StringIO("wA\x1b[D\x1b[A\x7f\n"))
    with r:
        keys = [r.read_key() for _ in range(7)]
    assert keys == ["w", "A", "left", "up", "backspace", "enter", None]
    pty = pytest.importorskip("pty")
    master, slave = pty.openpty()
    with os.fdopen(slave, "r", buffering=1) as tty_in:
        reader = KeyReader(tty_in)
        with reader:  # cbreak: keys arrive one at a time, without waiting for a line
            os.write(master, b"q\x1b[C")
            assert [reader.read_key() for _ in range(2)] == ["q", "right"]
            os.write(master, b"\r")
            assert reader.read_key() == "enter"
    os.close(master)
