"""The fetch oracle: demonstrates every fetch sketch's holes from the true sim state, with human-sized, seeded error.

Its decisions are built to be what issue 5's model families can learn from the skill-step
inputs alone (own arguments, step counter, previous callee, its returns):

* ``Reach(x, y, z, grip)``: Observe first, then Move by the remaining offset (a proportional
  step, linear in the returned gripper position; the robot saturates it at 5 cm), and return
  after a Move that left ``|target - gripper|^2 < r^2`` — a quadric in its arguments and the
  returns.  It returns the gripper, object and goal positions of its last observation.
* The high-level skills call a fixed sequence of Reach subgoals (``timed linear``): first the
  hand's home (a constant: it is where every episode starts, and its returns show the scene
  with 9 numbers instead of Observe's 28), then each subgoal a linear function of the
  positions the previous Reach returned, e.g. over the cube, or ``goal + (grip - cube)``:
  where the hand must be for the held cube to sit on the goal.

Error model (defaults, all seeded by the teacher's seed): each subgoal coordinate chosen by a
high-level skill is off by N(0, 5 mm) and each Move command by N(0, 2 mm) per axis, the
precision of a person jogging a gripper by eye (HIL-MT tolerates 1 cm for its teleoperated
skills). Decisions of *which* operation to take carry no error, so they stay learnable exactly.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from hsl.errors import HslRuntimeError, UsageError

from .adapter import OBS_SIZE, STEP, episode_seeds
from .tasks import GRIP_START

CLOSED, OPEN = -1.0, 1.0
Z_TRAVEL = 0.52  # gripper height for moving over the cube (and the closed gate)
Z_PUSH = 0.425  # gripper height while pushing: the cube's centre, fingertips 5 mm over the table
Z_HOVER = 0.55  # hover height over the cube before grasping: fingertips clear the wall's top
Z_LIFT = 0.06  # lift this much after grasping
Z_CLEAR = 0.58  # carry height over the wall / onto the block (their tops are at 0.5 m)


@dataclass(frozen=True)
class State:
    """What a high-level skill sees of the previous call's returns."""

    grip: np.ndarray
    obj: np.ndarray
    goal: np.ndarray

    @staticmethod
    def parse(prev: str | None, ret: tuple) -> "State":
        r = np.asarray(ret, dtype=float)
        if prev == "Reach" and len(r) == 9:
            return State(r[0:3], r[3:6], r[6:9])
        raise HslRuntimeError(f"the fetch oracle expects the 9 returns of the bundled Reach, "
                              f"got {prev} returning {len(r)} values",
                              hint="keep Reach's signature as in programs/push.hsl")


# A subgoal: a function of the state (and the scene's landmarks) -> (x, y, z, grip).
Subgoal = Callable[[State, dict], tuple]


def _xy(p) -> np.ndarray:
    return np.asarray(p[:2], dtype=float)


def above_object(z: float, grip: float) -> Subgoal:
    def f(s: State, lm: dict):
        return (s.obj[0], s.obj[1], z, grip)
    return f


def at_object(dz: float, grip: float) -> Subgoal:
    def f(s: State, lm: dict):
        return (s.obj[0], s.obj[1], s.obj[2] + dz, grip)
    return f


def drag_to(target: Callable[[State, dict], np.ndarray]) -> Subgoal:
    """The caging hand's centre onto the target: the cube slides along inside it."""
    def f(s: State, lm: dict):
        t = target(s, lm)
        return (t[0], t[1], Z_PUSH, OPEN)
    return f


def lift_to(z: float, grip: float) -> Subgoal:
    def f(s: State, lm: dict):
        return (s.grip[0], s.grip[1], z, grip)
    return f


def lift_by(dz: float, grip: float) -> Subgoal:
    def f(s: State, lm: dict):
        return (s.grip[0], s.grip[1], s.grip[2] + dz, grip)
    return f


def carry_to_goal(z: float | None = None) -> Subgoal:
    """Gripper where the held cube is on the goal (at height z for the gripper, if given)."""
    def f(s: State, lm: dict):
        p = s.goal + s.grip - s.obj
        return (p[0], p[1], p[2] if z is None else z, CLOSED)
    return f


def _goal(s: State, lm: dict) -> np.ndarray:
    return s.goal[:2]


def _button(s: State, lm: dict) -> np.ndarray:
    return _xy(lm["button"])


BRIDGE_APPROACH = 0.13  # the cube goes straight over the bridge, from this far before to after it


def _before_bridge(s: State, lm: dict) -> np.ndarray:
    return _xy(lm["bridge"]) - (0.0, BRIDGE_APPROACH)


def _after_bridge(s: State, lm: dict) -> np.ndarray:
    return _xy(lm["bridge"]) + (0.0, BRIDGE_APPROACH)


CAGE = [above_object(Z_TRAVEL, OPEN), above_object(Z_PUSH, OPEN)]
# Closing is asked twice: the second call is a wait of one action while the fingers settle.
GRASP = [above_object(Z_HOVER, OPEN), at_object(0.0, OPEN), at_object(0.0, CLOSED),
         at_object(0.0, CLOSED)]

PLANS: dict[str, list[Subgoal]] = {
    "Push": CAGE + [drag_to(_goal)],
    "PushGate": CAGE + [drag_to(_button), drag_to(_button), drag_to(_goal)],
    "PushGap": CAGE + [drag_to(_before_bridge), drag_to(_after_bridge), drag_to(_goal)],
    "PickAndPlace": GRASP + [lift_by(Z_LIFT, CLOSED), carry_to_goal(), carry_to_goal()],
    "PickAndPlaceWall": GRASP + [lift_to(Z_CLEAR, CLOSED), carry_to_goal(Z_CLEAR),
                                 carry_to_goal(), carry_to_goal()],
    "PickAndPlaceTable": GRASP + [lift_to(Z_CLEAR, CLOSED), carry_to_goal(Z_CLEAR),
                                  carry_to_goal(), carry_to_goal()],
}


class _Plan:
    """A high-level skill: Reach home, then one Reach per subgoal, then return."""

    def __init__(self, teacher: "OracleTeacher", plan: Sequence[Subgoal]):
        self.t, self.plan = teacher, plan

    def start(self, args: tuple) -> "_Plan":
        return _PlanRun(self.t, self.plan)


class _PlanRun:
    def __init__(self, teacher: "OracleTeacher", plan: Sequence[Subgoal]):
        self.t, self.plan = teacher, plan

    def step(self, cnt: int, prev: str | None, ret: tuple):
        if cnt == 0:
            x, y, z, g = (*GRIP_START, OPEN)
        elif cnt > len(self.plan):
            return (None, ())
        else:
            x, y, z, g = self.plan[cnt - 1](State.parse(prev, ret), self.t.robot.landmarks)
        e = self.t.subgoal_error()
        return ("Reach", (float(x + e[0]), float(y + e[1]), float(z + e[2]), float(g)))


class _Reach:
    def __init__(self, teacher: "OracleTeacher"):
        self.t = teacher

    def start(self, args: tuple) -> "_ReachRun":
        if len(args) != 4:
            raise HslRuntimeError(f"the fetch oracle's Reach takes (x, y, z, grip), got "
                                  f"{len(args)} arguments")
        return _ReachRun(self.t, args)


class _ReachRun:
    def __init__(self, teacher: "OracleTeacher", args: tuple):
        self.t = teacher
        self.target = np.asarray(args[:3], dtype=float)
        self.grip = float(args[3])

    def step(self, cnt: int, prev: str | None, ret: tuple):
        if prev is None:
            return ("Observe", ())
        obs = np.asarray(ret, dtype=float)
        if len(obs) != OBS_SIZE:
            raise HslRuntimeError(f"the fetch oracle's Reach expects an observation of "
                                  f"{OBS_SIZE} values, got {len(obs)} from {prev}")
        off = self.target - obs[0:3]
        if (prev == "Move" and off @ off < self.t.radius ** 2) or cnt > self.t.max_moves:
            return (None, tuple(float(v) for v in (*obs[0:6], *obs[25:28])))
        cmd = off / STEP + self.t.move_error() / STEP
        return ("Move", (float(cmd[0]), float(cmd[1]), float(cmd[2]), self.grip))


OPTIONS = {"subgoal_error": 0.005, "move_error": 0.002, "error_scale": 1.0, "radius": 0.01,
           "max_moves": 10}


class OracleTeacher:
    """Bodies for the holes of the bundled fetch sketches; ``None`` for any other skill.

    Options: ``subgoal_error`` and ``move_error`` (standard deviations in metres),
    ``error_scale`` (multiplies both; 0 demonstrates without error), ``radius`` (Reach stops
    within it) and ``max_moves`` (Reach gives up after this many Moves).
    """

    def __init__(self, robot, seed: int | None = None, **options):
        unknown = sorted(set(options) - set(OPTIONS))
        if unknown:
            raise UsageError(f"the fetch oracle has no option {', '.join(unknown)} "
                             f"(options: {', '.join(OPTIONS)})")
        o = {**OPTIONS, **options}
        try:
            scale = float(o["error_scale"])
            self.subgoal_sd = float(o["subgoal_error"]) * scale
            self.move_sd = float(o["move_error"]) * scale
            self.radius = float(o["radius"])
            self.max_moves = int(o["max_moves"])
        except (TypeError, ValueError):
            raise UsageError("fetch oracle options must be numbers") from None
        if min(self.subgoal_sd, self.move_sd) < 0 or self.radius <= 0 or self.max_moves < 1:
            raise UsageError("fetch oracle: errors must be >= 0, radius > 0, max_moves >= 1")
        self.robot = robot
        self.rng = np.random.default_rng(episode_seeds(seed)[1])

    def subgoal_error(self) -> np.ndarray:
        return self.rng.normal(0.0, self.subgoal_sd, 3) if self.subgoal_sd else np.zeros(3)

    def move_error(self) -> np.ndarray:
        return self.rng.normal(0.0, self.move_sd, 3) if self.move_sd else np.zeros(3)

    def body(self, skill: str):
        if skill == "Reach":
            return _Reach(self)
        plan = PLANS.get(skill)
        return _Plan(self, plan) if plan is not None else None
