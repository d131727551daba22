"""Synthetic sketches and demonstrations with known answers, for the learner's tests."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hsl.check import check_source
from hsl.demos.format import Demo, Header, Step

DRIVE = """robot toy
enum Kind { small, big }
task reach = Drive(small, 1)
skill Drive(k: Kind, g: real m) -> (k: Kind)
    calls Move, Sense
    model {model}
    tolerance Move (1 cm)
    ?
"""


def drive_program(model: str = "quadratic", path: str = "drive.hsl"):
    return check_source(DRIVE.replace("{model}", model), path)


def dx_rule(k: str, g: float) -> float:
    """The 'true' Move argument of Drive: quadratic in g, shifted for big."""
    return 0.5 * g * g - 0.25 * g + (1.0 if k == "big" else 0.0)


def drive_steps(k: str, g: float, rule=dx_rule, noise: float = 0.0, rng=None) -> list[Step]:
    dx = rule(k, g) + (float(rng.normal(0, noise)) if noise else 0.0)
    x = dx
    return [Step("Drive", (k, g), 0, None, (), "Move", (dx,), 1),
            Step("Drive", (k, g), 1, "Move", (x,), "Sense", (), 1),
            Step("Drive", (k, g), 2, "Sense", (x, g), None, (k,), 1)]


def make_demo(program, steps: list[Step], name: str, task: str = "reach") -> Demo:
    header = Header(program=program.name, signatures=program.signatures, robot="toy",
                    task=task, seed=0)
    return Demo(header, list(steps), Path(name))


def drive_demos(program, n: int, seed: int = 0, calls: int = 3, rule=dx_rule,
                noise: float = 0.0, prefix: str = "d") -> list[Demo]:
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        steps = []
        for _ in range(calls):
            k = "big" if rng.random() < 0.5 else "small"
            g = float(np.round(rng.uniform(-2, 2), 3))
            steps += drive_steps(k, g, rule, noise, rng)
        out.append(make_demo(program, steps, f"{prefix}{i:02d}.jsonl"))
    return out
