"""A run's saved policy (bench/rl_ablations.py's out/rl_ablations/CONFIG-sSEED.policy.json)
tested under two rules on the same held-out episodes: the top level keeps its budget
(hsl train's), or it goes on proposing subgoals until the episode's 50 Moves are used or its
goal is reached (the transfer paper's code, HAC/layer.py: return_to_higher_level).

    python bench/rl_test_rule.py push-no-stop-above --seed 0 [--episodes 100]
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace

import rl_ablations as R

RULES = {"own budget": {"test_top_budget": 0, "max_actions": 0},
         "until 50 Moves": {"test_top_budget": 50, "max_actions": 50}}


def main() -> int:
    from hsl.check import check_file
    from hsl.rl.agent import HacConfig
    from hsl.rl.trainer import Trainer
    from hsl.robot import open_robot
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("config", choices=sorted(R.CONFIGS))
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--episodes", type=int, default=100)
    a = ap.parse_args()
    program, task, fields, _ = R.CONFIGS[a.config]
    prog = check_file(R.ROOT / program)
    policy = R.CKPT / f"{a.config}-s{a.seed}.policy.json"
    for rule, extra in RULES.items():
        robot = open_robot(prog.manifest.name)
        try:
            cfg = replace(HacConfig(), **{**fields, **extra})
            tr = Trainer(prog, task, robot, cfg, seed=a.seed, init=(policy,))
            res = tr.evaluate(a.episodes)
        finally:
            robot.close()
        print(f"{a.config} seed {a.seed}, Top {rule}: test success {res['success']:.0%} "
              f"of {a.episodes}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
