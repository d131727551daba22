"""The HAC agent inside real episodes: subgoal testing, hindsight actions, frozen levels."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("jax")

from hsl.check import check_file  # noqa: E402
from hsl.rl import nets  # noqa: E402
from hsl.rl.agent import HacConfig, Rollout  # noqa: E402
from hsl.rl.body import to_norm  # noqa: E402
from hsl.rl.trainer import Trainer  # noqa: E402
from hsl.robot import open_robot  # noqa: E402

DATA = Path(__file__).parent / "data"


def _trainer(test_subgoal: float, relabel: str = "hac", norm: str = "running", **kw):
    program = check_file(DATA / "two_levels.hsl")
    # HAC's mechanisms with one set of settings for both levels (no action_level)
    cfg = HacConfig(batch=32, updates=1, noise=0.0, random_action=0.0, warmup=8,
                    test_subgoal=test_subgoal, relabel=relabel, norm=norm, action_level=())
    return Trainer(program, "reach", open_robot("toy"), cfg, seed=0, **kw)


def _buffer(tr, name):
    b = tr.agent.levels[name].buffer
    return {k: v[:b.size] for k, v in b.data.items()}


def test_a_missed_tested_subgoal_is_penalised():
    tr = _trainer(test_subgoal=1.0)
    ctx = Rollout(test=False)
    tr.run(ctx, seed=3)
    top = _buffer(tr, "Top")
    # Reach moves at most 2 x 10 cm, so Top's subgoals (near 2.5 m at first) are all missed:
    # each of Top's 3 attempts gives an action replay transition and a penalty; then 3 hindsight
    # goals relabel the 3 transitions (9 more).
    assert len(top["r"]) == 3 + 3 + 9
    pen = top["r"] == -3.0
    assert pen.sum() == 3 and (top["done"][pen] == 1).all()
    # The penalty keeps the proposed subgoal; the action replay uses the one reached instead.
    spec = tr.specs["Top"]
    replay = np.flatnonzero(~pen)[:3]
    for k, i in zip(np.flatnonzero(pen), replay):
        assert not np.allclose(top["a"][k], top["a"][i])
        x_reached = top["s2"][i][0]  # Sense returns (x, goal): x is what Reach achieved
        assert np.allclose(top["a"][i], to_norm(spec, [x_reached]), atol=1e-6)
    # Reach: 3 invocations of 2 actions, each 2 action replays + 2 x 2 goal replays.
    assert len(_buffer(tr, "Reach")["r"]) == 3 * (2 + 4)


def test_future_relabelling_gives_k_goals_per_transition_from_its_future():
    tr = _trainer(test_subgoal=1.0, relabel="future")
    tr.run(Rollout(test=False), seed=3)
    top = _buffer(tr, "Top")
    # 3 action replays, 3 penalties, then 4 hindsight goals for each of the 3 transitions.
    assert len(top["r"]) == 3 + 3 + 3 * 4
    relabelled = top["g"][6:].reshape(3, 4, -1)
    reached_x = top["s2"][[0, 2, 4], 0]  # what each of Top's attempts achieved (Sense's x)
    for t in range(3):  # goals from this transition's or a later one's achieved value
        assert all(np.isclose(reached_x[t:], g).any() for g in relabelled[t, :, 0])


def test_untested_subgoals_are_not_penalised():
    tr = _trainer(test_subgoal=0.0)
    tr.run(Rollout(test=False), seed=3)
    assert (_buffer(tr, "Top")["r"] > -3).all()


def test_test_episodes_record_nothing():
    tr = _trainer(test_subgoal=1.0)
    tr.run(Rollout(test=True), seed=3)
    assert tr.agent.levels["Top"].buffer.size == 0 == tr.agent.levels["Reach"].buffer.size


def test_the_input_statistics_follow_every_stored_transition():
    # After each round of updates the level normalises by the mean and deviation of every
    # [state, goal] row stored so far (relabelled goals included), not by the first ones.
    tr = _trainer(test_subgoal=0.3)
    lv = tr.agent.levels["Reach"]
    seen = []
    for ep in range(6):
        tr.run(Rollout(test=False), seed=ep)
        tr.agent.learn()
        b = _buffer(tr, "Reach")
        x = np.concatenate([np.concatenate([b["s"], b["g"]], 1),
                            np.concatenate([b["s2"], b["g"]], 1)])
        mean, std = lv.norm
        assert np.allclose(mean, x.mean(0), atol=1e-5)
        assert np.allclose(std, np.maximum(x.std(0), 1e-2), atol=1e-5)
        seen.append(mean.copy())
    assert not np.allclose(seen[0], seen[-1])  # the data moved, and so did the statistics


def test_frozen_statistics_stay_as_first_measured():
    tr = _trainer(test_subgoal=0.3, norm="frozen")
    lv = tr.agent.levels["Reach"]
    tr.run(Rollout(test=False), seed=0)
    tr.agent.learn()
    first = lv.norm[0].copy()
    for ep in range(1, 6):
        tr.run(Rollout(test=False), seed=ep)
        tr.agent.learn()
    assert np.array_equal(first, lv.norm[0])


def _scripted(tr, goal: float, stop_above: bool = True):
    """Top always proposes 5 m (the top of its range), Reach always Moves +10 cm; the goal is
    put at ``goal``: Reach's first Move brings the cart to Top's goal, never to its own."""
    from dataclasses import replace
    tr.agent.config = replace(tr.agent.config, stop_above=stop_above)
    for lv in tr.agent.levels.values():
        p = {k: np.zeros_like(v) for k, v in lv.actor_np.items()}
        p[f"b{nets.n_layers(p) - 1}"][:] = 20.0  # tanh -> 1: the top of the range
        lv.actor_np = p
    robot = tr.robot
    reset = robot.reset

    def placed(task, seed=None):
        reset(task, seed)
        robot.goal = goal
    robot.reset = placed
    moves = []
    act = robot.act
    robot.act = lambda name, args: (moves.append(args) if name == "Move" else None,
                                    act(name, args))[1]
    return moves


@pytest.mark.parametrize("stop_above", [True, False])
def test_the_end_goal_reached_mid_subgoal_ends_the_episode(stop_above):
    tr = _trainer(test_subgoal=1.0)
    moves = _scripted(tr, goal=0.1, stop_above=stop_above)
    ctx = Rollout(test=False)
    ep = tr.run(ctx, seed=3)
    top = _buffer(tr, "Top")
    if stop_above:  # HAC's rule: Reach returns after the Move that reaches Top's goal
        assert len(moves) == 1 and ep.success
        assert ctx.stats == {"Top": [1, 1], "Reach": [1, 0]}
        # Reach left its (tested) subgoal because the goal above was reached, not because
        # its budget ran out: no penalty, as in HAC's code
        assert (top["r"] > -3).all() and ctx.active == []
    else:  # Reach goes on to its budget, past the goal, and Top to its own
        assert len(moves) == 3 * 2 and not ep.success
        assert ctx.stats == {"Top": [1, 0], "Reach": [3, 0]}
        assert (top["r"] == -3).sum() == 3  # every tested, missed subgoal penalised
