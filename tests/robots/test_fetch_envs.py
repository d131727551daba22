"""hsl's Fetch variants as gymnasium environments, and gymnasium-robotics on the pinned mujoco."""

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
pytest.importorskip("gymnasium_robotics")

from hsl.robots.fetch import envs  # noqa: E402  (registers the variants)
from hsl.robots.fetch.compat import FIXED  # noqa: E402


@pytest.mark.parametrize("env_id", sorted(envs.VARIANTS))
def test_variant_passes_gymnasium_env_checker(env_id):
    from gymnasium.utils.env_checker import check_env
    env = gym.make(env_id)
    try:
        check_env(env.unwrapped, skip_render_check=True)
        obs, _ = env.reset(seed=0)
        assert obs["observation"].shape == (25,) and env.action_space.shape == (4,)
        assert env.spec.max_episode_steps == 50
        assert env.unwrapped.distance_threshold == 0.05
    finally:
        env.close()


@pytest.mark.parametrize("env_id", sorted(envs.VARIANTS))
def test_variant_places_cube_and_goal_on_opposite_sides(env_id):
    env = gym.make(env_id)
    for seed in range(5):
        obs, _ = env.reset(seed=seed)
        cube, goal = obs["observation"][3:6], obs["desired_goal"]
        assert cube[1] < envs.MIDLINE - 0.05 < envs.MIDLINE + 0.05 < goal[1]
        assert abs(cube[2] - (envs.TABLE_TOP + envs.CUBE_HALF)) < 0.005  # resting on the table
    again, _ = env.reset(seed=4)
    np.testing.assert_array_equal(again["desired_goal"], goal)  # seeded
    env.close()


def _gate_top(env) -> float:
    u = env.unwrapped
    g = u.model.geom("gate").id
    return float(u.data.geom_xpos[g][2] + u.model.geom_size[g][2])


def test_gate_sinks_once_the_cube_is_on_the_button_and_not_before():
    env = gym.make("hsl/FetchPushGate-v0")
    env.reset(seed=0)
    for _ in range(5):
        env.step(np.zeros(4, dtype=np.float32))
    assert _gate_top(env) == pytest.approx(envs.TABLE_TOP + envs.GATE_HEIGHT, abs=2e-3)
    u = env.unwrapped
    q = u._utils.get_joint_qpos(u.model, u.data, "object0:joint")
    q[:2] = envs.BUTTON[:2]
    u._utils.set_joint_qpos(u.model, u.data, "object0:joint", q)
    for _ in range(10):
        env.step(np.zeros(4, dtype=np.float32))
    assert u.gate_open and _gate_top(env) < envs.TABLE_TOP
    env.reset(seed=1)  # reset closes it again
    for _ in range(10):
        env.step(np.zeros(4, dtype=np.float32))
    assert not u.gate_open and _gate_top(env) > envs.TABLE_TOP + 0.07
    env.close()


def test_gap_has_no_table_under_it():
    env = gym.make("hsl/FetchPushGap-v0")
    env.reset(seed=0)
    u = env.unwrapped
    import mujoco
    g0, g1, bridge_x = envs.GAP
    down = np.array([0.0, 0.0, -1.0])
    geom = np.zeros(1, dtype=np.int32)
    over_gap = mujoco.mj_ray(u.model, u.data, np.array([1.2, (g0 + g1) / 2, 0.45]), down,
                             None, 1, -1, geom)
    assert u.model.geom(geom[0]).name.startswith("floor")  # through the gap to the floor
    assert over_gap > 0.4
    # The bridge and the table beside it are one box: a cube pushed along y over the bridge
    # crosses no seam between boxes (where a sliding cube's leading edge can catch).
    hits = set()
    for y in np.linspace(envs.TABLE_Y[0] + 0.01, envs.TABLE_Y[1] - 0.01, 15):
        mujoco.mj_ray(u.model, u.data, np.array([(bridge_x + 1.55) / 2, y, 0.45]), down,
                      None, 1, -1, geom)
        hits.add(u.model.geom(geom[0]).name)
    assert hits == {"table_far"}
    env.close()


def test_stock_fetch_tasks_run_on_the_pinned_mujoco():
    # gymnasium-robotics' own joint helpers assert on mujoco >= 3.12; hsl.robots.fetch.compat
    # replaces them (on import of hsl.robots.fetch.envs) with integer-comparing ones.
    from gymnasium_robotics.utils import mujoco_utils
    for name, f in FIXED.items():
        assert getattr(mujoco_utils, name) is f
    env = gym.make("FetchPush-v4")
    obs, _ = env.reset(seed=0)
    obs, _, _, _, info = env.step(env.action_space.sample())
    assert obs["observation"].shape == (25,) and "is_success" in info
    u = env.unwrapped
    fingers = [mujoco_utils.get_joint_qpos(u.model, u.data, f"robot0:{s}_gripper_finger_joint")
               for s in "lr"]
    assert all(f.shape == (1,) for f in fingers)
    env.close()
