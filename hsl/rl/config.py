"""hsl train's settings (:class:`HacConfig`): the transfer paper's code's, with one departure;
no numpy or JAX, so that the command line states the defaults without importing them."""

from __future__ import annotations

from dataclasses import dataclass, replace

from ..rlspec import HacSpec


@dataclass(frozen=True)
class HacConfig:
    """The transfer paper's code's settings (maltemosbach's HAC, the code of *Transfer of
    Hierarchical Reinforcement Learning Structures for Robotic Manipulation Tasks*: HAC/run.py,
    layer.py, baselineDDPG.py, actor.py, critic.py, transitions_buffer.py), with two departures.

    That code's subgoal level is HAC's actor-critic (3 x 64, critic ``-H sigmoid``, acting with
    its target actor) and its action level, the one that drives the robot, hindsight
    experience replay's DDPG (3 x 256, linear critic, action penalty): the fields below are
    the subgoal level's and every level's, ``action_level`` what differs for the level that
    drives the robot.  A one-level sketch's only level drives the robot, so it is HER's DDPG
    with these settings (the flat HER baseline).

    The first departure: **the subgoal level's inputs are normalised** (``norm="running"``; the
    paper's code feeds them raw).  Raw, Top's actor saturated at a corner of its subgoal box,
    where its sigmoid critic is dead (a gradient of exactly 0), on both seeds of
    bench/rl_ablations.py's push-paper row (8% and 7% after 3,000 episodes), measured by
    bench/rl_critic_probe.py; normalised (push-paper-table, in fetch_push.hsl's box) push
    reached 90% test success first at 2,500, 1,600, 2,100, 1,700 and 1,800 episodes on
    seeds 0-4 (the paper: 2,200).  A
    departure in the sketches, not here: Top's subgoal box lies on the table at a resting
    cube's height (programs/rl/fetch_push.hsl), not the paper's code's box up to 1.1 m, whose
    corners in the air caught Top even with normalised inputs (docs/learning.md has both).

    The second: **the subgoal level's actor imitates its own successes** (``self_imitation``,
    update.py's imitation_loss: the stored subgoals that reached their goal, wherever the
    critic rates them above the actor's).  Without it, on pick and place, Top's critic came to
    rate the end goal as a subgoal for goals in the air far above the actor's subgoal at the
    box's floor (Q about -0.5 against -10), but on the critic's -H plateau the actor had no
    gradient to follow: the pretraining stopped at 60% (bench/rl_critic_probe.py --air).
    Continued from that checkpoint at 8,000 episodes, with it: 90% at 8,900, 94% at 9,000;
    without: 58% (docs/learning.md).

    Every field is an option that bench/rl_ablations.py measures; ``BEFORE`` holds hsl
    train's defaults before these (Levy's HAC code's settings).
    """

    batch: int = 256  # minibatch, both levels (layer.py: batch_size; Levy's HAC: 1,024)
    updates: int = 40  # gradient updates per level after each training episode (agent.py)
    # no updates before a level's buffer holds this many transitions: the subgoal level's
    # 250 (layer.py: learn); the action level learns from its first episode (action_level)
    warmup: int = 250
    noise: float = 0.1  # exploration noise, a fraction of the half-range (run.py: ac_n, sg_n)
    random_action: float = 0.3  # probability of a uniformly random action while exploring
    #                            (layer.py: choose_action)
    test_subgoal: float = 0.1  # probability that a proposed subgoal is tested (run.py)
    # the buffer holds about this many episodes of transitions (the paper's code: 10^7
    # transitions, never full; 3,000 overwrites nothing in 3,000 episodes, a longer
    # pretraining its oldest: what push-paper-table measured, and memory)
    episodes_stored: int = 3000
    gamma: float = 0.98
    tau: float = 0.05
    lr: float = 1e-3
    # input statistics: "running" (HER's normaliser; the paper's action level), "frozen" (the
    # first batch) or "none" (the paper's subgoal level and Levy's HAC).  "running" at every
    # level is this class's departure from the paper's code (its docstring says why)
    norm: str = "running"
    action_l2: float = 0.0  # penalty on the mean squared robot action (HER's: 1.0)
    # hindsight goals: "her" (HER's: a fraction future_p of each minibatch gets goals from its
    # sequence's future, drawn when sampled), "future" (future_k such goals per transition,
    # drawn once and stored), "hac" (replay_k reached states, no more than the sequence has,
    # relabel the whole attempt sequence: Levy's HAC), "hac-k" (exactly replay_k, drawn with
    # replacement: the paper's code's "HAC" strategy, transitions_buffer.py)
    relabel: str = "hac-k"
    future_k: int = 4
    future_p: float = 0.8
    hide_goal: bool = True  # no level sees the end goal in its state (the environment's state)
    hidden: tuple = (64, 64, 64)  # hidden layers of the subgoal level (critic.py, actor.py)
    learn_every: int = 1  # episodes between two rounds of updates (HER's Fetch agent: 2)
    linear_q: bool = False  # the critic's output: HAC's sigmoid onto [-H, 0], or HER's linear
    # True: a level returns as soon as the goal of a level above it is reached (Levy's HAC);
    # the paper's code's check_goals stops at the first level whose goal is not reached, so
    # a level returns at its own goal or budget
    stop_above: bool = False
    # Bellman targets from target networks, both levels (False: the online networks)
    target_nets: bool = True
    replay_k: int = 4  # "hac", "hac-k": goals that relabel a sequence (transitions_buffer.py)
    terminal: bool = True  # a reached goal ends the Bellman target (critic.py); HER's DDPG: no
    q_clip: float = 0.0  # the Bellman target's lower bound: -H if 0, else -q_clip (HER: 50)
    # penalty on the mean squared actor output before its tanh (an option, off: measured on
    # pick and place, bench/rl_ablations.py's pick-pre-l2 rows)
    pre_l2: float = 0.0
    # the actor's Q-filtered imitation of its level's hindsight successes (update.py:
    # imitation_loss), this times its mean squared distance in the tanh's input; 0: off.  On
    # at the subgoal level (this class's second departure: its docstring says why), off at
    # the action level (action_level), as in the paper's code
    self_imitation: float = 1.0
    act_target: bool = True  # act (explore, test, the saved policy) with the target actor
    #                          (layer.py: use_target, True for the subgoal level)
    # subgoals a top subgoal level may propose in a test episode (0: its budget): the paper's
    # code lets it go on until the episode's 50 actions or its goal (return_to_higher_level)
    test_top_budget: int = 50
    # robot actions per episode after which every level returns and records its last attempt
    # (run.py: max_actions 50, the episode's length); 0: none, the robot's own episode end
    # cuts the levels off
    max_actions: int = 50
    # (field, value) pairs that differ for the level that drives the robot (no RL level below
    # it): the paper's code's action level, hindsight experience replay's DDPG
    # (baselineDDPG.py, layer.py): its running normaliser, 3 x 256, a linear critic, action
    # penalty 1.0, no terminal mask, targets clipped to [-50, 0], updates from the first
    # episode, acting with the online actor
    action_level: tuple = (("norm", "running"), ("hidden", (256, 256, 256)), ("linear_q", True),
                           ("action_l2", 1.0), ("terminal", False), ("q_clip", 50.0),
                           ("warmup", 1), ("act_target", False), ("self_imitation", 0.0))

    def everywhere(self, **fields) -> "HacConfig":
        """These settings at every level: ``fields`` replace their ``action_level`` values
        too (hsl train's options, a study's size)."""
        rest = tuple((k, v) for k, v in self.action_level if k not in fields)
        return replace(self, **fields, action_level=rest)

    def level(self, spec: HacSpec) -> "HacConfig":
        """The settings of the level ``spec``: ``action_level`` applies where it drives the
        robot (no RL level below it)."""
        if spec.child is not None or not self.action_level:
            return self
        return replace(self, action_level=(), **dict(self.action_level))


# hsl train's defaults before they became the paper's code's settings (Levy's HAC code's
# settings with the running statistics and stop_above): every HacConfig field whose default
# changed, at its old value.  The ablation rows measured before (bench/rl_ablations.py) and
# the stored scaled HRL study (hsl.experiments.hrl) run with these, so each still runs the
# agent it measured.
BEFORE = {"batch": 1024, "warmup": 1024, "random_action": 0.2, "test_subgoal": 0.3,
          "episodes_stored": 2000, "relabel": "hac", "replay_k": 3, "stop_above": True,
          "act_target": False, "test_top_budget": 0, "max_actions": 0, "action_level": (),
          "self_imitation": 0.0}
