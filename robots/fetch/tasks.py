"""The fetch tasks: which scene each uses and how its cube and goal are placed (seeded)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Mapping

import numpy as np

TABLE_TOP = 0.4
CUBE_HALF = 0.025
REST_Z = TABLE_TOP + CUBE_HALF  # height of the cube's centre resting on the table
GRIP_START = (1.34, 0.75, 0.535)  # as gymnasium-robotics' initial gripper position
MAX_TRIES = 10_000  # rejection sampling; the regions make acceptance likely (> 20 %)


@dataclass(frozen=True)
class Layout:
    """One episode's initial state: cube position (x, y), goal (x, y, z), block (x, y) or None."""

    obj: tuple[float, float]
    goal: tuple[float, float, float]
    block: tuple[float, float] | None = None


# Landmarks are read from the scene (robot.landmarks), so the geometry lives in one place.
Sampler = Callable[[np.random.Generator, Mapping[str, tuple]], Layout]


@dataclass(frozen=True)
class TaskDef:
    name: str
    scene: str
    sample: Sampler
    # Push tasks hold the fingers open whatever Move asks (gymnasium blocks them, closed):
    # the open hand cages the cube, and the cube cannot be lifted over a gap or barrier.
    block_gripper: bool = False


def _until(rng: np.random.Generator, draw, ok):
    for _ in range(MAX_TRIES):
        v = draw()
        if ok(v):
            return v
    raise RuntimeError("task sampler found no valid layout")  # pragma: no cover


def _near_start(rng: np.random.Generator) -> np.ndarray:
    return np.asarray(GRIP_START[:2]) + rng.uniform(-0.15, 0.15, size=2)


def _gym_object(rng: np.random.Generator) -> np.ndarray:
    # gymnasium-robotics: within 15 cm of the gripper in x and y, but at least 10 cm from it.
    return _until(rng, lambda: _near_start(rng),
                  lambda o: np.linalg.norm(o - np.asarray(GRIP_START[:2])) >= 0.1)


def _push(rng, lm) -> Layout:
    o = _gym_object(rng)
    # At least 15 cm between cube and goal: no episode starts solved, and a push has room to
    # get behind the cube (the oracle stands off by 40 % of the distance, i.e. >= 6 cm).
    g = _until(rng, lambda: _near_start(rng), lambda g: np.linalg.norm(g - o) >= 0.15)
    return Layout(tuple(o), (g[0], g[1], REST_Z))


def _pick_and_place(rng, lm) -> Layout:
    o = _gym_object(rng)

    def draw():
        g = _near_start(rng)
        up = rng.uniform(0.0, 0.45) if rng.uniform() < 0.5 else 0.0  # gymnasium: half in the air
        return np.array([g[0], g[1], REST_Z + up])

    g = _until(rng, draw, lambda g: np.linalg.norm(g - np.array([o[0], o[1], REST_Z])) >= 0.1)
    return Layout(tuple(o), tuple(g))


def _box(rng, x, y):
    return np.array([rng.uniform(*x), rng.uniform(*y)])


def _push_gate(rng, lm) -> Layout:
    b = np.asarray(lm["button"][:2])
    o = _until(rng, lambda: _box(rng, (1.12, 1.48), (0.45, 0.68)),
               lambda o: np.linalg.norm(o - b) >= 0.12)
    g = _box(rng, (1.12, 1.48), (0.86, 1.02))
    return Layout(tuple(o), (g[0], g[1], REST_Z))


def _push_gap(rng, lm) -> Layout:
    o = _box(rng, (1.12, 1.50), (0.45, 0.62))  # the right half, off the gap (y 0.69..0.81)
    g = _box(rng, (1.12, 1.50), (0.88, 1.05))  # the left half
    return Layout(tuple(o), (g[0], g[1], REST_Z))


def _pick_and_place_wall(rng, lm) -> Layout:
    o = _box(rng, (1.15, 1.45), (0.50, 0.66))
    g = _box(rng, (1.15, 1.45), (0.84, 1.00))
    return Layout(tuple(o), (g[0], g[1], REST_Z))


def _pick_and_place_table(rng, lm) -> Layout:
    top = lm["block_top"][0]
    o = _box(rng, (1.15, 1.45), (0.48, 0.66))
    b = _box(rng, (1.18, 1.45), (0.86, 1.00))
    return Layout(tuple(o), (b[0], b[1], top + CUBE_HALF), tuple(b))


TASKS: dict[str, TaskDef] = {t.name: t for t in (
    TaskDef("push", "scene.xml", _push, block_gripper=True),
    TaskDef("pick_and_place", "scene.xml", _pick_and_place),
    TaskDef("push_gate", "scene_gate.xml", _push_gate, block_gripper=True),
    TaskDef("push_gap", "scene_gap.xml", _push_gap, block_gripper=True),
    TaskDef("pick_and_place_wall", "scene_wall.xml", _pick_and_place_wall),
    TaskDef("pick_and_place_table", "scene_block.xml", _pick_and_place_table),
)}
