"""What the flat fetch agent stores is what FetchPush-v4 did, step by step.

bench/her_reference.py drives the environment directly and learns no faster than the flat
sketch (docs/learning.md); that comparison says something only while the sketch's path
(interpreter, gym robot kind, RL hole, buffer) hands the learner the environment's own
transitions.  This test holds that path to the raw environment: states, actions, next
states, goals, rewards, what the next state achieved, and one closed sequence per episode.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from rlcommon import ROOT

pytest.importorskip("jax")
pytest.importorskip("gymnasium_robotics")


@pytest.fixture(scope="module")
def episode():
    from hsl.check import check_file
    from hsl.rl.agent import HacConfig, Rollout
    from hsl.rl.trainer import Trainer
    from hsl.robot import open_robot
    prog = check_file(ROOT / "programs" / "rl" / "fetch_flat.hsl")
    robot = open_robot("fetch")
    cfg = replace(HacConfig(), relabel="her", hidden=(8, 8), batch=8)
    tr = Trainer(prog, "push", robot, cfg, seed=3)
    raw, act = [], robot.act

    def recording(name, args):  # the environment's own observation after every Move
        out = act(name, args)
        if name != "Observe":
            raw.append((np.asarray(args), robot.env.unwrapped._get_obs()))
        return out
    robot.act = recording
    robot.reset("push", 123)
    first = robot.env.unwrapped._get_obs()
    lv = tr.agent.levels["Push"]
    tr.run(Rollout(test=False), 123)
    robot.close()
    n = lv.buffer.size
    return first, raw, {k: v[:n] for k, v in lv.buffer.data.items()}


def test_every_move_is_one_stored_transition(episode):
    _, raw, d = episode
    assert len(raw) == 50 == len(d["s"])  # FetchPush-v4's 50 steps, none lost or doubled
    assert (d["seq"] == d["seq"][0]).all() and (d["last"] == 49).all()


def test_states_actions_goals_and_rewards_are_the_environment_s(episode):
    first, raw, d = episode
    before = [first] + [o for _, o in raw[:-1]]
    for k, ((a, after), prev) in enumerate(zip(raw, before)):
        np.testing.assert_allclose(d["s"][k], prev["observation"], atol=1e-6)
        np.testing.assert_allclose(d["s2"][k], after["observation"], atol=1e-6)
        np.testing.assert_allclose(d["a"][k], a, atol=1e-6)
        np.testing.assert_allclose(d["g"][k], prev["desired_goal"], atol=1e-6)
        np.testing.assert_allclose(d["ag2"][k], after["achieved_goal"], atol=1e-6)
        far = np.linalg.norm(after["achieved_goal"] - after["desired_goal"]) > 0.05
        assert d["r"][k] == (-1.0 if far else 0.0) and d["done"][k] == (not far)
