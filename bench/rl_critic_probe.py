"""What a level's networks have become, from a run of bench/rl_ablations.py: its checkpoint
(out/rl_ablations/CONFIG-sSEED.policy.json.train.npz) is loaded into a copy, nothing is
written back.  For 512 transitions sampled from the level's buffer it prints the share with
reward 0 (their Bellman target is 0) and with the subgoal penalty, the actor's values before
its tanh (|x| > 3: the action is saturated at a bound of the range), and the critic's
values before its sigmoid (HAC's critic, -H sigmoid(x); x > 17 gives -H with a gradient of
exactly 0 in float32: the critic no longer learns) and its Q at the stored actions.

    python bench/rl_critic_probe.py push-paper --seed 0 [--level Top]
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
from dataclasses import replace
from pathlib import Path

import numpy as np

import rl_ablations as R


def probe(name: str, seed: int, level: str) -> None:
    from hsl.check import check_file
    from hsl.rl import nets
    from hsl.rl.agent import HacConfig
    from hsl.rl.trainer import Trainer
    from hsl.robot import open_robot
    program, task, fields, _ = R.CONFIGS[name]
    src = R.CKPT / f"{name}-s{seed}.policy.json"
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / src.name
        shutil.copy(src, out)
        shutil.copy(str(src) + ".train.npz", str(out) + ".train.npz")
        prog = check_file(R.ROOT / program)
        robot = open_robot(prog.manifest.name)
        try:
            tr = Trainer(prog, task, robot, replace(HacConfig(), **fields), seed=seed, out=out)
            tr.resume()
        finally:
            robot.close()
    lv = tr.agent.levels[level]
    h = lv.spec.budget
    b = {k: v[:lv.buffer.size] for k, v in lv.buffer.data.items()}
    i = np.random.default_rng(0).integers(0, lv.buffer.size, 512)
    s, g, a, r = b["s"][i], b["g"][i], b["a"][i], b["r"][i]
    s, g = nets.normalize(lv.norm, s, g)
    print(f"{name} seed {seed}, {level} after {tr.episode} episodes: {lv.buffer.size} "
          f"transitions; sampled: reward 0 {np.mean(r == 0):.0%}, penalty "
          f"{np.mean(r == -h):.0%}")
    for key in ("actor", "actor_t"):
        x = nets.mlp(np, {k: np.asarray(v) for k, v in lv.state[key].items()},
                     np.concatenate([s, g], 1))
        print(f"  {key}: before tanh mean {np.round(x.mean(0), 2)}, "
              f"saturated (|x| > 3) {np.mean(np.abs(x) > 3):.0%}")
    print(f"  in training: {lv.invocations} invocations, goal reached in {lv.reached}")
    cp = {k: np.asarray(v) for k, v in lv.state["critic"].items()}
    if tr.agent.cfg(lv.spec).linear_q:  # no sigmoid to saturate
        q = nets.critic(np, cp, s, g, a, h, linear=True)
        print(f"  linear critic: Q at the stored actions mean {q.mean():.2f} (reward-0 rows "
              f"{q[r == 0].mean():.2f})")
        return
    z = nets.mlp(np, cp, np.concatenate([s, g, a], 1))[..., 0] + nets.q_offset(h)
    q = nets.critic(np, cp, s, g, a, h)
    print(f"  critic: before sigmoid min {z.min():.1f}, median {np.median(z):.1f}, max "
          f"{z.max():.1f}; dead (x > 17) {np.mean(z > 17):.0%}; Q at the stored actions mean "
          f"{q.mean():.2f} (reward-0 rows {q[r == 0].mean():.2f})")
    pi = nets.actor(np, {k: np.asarray(v) for k, v in lv.state["actor"].items()}, s, g)
    z = nets.mlp(np, cp, np.concatenate([s, g, pi], 1))[..., 0] + nets.q_offset(h)
    print(f"  critic at the actor's actions: dead {np.mean(z > 17):.0%}, Q mean "
          f"{nets.critic(np, cp, s, g, pi, h).mean():.2f}")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("config", choices=sorted(R.CONFIGS))
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--level", default="Top")
    a = ap.parse_args()
    probe(a.config, a.seed, a.level)
    return 0


if __name__ == "__main__":
    sys.exit(main())
