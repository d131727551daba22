"""Scripted pushes on the push variants' gymnasium environments, for measuring and testing.

- ``push_across(env, command)``: the arm, fingers closed at push height behind the cube,
  pushes it straight along +y at ``command`` times its full speed (gymnasium's action ``dy``)
  until its own target reaches the gap's near edge, then stops: fast, the cube skips over
  Push-Gap's gap (the paper's Fig. 7); slowly, it drops in.
- ``launch(env, speed)``: the cube alone, given a speed along +y (the arm parked).
- ``over_bridge(env)``: the cube set on the bridge and pushed slowly across.

Each returns the cube's path, its centre every 8 ms, for ``crossing.crossing``.

- ``watched_oracle(robot, task, seed, look)``: the oracle's episode of a bundled sketch on
  the fetch robot, ``look()`` called at the start and after every Move (cameras, frames).
"""

from __future__ import annotations

import mujoco
import numpy as np

HAND_SPEED = 0.033  # m per Move at full command: the arm's measured speed (~0.83 m/s)
PUSH_Z, OVER_Z = 0.42, 0.50
EVERY = 4  # physics steps between recorded positions (2 ms each)
SETTLE = 25  # Moves of stillness after a push or launch (1 s)


def cube_position(u) -> np.ndarray:
    return u._utils.get_site_xpos(u.model, u.data, "object0").copy()


def place_cube(u, xy, vel=(0.0, 0.0), top: float = 0.4, half: float = 0.025) -> None:
    """The cube square on the table at ``xy``, moving at ``vel`` (m/s)."""
    q = u._utils.get_joint_qpos(u.model, u.data, "object0:joint")
    q[:3] = (xy[0], xy[1], top + half)
    q[3:] = (1.0, 0.0, 0.0, 0.0)
    u._utils.set_joint_qpos(u.model, u.data, "object0:joint", q)
    v = np.zeros(6)
    v[:2] = vel
    u._utils.set_joint_qvel(u.model, u.data, "object0:joint", v)
    mujoco.mj_forward(u.model, u.data)


def hand_to(env, target, moves: int) -> None:
    """``moves`` Moves towards ``target``, proportional and saturating, fingers closed."""
    u = env.unwrapped
    for _ in range(moves):
        grip = u._utils.get_site_xpos(u.model, u.data, "robot0:grip")
        a = np.zeros(4, dtype=np.float32)
        a[:3] = np.clip((np.asarray(target) - grip) / 0.05, -1.0, 1.0)
        a[3] = -1.0
        env.step(a)


def physics_path(env, actions, watch=None) -> list[np.ndarray]:
    """Take ``actions``; the cube's centre before and every EVERY physics steps during them
    (and ``watch(env, path)`` called at each, if given: to take a picture, say)."""
    u = env.unwrapped
    path = [cube_position(u)]

    def step(action):  # as MujocoRobotEnv._mujoco_step, recording between chunks
        for _ in range(u.n_substeps // EVERY):
            mujoco.mj_step(u.model, u.data, nstep=EVERY)
            path.append(cube_position(u))
            if watch is not None:
                watch(env, path)
    u._mujoco_step = step  # this instance only
    try:
        for a in actions:
            env.step(np.asarray(a, dtype=np.float32))
    finally:
        del u._mujoco_step
    return path


def push_across(env, command: float, seed: int = 0, past: float = 0.0,
                watch=None) -> list[np.ndarray]:
    """From the layout of ``reset(seed)``: the arm pushes the cube along +y at ``command`` of
    its full speed until its target is ``past`` beyond the gap's near edge."""
    env.reset(seed=seed)
    return _push(env, command, env.unwrapped.landmarks["gap"][0] + past, watch=watch)


def _push(env, command: float, until: float, run_up: float = 0.06,
          watch=None) -> list[np.ndarray]:
    """Down behind the cube, then Moves of ``dy = command`` until the hand's target is at y
    ``until``, then stillness."""
    u = env.unwrapped
    cube = cube_position(u)
    start = (cube[0], cube[1] - run_up)
    hand_to(env, (*start, OVER_Z), 10)
    hand_to(env, (*start, PUSH_Z), 4)
    moves = int(np.ceil((until - start[1]) / (command * HAND_SPEED)))
    return physics_path(env, [(0.0, command, 0.0, -1.0)] * moves + [np.zeros(4)] * SETTLE,
                        watch)


def launch(env, speed: float, x: float, y: float, seed: int = 0) -> list[np.ndarray]:
    """The cube alone at (x, y), sliding along +y at ``speed`` m/s."""
    env.reset(seed=seed)
    place_cube(env.unwrapped, (x, y), (0.0, speed))
    return physics_path(env, [np.zeros(4)] * SETTLE)


def over_bridge(env, seed: int = 0) -> list[np.ndarray]:
    """The cube of ``reset(seed)`` set on the bridge, 3.5 cm in from its start, and pushed
    slowly along +y past the gap."""
    u = env.unwrapped
    env.reset(seed=seed)
    gap = u.landmarks["gap"]
    place_cube(u, (gap[2] + 0.035, cube_position(u)[1]))
    return _push(env, 0.4, gap[1] + 0.08)


def watched_oracle(robot, task: str, seed: int, look):
    """The oracle's episode of ``task`` (its bundled sketch, ``programs/TASK.hsl``) on the
    fetch robot, calling ``look()`` at the start (the arm in its start pose, before the first
    Move) and after every Move; the episode."""
    from hsl.bundled import sketch
    from hsl.check import check_file
    from hsl.interp import run_episode
    act, started = robot.act, []

    def watching(name, args):
        if name == "Move" and not started:
            started.append(True)
            look()
        out = act(name, args)
        if name == "Move":
            look()
        return out
    robot.act = watching  # this instance only, for this episode
    try:
        return run_episode(check_file(str(sketch(f"{task}.hsl"))), task, robot, seed=seed,
                           teacher="oracle")
    finally:
        del robot.act
