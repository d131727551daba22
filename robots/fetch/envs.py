"""The four Fetch variants of *Transfer of Hierarchical Reinforcement Learning Structures for
Robotic Manipulation Tasks* as gymnasium environments on gymnasium-robotics' Fetch.

Each is gymnasium-robotics' ``FetchPush-v4`` or ``FetchPickAndPlace-v4`` (the 7-DoF Fetch arm,
its 25-value observation, 4-value action, 5 cm success threshold) with the scene edited at load
time from the installed package's model through ``mujoco.MjSpec`` (no copied model files), and
the cube and goal placed so that the obstacle lies between them:

- ``hsl/FetchPushGate-v0``: a 2 x 8 cm barrier along x halves the table, fixed to the world;
  pushing the cube onto the green button at the table's far end, off every straight cube-goal
  line, lowers it into the table (it latches until reset).
- ``hsl/FetchPushGap-v0``: a 6.5 cm gap cut from the near edge to a bridge at the far end,
  across every straight cube-goal line: a full-speed push can skip the cube over it, a slow
  one drops it in (robots/fetch/README.md has the measurements).
- ``hsl/FetchPickAndPlaceWall-v0``: a fixed 10 cm wall along x; the cube goes over it.
- ``hsl/FetchPickAndPlaceTable-v0``: the goal is on a 12 x 12 x 10 cm block placed at random.

Importing this module registers them with gymnasium (50 steps per episode, as the stock tasks),
as gymnasium-robotics registers its own on import: ``import hsl.robots.fetch.envs`` then
``gymnasium.make("hsl/FetchPushGate-v0")``, or
``gymnasium.make("hsl.robots.fetch.envs:hsl/FetchPushGate-v0")``.  Geometry (metres,
gymnasium-robotics' world frame): the table top is at z = 0.4, x 1.05..1.55, y 0.40..1.10;
the gripper starts at (1.34, 0.75).
"""

from __future__ import annotations

import os

import mujoco
import numpy as np
from gymnasium.utils.ezpickle import EzPickle

from .compat import patch_gymnasium_robotics  # first: it imports gymnasium-robotics quietly

from gymnasium_robotics.envs.fetch.fetch_env import MujocoFetchEnv  # noqa: E402  isort: skip

TABLE_X, TABLE_Y, TABLE_TOP = (1.05, 1.55), (0.40, 1.10), 0.4
CUBE_HALF = 0.025
MIDLINE = 0.75  # the barrier, wall and gap run along x here: the cube right of it, the goal left
GATE_HEIGHT, GATE_DROP = 0.08, 0.09  # sunk, its top is 1 cm below the table top
GATE_SINK = 0.03  # how far the opened barrier sinks per environment step (it takes three)
# The green button (centre x, y, half sizes x, y): at the far end of the table in front of the
# barrier, off every straight cube-goal line (the cubes and goals lie at x <= 1.36), so that
# the cube must be pushed out to it and back.
BUTTON = (1.45, 0.675, 0.035, 0.03)
# The gap (y from, y to, the x where the bridge begins): 6.5 cm across, the width at which the
# arm's full-speed push skips the stock cube over it and pushes at half speed or less drop it
# in (bench/gap_launch.py, README); the bridge is the table's last 11 cm.
GAP = (0.7175, 0.7825, 1.42)
# Cube and goal x for both push variants: at least 9 and 5 cm short of the bridge (and the
# button), so that the straight line crosses the hole and going round is >= 1.3x longer; the
# goal the nearer, because the last of the three pushes is the least accurate.
CUBE_X, GOAL_X = (1.29, 1.33), (1.33, 1.37)
SEAM_STEP = 0.0005  # Push-Gap's table boxes: each seam a cube crosses steps down this much
WALL_HEIGHT = 0.10
BLOCK_HALF = (0.06, 0.06, 0.05)
GREEN = (0.2, 0.75, 0.3, 1.0)
OBSTACLE = (0.55, 0.45, 0.35, 1.0)


def _box(body, name: str, pos, half, rgba=None, material: str = "", collide: bool = True):
    g = body.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_BOX, pos=pos, size=half)
    if material:
        g.material = material
    if rgba is not None:
        g.rgba = rgba
    if not collide:
        g.contype = g.conaffinity = 0
    return g


class SceneFetchEnv(MujocoFetchEnv):
    """A stock Fetch task whose model is edited at load time (``_edit``) and whose cube and
    goal come from ``_sample_layout`` instead of gymnasium-robotics' ranges around the gripper."""

    def _initialize_simulation(self):
        # As MujocoRobotEnv's, with the model built from an edited spec.
        spec = mujoco.MjSpec.from_file(self.fullpath)
        self._edit(spec)
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        self._model_names = self._utils.MujocoModelNames(self.model)
        self.model.vis.global_.offwidth = self.width
        self.model.vis.global_.offheight = self.height
        self._env_setup(initial_qpos=self.initial_qpos)
        self.initial_time = self.data.time
        self.initial_qpos = np.copy(self.data.qpos)
        self.initial_qvel = np.copy(self.data.qvel)
        mujoco.mj_forward(self.model, self.data)
        self.landmarks = self._landmarks()

    # Subclasses fill these in.
    def _edit(self, spec: mujoco.MjSpec) -> None:
        raise NotImplementedError

    def _landmarks(self) -> dict[str, np.ndarray]:
        return {}

    def _sample_layout(self) -> tuple[np.ndarray, np.ndarray]:
        """(cube x, y), goal (x, y, z), drawn from ``self.np_random``."""
        raise NotImplementedError

    def _uniform(self, x, y) -> np.ndarray:
        return np.array([self.np_random.uniform(*x), self.np_random.uniform(*y)])

    def _reset_sim(self):
        super()._reset_sim()  # the stock reset (it also draws a cube position, overwritten)
        obj, self._next_goal = self._sample_layout()
        q = self._utils.get_joint_qpos(self.model, self.data, "object0:joint")
        q[:2] = obj
        self._utils.set_joint_qpos(self.model, self.data, "object0:joint", q)
        mujoco.mj_forward(self.model, self.data)
        return True

    def _sample_goal(self):
        return self._next_goal.copy()


def _stock_kwargs(push: bool) -> dict:
    """gymnasium-robotics' FetchPush-v4 / FetchPickAndPlace-v4 settings."""
    return dict(
        model_path=os.path.join("fetch", "push.xml" if push else "pick_and_place.xml"),
        has_object=True, block_gripper=push, n_substeps=20,
        gripper_extra_height=0.0 if push else 0.2, target_in_the_air=not push,
        target_offset=0.0, obj_range=0.15, target_range=0.15, distance_threshold=0.05,
        initial_qpos={"robot0:slide0": 0.405, "robot0:slide1": 0.48, "robot0:slide2": 0.0,
                      "object0:joint": [1.25, 0.53, 0.4, 1.0, 0.0, 0.0, 0.0]})


class _Variant(SceneFetchEnv, EzPickle):
    PUSH = True
    EXTRA_HEIGHT: float | None = None  # the gripper's start height over the stock one's

    def __init__(self, reward_type: str = "sparse", **kwargs):
        settings = _stock_kwargs(self.PUSH)
        if self.EXTRA_HEIGHT is not None:
            settings["gripper_extra_height"] = self.EXTRA_HEIGHT
        settings["target_in_the_air"] = False  # every variant's goal rests on a surface
        SceneFetchEnv.__init__(self, reward_type=reward_type, **settings, **kwargs)
        EzPickle.__init__(self, reward_type=reward_type, **kwargs)

    # How far the surface the cube starts on lies above the table top (Push-Gap's stepped
    # boxes): the stock cube rests at ``height_offset`` less this on the stock table.
    START_RISE = 0.0

    def _rest(self, xy, top: float = TABLE_TOP) -> np.ndarray:
        """A goal resting on a surface ``top`` high.  The push variants' goal is at
        FetchPush's goal height, where the stock cube rests on the stock table (0.11 mm
        below ``top + CUBE_HALF``: the contact sinks it).  0.11 mm higher, the goal's height
        alone told a variant's demonstrations from push's, and skills learned on both read
        it as which task they were in (robots/fetch/README.md).  The pick-and-place
        variants keep ``top + CUBE_HALF``: pick_and_place's goals vary in height anyway."""
        if self.PUSH:
            return np.array([xy[0], xy[1], self.height_offset - self.START_RISE])
        return np.array([xy[0], xy[1], top + CUBE_HALF])


class FetchPushGateEnv(_Variant):
    """Push the cube onto the green button, which sinks the barrier, then to the goal."""

    gate_open = False

    # The gripper starts where FetchPickAndPlace's does (z 0.535), above the barrier:
    # FetchPush's start (resting on the table at z 0.416) is inside it.
    EXTRA_HEIGHT = 0.2

    def _edit(self, spec):
        x0, x1 = TABLE_X
        # No joint: a body fixed to the world, which no contact moves (the arm can neither
        # press it down nor push through it); opening it moves the body itself, into the
        # table, as the Table variant moves its block.
        gate = spec.worldbody.add_body(name="gate", pos=self._gate_pos(0.0))
        _box(gate, "gate", (0, 0, 0), ((x1 - x0) / 2, 0.01, GATE_HEIGHT / 2), rgba=OBSTACLE)
        bx, by, hx, hy = BUTTON
        _box(spec.worldbody, "button", (bx, by, TABLE_TOP + 0.0005), (hx, hy, 0.0005),
             rgba=GREEN, collide=False)

    @staticmethod
    def _gate_pos(drop: float) -> tuple:
        return ((TABLE_X[0] + TABLE_X[1]) / 2, MIDLINE, TABLE_TOP + GATE_HEIGHT / 2 - drop)

    def _env_setup(self, initial_qpos):
        # The arm swings into its start pose through where the barrier stands: let it pass.
        g = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_GEOM, "gate")
        kinds = self.model.geom_contype[g], self.model.geom_conaffinity[g]
        self.model.geom_contype[g] = self.model.geom_conaffinity[g] = 0
        super()._env_setup(initial_qpos)
        self.model.geom_contype[g], self.model.geom_conaffinity[g] = kinds

    def _landmarks(self):
        return {"button": np.array(BUTTON[:2]), "button_half": np.array(BUTTON[2:]),
                "gate_top": np.array([TABLE_TOP + GATE_HEIGHT])}

    def _sample_layout(self):
        # The cube before the barrier, the goal beyond it, both well short of the button's x.
        obj = self._uniform(CUBE_X, (0.66, 0.69))
        return obj, self._rest(self._uniform(GOAL_X, (0.81, 0.84)))

    def _gate_drop(self) -> float:
        body = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, "gate")
        return self._gate_pos(0.0)[2] - float(self.model.body_pos[body][2])

    def _set_gate(self, drop: float) -> None:
        body = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, "gate")
        self.model.body_pos[body] = self._gate_pos(drop)

    def _reset_sim(self):
        self.gate_open = False
        self._set_gate(0.0)
        return super()._reset_sim()

    def _step_callback(self):
        super()._step_callback()
        if not self.gate_open:
            obj = self._utils.get_site_xpos(self.model, self.data, "object0")
            bx, by, hx, hy = BUTTON
            if not (abs(obj[0] - bx) <= hx and abs(obj[1] - by) <= hy
                    and obj[2] < TABLE_TOP + 0.04):
                return
            # The gate's controller latches: once the cube is on the button it stays down.
            self.gate_open = True
        # Sinking, a few centimetres a step, so that a video shows it go (the physics sees
        # each new position from the next step on).
        self._set_gate(min(GATE_DROP, self._gate_drop() + GATE_SINK))


class FetchPushGapEnv(_Variant):
    """Push the cube around a gap cut out of the table, over the bridge at its far end (or,
    fast, skip it over the gap, as the paper's agents learnt to)."""

    # The gripper starts where FetchPickAndPlace's does (z 0.535): FetchPush's start rests on
    # the table, which here is the gap.
    EXTRA_HEIGHT = 0.2
    START_RISE = SEAM_STEP  # the cube starts on the right box, the highest

    def __init__(self, reward_type: str = "sparse", gap=GAP, **kwargs):
        # ``gap`` (y from, y to, bridge's x) other than the task's: for measuring widths.
        self.gap = tuple(float(v) for v in gap)
        super().__init__(reward_type=reward_type, **kwargs)
        EzPickle.__init__(self, reward_type=reward_type, gap=gap, **kwargs)

    def _edit(self, spec):
        table = spec.body("table0")
        top = table.first_geom()
        material = top.material
        spec.delete(top)
        (x0, x1), (y0, y1) = TABLE_X, TABLE_Y
        g0, g1, bridge_x = self.gap
        cx, cy = (x0 + x1) / 2, (y0 + y1) / 2  # the table body's origin
        h = TABLE_TOP / 2
        # Three boxes: the table right of the gap and left of it, each whole from the near
        # edge to the far one, and the bridge between them.  Where a sliding cube crosses a
        # seam between two flush boxes, MuJoCo's box-box contact can catch its leading edge
        # and turn or tip it: the pushes out to the bridge and back cross none, and the push
        # over the bridge steps down at both of its seams (right box, bridge, left box each
        # SEAM_STEP lower than the one before).
        for name, (xa, xb), (ya, yb), dz in (
                ("table_right", (x0, x1), (y0, g0), SEAM_STEP),
                ("bridge", (bridge_x, x1), (g0, g1), 0.0),
                ("table_left", (x0, x1), (g1, y1), -SEAM_STEP)):
            _box(table, name, ((xa + xb) / 2 - cx, (ya + yb) / 2 - cy, dz),
                 ((xb - xa) / 2, (yb - ya) / 2, h), material=material)

    def _landmarks(self):
        g0, g1, bridge_x = self.gap
        # "gap": its y from and to, the x where the bridge begins, the table top's height
        return {"bridge": np.array([(bridge_x + TABLE_X[1]) / 2, (g0 + g1) / 2]),
                "gap": np.array([g0, g1, bridge_x, TABLE_TOP])}

    def _sample_layout(self):
        # Cube and goal on either side of the gap, 1-3 cm from its edges (face to edge),
        # both at least 7 cm short of the bridge: the straight line crosses the hole, and
        # going round, over the bridge, is >= 1.3x longer (tests/robots/test_fetch_envs.py).
        g0, g1, _ = self.gap
        obj = self._uniform(CUBE_X, (g0 - CUBE_HALF - 0.03, g0 - CUBE_HALF - 0.01))
        goal = self._uniform(GOAL_X, (g1 + CUBE_HALF + 0.01, g1 + CUBE_HALF + 0.03))
        return obj, self._rest(goal)


class FetchPickAndPlaceWallEnv(_Variant):
    """Lift the cube over a 10 cm wall to the goal beyond it."""

    PUSH = False

    def _edit(self, spec):
        x0, x1 = TABLE_X
        _box(spec.worldbody, "wall", ((x0 + x1) / 2, MIDLINE, TABLE_TOP + WALL_HEIGHT / 2),
             ((x1 - x0) / 2, 0.01, WALL_HEIGHT / 2), rgba=OBSTACLE)

    def _landmarks(self):
        return {"wall_top": np.array([TABLE_TOP + WALL_HEIGHT])}

    def _sample_layout(self):
        obj = self._uniform((1.15, 1.45), (0.50, 0.66))
        return obj, self._rest(self._uniform((1.15, 1.45), (0.84, 1.00)))


class FetchPickAndPlaceTableEnv(_Variant):
    """Place the cube on top of a raised block, placed at random on the table's left half."""

    PUSH = False

    def _edit(self, spec):
        block = spec.worldbody.add_body(name="block", pos=(1.3, 0.93, TABLE_TOP + BLOCK_HALF[2]))
        _box(block, "block", (0, 0, 0), BLOCK_HALF, rgba=OBSTACLE)

    def _landmarks(self):
        return {"block_top": np.array([TABLE_TOP + 2 * BLOCK_HALF[2]])}

    def _sample_layout(self):
        obj = self._uniform((1.15, 1.45), (0.48, 0.66))
        b = self._uniform((1.18, 1.45), (0.86, 1.00))
        body = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, "block")
        self.model.body_pos[body][:2] = b
        return obj, self._rest(b, TABLE_TOP + 2 * BLOCK_HALF[2])


VARIANTS = {
    "hsl/FetchPushGate-v0": FetchPushGateEnv,
    "hsl/FetchPushGap-v0": FetchPushGapEnv,
    "hsl/FetchPickAndPlaceWall-v0": FetchPickAndPlaceWallEnv,
    "hsl/FetchPickAndPlaceTable-v0": FetchPickAndPlaceTableEnv,
}
MAX_EPISODE_STEPS = 50  # as gymnasium-robotics' Fetch tasks


def register() -> None:
    """Add the variants to gymnasium's registry (idempotent), and gymnasium-robotics' own,
    with its joint helpers fixed for the pinned mujoco (robots/fetch/compat.py)."""
    import gymnasium
    import gymnasium_robotics
    gymnasium.register_envs(gymnasium_robotics)
    patch_gymnasium_robotics()
    for env_id, cls in VARIANTS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point=f"{cls.__module__}:{cls.__name__}",
                               max_episode_steps=MAX_EPISODE_STEPS)


register()
