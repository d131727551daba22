"""Simulated time / wall time of fetch push episodes run by hsl, and the share spent outside mj_step.

    python bench/sim_speed_fetch.py [--task push] [--episodes 50] [--seed 0]

The episodes run through hsl.interp.run_episode with the oracle, as `hsl run` does.  Wall
time is split three ways: MuJoCo's mj_step, the rest of the adapter (reset, observation,
control, gate), and hsl's interpreter plus the teacher.  Target for issue 4: at least 30x real time.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import mujoco  # noqa: E402

from hsl.check import check_file  # noqa: E402
from hsl.interp import run_episode  # noqa: E402
from hsl.robot import open_robot  # noqa: E402
import hsl.robots.fetch.adapter as adapter  # noqa: E402


class _TimedMujoco:
    """The mujoco module with mj_step timed (a few hundred ns of overhead per call)."""

    def __init__(self):
        self.seconds = 0.0
        self.steps = 0

    def __getattr__(self, name):
        return getattr(mujoco, name)

    def mj_step(self, m, d, nstep=1):
        t = time.perf_counter()
        mujoco.mj_step(m, d, nstep=nstep)
        self.seconds += time.perf_counter() - t
        self.steps += nstep


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--task", default="push")
    ap.add_argument("--episodes", type=int, default=50)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args(argv)
    program = check_file(str(ROOT / "programs" / f"{a.task}.hsl"))
    robot = open_robot("fetch")
    run_episode(program, a.task, robot, seed=a.seed, teacher="oracle")  # loads the scene
    timed = _TimedMujoco()
    adapter.mujoco = timed
    act_seconds = 0.0
    act = robot.act

    def timed_act(name, args):
        nonlocal act_seconds
        t = time.perf_counter()
        out = act(name, args)
        act_seconds += time.perf_counter() - t
        return out

    robot.act = timed_act
    reset_seconds = 0.0
    reset = robot.reset

    def timed_reset(task, seed=None):
        nonlocal reset_seconds
        t = time.perf_counter()
        reset(task, seed)
        reset_seconds += time.perf_counter() - t

    robot.reset = timed_reset
    sim = 0.0
    moves = 0
    t0 = time.perf_counter()
    for i in range(a.episodes):
        ep = run_episode(program, a.task, robot, seed=a.seed + i, teacher="oracle")
        sim += ep.sim_time
        moves += robot.n_actions
    wall = time.perf_counter() - t0
    adapter.mujoco = mujoco
    step_rate = timed.steps / timed.seconds if timed.seconds else float("nan")
    print(f"{a.episodes} {a.task} episodes ({moves / a.episodes:.1f} Moves each): "
          f"{sim:.1f} s simulated in {wall:.2f} s wall = {sim / wall:.0f}x real time")
    print(f"  mj_step:                {timed.seconds / wall:6.1%} of wall time "
          f"({timed.steps} steps, {step_rate:,.0f} steps/s)")
    print(f"  adapter outside mj_step: {(act_seconds + reset_seconds - timed.seconds) / wall:6.1%}"
          f" (reset with its settling steps: {reset_seconds / wall:.1%})")
    print(f"  interpreter + teacher:   {(wall - act_seconds - reset_seconds) / wall:6.1%}")
    print(f"  outside mj_step in all:  {1 - timed.seconds / wall:6.1%}")
    robot.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
