"""Where a pick-and-place policy of hsl train fails: its held-out test episodes (the trainer's
own test, Top proposing subgoals until the episode's 50 Moves) split by whether the goal is on
the table or in the air, with the Moves and subgoals of each failure; then the same episodes
with Top replaced by code that gives MoveCube the end goal itself as its subgoal, five times:
what the action level can do when asked directly.

    python bench/pick_failures.py POLICY [--episodes 50] [--program programs/rl/fetch_pick.hsl]

POLICY is a policy file of fetch_pick.hsl's skills, e.g. a pretraining of `hsl experiment hrl
--size paper` (out/experiments/paper/hrl/pretrain_pick_and_place_0.policy.json), or the copy
the study keeps of it, xz-compressed
(docs/results/hrl/paper/kept/pretrain_pick_and_place_0.policy.json.xz).
"""

from __future__ import annotations

import argparse
import lzma
import sys
import tempfile
from collections import Counter
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
AIR = 0.45  # a goal's centre above this is in the air (a resting cube's centre: 0.425 m)

# Top as code: the end goal is MoveCube's subgoal, five times (at most 50 Moves)
DIRECT_TOP = """robot fetch

task pick_and_place = Top()

skill Top()
    calls Observe, MoveCube
{
    let o = Observe()
""" + "    MoveCube(o.goal_x, o.goal_y, o.goal_z)\n" * 5 + "}\n\n"


def trainer_tests(program: Path, policy: str, n: int) -> list[tuple]:
    """(success, goal z, cube z at the end, distance, Moves, subgoals, reached) per test."""
    from hsl.check import check_file
    from hsl.rl.agent import Rollout
    from hsl.rl.config import HacConfig
    from hsl.rl.trainer import Trainer
    from hsl.robot import open_robot
    from hsl.seeds import EVAL_SEED
    prog = check_file(program)
    robot = open_robot(prog.robot_name)
    moves: Counter = Counter()
    act = robot.act

    def counted(name, args):
        moves[name] += 1
        return act(name, args)

    try:
        tr = Trainer(prog, "pick_and_place", robot, HacConfig(), seed=0, init=(policy,))
        top = tr.specs["Top"]
        goal, cube = [i for _, i in top.goal], list(top.achieved)
        robot.act = counted
        rows = []
        for i in range(n):
            moves.clear()
            ctx = Rollout(test=True)
            ep = tr.run(ctx, EVAL_SEED + i)
            obs = np.asarray(act(top.observe, ()), float)
            calls, hit = ctx.stats.get("MoveCube", (0, 0))
            rows.append((bool(ep.success), obs[goal][2], obs[cube][2],
                         float(np.linalg.norm(obs[goal] - obs[cube])), moves["Move"], calls, hit))
        return rows
    finally:
        robot.close()


def direct(program: Path, policy: str, n: int) -> list[tuple]:
    """(success, goal z) per episode with Top replaced by DIRECT_TOP."""
    from hsl.check import check_file
    from hsl.check.rl import rl_specs
    from hsl.interp.machine import run_episode
    from hsl.learn.policy import Policy
    from hsl.robot import open_robot
    from hsl.seeds import EVAL_SEED
    goal_z = [i for _, i in rl_specs(check_file(program))["Top"].goal][2]
    text = program.read_text()
    move_cube = text[text.index("skill MoveCube("):]
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "direct.hsl"
        path.write_text(DIRECT_TOP + move_cube)
        prog = check_file(path)
    robot = open_robot(prog.robot_name)
    try:
        pol = Policy.load(Path(policy), prog)
        rows = []
        for i in range(n):
            ep = run_episode(prog, "pick_and_place", robot, seed=EVAL_SEED + i, policy=pol)
            rows.append((bool(ep.success), float(robot.act("Observe", ())[goal_z])))
        return rows
    finally:
        robot.close()


def split(rows) -> str:
    air = [r for r in rows if r[1] > AIR]
    table = [r for r in rows if r[1] <= AIR]
    return (f"goal on the table {sum(r[0] for r in table)}/{len(table)}, "
            f"in the air {sum(r[0] for r in air)}/{len(air)}")


def report(program: Path, policy: str, n: int) -> None:
    rows = trainer_tests(program, policy, n)
    print(f"the trainer's test, {n} episodes: {split(rows)}")
    for ok, gz, cz, dist, moves, calls, hit in rows:
        if not ok:
            print(f"  failed: goal z {gz:.3f}, cube z {cz:.3f} at the end, {dist:.3f} m from "
                  f"the goal; {moves} Moves, {calls} subgoals, {hit} reached")
    by_move_cube = split(direct(program, policy, n))
    print(f"MoveCube given the end goal itself, 5 times: {by_move_cube}")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("policy")
    ap.add_argument("--episodes", type=int, default=50)
    ap.add_argument("--program", default=str(ROOT / "programs/rl/fetch_pick.hsl"))
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        policy = a.policy
        if policy.endswith(".xz"):  # a study's kept copy
            policy = str(Path(tmp) / Path(policy).stem)
            Path(policy).write_bytes(lzma.decompress(Path(a.policy).read_bytes()))
        report(Path(a.program), policy, a.episodes)
    return 0


if __name__ == "__main__":
    sys.exit(main())
