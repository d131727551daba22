"""Push-Gap: how a policy's cubes get past the gap (over the bridge, skipped over the gap, not
at all), and its subgoal level's critic over the table top for one initial state (the paper's
Fig. 8)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np


@dataclass
class GapStudy:
    """How a policy's test cubes ended and got past the gap; one initial state's critic over
    the table (the heat map)."""

    episodes: int
    ends: dict[str, int]  # success, fell (in the gap), other
    crossed: dict[str, int]  # bridge, gap (skipped over it), not
    q: list[list[float]] | None = None
    x: list[float] | None = None
    y: list[float] | None = None
    cube: list[float] | None = None
    goal: list[float] | None = None
    gap: list[float] | None = None  # the scene's landmark: y from, y to, bridge x, table top


def gap_study(policy: Path, robot_dir=None, episodes: int = 20, critic: bool = True,
              program: str = "fetch_push.hsl") -> GapStudy:
    """The ends and crossings of ``episodes`` held-out Push-Gap episodes of ``policy`` (trained
    on ``program``, a push sketch of programs/rl), and (``critic``) its subgoal level's Q over
    the table top for the first one's initial state."""
    from ..bundled import sketch
    from ..check import check_file
    from ..interp.machine import run_episode
    from ..learn.policy import Policy
    from ..rl.probe import level
    from ..seeds import EVAL_SEED
    from ..robot import open_robot
    prog = check_file(sketch(f"rl/{program}"), robot_dir)
    robot = open_robot(prog.robot_name, robot_dir)
    ends = {"success": 0, "fell": 0, "other": 0}
    crossed = {"bridge": 0, "gap": 0, "not": 0}
    try:
        pol = Policy.load(policy, prog)
        top = level(pol, "Top")
        spec = top.spec
        robot.reset("push_gap", EVAL_SEED)  # the first test episode's initial state
        obs = np.asarray(robot.act("Observe", ()), np.float32)
        # the scene's, published by it
        gap = [float(v) for v in getattr(robot, "landmarks", {})["gap"]]
        for i in range(episodes):
            ep = run_episode(prog, "push_gap", robot, seed=EVAL_SEED + i, policy=pol,
                             trace=True)
            path = cube_path(ep.steps, spec.observe, spec.achieved)
            path.append(np.asarray(robot.act(spec.observe, ()))[list(spec.achieved)])
            fell = path[-1][2] < gap[3] - 0.02  # below the table top
            ends["success" if ep.success else "fell" if fell else "other"] += 1
            crossed[crossing(path, gap)] += 1
    finally:
        robot.close()
    out = GapStudy(episodes, ends, crossed)
    return _with_critic(out, top, obs, gap) if critic else out


def _with_critic(out: GapStudy, top, obs, gap) -> GapStudy:
    from ..rl.probe import q_values
    spec = top.spec  # the subgoal level: its goal and achieved values index the observation
    cube = obs[list(spec.achieved)]
    goal = obs[[i for _, i in spec.goal]]
    xs = np.linspace(spec.low[0], spec.high[0], 56)
    ys = np.linspace(spec.low[1], spec.high[1], 71)
    # Subgoals over the table top at the cube's height (the other dimensions at their middle)
    rest = [(lo + hi) / 2 for lo, hi in zip(spec.low[3:], spec.high[3:])]
    grid = np.array([[x, y, float(cube[2]), *rest] for y in ys for x in xs])
    q = q_values(top, obs, goal, grid).reshape(len(ys), len(xs))
    out.q, out.x, out.y = np.round(q, 4).tolist(), xs.tolist(), ys.tolist()
    out.cube, out.goal, out.gap = cube[:2].tolist(), goal[:2].tolist(), gap
    return out


def cube_path(steps, observe: str, achieved) -> list[np.ndarray]:
    """The cube's positions in a traced episode: every observation a skill read."""
    return [np.asarray(st.ret, float)[list(achieved)] for st in steps
            if st.prev == observe and st.ret]


def crossing(path, gap) -> str:
    """How the cube got past the gap: ``robots/fetch/crossing.py``'s class from the cube's
    footprint ("bridge", "gap": skipped over it, "fell" in), a fall counted as "not" past.

    A cube that ends on the far side at table height did not fall in, whatever it dipped on
    the way: skipped at about 1 m/s, a cube drops 1-2 cm in the flight over the hole before
    its front lands on the far edge, and the footprint classifier's 1 cm reads that as a fall.
    Such a path is classed as if it had not dipped."""
    from ..robots.fetch.crossing import DROP, HALF, crossing as by_footprint
    c = by_footprint(path, gap)
    rest = float(gap[3]) + HALF
    if c == "fell" and len(path) and path[-1][1] >= gap[1] and path[-1][2] >= rest - DROP:
        c = by_footprint([(x, y, max(z, rest)) for x, y, z in path], gap)
    return "not" if c == "fell" else c


def classifier() -> str:
    """The version of the crossing and end classes (this module's source): a Push-Gap study
    recorded with another is made again (a study takes seconds, a run an hour)."""
    import hashlib
    return hashlib.sha256(Path(__file__).read_bytes()).hexdigest()[:12]
