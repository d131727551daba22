"""The transfer paper's code's settings (bench/rl_ablations.py's push-paper): per-level
settings, its relabelling, no input statistics, acting with the target actor, the top level's
test budget."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("jax")

from hsl.check import check_file  # noqa: E402
from hsl.rl import nets  # noqa: E402
from hsl.rl.agent import HacConfig, Rollout  # noqa: E402
from hsl.rl.trainer import Trainer  # noqa: E402
from hsl.robot import open_robot  # noqa: E402

DATA = Path(__file__).parent / "data"
ROOT = Path(__file__).resolve().parents[2]
# one set of settings for both levels (action_level=()): each test sets what it is about
BASE = HacConfig(batch=16, updates=2, noise=0.0, random_action=0.0, warmup=8, action_level=())


def _trainer(**fields):
    # two_levels.hsl: Top (budget 3) proposes where Reach (budget 2, Moves of 10 cm) takes
    # the toy cart
    return Trainer(check_file(DATA / "two_levels.hsl"), "reach", open_robot("toy"),
                   replace(BASE, **fields), seed=0)


def test_hac_k_relabels_with_k_goals_however_short_the_sequence():
    # Every subgoal is tested and missed (seed 3): Top's 3 attempts give 3 action replays
    # and 3 penalties; Reach's 3 invocations have 2 Moves each.
    tr = _trainer(test_subgoal=1.0, relabel="hac-k", replay_k=4)
    tr.run(Rollout(test=False), seed=3)
    assert tr.agent.levels["Top"].buffer.size == 3 + 3 + 4 * 3
    assert tr.agent.levels["Reach"].buffer.size == 3 * (2 + 4 * 2)
    capped = _trainer(test_subgoal=1.0, relabel="hac", replay_k=4)  # HAC's code: <= 3, 2
    capped.run(Rollout(test=False), seed=3)
    assert capped.agent.levels["Top"].buffer.size == 3 + 3 + 3 * 3
    assert capped.agent.levels["Reach"].buffer.size == 3 * (2 + 2 * 2)


def test_action_level_settings_apply_to_the_level_that_drives_the_robot_only():
    tr = _trainer(warmup=1000, action_level=(("hidden", (8, 8)), ("warmup", 1),
                                             ("terminal", False), ("q_clip", 50.0)))
    top, reach = tr.agent.levels["Top"], tr.agent.levels["Reach"]
    assert reach.state["actor"]["W0"].shape[1] == 8 and nets.n_layers(reach.actor_np) == 3
    assert top.state["actor"]["W0"].shape[1] == 64 and nets.n_layers(top.actor_np) == 4
    h_top, h_reach = tr.agent.hyper(top.spec), tr.agent.hyper(reach.spec)
    assert (h_top.terminal, h_top.q_clip) == (True, 0.0)
    assert (h_reach.terminal, h_reach.q_clip) == (False, 50.0)
    tr.run(Rollout(test=False), seed=3)
    tr.agent.learn()
    assert reach.updates == 2 and top.updates == 0  # Top waits for its 1,000 transitions


def test_no_input_statistics_leave_the_inputs_as_they_are():
    tr = _trainer(norm="none")
    for ep in range(3):
        tr.run(Rollout(test=False), seed=ep)
        tr.agent.learn()
    for lv in tr.agent.levels.values():
        assert lv.updates > 0 and lv.norm is None
    running = _trainer()
    running.run(Rollout(test=False), seed=0)
    running.agent.learn()
    assert all(lv.norm is not None for lv in running.agent.levels.values())


def test_a_level_may_act_with_its_target_actor():
    tr = _trainer(act_target=True)
    for ep in range(3):
        tr.run(Rollout(test=False), seed=ep)
        tr.agent.learn()
    for lv in tr.agent.levels.values():
        online, target = lv.state["actor"], lv.state["actor_t"]
        assert all(np.array_equal(lv.actor_np[k], np.asarray(target[k])) for k in target)
        assert not all(np.array_equal(lv.actor_np[k], np.asarray(online[k])) for k in online)


@pytest.mark.parametrize("budget", [0, 7])
def test_in_tests_the_top_level_may_propose_more_subgoals_than_its_budget(budget):
    tr = _trainer(stop_above=False, test_top_budget=budget)
    for lv in tr.agent.levels.values():  # Top proposes 5 m, Reach Moves +10 cm: never there
        p = {k: np.zeros_like(v) for k, v in lv.actor_np.items()}
        p[f"b{nets.n_layers(p) - 1}"][:] = 20.0
        lv.actor_np = p
    test, train = Rollout(test=True), Rollout(test=False)
    tr.run(test, seed=3)
    tr.run(train, seed=3)
    assert test.stats["Top"] == [1, 0] and test.stats["Reach"][0] == (budget or 3)
    assert train.stats["Reach"][0] == 3  # training keeps Top's budget


def test_only_a_subgoal_level_gets_the_top_test_budget():
    """test_top_budget is the paper's code's subgoal level's: a one-level sketch's level (HER's
    DDPG, whose test episode is its budget) keeps its budget in tests."""
    toy = Trainer(check_file(ROOT / "programs" / "rl" / "toy_reach.hsl"), "reach",
                  open_robot("toy"), BASE, seed=0)
    assert toy.agent.top == set() and _trainer().agent.top == {"Top"}


@pytest.mark.parametrize("limit", [0, 3])
def test_after_max_actions_every_level_returns_and_records_its_attempt(limit):
    tr = _trainer(stop_above=False, test_subgoal=0.0, max_actions=limit, relabel="hac",
                  replay_k=3)
    for lv in tr.agent.levels.values():  # as above: never at a goal
        p = {k: np.zeros_like(v) for k, v in lv.actor_np.items()}
        p[f"b{nets.n_layers(p) - 1}"][:] = 20.0
        lv.actor_np = p
    ctx = Rollout(test=False)
    tr.run(ctx, seed=3)
    attempts = 2 if limit else 3  # Reach: 2 Moves, then 1 of its 2, out of moves
    assert ctx.moves == (limit or 3 * 2) and ctx.stats["Reach"][0] == attempts
    # Top recorded every attempt: an action replay each, then up to 3 relabelled goals each
    assert tr.agent.levels["Top"].buffer.size == attempts + attempts * attempts


def test_the_paper_sketch_changes_top_only_so_movecube_transfers():
    from hsl.check.rl import rl_specs
    rl = Path(__file__).resolve().parents[2] / "programs" / "rl"
    paper, push = check_file(rl / "fetch_push_paper.hsl"), check_file(rl / "fetch_push.hsl")
    sp, sb = rl_specs(paper), rl_specs(push)
    # --init matches a skill by name and signature and refuses another reinforce clause
    assert sp["MoveCube"] == sb["MoveCube"]
    assert paper.signatures["MoveCube"].hash == push.signatures["MoveCube"].hash
    top = sp["Top"]  # the paper's code: 10 attempts, its subgoal box (HAC/init_runs.py)
    assert top.budget == 10 and top.achieved == sb["Top"].achieved
    assert np.allclose(top.low, (1.05, 0.4, 0.4)) and np.allclose(top.high, (1.55, 1.1, 1.1))
