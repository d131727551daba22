"""How often the cube moves when nothing is learned: hsl's flat agent (programs/rl/fetch_flat.hsl
with bench/rl_ablations.py's flat-her-linear settings) and bench/her_reference.py, on the same
training seeds, each exploring from its untrained actor (no updates; the input statistics
follow the data as in training).  Equal rates say that the two explore alike: how noise and
random actions are applied, the action's way into the Move, the gripper and what the actor
sees; a difference that appears only once they learn lies in the learning (docs/learning.md).

    python bench/flat_exploration.py [--episodes 1500] [--seeds 0 1]

Prints, per agent and seed, the share of episodes in which the cube moved by more than 5 mm
and 2 cm, and the CPU seconds it took.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace

import numpy as np

from _common import ROOT


def reference(seed: int, episodes: int) -> np.ndarray:
    import her_reference as H
    from hsl.seeds import train_seed
    env = H.make_env()
    obs, _ = env.reset(seed=0)
    dims = {"o": obs["observation"].size, "g": obs["desired_goal"].size,
            "u": env.action_space.shape[0]}
    agent = H.Agent(H.Her(), dims, seed, "hsl")
    out = []
    for e in range(episodes):
        ep, _ = H.rollout(env, agent, train_seed(seed, e), True)
        out.append(np.linalg.norm(ep["ag"] - ep["ag"][0], axis=-1).max())
        agent.store([ep])
    env.close()
    return np.asarray(out)


def flat(seed: int, episodes: int) -> np.ndarray:
    import rl_ablations as A
    from hsl.check import check_file
    from hsl.rl.agent import HacConfig, Rollout
    from hsl.rl.trainer import Trainer
    from hsl.robot import open_robot
    from hsl.seeds import train_seed
    program, task, fields, _ = A.CONFIGS["flat-her-linear"]
    robot = open_robot("fetch")
    tr = Trainer(check_file(ROOT / program), task, robot, replace(HacConfig(), **fields),
                 seed=seed)
    lv = tr.agent.levels["Push"]
    out = []
    for e in range(episodes):
        n0 = lv.buffer.size
        tr.run(Rollout(test=False), train_seed(seed, e))
        d, n1 = lv.buffer.data, lv.buffer.size
        start = d["s"][n0, 3:6]  # obj_x, obj_y, obj_z before the first Move
        out.append(np.linalg.norm(d["ag2"][n0:n1] - start, axis=-1).max())
        lv.norm = lv.stats.norm()  # as learn() would set them
    robot.close()
    return np.asarray(out)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=1500)
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1])
    a = ap.parse_args()
    for name, fn in (("hsl flat", flat), ("reference", reference)):
        for seed in a.seeds:
            t0 = time.process_time()
            moved = fn(seed, a.episodes)
            print(f"{name:9s} seed {seed}: cube moved > 5 mm in {100 * (moved > 0.005).mean():.1f}%"
                  f", > 2 cm in {100 * (moved > 0.02).mean():.1f}% of {a.episodes} episodes "
                  f"({time.process_time() - t0:.0f} CPU s)", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
