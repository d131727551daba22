"""A pure-Python robot for tests and benchmarks: a cart on a line, no physics."""

from __future__ import annotations

import numpy as np

from hsl.robot import ActionError


class ToyRobot:
    def __init__(self, manifest, noise: float = 0.0):
        self.manifest = manifest
        self.noise = noise
        self.x = 0.0
        self.goal = 0.0
        self.task = None
        self.t = 0.0
        self._rng = np.random.default_rng(0)

    def reset(self, task: str, seed: int | None = None) -> None:
        self._rng = np.random.default_rng(seed)
        self.task, self.x, self.t = task, 0.0, 0.0
        self.goal = float(np.round(self._rng.uniform(0.0, 5.0), 3))

    @property
    def sim_time(self) -> float:
        return self.t

    def act(self, name: str, args: tuple) -> tuple:
        self.t += 0.01
        if name == "Move":
            (dx,) = args
            self.x += dx + (self._rng.normal(0, self.noise) if self.noise else 0.0)
            return (self.x,)
        if name == "Sense":
            return (self.x, self.goal)
        if name == "Look":
            return ("left" if self.goal < self.x else "right",)
        if name == "Noop":
            return ()
        raise ActionError(f"toy robot has no action {name}")

    def success(self) -> bool:
        if self.task == "reach":
            return abs(self.x - self.goal) < 0.01
        return True

    def render(self, width: int = 640, height: int = 480, camera: str | None = None):
        img = np.full((height, width, 3), 255, np.uint8)
        for value, colour in ((self.goal, (0, 160, 0)), (self.x, (200, 0, 0))):
            col = int(np.clip(value / 5.0, 0, 1) * (width - 1))
            img[height // 3: 2 * height // 3, max(0, col - 2): col + 3] = colour
        return img

    def teacher(self, kind: str, seed: int | None = None, **options):
        if kind != "oracle":
            raise ActionError(f"toy robot has no {kind} teacher")
        return ToyOracle(self, seed, **options)

    def close(self) -> None:
        pass


class _StepToGoal:
    """Oracle for the hole `Step(x, goal) -> (x, goal)`: Move the whole way, then Sense."""

    def __init__(self, robot, rng, error):
        self.robot, self.rng, self.error = robot, rng, error

    def start(self, args):
        return self

    def step(self, cnt, prev, ret):
        if cnt == 0:
            dx = float(np.clip(self.robot.goal - self.robot.x, -10, 10))
            if self.error:
                dx += float(self.rng.normal(0, self.error))
            return ("Move", (dx,))
        if cnt == 1:
            return ("Sense", ())
        return (None, ret)


class ToyOracle:
    def __init__(self, robot, seed, error: float = 0.0):
        self.robot = robot
        self.rng = np.random.default_rng(seed)
        self.error = error

    def body(self, skill: str):
        if skill == "Step":
            return _StepToGoal(self.robot, self.rng, self.error)
        return None
