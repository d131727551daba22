"""Why reuse under the pooled rule fails on the push variants: one skill at a time.

    python bench/fetch_reuse_swap.py [--out DIR] [--tasks push_gap,push_gate]

For each push variant, the fetch study's own reuse study (docs/results/fetch.json, `hsl
experiment fetch`): its orders, the count of demonstrations each order ended with under the
pooled rule and the data mode it chose per skill.  Policies are fitted with those modes, then
with one skill at a time given the determined rule's mode instead, and run on the study's
held-out episodes (every skill learned).  Then the goal's height in the demonstrations (push's
and the variant's), and what the policies make of it in the first held-out episode: the goal
height Reach returns and the budgets (Moves) ShoveX gives its Reach calls.  Last, the same
orders, counts and modes with the variant's goal put at FetchPush's goal height (its
demonstrations recorded and its episodes run so).  Demonstrations are recorded as the study
records them (same seeds) into ``--out``, once.

It found the goal's height to be the cause (robots/fetch/README.md); the variants' goal has
since moved to FetchPush's height, so on the present scenes both parts measure the same thing
(the table of the README was measured at commit b24342b, before the move).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from _common import ROOT
from hsl.bundled import sketch
from hsl.check import check_file
import hsl.robots.fetch.envs as envs
from hsl.experiments.episodes import record
from hsl.experiments.imitation import FETCH_VARIANTS, TASK_INDEX
from hsl.interp import run_episode
from hsl.learn import fit
from hsl.robot import open_robot
from hsl.seeds import EVAL_SEED, TASK_SEED

GOAL_Z = 27  # the goal's z among Observe's 28 values (Where's inputs)
PUSH_GOAL_Z = 0.42489222  # FetchPush-v4's goal height: where its cube rests on the table


def demos(task: str, pool: int, out: Path):
    base = TASK_SEED * TASK_INDEX[task]
    return record(sketch(f"{task}.hsl"), task, range(base, base + pool), out / task)


def under(study: dict, rule: str) -> dict:
    return next(s for s in (study, *study["also"]) if s["rule"] == rule)


def modes(study: dict) -> dict[str, str]:
    return {s: max(v["modes"], key=v["modes"].get) for s, v in study["per_skill"].items()}


def goal_heights(ds) -> set[float]:
    return {round(st.ret[GOAL_Z], 6) for d in ds for st in d.steps
            if st.skill == "Where" and st.cnt == 1}


def budgets(ep) -> tuple[list[float], list[float], int]:
    """What ShoveX and ShoveY gave Reach as its budget, the goal heights Reach returned, and
    the Moves the episode made."""
    given, heights, moves = [], [], 0
    for st in ep.steps:
        if st.skill == "Reach" and st.cnt == 0:
            given.append(round(st.args[4], 2))
        if st.skill == "Reach" and st.op is None:
            heights.append(round(st.op_args[8], 6))
        moves += st.op == "Move"
    return given, sorted(set(heights)), moves


def success(prog, task, new, past, perms, counts, modes, episodes, robot):
    """Held-out successes of the policies fitted with ``modes`` at each order's count, and
    the first episode's budgets (:func:`budgets`)."""
    ok, first = 0, None
    for i, k in enumerate(counts):
        policy = fit(prog, [new[j] for j in perms[i][:k]], past, modes)
        for seed in range(EVAL_SEED + i * episodes, EVAL_SEED + (i + 1) * episodes):
            ep = run_episode(prog, task, robot, seed=seed, policy=policy, learned_all=True)
            ok += ep.success
            first = first or budgets(ep)
    return ok, first


def one(task: str, res: dict, out: Path, push_height: bool = False) -> None:
    size = res["size"]
    run = next(r for r in res["runs"] if r["task"] == task)
    reuse = run["studies"][0]
    pooled, determined = under(reuse, "pooled"), under(reuse, "determined")
    prog = check_file(sketch(f"{task}.hsl"))
    new = demos(task, size["pool"], out / "push_height" if push_height else out)
    past = demos(FETCH_VARIANTS[task], size["pool"], out)
    rng = np.random.default_rng(0)  # the curve's orders (hsl.learn.curve, seed 0)
    perms = [[int(i) for i in rng.permutation(len(new))] for _ in pooled["counts"]]
    pm, dm = modes(pooled), modes(determined)
    differ = [s for s in pm if pm[s] != dm[s]]
    print(f"\n{task}" + (" with its goal at FetchPush's height" if push_height else "")
          + f": pooled counts {pooled['counts']}, skills whose mode differs: "
          + ", ".join(f"{s} {pm[s]} (determined: {dm[s]})" for s in differ))
    print(f"  goal height: push's demonstrations {sorted(goal_heights(past))}, "
          f"{task}'s {sorted(goal_heights(new))}")
    changes = [("pooled's modes", {}), ("all three determined's", {s: dm[s] for s in differ})]
    if not push_height:
        changes[1:1] = [(f"{s} {dm[s]}", {s: dm[s]}) for s in differ]
    robot = open_robot(prog.robot_name)
    try:
        for label, change in changes:
            ok, (given, heights, moves) = success(prog, task, new, past, perms,
                                                  pooled["counts"], {**pm, **change},
                                                  size["eval_episodes"], robot)
            print(f"  {label:<24} {ok}/{len(pooled['counts']) * size['eval_episodes']} "
                  f"held-out episodes; first episode: Reach budgets {given}, goal height "
                  f"returned {heights}, {moves} Moves")
    finally:
        robot.close()


def at_push_height(self, xy, top=envs.TABLE_TOP):
    return np.array([xy[0], xy[1], PUSH_GOAL_Z])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=str(ROOT / "out" / "bench" / "fetch_reuse"))
    ap.add_argument("--tasks", default="push_gap,push_gate")
    args = ap.parse_args()
    res = json.loads((ROOT / "docs" / "results" / "fetch.json").read_text())
    t0 = time.process_time()
    for task in args.tasks.split(","):
        one(task, res, Path(args.out))
    envs._Variant._rest = at_push_height  # this process only: the counterfactual scenes
    for task in args.tasks.split(","):
        one(task, res, Path(args.out), push_height=True)
    print(f"\n{time.process_time() - t0:.0f} s CPU (this process)")


if __name__ == "__main__":
    main()
