"""hsl train's defaults are the transfer paper's code's settings (maltemosbach/Learning-
Transferable-Hierarchical-Structures-for-Robotic-Mainpulation, folder HAC/), but for Top's
normalised inputs and its actor's self-imitation; the ablation rows measured before them still
run what they measured."""

from __future__ import annotations

import json
from dataclasses import asdict, replace

from hsl.rl.config import BEFORE, HacConfig
from rlcommon import ROOT, bench_module

# Each value with the file of the paper's code that sets it.  Every level, and the subgoal
# level (HAC's actor-critic: actor.py, critic.py):
PAPER = {
    "batch": 256,             # layer.py: batch_size
    "updates": 40,            # agent.py: num_updates
    "warmup": 250,            # layer.py: learn (the subgoal level waits for 250 transitions)
    "noise": 0.1,             # run.py: ac_n, sg_n
    "random_action": 0.3,     # layer.py: choose_action (random_sample() > 0.3: the policy)
    "test_subgoal": 0.1,      # run.py: sg_test_perc
    "gamma": 0.98, "tau": 0.05, "lr": 1e-3,  # critic.py, actor.py
    "relabel": "hac-k",       # transitions_buffer.py: strategy 'HAC', drawn with replacement
    "replay_k": 4,            # transitions_buffer.py: replay_k
    "hidden": (64, 64, 64),   # critic.py, actor.py (utils.py: nn_layer), 3 x 64
    "linear_q": False,        # critic.py: -time_scale * sigmoid
    "terminal": True,         # critic.py: r if finished else r + gamma Q'
    "q_clip": 0.0,            # critic.py: clipped to [-H, 0]
    "action_l2": 0.0,         # layer.py: no penalty above the action level
    "target_nets": True,      # layer.py: both levels bootstrap from target networks
    "act_target": True,       # layer.py: use_target [False, True], choose_action
    "stop_above": False,      # agent.py: check_goals stops at the first goal not reached
    "hide_goal": True,        # environment.py: the state is the env's observation
    "test_top_budget": 50,    # layer.py: return_to_higher_level (Top goes on in tests)
    "max_actions": 50,        # run.py: max_actions, layer.py: steps_taken >= max_actions
    "learn_every": 1,         # agent.py: updates after every training episode
}
# The action level (hindsight experience replay's DDPG: baselineDDPG.py, layer.py)
ACTION_LEVEL = {
    "norm": "running",        # baselines' normaliser (layer.py: store_episode_...)
    "hidden": (256, 256, 256),  # layer.py: hidden 256, 3 layers
    "linear_q": True,         # baselineDDPG.py: linear critic
    "action_l2": 1.0,         # layer.py: action_l2
    "terminal": False,        # baselineDDPG.py: r + gamma Q', no terminal mask
    "q_clip": 50.0,           # baselineDDPG.py: clip_return 50
    "warmup": 1,              # layer.py: the action level learns from its first episode
    "act_target": False,      # layer.py: use_target False for the action level
    "self_imitation": 0.0,    # layer.py: the actor's loss is -Q and the action penalty
}
# The departures: the subgoal level's inputs normalised (the paper's code feeds them raw),
# measured in bench/rl_ablations.py's push-paper (raw) and push-paper-table rows; its actor
# imitates its own successes (actor.py: the loss is -Q alone), the pick-sil and push-sil rows.
DEPARTURES = {"norm": ("running", "none"), "self_imitation": (1.0, 0.0)}


def test_hacconfig_defaults_are_the_paper_codes_settings():
    c = HacConfig()
    assert {k: getattr(c, k) for k in PAPER} == PAPER
    assert dict(c.action_level) == ACTION_LEVEL
    for k, (ours, paper) in DEPARTURES.items():
        assert getattr(c, k) == ours != paper
    # the paper's code's buffer: 10^7 transitions (layer.py), never full; hsl's about 3,000
    # episodes, what push-paper-table measured (docs/learning.md's departures)
    assert c.episodes_stored == 3000


def test_a_one_level_sketch_is_the_paper_codes_action_level():
    """Its only level drives the robot: HER's DDPG with the paper's settings (the flat
    baseline), and in tests it keeps its own budget (test_top_budget is a subgoal level's)."""
    from hsl.check import check_file
    from hsl.check.rl import rl_specs
    spec = rl_specs(check_file(ROOT / "programs" / "rl" / "fetch_flat.hsl"))["Push"]
    lc = HacConfig().level(spec)
    assert {k: getattr(lc, k) for k in ACTION_LEVEL} == ACTION_LEVEL
    assert lc.batch == 256 and lc.random_action == 0.3 and lc.action_level == ()


def test_before_pins_every_default_that_changed():
    old = HacConfig(**BEFORE)
    changed = {k for k, v in asdict(HacConfig()).items() if asdict(old)[k] != v}
    assert changed == set(BEFORE) - {"norm"}  # norm: the same default, "running"
    assert (old.batch, old.relabel, old.action_level) == (1024, "hac", ())


def _ablations():
    return bench_module("rl_ablations")


# Measured before bench/rl_ablations.py's HER row gained its 1e6-transition buffer.
EARLIER_HER = {("flat-her-linear", 2): {"episodes_stored"}, ("flat-her-stored", 0):
               {"episodes_stored"}}


def test_every_committed_ablation_curve_is_what_its_row_runs():
    """A row rerun reproduces its curve: its sketch is the one the curve names, and its
    settings are the ones the curve recorded (the fields it recorded; later ones are new)."""
    bench = _ablations()
    curves = sorted(bench.OUT.glob("*.json"))
    assert curves
    for path in curves:
        doc = json.loads(path.read_text())
        if doc["config"] not in bench.CONFIGS:
            continue  # another benchmark's curve (bench/her_reference.py)
        program, task, fields, _ = bench.CONFIGS[doc["config"]]
        assert (program, task) == (doc["program"], doc["task"]), path.name
        now = json.loads(json.dumps(asdict(replace(HacConfig(), **fields))))
        differ = {k for k, v in doc["hac_config"].items() if now[k] != v}
        assert differ == EARLIER_HER.get((doc["config"], doc["seed"]), set()), path.name
