"""The fetch oracle: demonstrates every fetch sketch's holes from the true sim state, with human-sized, seeded error.

Its decisions are built to be what hsl's model families can learn from the skill-step
inputs alone (own arguments, step counter, previous callee, its returns):

* ``Reach(x, y, z, grip, moves)``: ``moves`` Steps towards (x, y, z) (the coded Step moves
  by the whole offset; the robot saturates it at 5 cm per axis), then ``Where``, then return
  what it returned.  Which operation comes next is a function of ``cnt - moves`` alone: a
  threshold on integers, with a margin of one step.  A stop *distance* has no margin:
  saturated 5 cm steps leave every remainder, so some held-out states always fall on the
  wrong side of a learned radius.
* The high-level skills call ``Where``, then a fixed sequence of Reach subgoals (``timed
  linear``), each a linear function of the positions the call before returned, e.g. over the
  cube, or ``goal + (grip - cube)``: where the hand must be for the held cube to sit on the
  goal.  Each subgoal has a fixed budget of Moves, enough for the farthest layout of its task.

Error model (defaults, all seeded by the teacher's seed): each subgoal coordinate chosen by a
high-level skill is off by N(0, 5 mm) and each Step's target by N(0, 2 mm) per axis, the
precision of a person jogging a gripper by eye (HIL-MT tolerates 1 cm for its teleoperated
skills). Decisions of *which* operation to take carry no error, so they stay learnable exactly.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from hsl.errors import HslRuntimeError, UsageError

from .adapter import episode_seeds

CLOSED, OPEN = -1.0, 1.0
Z_TRAVEL = 0.52  # gripper height for moving over the cube (and the closed gate)
Z_PUSH = 0.425  # gripper height while pushing: the cube's centre, fingertips 5 mm over the table
Z_HOVER = 0.55  # hover height over the cube before grasping: fingertips clear the wall's top
Z_LIFT = 0.06  # lift this much after grasping
Z_CLEAR = 0.58  # carry height over the wall / onto the block (their tops are at 0.5 m)
POSITIONS = 9  # what Where and Reach return: gripper, cube and goal positions


@dataclass(frozen=True)
class State:
    """What a high-level skill sees of the previous call's returns."""

    grip: np.ndarray
    obj: np.ndarray
    goal: np.ndarray

    @staticmethod
    def parse(prev: str | None, ret: tuple) -> "State":
        r = np.asarray(ret, dtype=float)
        if prev in ("Where", "Reach") and len(r) == POSITIONS:
            return State(r[0:3], r[3:6], r[6:9])
        raise HslRuntimeError(f"the fetch oracle expects the 9 returns of the bundled Where "
                              f"or Reach, got {prev} returning {len(r)} values",
                              hint="keep their signatures as in programs/push.hsl")


# A subgoal: a function of the state (and the scene's landmarks) -> (x, y, z, grip).
Subgoal = Callable[[State, dict], tuple]


@dataclass(frozen=True)
class Leg:
    """One Reach of a plan: where to, and its budget of Moves."""

    to: Subgoal
    moves: int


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


def cage(moves: int) -> list[Leg]:
    """Over the cube (``moves`` from the start), then down around it."""
    return [Leg(above_object(Z_TRAVEL, OPEN), moves), Leg(above_object(Z_PUSH, OPEN), 3)]


def grasp(moves: int) -> list[Leg]:
    """Over the cube (``moves`` from the start), down, and close: two Moves, the second a
    wait while the fingers settle."""
    return [Leg(above_object(Z_HOVER, OPEN), moves), Leg(at_object(0.0, OPEN), 3),
            Leg(at_object(0.0, CLOSED), 2)]


# Budgets: the largest per-axis distance of each leg over 200 seeded layouts (default error),
# plus at least 1 cm, in 5 cm Moves; a leg's last Move is then never saturated, so it lands.
# E.g. push's last leg is at most 28.9 cm along one axis: 6 Moves.
PLANS: dict[str, list[Leg]] = {
    "Push": cage(4) + [Leg(drag_to(_goal), 6)],
    "PushGate": cage(7) + [Leg(drag_to(_button), 5), Leg(drag_to(_button), 1),
                           Leg(drag_to(_goal), 8)],
    "PushGap": cage(7) + [Leg(drag_to(_before_bridge), 8), Leg(drag_to(_after_bridge), 6),
                          Leg(drag_to(_goal), 8)],
    "PickAndPlace": grasp(4) + [Leg(lift_by(Z_LIFT, CLOSED), 2), Leg(carry_to_goal(), 9),
                                Leg(carry_to_goal(), 1)],
    "PickAndPlaceWall": grasp(6) + [Leg(lift_to(Z_CLEAR, CLOSED), 4),
                                    Leg(carry_to_goal(Z_CLEAR), 10), Leg(carry_to_goal(), 4),
                                    Leg(carry_to_goal(), 1)],
    "PickAndPlaceTable": grasp(6) + [Leg(lift_to(Z_CLEAR, CLOSED), 4),
                                     Leg(carry_to_goal(Z_CLEAR), 11), Leg(carry_to_goal(), 2),
                                     Leg(carry_to_goal(), 1)],
}


class _Plan:
    """A high-level skill: Where, then one Reach per leg, then return."""

    def __init__(self, teacher: "OracleTeacher", plan: Sequence[Leg]):
        self.t, self.plan = teacher, plan

    def start(self, args: tuple) -> "_PlanRun":
        return _PlanRun(self.t, self.plan)


class _PlanRun:
    def __init__(self, teacher: "OracleTeacher", plan: Sequence[Leg]):
        self.t, self.plan = teacher, plan

    def step(self, cnt: int, prev: str | None, ret: tuple):
        if cnt == 0:
            return ("Where", ())
        if cnt > len(self.plan):
            return (None, ())
        leg = self.plan[cnt - 1]
        x, y, z, g = leg.to(State.parse(prev, ret), self.t.robot.landmarks)
        e = self.t.subgoal_error()
        return ("Reach", (float(x + e[0]), float(y + e[1]), float(z + e[2]), float(g),
                          float(leg.moves)))


class _Reach:
    def __init__(self, teacher: "OracleTeacher"):
        self.t = teacher

    def start(self, args: tuple) -> "_ReachRun":
        if len(args) != 5:
            raise HslRuntimeError(f"the fetch oracle's Reach takes (x, y, z, grip, moves), got "
                                  f"{len(args)} arguments")
        return _ReachRun(self.t, args)


class _ReachRun:
    def __init__(self, teacher: "OracleTeacher", args: tuple):
        self.t = teacher
        self.target = np.asarray(args[:3], dtype=float)
        self.grip = float(args[3])
        # A learned caller may pass 3.0000000001: the budget is a whole number of Moves.
        moves = float(args[4])
        self.moves = round(moves) if np.isfinite(moves) else 0
        if self.moves < 1:
            raise HslRuntimeError(f"the fetch oracle's Reach needs a budget of at least one "
                                  f"Move, got {args[4]}")

    def step(self, cnt: int, prev: str | None, ret: tuple):
        left = self.moves - cnt
        if left > 0:
            # A person's error on each Step: the target it aims at is off by a few mm.
            x, y, z = self.target + self.t.move_error()
            return ("Step", (float(x), float(y), float(z), self.grip))
        if left == 0:
            return ("Where", ())
        if prev != "Where" or len(ret) != POSITIONS:
            raise HslRuntimeError(f"the fetch oracle's Reach returns what Where returned, got "
                                  f"{prev} returning {len(ret)} values")
        return (None, tuple(float(v) for v in ret))


OPTIONS = {"subgoal_error": 0.005, "move_error": 0.002, "error_scale": 1.0}


class OracleTeacher:
    """Bodies for the holes of the bundled fetch sketches; ``None`` for any other skill.

    Options: ``subgoal_error`` and ``move_error`` (standard deviations in metres) and
    ``error_scale`` (multiplies both; 0 demonstrates without error).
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
        except (TypeError, ValueError):
            raise UsageError("fetch oracle options must be numbers") from None
        if not min(self.subgoal_sd, self.move_sd) >= 0:
            raise UsageError("fetch oracle: errors must be >= 0")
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
