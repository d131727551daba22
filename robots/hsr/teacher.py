"""Teachers that fill the holes of the hsr sketches: a simulated one and keyboard teleoperation.

The holes are the skills HIL-MT demonstrated by teleoperation:

- ``MoveToLoc(d, c, px, py) -> (d, c)``: drive the base so that the dish seen at pixel
  (px, py) ends under the open gripper (programs/table.hsl);
- ``MoveToPos(level, index, seg, dir)``: look at the markers, then drive to the pose from which
  a glass is put into pyramid slot (level, index) (dir 0), or back to the stand-by pose in front
  of the feeder (dir 1) (programs/pyramid.hsl).

The oracle reads the true simulated state and adds a human-sized error to what it does.  Its
defaults: 3 mm (std, per axis, normal cut at 3 std) in translation and 0.3 degrees in
rotation, the accuracy of a
person jogging the base in 1 cm / 1 degree steps and judging the final pose by eye, and well
inside the 1 cm / 1 degree tolerance the paper validates these skills against (a held-out
RMSE can never be below the teacher's own error, so a larger error would make the skills
unlearnable at that tolerance however many demonstrations were given).
"""

from __future__ import annotations

import math
import sys

import numpy as np

from hsl.errors import HslRuntimeError
from hsl.interp.keyboard import KeyReader

from . import tasks as T
from .sim import REACH, wrap

MAX_LOOKS = 5  # LocateMarkers calls before the teacher gives up on seeing the markers


def _relative_move(base, target) -> tuple[float, float, float]:
    """MoveBaseRel arguments that take base pose ``base`` to world pose ``target``."""
    c, s = math.cos(base[2]), math.sin(base[2])
    dx, dy = target[0] - base[0], target[1] - base[1]
    return c * dx + s * dy, -s * dx + c * dy, wrap(target[2] - base[2])


class OracleTeacher:
    """Demonstrates the holes from the true state, with seeded human-sized error.

    Options: ``error`` (0.003 m) and ``rot_error`` (0.3 deg, in radians here) are the stds of
    the demonstrated motion's error.
    """

    def __init__(self, robot, seed: int | None = None, *, error: float = 0.003,
                 rot_error: float = math.radians(0.3)):
        self.robot = robot
        self.rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(4)[3])
        self.error = float(error)
        self.rot_error = float(rot_error)

    def body(self, skill: str):
        if skill == "MoveToLoc":
            return _Body(self, _MoveToLoc)
        if skill == "MoveToPos":
            return _Body(self, _MoveToPos)
        return None

    def noisy(self, move) -> tuple[float, float, float]:
        # A person looks at the result before pressing Enter: errors beyond 3 std (about a
        # centimetre) would be seen and corrected, so the normal is cut there.
        e = np.clip(self.rng.normal(0.0, 1.0, 3), -3.0, 3.0)
        return (float(move[0] + e[0] * self.error), float(move[1] + e[1] * self.error),
                float(move[2] + e[2] * self.rot_error))


class _Body:
    def __init__(self, teacher, cls):
        self.teacher, self.cls = teacher, cls

    def start(self, args: tuple):
        return self.cls(self.teacher, args)


class _MoveToLoc:
    """One MoveBaseRel that puts the dish seen at (px, py) under the gripper, then return."""

    def __init__(self, teacher, args):
        self.t, self.args = teacher, args

    def step(self, cnt: int, prev, ret):
        d, c, px, py = self.args
        if cnt > 0:
            return (None, (d, c))
        robot = self.t.robot
        name = _dish_at(robot, d, c, px, py)
        if name is None:  # nothing there to go to: stay put
            return ("MoveBaseRel", (0.0, 0.0, 0.0))
        p = robot.sim.object_pos(name)
        base = robot.base_pose()
        target = (p[0] - REACH * math.cos(base[2]), p[1] - REACH * math.sin(base[2]), base[2])
        return ("MoveBaseRel", self.t.noisy(_relative_move(base, target)))


def _dish_at(robot, d: str, c: str, px: float, py: float) -> str | None:
    """The dish of this type and colour whose image is nearest to (px, py)."""
    best, dist = None, math.inf
    for name, u, v in robot.visible_dishes():
        k, col = name.split("_")
        if d in ("any", k) and c in ("any", col):
            e = math.hypot(u - px, v - py)
            if e < dist:
                best, dist = name, e
    return best


class _MoveToPos:
    """LocateMarkers (again while they are not seen), then one MoveBaseRel, then return."""

    def __init__(self, teacher, args):
        self.t, self.args = teacher, args

    def step(self, cnt: int, prev, ret):
        if prev == "MoveBaseRel":
            return (None, ())
        found = cnt > 0 and bool(ret[-1])  # LocateMarkers' last return: both markers seen
        if cnt == 0 or (not found and cnt < MAX_LOOKS):
            return ("LocateMarkers", ())
        if not found:
            return ("MoveBaseRel", (0.0, 0.0, 0.0))  # never saw the markers: do not move
        level, index, _seg, direction = self.args
        robot = self.t.robot
        if direction >= 0.5:
            target = T.standby_world(robot.sim)
        else:
            target = T.placing_pose(robot.sim, int(round(level)), int(round(index)))
        return ("MoveBaseRel", self.t.noisy(_relative_move(robot.base_pose(), target)))


# ---------------------------------------------------------------------------- keyboard
JOG = {"w": (1, 0, 0), "s": (-1, 0, 0), "a": (0, 1, 0), "d": (0, -1, 0),
       "q": (0, 0, 1), "e": (0, 0, -1), "up": (1, 0, 0), "down": (-1, 0, 0),
       "left": (0, 1, 0), "right": (0, -1, 0)}
STEP = (0.01, 0.01, math.radians(1.0))  # one jog: 1 cm or 1 degree; capitals jog 5 times that
HELP = ("jog the base: w/s ahead/back, a/d left/right, q/e turn left/right "
        "(1 cm, 1 deg; W A S D Q E: 5x); Enter records; Backspace undoes all; ? help")


class KeyboardTeacher:
    """Teleoperation at a terminal: jog keys move the base, Enter records the pose change as
    one MoveBaseRel, already executed.  ``keys`` is any text stream (default: the terminal);
    ``out`` where prompts go (default: stderr)."""

    def __init__(self, robot, *, keys=None, out=None):
        self.robot = robot
        self.reader = KeyReader(keys)
        self.out = out if out is not None else sys.stderr

    def body(self, skill: str):
        if skill in ("MoveToLoc", "MoveToPos"):
            return _Body(self, lambda teacher, args: _Teleop(teacher, args, skill))
        return None

    def say(self, text: str) -> None:
        print(text, file=self.out, flush=True)


class _Teleop:
    """Looks at the markers first (MoveToPos), then lets the person jog until Enter."""

    def __init__(self, teacher, args, skill: str):
        self.t, self.args, self.skill = teacher, args, skill
        self.done = False
        self.is_pos = skill == "MoveToPos"

    def step(self, cnt: int, prev, ret):
        if self.done:
            return (None, () if self.is_pos else (self.args[0], self.args[1]))
        if self.is_pos and cnt == 0:
            return ("LocateMarkers", ())
        robot, t = self.t.robot, self.t
        t.say(f"{self.skill}{tuple(self.args)}" + (f": markers {ret}" if self.is_pos else ""))
        t.say(HELP)
        start = robot.base_pose()
        target = start.copy()
        with t.reader:
            while True:
                key = t.reader.read_key()
                if key is None:
                    raise HslRuntimeError("keyboard teacher: the input ended before Enter")
                if key == "enter":
                    break
                if key == "?":
                    t.say(HELP)
                    continue
                if key == "backspace":
                    target = start.copy()
                else:
                    jog = JOG.get(key.lower() if len(key) == 1 else key)
                    if jog is None:
                        continue
                    k = 5 if len(key) == 1 and key.isupper() else 1
                    c, s = math.cos(target[2]), math.sin(target[2])
                    fx, fy, ft = (k * j * st for j, st in zip(jog, STEP))
                    target = target + np.array([c * fx - s * fy, s * fx + c * fy, ft])
                robot.sim.drive_base(*target)
                robot.sim.forward()
                rel = _relative_move(start, robot.base_pose())
                t.say(f"  moved {rel[0] * 100:+.1f} cm, {rel[1] * 100:+.1f} cm, "
                      f"{math.degrees(rel[2]):+.1f} deg")
        self.done = True
        rel = _relative_move(start, robot.base_pose())
        return ("MoveBaseRel", tuple(float(v) for v in rel), ())
