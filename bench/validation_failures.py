"""Which skill makes a validated policy fail: the diagnosis behind hsl's validation rules.

    python bench/validation_failures.py table.hsl clear_table --rule pooled
    python bench/validation_failures.py pyramid.hsl pyramid2 --rule pooled --orders 10

As `hsl experiment` does: 30 oracle demonstrations of the task (seeds as the experiment's,
recorded once into --out and reused), seeded random orders, and the policy at the count where
every skill first validates under --rule, run on the experiment's held-out seeds (5 per
order). For every failed episode, each learned skill is then run alone (every other skill
coded, holes by the oracle teacher) on the same seed: the skills whose policy fails alone are
the culprits.  Target: under the default rule, >= 95% of those episodes succeed on every
bundled task.

Measured (2 shared cores, heavily loaded; seed 0, 10 orders, 50 episodes):
- pyramid2, pooled: counts 8 5 6 2 7 2 6 2 2 2, 18 episodes failed, all in the orders that
  stopped at 2, each with MoveToPos alone as the culprit (fitted from one demonstration in
  each fold: 9 rows in 20 input dimensions).
- clear_table, pooled: counts 7 6 5 6 7 4 5 6 7 9, 6 failed: all 5 of the order stopped at 4
  (MoveToLoc fails alone; MoveDish passes a blue cup on as green: no training step had a
  blue cup) and one of an order stopped at 6 (MoveToLoc).
- pyramid3/pyramid4, determined with only the span condition: the failed episodes were in
  orders none of whose 2-3 demonstrations held a marker-detector miss (MoveToPos alone the
  culprit: after a miss it returned without moving); LocateMarkers' ``found`` (a bool) and
  the rule's condition that both values of a bool input are held out closed that gap.
- pyramid3, determined (with found): counts 7 6 4 3 3 6 6 3 3 3, 49/50; the failure (order
  9, count 3) has MoveToPos alone as the culprit. pyramid4: counts 4 5 2 2 3 3 4 2 2 4,
  49/50; the failure (order 2, count 2) is MoveToPos's alone, not on a miss (it looked again
  after each of the episode's four).
A MoveDish run alone failed too while its ``ok`` return was typed real: least squares
learned it as 1e-16 rather than 0, which the coded MoveDishes loop read as true.  ``ok`` is a
bool, learned as a choice between 0 and 1.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

from hsl.bundled import sketch  # noqa: E402
from hsl.check import check_file  # noqa: E402
from hsl.experiments.episodes import record  # noqa: E402
from hsl.experiments.imitation import TASK_INDEX  # noqa: E402
from hsl.seeds import EVAL_SEED, TASK_SEED  # noqa: E402
from hsl.interp import run_episode  # noqa: E402
from hsl.interp.bodies import choose_bodies  # noqa: E402
from hsl.learn import Policy, curve, fit  # noqa: E402
from hsl.learn.rules import RULES  # noqa: E402
from hsl.robot import open_robot  # noqa: E402


def alone(program, robot, policy, skill: str, task: str, seed: int) -> bool:
    """Does the episode succeed with only ``skill`` learned?"""
    one = Policy(policy.program, policy.learner, {skill: policy.entries[skill]})
    teacher = robot.teacher("oracle", seed=seed)
    bodies = choose_bodies(program, teacher=teacher, policy=one, learned_all=False)
    if not program.skills[skill].is_hole:
        bodies.table[skill], bodies.kinds[skill] = one.body(skill), "learned"
    return run_episode(program, task, robot, seed=seed, bodies=bodies, trace=False).success


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("sketch", help="a bundled sketch, e.g. table.hsl")
    ap.add_argument("task")
    ap.add_argument("--rule", choices=list(RULES), default="pooled")
    ap.add_argument("--orders", type=int, default=10)
    ap.add_argument("--episodes", type=int, default=5, help="held-out episodes per order")
    ap.add_argument("--out", type=Path, default=ROOT / "out" / "experiments" / "full" / "demos")
    args = ap.parse_args(argv)
    program = check_file(sketch(args.sketch))
    base = TASK_SEED * TASK_INDEX[args.task]
    demos = record(sketch(args.sketch), args.task, range(base, base + 30),
                   args.out / Path(args.sketch).stem)
    c = curve(program, demos, orders=args.orders, rules=[args.rule])
    print(f"counts under {args.rule}: {[o.count for o in c.orders]}")
    by_name = {d.name: d for d in demos}
    robot = open_robot(program.manifest.name)
    failed = 0
    try:
        for i, o in enumerate(c.orders):
            k = o.count or len(demos)
            modes = {s: (o.first[s][1] or "new") for s in c.skills}
            policy = fit(program, [by_name[n] for n in o.order[:k]], (), modes)
            for seed in range(EVAL_SEED + i * args.episodes, EVAL_SEED + (i + 1) * args.episodes):
                if run_episode(program, args.task, robot, seed=seed, policy=policy,
                               learned_all=True, trace=False).success:
                    continue
                failed += 1
                culprits = [s for s in c.skills
                            if not alone(program, robot, policy, s, args.task, seed)]
                print(f"order {i} (count {k}) seed {seed}: failed; alone, these fail: "
                      f"{', '.join(culprits) or 'none (only together)'}", flush=True)
    finally:
        robot.close()
    total = args.orders * args.episodes
    print(f"{total - failed}/{total} held-out episodes succeeded under {args.rule}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
