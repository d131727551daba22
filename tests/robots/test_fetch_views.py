"""The fetch cameras: the default one keeps cube, obstacle and goal in view through the oracle's
episodes, from the start (rays from the camera), and `--camera` chooses one for `hsl scene` and
`hsl run`."""

from __future__ import annotations

import os
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")  # before MuJoCo is imported, for the GL test

import numpy as np  # noqa: E402
import pytest  # noqa: E402

pytest.importorskip("gymnasium_robotics")

from hsl.robot import open_robot  # noqa: E402
from hsl.robots.fetch import scripted, views  # noqa: E402

PROGRAMS = Path(__file__).resolve().parents[2] / "programs"


@pytest.fixture(scope="module")
def fetch():
    robot = open_robot("fetch")
    yield robot
    robot.close()


def _watch(fetch, task, seed, cameras=(views.DEFAULT, "side")):
    """Per camera, at the start and after every Move of the oracle's episode: (cube seen, goal
    seen, obstacle seen, the cube's y)."""
    seen = {c: [] for c in cameras}

    def look():
        u = fetch.env.unwrapped
        y = float(u.data.geom_xpos[u.model.geom("object0").id][1])
        for c in cameras:
            seen[c].append((*views.in_view(u, c), y))
    assert scripted.watched_oracle(fetch, task, seed, look).success
    return {c: [np.array(v) for v in zip(*rows)] for c, rows in seen.items()}


@pytest.mark.parametrize("task", ["push_gap", "push_gate"])
def test_the_default_camera_sees_the_crossing(fetch, task):
    seen = _watch(fetch, task, seed=1)
    cube, goal, obstacle, y = seen[views.DEFAULT]
    crossing = np.abs(y - 0.75) < 0.055  # its footprint over the gap or the barrier's line
    assert crossing.sum() >= 3 and (cube & goal & obstacle)[crossing].all()


# The former default (azimuth 255, 52 degrees down, nearer): the arm's start pose hid the cube
# for the first Moves of push_gate.
FORMER_LEFT = ((1.32, 0.74, 0.42), 1.05, 255.0, -52.0)


@pytest.mark.parametrize("task", ["push_gap", "push_gate", "pick_and_place_wall",
                                  "pick_and_place_table"])
def test_the_default_camera_sees_cube_goal_and_obstacle_from_the_start(fetch, task,
                                                                      monkeypatch):
    monkeypatch.setitem(views.CAMERAS, "former_left", FORMER_LEFT)
    seen = _watch(fetch, task, seed=0, cameras=(views.DEFAULT, "former_left"))
    cube, goal, obstacle, _ = seen[views.DEFAULT]
    every = cube & goal & obstacle
    assert every[:6].all()  # the start and the first five Moves, the arm leaving its start pose
    # bench/fetch_views.py: over 12 seeds of each variant, 98-100% of the Moves
    assert every.mean() >= 0.97
    if task == "push_gate":  # the rays do catch a hidden cube: the former default lost it
        assert not seen["former_left"][0][:6].all()


def test_camera_poses_match_mujocos_free_camera():
    pos, forward, right, up = views.pose("left")
    lookat, distance = np.array(views.CAMERAS["left"][0]), views.CAMERAS["left"][1]
    np.testing.assert_allclose(pos + distance * forward, lookat)
    assert forward[2] < 0 and abs(forward @ right) < 1e-12 and up[2] > 0


@pytest.mark.gl
def test_scene_and_run_take_a_camera(tmp_path):
    from hsl.cli.main import main
    try:
        assert main(["scene", "fetch", "push_gap", "--camera", "top", "--size", "64x48",
                     "-o", str(tmp_path / "s.png")]) == 0
    except Exception as e:  # no GL context on this machine
        pytest.skip(f"no OpenGL context: {e}")
    assert (tmp_path / "s.png").exists()
    assert main(["run", str(PROGRAMS / "push_gap.hsl"), "push_gap", "--teacher", "oracle",
                 "--render", str(tmp_path / "v.gif"), "--camera", "front", "-q"]) in (0, 1)
    assert (tmp_path / "v.gif").stat().st_size > 1000
    assert main(["run", str(PROGRAMS / "push_gap.hsl"), "push_gap", "--teacher", "oracle",
                 "--render", str(tmp_path / "w.gif"), "--camera", "nose", "-q"]) == 2
    assert main(["run", str(PROGRAMS / "push_gap.hsl"), "push_gap", "--teacher", "oracle",
                 "--camera", "top", "-q"]) == 2
