"""What the fetch cameras see through the oracle's episodes: cube, goal and obstacle, by rays.

    python bench/fetch_views.py [--seeds 12] [--cameras left,side] [--tasks push_gap,...]

For each task and camera: of the snapshots (the start and after every Move, over the seeds),
how many see all three, and how many of the starts and of the first three Moves do
(robots/fetch/views.py, ``in_view``).
"""

from __future__ import annotations

import argparse
from hsl.robot import open_robot
from hsl.robots.fetch import scripted, views

TASKS = ("push_gap", "push_gate", "pick_and_place_wall", "pick_and_place_table", "push",
         "pick_and_place")


def watch(robot, task: str, seed: int, cameras) -> dict[str, list[bool]]:
    """Per camera, at the start and after every Move: whether it sees all three."""
    seen = {c: [] for c in cameras}

    def look():
        for c in cameras:
            seen[c].append(all(views.in_view(robot.env.unwrapped, c)))
    scripted.watched_oracle(robot, task, seed, look)
    return seen


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=12)
    ap.add_argument("--cameras", default=f"{views.DEFAULT},side")
    ap.add_argument("--tasks", default=",".join(TASKS))
    a = ap.parse_args(argv)
    cameras = a.cameras.split(",")
    robot = open_robot("fetch")
    print("| task | camera | all three seen | at the start | in the first 3 Moves |")
    print("|---|---|---|---|---|")
    try:
        for task in a.tasks.split(","):
            runs = [watch(robot, task, s, cameras) for s in range(a.seeds)]
            for c in cameras:
                every = [x for r in runs for x in r[c]]
                first = [x for r in runs for x in r[c][1:4]]
                print(f"| {task} | {c} | {sum(every)}/{len(every)} | "
                      f"{sum(r[c][0] for r in runs)}/{len(runs)} | {sum(first)}/{len(first)} |")
    finally:
        robot.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
