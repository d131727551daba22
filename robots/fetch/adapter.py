"""The fetch robot: Move/Observe on a MuJoCo gripper-and-cube scene, gymnasium-style observations."""

from __future__ import annotations

import math
from pathlib import Path

import mujoco
import numpy as np

from hsl.errors import UsageError
from hsl.robot import ActionError

from .tasks import GRIP_START, TABLE_TOP, TASKS

HERE = Path(__file__).resolve().parent
N_SUBSTEPS = 20  # physics steps per action, as gymnasium-robotics' Fetch
# The target moves during the first 15 substeps (in 5 chunks), then holds for 5: a ramp
# rather than a jump, so a held cube is not jerked out of the fingers.
CHUNKS = (3, 3, 3, 3, 3, 5)
STEP = 0.05  # metres per unit of Move's dx, dy, dz
ACTION_LIMIT = 50  # actions per episode (second paper, §III-B)
SUCCESS_RADIUS = 0.05
SETTLE_STEPS = 20  # physics steps after reset, so the cube rests on its contacts
FINGER_CLOSED, FINGER_OPEN = -0.02, 0.045  # servo targets; below 0 squeezes at the force limit
BUTTON_FORCE = 0.9  # N on the button's touch sensor that opens the gate: about half the cube's 2 N
GATE_OPEN = -0.1  # gate servo target once opened: its top sinks 2 cm below the table top
# The hand's target stays within reach of the hand (a blocked hand cannot wind up a huge
# force) and inside the workspace; the floor keeps the fingertips off the table top.
LEASH = 0.08
WORKSPACE = (np.array([0.9, 0.25, 0.42]), np.array([1.8, 1.25, 1.2]))
OBS_SIZE = 28
GOAL = slice(25, 28)


def episode_seeds(seed: int | None) -> list[np.random.SeedSequence]:
    """Independent streams for the layout [0] and the teacher's error [1] of one seed."""
    return np.random.SeedSequence(seed).spawn(2)


def mat2euler(m: np.ndarray) -> np.ndarray:
    """Static x-y-z Euler angles of a rotation matrix (gymnasium-robotics' rotations.mat2euler)."""
    cy = math.hypot(m[2, 2], m[2, 1])
    if cy > 1e-9:
        return np.array([math.atan2(m[2, 1], m[2, 2]), math.atan2(-m[2, 0], cy),
                         math.atan2(m[1, 0], m[0, 0])])
    return np.array([0.0, math.atan2(-m[2, 0], cy), math.atan2(-m[0, 1], m[1, 1])])


class FetchRobot:
    """One simulated fetch scene per task; ``reset`` loads the task's scene when it changes."""

    def __init__(self, manifest, action_limit: int = ACTION_LIMIT):
        self.manifest = manifest
        self.action_limit = int(action_limit)
        self.task: str | None = None
        self.model: mujoco.MjModel | None = None
        self.data: mujoco.MjData | None = None
        self.landmarks: dict[str, tuple] = {}
        self.goal = np.zeros(3)
        self.n_actions = 0
        self.gate_open = False
        self.blocked = False
        self._scene: str | None = None
        self._renderer = None
        self._frames = None  # (callback, seconds per frame, (width, height)) while recording
        self._next_frame = 0.0
        self._obs = np.zeros(OBS_SIZE)
        self._vel = np.zeros(6)
        self._target = np.array(GRIP_START, dtype=float)  # the hand's accumulated target

    # ------------------------------------------------------------------ episode

    def reset(self, task: str, seed: int | None = None) -> None:
        spec = TASKS.get(task)
        if spec is None:
            raise UsageError(f"robot fetch has no task '{task}' (tasks: {', '.join(TASKS)})")
        if spec.scene != self._scene:
            self._load(spec.scene)
        m, d = self.model, self.data
        layout = spec.sample(np.random.default_rng(episode_seeds(seed)[0]), self.landmarks)
        mujoco.mj_resetData(m, d)
        if layout.block is not None:
            m.body_pos[self._id("body", "block")][:2] = layout.block
        d.qpos[self._gq:self._gq + 7] = (*GRIP_START, 1, 0, 0, 0)
        d.mocap_pos[0] = GRIP_START
        d.qpos[self._oq:self._oq + 7] = (layout.obj[0], layout.obj[1], self.landmarks["rest_z"][0],
                                         1, 0, 0, 0)
        self.goal = np.asarray(layout.goal, dtype=float)
        m.site_pos[self._goal_site] = self.goal
        d.qpos[self._fq] = FINGER_OPEN
        d.ctrl[self._finger_act] = FINGER_OPEN
        self.blocked = spec.block_gripper
        mujoco.mj_forward(m, d)
        mujoco.mj_step(m, d, nstep=SETTLE_STEPS)
        d.time = 0.0
        self._next_frame = 0.0
        self.task, self.n_actions, self.gate_open = task, 0, False
        self._target = np.array(GRIP_START, dtype=float)

    def _load(self, scene: str) -> None:
        self.close()
        self.model = mujoco.MjModel.from_xml_path(str(HERE / scene))
        self.data = mujoco.MjData(self.model)
        self._scene = scene
        m = self.model
        self._grip = self._id("site", "grip")
        self._object = self._id("site", "object")
        self._goal_site = self._id("site", "goal")
        self._gq = m.jnt_qposadr[self._id("joint", "gripper")]
        self._oq = m.jnt_qposadr[self._id("joint", "object")]
        fl, fr = self._id("joint", "finger_l"), self._id("joint", "finger_r")
        self._fq = np.array([m.jnt_qposadr[fl], m.jnt_qposadr[fr]])
        self._fv = np.array([m.jnt_dofadr[fl], m.jnt_dofadr[fr]])
        self._finger_act = self._id("actuator", "fingers")
        self._gate_act = self._opt_id("actuator", "gate")
        sensor = self._opt_id("sensor", "button")
        self._button = m.sensor_adr[sensor] if sensor >= 0 else -1
        self._dt = N_SUBSTEPS * m.opt.timestep
        mujoco.mj_forward(m, self.data)
        self.landmarks = self._find_landmarks()

    def _find_landmarks(self) -> dict[str, tuple]:
        m, d = self.model, self.data
        size = m.geom_size[self._id("geom", "object")]
        lm: dict[str, tuple] = {"rest_z": (TABLE_TOP + size[2],)}
        if self._opt_id("site", "button") >= 0:
            lm["button"] = tuple(d.site_xpos[self._id("site", "button")])
        if self._opt_id("geom", "bridge") >= 0:
            lm["bridge"] = tuple(d.geom_xpos[self._id("geom", "bridge")])
        for name in ("wall", "block", "gate"):
            g = self._opt_id("geom", name)
            if g >= 0:
                lm[f"{name}_top"] = (float(d.geom_xpos[g][2] + m.geom_size[g][2]),)
        return lm

    def _id(self, kind: str, name: str) -> int:
        i = self._opt_id(kind, name)
        if i < 0:
            raise ActionError(f"fetch scene {self._scene} has no {kind} '{name}'")
        return i

    def _opt_id(self, kind: str, name: str) -> int:
        return mujoco.mj_name2id(self.model, getattr(mujoco.mjtObj, f"mjOBJ_{kind.upper()}"), name)

    # ------------------------------------------------------------------ actions

    def act(self, name: str, args: tuple) -> tuple:
        if self.data is None:
            raise ActionError("the robot has not been reset to a task")
        if name == "Observe":
            return self.observe()
        if name != "Move":
            raise ActionError(f"robot fetch has no action {name}")
        if self.n_actions >= self.action_limit:
            raise ActionError(f"episode action limit ({self.action_limit}) reached")
        self.n_actions += 1
        self._move(np.asarray(args, dtype=float))
        return self.observe()

    def _move(self, a: np.ndarray) -> None:
        m, d = self.model, self.data
        grip = d.site_xpos[self._grip]
        target = self._target + STEP * np.minimum(np.maximum(a[:3], -1.0), 1.0)
        target = np.minimum(np.maximum(target, grip - LEASH), grip + LEASH)
        target = np.minimum(np.maximum(target, WORKSPACE[0]), WORKSPACE[1])
        g = 1.0 if self.blocked else min(max(float(a[3]), -1.0), 1.0)
        d.ctrl[self._finger_act] = FINGER_CLOSED + (g + 1) / 2 * (FINGER_OPEN - FINGER_CLOSED)
        mocap = d.mocap_pos[0]
        step = (target - mocap) / (len(CHUNKS) - 1)
        watch = self._button >= 0 and not self.gate_open
        for k, n in enumerate(CHUNKS):
            if k < len(CHUNKS) - 1:  # the target advances every 6 ms, then holds
                mocap += step
            mujoco.mj_step(m, d, nstep=n)
            if self._frames is not None and d.time >= self._next_frame:
                self._grab_frame()
            if watch and d.sensordata[self._button] > BUTTON_FORCE:
                # The gate's controller latches: once pressed, the gate stays down.
                self.gate_open, watch = True, False
                d.ctrl[self._gate_act] = GATE_OPEN
        mocap[:] = target  # exactly, whatever the rounding of the steps
        self._target = target

    def observe(self) -> tuple:
        """The 25-dim gymnasium-robotics Fetch observation followed by the desired goal."""
        m, d, o, dt = self.model, self.data, self._obs, self._dt
        grip, obj = d.site_xpos[self._grip], d.site_xpos[self._object]
        o[0:3] = grip
        o[3:6] = obj
        o[6:9] = obj - grip
        o[9:11] = d.qpos[self._fq]
        o[11:14] = mat2euler(d.site_xmat[self._object].reshape(3, 3))
        v = self._vel
        mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_SITE, self._grip, v, 0)
        grip_v = v[3:6] * dt
        o[20:23] = grip_v
        mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_SITE, self._object, v, 0)
        o[14:17] = v[3:6] * dt - grip_v
        o[17:20] = v[0:3] * dt
        o[23:25] = d.qvel[self._fv] * dt
        o[GOAL] = self.goal
        return tuple(o.tolist())

    def success(self) -> bool:
        if self.data is None:
            return False
        return bool(np.linalg.norm(self.data.site_xpos[self._object] - self.goal)
                    < SUCCESS_RADIUS)

    @property
    def sim_time(self) -> float:
        return float(self.data.time) if self.data is not None else 0.0

    # ------------------------------------------------------------------ pictures, teachers

    def render(self, width: int = 640, height: int = 480, camera: str | None = None):
        """An RGB image (height x width x 3, uint8) of the scene from a named camera."""
        if self.data is None:
            raise ActionError("the robot has not been reset to a task")
        cam = camera or "front"
        if self._opt_id("camera", cam) < 0:
            names = [self.model.camera(i).name for i in range(self.model.ncam)]
            raise UsageError(f"fetch has no camera '{cam}' (cameras: {', '.join(names)})")
        r = self._renderer
        if r is None or (r.width, r.height) != (width, height):
            if r is not None:
                r.close()
            self._renderer = r = mujoco.Renderer(self.model, height, width)
        opt = mujoco.MjvOption()
        opt.sitegroup[2] = 0  # hide the grip and object reference points
        r.update_scene(self.data, camera=cam, scene_option=opt)
        return r.render()

    def set_frame_hook(self, callback, fps: float = 10.0, size: tuple[int, int] = (480, 360)):
        """Call ``callback(image)`` every 1/fps s of simulated time (None stops), for videos."""
        self._frames = None if callback is None else (callback, 1.0 / fps, tuple(size))
        self._next_frame = self.sim_time

    def _grab_frame(self) -> None:
        callback, period, (w, h) = self._frames
        callback(np.asarray(self.render(w, h)).copy())
        self._next_frame += period

    def teacher(self, kind: str, seed: int | None = None, **options):
        if kind != "oracle":
            raise UsageError(f"robot fetch has no '{kind}' teacher (teachers: oracle)")
        from .teacher import OracleTeacher
        return OracleTeacher(self, seed, **options)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
