"""Frames of the push variants at the crossing, from the fetch robot's default camera.

    python bench/fetch_frames.py [--out docs/img] [--size 480x360]

Writes ``push_gap_crossing.png`` and ``push_gate_crossing.png`` (the oracle, seed 1, at the Move
whose cube is nearest the gap's or barrier's line: over the bridge, through the sunk gate) and
``push_gap_skip.png`` (a scripted full-speed push, seed 3, the cube over the hole in mid-skip).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent

from hsl.headless import ensure_headless_gl

ensure_headless_gl()  # before MuJoCo is imported

import gymnasium as gym
import mujoco

from hsl.render import write_png
from hsl.robot import open_robot
from hsl.robots.fetch import envs, scripted, views
from hsl.robots.fetch.crossing import unsupported


def oracle_crossing(robot, task: str, seed: int, size) -> np.ndarray:
    """The frame after the Move that leaves the cube nearest the obstacle's line."""
    best = [np.inf, None]

    def look():
        u = robot.env.unwrapped
        off = abs(float(u._utils.get_site_xpos(u.model, u.data, "object0")[1]) - envs.MIDLINE)
        if off < best[0]:
            best[:] = off, robot.render(*size)
    scripted.watched_oracle(robot, task, seed, look)
    return best[1]


def skip_frame(seed: int, size) -> np.ndarray:
    """A full-speed scripted push: the first instant (8 ms apart) at which the cube is over
    the hole with nothing under it."""
    env = gym.make("hsl/FetchPushGap-v0")
    frame = {}

    def watch(env, path):
        u = env.unwrapped
        if "image" not in frame and unsupported(path[-1][0], path[-1][1], u.landmarks["gap"]):
            with mujoco.Renderer(u.model, size[1], size[0]) as r:
                u._render_callback()
                r.update_scene(u.data, camera=views.free_camera(views.DEFAULT))
                frame["image"] = r.render().copy()
    try:
        scripted.push_across(env, 1.0, seed=seed, watch=watch)
    finally:
        env.close()
    return frame["image"]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "docs" / "img"))
    ap.add_argument("--size", default="480x360")
    a = ap.parse_args(argv)
    size = tuple(int(v) for v in a.size.split("x"))
    out = Path(a.out)
    robot = open_robot("fetch")
    try:
        for task in ("push_gap", "push_gate"):
            print(write_png(oracle_crossing(robot, task, 1, size), out / f"{task}_crossing.png"))
    finally:
        robot.close()
    print(write_png(skip_frame(3, size), out / "push_gap_skip.png"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
