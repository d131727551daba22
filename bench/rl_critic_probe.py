"""What a level's networks have become, from a run of bench/rl_ablations.py: its checkpoint
(out/rl_ablations/CONFIG-sSEED.policy.json.train.npz) is loaded into a copy, nothing is
written back.  For 512 transitions sampled from the level's buffer it prints the share with
reward 0 (their Bellman target is 0) and with the subgoal penalty, the actor's values before
its tanh (|x| > 3: the action is saturated at a bound of the range), and the critic's
values before its sigmoid (HAC's critic, -H sigmoid(x); x > 17 gives -H with a gradient of
exactly 0 in float32: the critic no longer learns) and its Q at the stored actions.

    python bench/rl_critic_probe.py push-paper --seed 0 [--level Top]

``--air`` (pick and place, Top): for 512 stored transitions whose goal is in the air (above
0.55 m) and whose cube rests on the table, the critic's Q at the actor's subgoal against Q at
other subgoals (the end goal itself, the cube lifted in place, ...), the slope of Q along the
subgoal's height at the actor's subgoal, and the heights Top proposes for goals on the table
and in the air.  ``--checkpoint POLICY`` probes another run of the row's settings, e.g. a
pretraining of ``hsl experiment hrl`` (its policy file; the checkpoint beside it):

    python bench/rl_critic_probe.py pick-paper-table --air \
        --checkpoint out/experiments/paper/hrl/pretrain_pick_and_place_0.policy.json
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


def load(name: str, seed: int, src: Path):
    """A trainer resumed from a copy of the checkpoint beside the policy file ``src``."""
    from hsl.check import check_file
    from hsl.rl.agent import HacConfig
    from hsl.rl.trainer import Trainer
    from hsl.robot import open_robot
    program, task, fields, _ = R.CONFIGS[name]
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
    return tr


def probe(tr, name: str, seed: int, level: str) -> None:
    from hsl.rl import nets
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


AIR_GOAL = 0.55  # a goal this high (m) needs the cube lifted 12.5 cm


def air(tr, level: str = "Top") -> None:
    from hsl.rl import nets
    from hsl.rl.body import to_norm
    lv = tr.agent.levels[level]
    sp, h = lv.spec, lv.spec.budget
    b = {k: v[:lv.buffer.size] for k, v in lv.buffer.data.items()}
    s, g, r = b["s"], b["g"], b["r"]
    cube = s[:, [sp.seen.index(i) for i in sp.achieved]]
    lo, hi = sp.low[2], sp.high[2]
    print(f"{level}: {lv.buffer.size} transitions; goal in the air {np.mean(g[:, 2] > AIR_GOAL):.1%}, "
          f"reached there {np.mean((r == 0) & (g[:, 2] > AIR_GOAL)):.2%}; cube lifted above 0.5 m "
          f"in {np.mean(cube[:, 2] > 0.5):.2%} of the states")
    rows = np.where((g[:, 2] > AIR_GOAL) & (r > -h) & (cube[:, 2] < 0.45))[0]
    i = np.random.default_rng(0).choice(rows, min(512, len(rows)), replace=False)
    sn, gn = nets.normalize(lv.norm, s[i], g[i])
    cp = {k: np.asarray(v) for k, v in lv.state["critic"].items()}
    pi = nets.actor(np, lv.actor_np, sn, gn)  # the actor the level acts with
    c, goal = cube[i], g[i]

    def q(a):
        return nets.critic(np, cp, sn, gn, np.asarray(a, np.float32), h)

    for what, a in (("the actor's subgoal", pi), ("the end goal", to_norm(sp, goal)),
                    ("the cube 5 cm up", to_norm(sp, np.c_[c[:, :2], c[:, 2] + 0.05])),
                    ("the cube where it is", to_norm(sp, c))):
        v = q(a)
        print(f"  goals in the air, Q at {what}: mean {v.mean():.2f}, median {np.median(v):.2f}")
    dz = np.zeros_like(pi)
    dz[:, 2] = 0.02
    slope = (q(np.clip(pi + dz, -1, 1)) - q(np.clip(pi - dz, -1, 1))) / 0.04
    print(f"  slope of Q along the height at the actor's subgoal: mean {slope.mean():.3f}")
    table = np.where((g[:, 2] < 0.45) & (r > -h))[0][:512]
    on_table = nets.actor(np, lv.actor_np, *nets.normalize(lv.norm, s[table], g[table]))
    for what, a in (("on the table", on_table), ("in the air", pi)):
        print(f"  the actor's subgoal height for goals {what}: "
              f"{np.mean(lo + (a[:, 2] + 1) * 0.5 * (hi - lo)):.3f} m")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("config", choices=sorted(R.CONFIGS))
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--level", default="Top")
    ap.add_argument("--air", action="store_true", help="Top's subgoals for goals in the air")
    ap.add_argument("--checkpoint", type=Path, help="policy file of another run of CONFIG's "
                    "settings (default: the row's own)")
    a = ap.parse_args()
    src = a.checkpoint or R.CKPT / f"{a.config}-s{a.seed}.policy.json"
    tr = load(a.config, a.seed, src)
    air(tr, a.level) if a.air else probe(tr, a.config, a.seed, a.level)
    return 0


if __name__ == "__main__":
    sys.exit(main())
