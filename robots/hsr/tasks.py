"""The hsr tasks: seeded initial states and success tests on the final simulated state.

Frames: the world frame is the robot's *nominal* start pose (x ahead, y left).  The actual start
pose is drawn around it (HIL-MT §V: 30 ± 2 cm from the table, 0 ± 2 cm, 0 ± 2°); MoveBaseAbs and
the Set Table places are in that actual start frame (the "initial frame").
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .sim import REACH, TABLE_DISHES, TABLE_TOP, Sim

START_SPREAD = (0.02, 0.02, math.radians(2.0))  # std of the start pose
START_CLIP = 2.5  # draws are cut at 2.5 std: an experimenter would not start further off

# Where dishes may lie on the front table (world frame): in two rows of three places, each
# jittered.  Rows are far enough apart for the open fingers (which spread along x) to miss a
# neighbour, columns for the hand to fit between.
DISH_ROWS, DISH_ROW_JITTER = (0.60, 0.78), 0.01
DISH_COLUMNS, DISH_COLUMN_JITTER = (-0.21, 0.0, 0.21), 0.04

BIN_POS = (0.12, 0.68, TABLE_TOP)
BIN_INNER = 0.18  # half the inner side of the bin
BIN_RIM = TABLE_TOP + 0.15
BIN_AWAY = (5.0, 5.0, 0.0)

# Set Table: where the base stands (initial frame, facing the left table) to put down the
# dishes of each colour (HIL-MT §V); the dish lands REACH further to the robot's left.
SET_PLACES = {"blue": (0.0, 0.20), "green": (0.30, 0.20), "red": (0.15, 0.0)}
PLATE_TOL = 0.03  # a plate within 3 cm of its place
CUP_TOL = 0.02  # a cup within 2 cm of its plate's centre
UPRIGHT = math.cos(math.radians(10))

# Pyramid: rows along the wall, anchored to the markers' midpoint.  Slot (level L, index i).
GLASS_PITCH = 0.075  # centre spacing within a level (glass diameter 6 cm)
PYRAMID_DEPTH = 0.33  # slot centres lie this far in front of the wall's markers
PYRAMID_LEFT = 0.15  # slot (0, 0) lies this far left of the markers' midpoint
SLOT_TOL_XY, SLOT_TOL_Z = 0.015, 0.01
# The base pose between glasses (facing the wall, with the feeder to its left), relative to
# the markers' midpoint: (0.10, 0.05) in the world.
STANDBY_FROM_MARKERS = (-1.009, 0.05)

TASKS = ("clear_table", "set_table", "pyramid2", "pyramid3", "pyramid4", "pyramid5")


@dataclass(frozen=True)
class Scenario:
    """What reset() drew: the start pose and the objects put out."""

    task: str
    start: tuple[float, float, float]  # world pose of the initial frame
    dishes: tuple[str, ...] = ()
    height: int = 0  # pyramid levels

    @property
    def family(self) -> str:
        return family_of(self.task)


def family_of(task: str) -> str:
    return "pyramid" if task.startswith("pyramid") else "table"


def pyramid_height(task: str) -> int:
    return int(task[len("pyramid"):])


def to_world(start, x: float, y: float, yaw: float = 0.0) -> tuple[float, float, float]:
    """A pose in the initial frame, in world coordinates."""
    sx, sy, st = start
    c, s = math.cos(st), math.sin(st)
    return sx + c * x - s * y, sy + s * x + c * y, st + yaw


def to_initial(start, x: float, y: float) -> tuple[float, float]:
    sx, sy, st = start
    c, s = math.cos(st), math.sin(st)
    dx, dy = x - sx, y - sy
    return c * dx + s * dy, -s * dx + c * dy


def draw_start(rng: np.random.Generator) -> tuple[float, float, float]:
    z = np.clip(rng.standard_normal(3), -START_CLIP, START_CLIP)
    return tuple(float(v) for v in z * np.array(START_SPREAD))


def draw_layout(rng: np.random.Generator, n: int) -> list[tuple[float, float]]:
    """n dish positions on the front table, in n of the six places, in random order."""
    cells = [(x, y) for x in DISH_ROWS for y in DISH_COLUMNS]
    pick = rng.permutation(len(cells))[:n]
    return [(float(cells[k][0] + rng.uniform(-DISH_ROW_JITTER, DISH_ROW_JITTER)),
             float(cells[k][1] + rng.uniform(-DISH_COLUMN_JITTER, DISH_COLUMN_JITTER)))
            for k in pick]


def pick_dishes(rng: np.random.Generator, task: str) -> tuple[str, ...]:
    n = int(rng.integers(2, 7))
    names = [d.name for d in TABLE_DISHES]
    if task == "set_table":
        return tuple(names[:n])  # Set Table uses the first n of its colour order
    return tuple(names[i] for i in sorted(rng.choice(len(names), n, replace=False)))


def set_table_goal(start, colour: str) -> tuple[float, float]:
    """Where the plate of a colour must end, in world coordinates."""
    bx, by = SET_PLACES[colour]
    x, y, _ = to_world(start, bx, by + REACH)
    return x, y


def slot_world(sim: Sim, level: int, index: int) -> np.ndarray:
    """Centre of the bottom of pyramid slot (level, index) in the world, from the markers."""
    mid = markers_mid(sim)
    y = mid[1] + PYRAMID_LEFT - GLASS_PITCH * (index + level / 2)
    return np.array([mid[0] - PYRAMID_DEPTH, y, TABLE_TOP + level * 0.06])


def markers_mid(sim: Sim) -> np.ndarray:
    d, m = sim.data, sim.model
    return 0.5 * (d.xpos[m.body("marker_left").id] + d.xpos[m.body("marker_right").id])


def standby_world(sim: Sim) -> tuple[float, float, float]:
    mid = markers_mid(sim)
    return (float(mid[0] + STANDBY_FROM_MARKERS[0]), float(mid[1] + STANDBY_FROM_MARKERS[1]), 0.0)


def placing_pose(sim: Sim, level: int, index: int) -> tuple[float, float, float]:
    """The base pose that puts the grasp point over a slot, facing the wall."""
    s = slot_world(sim, level, index)
    return float(s[0] - REACH), float(s[1]), 0.0


# ------------------------------------------------------------------------ success tests
def in_bin(sim: Sim, name: str, bin_pos) -> bool:
    p = sim.object_pos(name)
    return (abs(p[0] - bin_pos[0]) < BIN_INNER and abs(p[1] - bin_pos[1]) < BIN_INNER
            and TABLE_TOP < p[2] < BIN_RIM)


def clear_table_done(sim: Sim, sc: Scenario) -> bool:
    return all(in_bin(sim, n, BIN_POS) for n in sc.dishes)


def set_table_done(sim: Sim, sc: Scenario) -> bool:
    for name in sc.dishes:
        kind, colour = name.split("_")
        plate = sim.object_pos(f"plate_{colour}")
        if kind == "plate":
            gx, gy = set_table_goal(sc.start, colour)
            if (math.hypot(plate[0] - gx, plate[1] - gy) > PLATE_TOL
                    or abs(plate[2] - (TABLE_TOP + 0.0125)) > 0.005):
                return False
        else:
            cup = sim.object_pos(name)
            if f"plate_{colour}" not in sc.dishes:
                return False  # a cup's place is on its plate
            if (math.hypot(cup[0] - plate[0], cup[1] - plate[1]) > CUP_TOL
                    or abs(cup[2] - (plate[2] + 0.0125 + 0.05)) > 0.01
                    or sim.object_up(name)[2] < UPRIGHT):
                return False
    return True


def pyramid_slots(height: int) -> list[tuple[int, int]]:
    return [(L, i) for L in range(height) for i in range(height - L)]


def pyramid_done(sim: Sim, sc: Scenario) -> bool:
    glasses = [o.name for o in sim.objects if sim.in_scene(o.name)]
    slots = pyramid_slots(sc.height)
    if len(glasses) != len(slots) or sim.held() is not None:
        return False
    free = set(glasses)
    for L, i in slots:
        s = slot_world(sim, L, i)
        centre = s + np.array([0, 0, 0.03])
        match = None
        for g in free:
            p = sim.object_pos(g)
            if (math.hypot(p[0] - centre[0], p[1] - centre[1]) < SLOT_TOL_XY
                    and abs(p[2] - centre[2]) < SLOT_TOL_Z and sim.object_up(g)[2] > UPRIGHT):
                match = g
                break
        if match is None:
            return False
        free.discard(match)
    return True
