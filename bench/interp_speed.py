"""Skill steps per second of the call-stack machine on a no-op robot.

Runs, in one process: a long loop and a deep recursion in hsl (tracing off and on), the same
work as plain Python function calls, and py_trees ticking an equivalent tree.  Rates are per
second of CPU time (the best of ``--repeat`` runs), so a busy machine slows them less than
it would wall-clock rates.

    python bench/interp_speed.py [--steps 200000] [--repeat 3]

py_trees is a benchmark-only dependency: pip install 'hsl[bench]'.

Measured (2 shared cores, CPU time, the two versions run one after the other): before coded
bodies ran their actions in one loop, 750k steps/s on the loop (2.1x py_trees' 354k nodes/s),
628k/s deep; after, 2.7-3.5M/s on the loop (8.3-9.8x py_trees in the same run, the machine's
load changing between runs), 520-600k/s deep.

Tracing cost 2.7x on the loop while each record was a ``Step`` named tuple: Python's garbage
collector never untracks a tuple subclass, so the collections a growing trace triggers walked
all of it.  The machine writes plain values into flat lists (hsl.interp.recorder) and
builds the ``Step`` list when it is first read.  The two versions one after the other (load 7):
before, tracing 2.77x on the loop and 1.39x deep (3.15M and 631k steps/s untraced); after,
1.17x and 1.19x (3.11M and 581k/s), and with every step read as well 1.78x and 1.19x.
"""

from __future__ import annotations

import argparse
import sys

from hsl.check import check_source
from hsl.interp import run_episode
from hsl.robot import open_robot
from _common import best  # noqa: E402

LOOP = """robot toy
task count = Loop(N)
skill Loop(k: real) calls Noop {
    let n = 0
    while n < k {
        Noop()
        n = n + 1
    }
}
"""
DEEP = """robot toy
task count = Down(N)
skill Down(n: real) calls Down, Noop {
    if n > 0 { Down(n - 1) } else { Noop() }
}
"""


def hsl_rate(src: str, n: int, trace: bool, repeat: int, robot, read: bool = False):
    """Skill steps per CPU second; with ``read``, reading the trace's ``Step`` list (built
    when first read) is part of the time."""
    prog = check_source(src.replace("(N)", f"({n})"), "bench.hsl")

    def go():
        ep = run_episode(prog, "count", robot, trace=trace, max_steps=10 ** 9,
                         max_depth=10 ** 7)
        assert ep.error is None, ep.error.render()
        if read:
            assert len(ep.steps) == ep.n_steps
        return ep.n_steps
    dt, _, steps = best(go, repeat)
    return steps / dt, steps


def python_loop(n: int, repeat: int):
    def noop():
        return ()

    def loop(k):
        i = 0
        while i < k:
            noop()
            i += 1
    dt, _, _ = best(lambda: loop(n), repeat)
    return (n + 1) / dt  # as many "steps" as the hsl loop makes (n calls + the return)


def python_deep(n: int, repeat: int):
    sys.setrecursionlimit(max(sys.getrecursionlimit(), n + 1000))

    def noop():
        return ()

    def down(k):
        if k > 0:
            down(k - 1)
        else:
            noop()
    dt, _, _ = best(lambda: down(n), repeat)
    return 2 * (n + 1) / dt


def pytrees_rates(n: int, depth: int, repeat: int):
    try:
        import py_trees
    except ImportError:
        return None
    from py_trees.behaviour import Behaviour
    from py_trees.common import Status

    class Noop(Behaviour):
        def update(self):
            return Status.SUCCESS

    # Long loop: a sequence of n no-op leaves, ticked once (n + 1 nodes visited).
    seq = py_trees.composites.Sequence("loop", memory=False,
                                       children=[Noop(f"n{i}") for i in range(n)])

    def tick_loop():
        seq.tick_once()
        assert seq.status == Status.SUCCESS
    dt, _, _ = best(tick_loop, repeat)
    loop_rate = (n + 1) / dt
    # Deep: a chain of `depth` sequences, each with one child, a no-op leaf at the bottom.
    node = Noop("leaf")
    for i in range(depth):
        node = py_trees.composites.Sequence(f"s{i}", memory=False, children=[node])
    sys.setrecursionlimit(max(sys.getrecursionlimit(), 20 * depth + 1000))

    def tick_deep():
        node.tick_once()
    dt, _, _ = best(tick_deep, repeat)
    return loop_rate, (depth + 1) / dt


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=200_000, help="loop iterations / recursion depth")
    ap.add_argument("--tree-depth", type=int, default=2_000,
                    help="py_trees chain depth (its recursive tick needs the C stack)")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    robot = open_robot("toy")
    n = args.steps
    rows = []
    for label, src, depth in (("long loop", LOOP, n), ("deep recursion", DEEP, n // 2)):
        off, steps = hsl_rate(src, depth, False, args.repeat, robot)
        on, _ = hsl_rate(src, depth, True, args.repeat, robot)
        read, _ = hsl_rate(src, depth, True, args.repeat, robot, read=True)
        rows.append((label, steps, off, on, read))
    py_loop = python_loop(n, args.repeat)
    py_deep = python_deep(min(n // 2, 50_000), args.repeat)
    trees = pytrees_rates(n, args.tree_depth, args.repeat)
    print(f"{'program':16s} {'skill steps':>11s} {'trace off':>14s} {'trace on':>14s} "
          f"{'tracing cost':>12s} {'+ reading it':>12s}")
    for label, steps, off, on, read in rows:
        print(f"{label:16s} {steps:11,d} {off:12,.0f}/s {on:12,.0f}/s {off / on:11.2f}x "
              f"{off / read:11.2f}x")
    print(f"plain Python     loop {py_loop:12,.0f} calls/s   deep {py_deep:12,.0f} calls/s")
    if trees:
        print(f"py_trees         loop {trees[0]:12,.0f} nodes/s   deep {trees[1]:12,.0f} nodes/s")
        print(f"hsl vs py_trees  loop {rows[0][2] / trees[0]:.1f}x faster   "
              f"deep {rows[1][2] / trees[1]:.1f}x faster (trace off, per step vs per node)")
    else:
        print("py_trees not installed: pip install 'hsl[bench]'")
    fast = trees is None or rows[0][2] >= 4 * trees[0]
    cheap = [label for label, _, off, on, _ in rows if off / on > 1.5]
    print("targets: loop >= 4x py_trees (trace off):", "met" if fast else "NOT met",
          "; tracing <= 1.5x:", "met" if not cheap else "NOT met (" + ", ".join(cheap) + ")")
    return 0


if __name__ == "__main__":
    sys.exit(main())
