"""Speed of hsl train (HAC): environment steps and gradient updates per second, and where the
wall time goes (physics, learning, the rest: interpreter, actors, hindsight transitions).

    python bench/rl_speed.py [--program programs/rl/fetch_push.hsl] [--task push]
                             [--episodes 100] [--batch 1024] [--updates 40]

Training episodes only (no tests).  "Physics" is the time inside the robot's actions (for
fetch: MuJoCo stepping and reading the observation), "learning" the time in the agent's
updates after each episode (sampling on the host, then one compiled call per level that
normalises, runs all the updates and the targets' soft update).  Last, the compiled call alone
on the level's own buffer, at the given minibatch and at --compare-batch: the updates/s the
learning time would allow without sampling and transfers.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

from hsl.check import check_file  # noqa: E402
from hsl.rl.agent import HacConfig, Rollout  # noqa: E402
from hsl.rl.trainer import Trainer  # noqa: E402
from hsl.robot import open_robot  # noqa: E402


class _Timed:
    """Wraps a callable, adding up its wall time and calls."""

    def __init__(self, fn):
        self.fn, self.seconds, self.calls = fn, 0.0, 0
        self.names: dict = {}  # robot actions: calls per action name

    def __call__(self, *a, **k):
        t = time.perf_counter()
        try:
            return self.fn(*a, **k)
        finally:
            self.seconds += time.perf_counter() - t
            self.calls += 1
            if a and isinstance(a[0], str):
                self.names[a[0]] = self.names.get(a[0], 0) + 1


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--program", default=str(ROOT / "programs/rl/fetch_push.hsl"))
    ap.add_argument("--task", default="push")
    ap.add_argument("--episodes", type=int, default=100)
    ap.add_argument("--batch", type=int, default=1024)
    ap.add_argument("--updates", type=int, default=40)
    ap.add_argument("--warmup", type=int, default=1024)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--compare-batch", type=int, default=1024, metavar="N",
                    help="also time the compiled update alone at this minibatch (default 1024)")
    a = ap.parse_args()
    program = check_file(a.program)
    robot = open_robot(program.manifest.name)
    tr = Trainer(program, a.task, robot, HacConfig(batch=a.batch, updates=a.updates,
                                                   warmup=a.warmup), seed=a.seed)
    act = robot.act = _Timed(robot.act)
    learn = tr.agent.learn = _Timed(tr.agent.learn)
    # Compile the updates before timing (the first call of each level traces and compiles).
    while any(lv.buffer.size < a.warmup for lv in tr.agent.levels.values()):
        tr.run(Rollout(test=False), 10_000_000 + act.calls)
    tr.agent.learn.fn()
    act.seconds, act.calls, act.names = 0.0, 0, {}
    updates0 = sum(lv.updates for lv in tr.agent.levels.values())
    t0 = time.perf_counter()
    for ep in range(a.episodes):
        tr.run(Rollout(test=False), a.seed * 1_000_003 + ep)
        learn()
    wall = time.perf_counter() - t0
    updates = sum(lv.updates for lv in tr.agent.levels.values()) - updates0
    # Environment steps: the action callees' calls (for fetch, Move); the observe callees
    # (Observe) read the state without advancing the world.
    observe = {s.observe for s in tr.specs.values()}
    moves = sum(n for name, n in act.names.items() if name not in observe)
    print(f"{a.program} {a.task}: {a.episodes} training episodes, minibatch {a.batch}, "
          f"{a.updates} updates per level and episode, {len(tr.agent.levels)} levels")
    print(f"  wall {wall:.1f} s; environment steps {moves} ({moves / wall:.0f}/s overall, "
          f"{moves / max(act.seconds, 1e-9):.0f}/s inside the robot's actions, "
          f"which include {act.calls - moves} observations)")
    print(f"  gradient updates {updates} ({updates / wall:.0f}/s overall, "
          f"{updates / max(learn.seconds, 1e-9):.0f}/s while learning)")
    rest = wall - act.seconds - learn.seconds
    print(f"  share of wall time: physics {100 * act.seconds / wall:.0f}%, learning "
          f"{100 * learn.seconds / wall:.0f}%, rest (interpreter, actors, transitions) "
          f"{100 * rest / wall:.0f}%")
    for batch in dict.fromkeys((a.batch, a.compare_batch)):
        for name in sorted(tr.agent.levels):
            rate, flops = compiled_rate(tr.agent, name, batch, a.updates)
            print(f"  compiled update alone ({name}, minibatch {batch}): {rate:.0f} updates/s, "
                  f"{flops / 1e6:.0f} MFLOP each (XLA's count): {rate * flops / 1e9:.1f} GFLOP/s")
    print(f"  one XLA thread's float32 matrix product (1024 x 1024 by 1024 x 1024): "
          f"{matmul_rate() / 1e9:.0f} GFLOP/s, the arithmetic ceiling of the updates")
    robot.close()
    return 0


def compiled_rate(agent, name: str, batch: int, updates: int, calls: int = 5):
    """Updates/s of ``learn_step`` on level ``name``'s own transitions, samples already in
    hand, and the floating-point operations of one update as XLA counts them."""
    import jax
    from hsl.rl import update as U
    lv = agent.levels[name]
    raw = lv.buffer.sample(lv.rng, batch * updates)
    raw = {k: v.reshape(updates, batch, *v.shape[1:]) for k, v in raw.items()}
    hyper, st = agent.hyper(lv.spec), lv.state
    jax.block_until_ready(U.learn_step(st, raw, lv.norm, hyper, agent.config.tau))  # compile
    t = time.perf_counter()
    for _ in range(calls):
        st, _ = U.learn_step(st, raw, lv.norm, hyper, agent.config.tau)
    jax.block_until_ready(st)
    rate = calls * updates / (time.perf_counter() - t)
    cost = U.learn_step.lower(st, raw, lv.norm, hyper, agent.config.tau).compile() \
        .cost_analysis()
    cost = cost[0] if isinstance(cost, list) else cost  # a list in older jax versions
    # XLA counts a loop's body once, whatever its trip count (measured: the same count for a
    # scan of 1, 2 and 40 updates), so this is one update's
    return rate, cost.get("flops", float("nan"))


def matmul_rate(n: int = 1024, calls: int = 20) -> float:
    """Floating-point operations per second of one n x n by n x n float32 product."""
    import jax
    import jax.numpy as jnp
    x = jnp.ones((n, n), jnp.float32)
    f = jax.jit(lambda m: m @ m)
    jax.block_until_ready(f(x))
    t = time.perf_counter()
    for _ in range(calls):
        y = f(x)
    jax.block_until_ready(y)
    return calls * 2 * n ** 3 / (time.perf_counter() - t)


if __name__ == "__main__":
    sys.exit(main())
