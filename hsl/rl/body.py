"""RL holes as skill bodies (hsl.robot.Body): HAC's loop around an actor, numpy only.

Every step of the hole is one Fig. 2 step: call the observe callee, then (unless the goal is
reached or the budget used up) the action callee with the actor's arguments, and so on.  The
actor sees the state (the arguments that are not the goal, then the observe callee's returns,
i.e. the previous callee's returns) and the goal; the step counter is not an input, since
HAC's policies are stationary.  Training subclasses the activation to add exploration and
record transitions (hsl.rl.agent).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .hindsight import reached
from .nets import actor, normalize
from ..rlspec import HacSpec


def to_action(spec: HacSpec, a_norm) -> tuple:
    """[-1, 1] -> the callee's range."""
    lo, hi = np.asarray(spec.low), np.asarray(spec.high)
    a = lo + (np.clip(np.asarray(a_norm, np.float64), -1.0, 1.0) + 1.0) * 0.5 * (hi - lo)
    return tuple(float(x) for x in np.clip(a, lo, hi))


def to_norm(spec: HacSpec, a) -> np.ndarray:
    lo, hi = np.asarray(spec.low), np.asarray(spec.high)
    return np.clip(2.0 * (np.asarray(a, np.float64) - lo) / (hi - lo) - 1.0, -1, 1) \
        .astype(np.float32)


def state_of(spec: HacSpec, state_args, obs) -> np.ndarray:
    """What a level sees as its state: its non-goal arguments, then the observation without
    the values it does not see (the end goal's)."""
    return np.concatenate([np.asarray(state_args, np.float32),
                           np.asarray(obs, np.float32)[spec.seen]])


class HacActivation:
    """One invocation of an RL hole, acting greedily with its actor."""

    def __init__(self, spec: HacSpec, params: dict, args: tuple, norm=None):
        self.spec, self.params, self.args, self.norm = spec, params, tuple(args), norm
        self.goal: np.ndarray | None = None
        if all(k == "arg" for k, _ in spec.goal):
            self.goal = np.asarray([args[i] for _, i in spec.goal], np.float32)
        self.n_actions = 0
        self.budget = spec.budget  # actions this invocation may take
        self.state: np.ndarray | None = None
        self.achieved: np.ndarray | None = None
        self.action: np.ndarray | None = None
        self.reached = False

    def step(self, cnt: int, prev: str | None, ret: tuple):
        spec = self.spec
        if cnt == 0 or prev != spec.observe:
            return (spec.observe, ())
        obs = np.asarray(ret, np.float32)
        state = state_of(spec, [self.args[i] for i in spec.state_args], obs)
        if self.goal is None:
            self.goal = np.asarray([obs[i] if k == "obs" else self.args[i]
                                    for k, i in spec.goal], np.float32)
        achieved = obs[list(spec.achieved)]
        self.reached = reached(achieved, self.goal, spec.threshold)
        if self.action is not None:
            self.after(state, achieved, obs)
        self.state, self.achieved = state, achieved
        # As in HAC, a level acts at least once: a subgoal that is already reached still costs
        # the level above one of its calls, so proposing where things already are gains it
        # nothing, and an episode never ends without a step of the robot.
        # HAC's rule too: a level returns as soon as a goal above its own is reached (the
        # end goal mid-subgoal ends the episode at once), where the levels above are known.
        if (self.n_actions and (self.reached or self.goal_above(obs))) or \
                self.n_actions >= self.budget or self.out_of_moves():
            self.finish()
            return (None, self._returns(obs, achieved))
        self.action = self.choose(state, self.goal)
        self.n_actions += 1
        return (spec.action, to_action(spec, self.action))

    def choose(self, state, goal) -> np.ndarray:
        s, g = normalize(self.norm, state[None], goal[None])
        return actor(np, self.params, s, g)[0]

    def goal_above(self, obs) -> bool:
        """Whether ``obs`` reaches the goal of a level above this one: never here, where a
        level runs as a skill on its own and does not know its callers (training knows them,
        hsl.rl.agent)."""
        return False

    def out_of_moves(self) -> bool:
        """Whether the episode's robot actions are used up: never here, where a level does not
        know its episode (training does, hsl.rl.agent; otherwise the robot's episode end cuts
        every level off)."""
        return False

    def after(self, state, achieved, obs) -> None:
        """Called with the state an action led to (training records transitions here)."""

    def finish(self) -> None:
        """Called when the invocation returns."""

    def _returns(self, obs, achieved) -> tuple:
        kind = self.spec.returns
        vals = () if kind == "none" else (achieved if kind == "achieved" else obs)
        return tuple(float(x) for x in vals)


@dataclass(frozen=True)
class HacBody:
    spec: HacSpec
    params: dict
    norm: tuple | None = None

    def start(self, args: tuple) -> HacActivation:
        return HacActivation(self.spec, self.params, args, self.norm)
