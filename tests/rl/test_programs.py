"""The bundled fetch sketches: the paper's hierarchy, with cube positions as subgoals."""

from __future__ import annotations

import numpy as np

from hsl.check import check_file
from hsl.check.rl import rl_specs
from hsl.rl.config import HacConfig
from rlcommon import ROOT

RL = ROOT / "programs" / "rl"
CUBE = (3, 4, 5)  # obj_x, obj_y, obj_z in the fetch observation


def test_fetch_subgoals_are_cube_positions_over_the_table():
    # As in the paper, Top proposes where the cube should be and MoveCube moves it there:
    # both levels achieve the cube's position, and the subgoals lie over the table (x
    # 1.05-1.6 m, y 0.40-1.10 m), no lower than a cube resting on it (centre 0.425 m, 5 cm
    # tolerance).
    for name in ("fetch_push.hsl", "fetch_pick.hsl", "fetch_push_top5.hsl",
                 "fetch_pick_top5.hsl"):
        specs = rl_specs(check_file(RL / name))
        top, low = specs["Top"], specs["MoveCube"]
        assert top.child == "MoveCube" and low.child is None and low.action == "Move"
        assert top.achieved == CUBE == low.achieved
        # the paper's code's time scale 10 at every level (HAC/run.py), the episode cut at 50
        # Moves by max_actions; the *_top5 sketches: 5 x 10, what the rows of before ran
        assert (top.budget, low.budget) == ((5, 10) if "top5" in name else (10, 10))
        assert 1.05 <= top.low[0] and top.high[0] <= 1.6 and 0.4 <= top.low[1]
        assert top.high[1] <= 1.1 and 0.375 <= top.low[2] <= 0.425 <= top.high[2]


def test_the_push_sketch_reaches_no_higher_than_the_table_and_pick_lifts():
    push = rl_specs(check_file(RL / "fetch_push.hsl"))["Top"]
    pick = rl_specs(check_file(RL / "fetch_pick.hsl"))["Top"]
    assert push.high[2] < 0.45 and pick.high[2] >= 0.85  # pick's goals go 45 cm up


def test_fetch_nudge_trains_the_move_cube_that_fetch_push_calls():
    # --init matches skills by name and signature and refuses another reinforce clause, so
    # the diagnostic sketch must declare MoveCube exactly as the push hierarchy does.
    alone, push = check_file(RL / "fetch_nudge.hsl"), check_file(RL / "fetch_push.hsl")
    assert alone.signatures["MoveCube"].hash == push.signatures["MoveCube"].hash
    assert rl_specs(alone)["MoveCube"] == rl_specs(push)["MoveCube"]


def test_the_flat_baseline_has_the_hierarchy_s_goal_and_episode_length():
    flat = rl_specs(check_file(RL / "fetch_flat.hsl"))["Push"]
    top = rl_specs(check_file(RL / "fetch_push.hsl"))["Top"]
    low = rl_specs(check_file(RL / "fetch_push.hsl"))["MoveCube"]
    assert flat.goal == top.goal and flat.achieved == top.achieved
    # 50 Moves: the paper's episode (hsl train's max_actions), the budget-5 hierarchy's 5 x 10
    assert flat.threshold == top.threshold and flat.budget == HacConfig().max_actions == 50
    top5 = rl_specs(check_file(RL / "fetch_push_top5.hsl"))
    assert flat.budget == top5["Top"].budget * low.budget and top5["MoveCube"] == low


def test_no_level_sees_the_end_goal_in_its_state():
    from hsl.rl.body import HacBody
    from hsl.rl.nets import init_level
    from hsl.rlspec import HacSpec, hide_end_goal
    specs = hide_end_goal(rl_specs(check_file(RL / "fetch_push.hsl")))
    for spec in specs.values():  # Observe's goal_x, goal_y, goal_z: its last three values
        assert spec.unseen == (25, 26, 27) and spec.state_dim == len(spec.state_args) + 25
        assert HacSpec.from_json(spec.to_json()) == spec
    low = specs["MoveCube"]
    p = init_level(0, low.state_dim, low.goal_dim, low.action_dim)
    act = HacBody(low, p["actor"]).start((1.3, 0.7, 0.425))
    obs = tuple(float(i) for i in range(28))
    act.step(0, None, ())
    act.step(1, "Observe", obs)
    assert list(act.state) == [float(i) for i in range(25)]  # the goal is the argument


def test_the_critic_probe_takes_the_whole_observation_as_the_level_sees_it():
    from hsl.rl.nets import init_level
    from hsl.rl.policyio import HacModel
    from hsl.rl.probe import q_values
    from hsl.rlspec import hide_end_goal
    top = hide_end_goal(rl_specs(check_file(RL / "fetch_push.hsl")))["Top"]
    p = init_level(3, top.state_dim, top.goal_dim, top.action_dim)
    model = HacModel(top, p["actor"], p["critic"])
    obs = np.linspace(0.0, 1.0, 28)
    subgoals = [[1.2, 0.6, 0.425], [1.4, 0.9, 0.425]]
    q_obs = q_values(model, obs, obs[25:], subgoals)
    assert np.array_equal(q_obs, q_values(model, obs[:25], obs[25:], subgoals))
    assert not np.array_equal(q_obs, q_values(model, obs[3:], obs[25:], subgoals))


def test_move_cube_is_one_skill_in_every_sketch_of_its_task():
    """A MoveCube trained on any push (pick-and-place) sketch starts another's (--init matches
    name and signature and refuses another reinforce clause): transfer depends on it."""
    for names in (("fetch_push", "fetch_push_top5", "fetch_push_paper", "fetch_push_paper_table",
                   "fetch_nudge"), ("fetch_pick", "fetch_pick_top5", "fetch_pick_paper")):
        progs = [check_file(RL / f"{n}.hsl") for n in names]
        assert len({rl_specs(p)["MoveCube"] for p in progs}) == 1, names
        assert len({p.signatures["MoveCube"].hash for p in progs}) == 1, names
