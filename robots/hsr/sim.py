"""The HSR scene in MuJoCo: objects per task family, named access, and settled, ramped motion."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

SCENE = Path(__file__).resolve().parent / "scene.xml"

TABLE_TOP = 0.45
# Grasp centre in the base frame when the arm points ahead and the hand down (top grasp).
REACH = 0.465
SHOULDER_Z0 = 0.34  # shoulder height at lift 0
WRIST_TO_GRASP = 0.125  # the grasp site lies this far past the wrist along the hand
FINGER_OPEN = 0.0  # finger joint at the open end of its range...
FINGER_CLOSED = -0.075  # ...and at the closed end (fingers touching)


@dataclass(frozen=True)
class Dish:
    """A kind of object of the scene: what it is, its shape and colour."""

    name: str
    kind: str  # "plate" | "cup" | "glass"
    color: str  # "blue" | "green" | "red" | "clear"
    radius: float
    height: float
    mass: float


COLORS = {"blue": (0.15, 0.3, 0.85, 1), "green": (0.15, 0.62, 0.25, 1),
          "red": (0.85, 0.15, 0.15, 1), "clear": (0.72, 0.86, 0.95, 0.45)}
PLATE = dict(kind="plate", radius=0.06, height=0.025, mass=0.25)
CUP = dict(kind="cup", radius=0.035, height=0.10, mass=0.15)
GLASS = dict(kind="glass", radius=0.03, height=0.06, mass=0.1)

# One plate and one cup of each colour: the order is Set Table's.
TABLE_DISHES = tuple(Dish(f"{k['kind']}_{c}", color=c, **k)
                     for c in ("blue", "green", "red") for k in (PLATE, CUP))
MAX_GLASSES = 15  # a five-level pyramid
PYRAMID_GLASSES = tuple(Dish(f"glass{i}", color="clear", **GLASS) for i in range(MAX_GLASSES))
FAMILIES = {"table": TABLE_DISHES, "pyramid": PYRAMID_GLASSES}

ARM_JOINTS = ("arm_lift", "arm_flex", "arm_roll", "wrist_flex", "wrist_roll")
BASE_JOINTS = ("base_x", "base_y", "base_yaw")
HEAD_JOINTS = ("head_pan", "head_tilt")

# Speeds used to time the ramps (per joint), the settle tolerances and step caps.
BASE_SPEED, BASE_TURN = 0.5, 1.5  # m/s, rad/s
ARM_SPEED = np.array([0.5, 2.0, 2.5, 2.5, 3.0])
HEAD_SPEED = 2.0
CONTROL_STEPS = 5  # physics steps per control update (20 ms)


def park_position(i: int) -> tuple[float, float]:
    """Where unused objects wait: on the floor behind the robot, out of the camera's view."""
    return (-2.0 - 0.2 * (i % 8), -2.0 - 0.2 * (i // 8))


def build_model(family: str) -> mujoco.MjModel:
    """The scene with the objects of one task family, each with an (inactive) grasp weld."""
    spec = mujoco.MjSpec.from_file(str(SCENE))
    for i, o in enumerate(FAMILIES[family]):
        x, y = park_position(i)
        b = spec.worldbody.add_body(name=o.name, pos=[x, y, 0.5])
        b.add_freejoint(name=o.name)
        g = b.add_geom(name=o.name, type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                       size=[o.radius, o.height / 2, 0], rgba=list(COLORS[o.color]),
                       mass=o.mass, friction=[1.0, 0.01, 0.001], contype=1, conaffinity=3)
        if o.kind == "glass":
            g.condim = 4  # torsional friction keeps stacked glasses from spinning off
        e = spec.add_equality(name=f"grip_{o.name}", type=mujoco.mjtEq.mjEQ_WELD,
                              name1="hand", name2=o.name, objtype=mujoco.mjtObj.mjOBJ_BODY)
        e.active = False
        e.solref = [0.01, 1.0]
    return spec.compile()


def smooth(s: float) -> float:
    """A ramp from 0 to 1 with zero speed at both ends."""
    return 0.5 - 0.5 * math.cos(math.pi * min(max(s, 0.0), 1.0))


def wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


class Sim:
    """One MuJoCo model and its state, with named access and motion primitives."""

    def __init__(self, family: str):
        self.family = family
        self.objects = FAMILIES[family]
        self.model = build_model(family)
        self.data = mujoco.MjData(self.model)
        m = self.model
        self._jid = {n: m.joint(n).id for n in
                     BASE_JOINTS + HEAD_JOINTS + ARM_JOINTS + ("finger_left", "finger_right")}
        self._qadr = {n: int(m.jnt_qposadr[j]) for n, j in self._jid.items()}
        self._vadr = {n: int(m.jnt_dofadr[j]) for n, j in self._jid.items()}
        self._act = {m.actuator(i).name: i for i in range(m.nu)}
        self.base_q = [self._qadr[n] for n in BASE_JOINTS]
        self.base_v = [self._vadr[n] for n in BASE_JOINTS]
        self.arm_q = [self._qadr[n] for n in ARM_JOINTS]
        self.arm_v = [self._vadr[n] for n in ARM_JOINTS]
        self.head_q = [self._qadr[n] for n in HEAD_JOINTS]
        self.base_u = [self._act[n] for n in BASE_JOINTS]
        self.arm_u = [self._act[n] for n in ARM_JOINTS]
        self.head_u = [self._act[n] for n in HEAD_JOINTS]
        self.grip_u = self._act["gripper"]
        self.obj_body = {o.name: m.body(o.name).id for o in self.objects}
        self.obj_geom = {o.name: m.geom(o.name).id for o in self.objects}
        self.obj_qadr = {o.name: int(m.jnt_qposadr[m.joint(o.name).id]) for o in self.objects}
        self.obj_vadr = {o.name: int(m.jnt_dofadr[m.joint(o.name).id]) for o in self.objects}
        self.weld = {o.name: m.equality(f"grip_{o.name}").id for o in self.objects}
        self.hand = m.body("hand").id
        self.grasp_site = m.site("grasp").id
        self.fingers = (m.geom("finger_left").id, m.geom("finger_right").id)
        self.cam = m.camera("head_cam").id
        self.bin = m.body("bin").id
        self.steps = 0  # physics steps taken since reset
        self.step_wall = 0.0  # wall time spent inside mj_step since reset (benchmarks)
        self.on_tick = None  # called after every control period (video recording)

    # ------------------------------------------------------------------ state access
    def reset(self) -> None:
        mujoco.mj_resetData(self.model, self.data)
        self.release()
        for i, o in enumerate(self.objects):
            self.park(o.name, i)
        self.steps = 0
        self.step_wall = 0.0

    def park(self, name: str, i: int) -> None:
        """Take an object out of the scene: it floats, untouchable, out of every view, so
        that unused objects cost the physics nothing."""
        x, y = park_position(i)
        self.place(name, x, y, 0.5)
        self.model.geom_contype[self.obj_geom[name]] = 0
        self.model.geom_conaffinity[self.obj_geom[name]] = 0
        self.model.body_gravcomp[self.obj_body[name]] = 1.0

    def in_scene(self, name: str) -> bool:
        return bool(self.model.geom_contype[self.obj_geom[name]])

    def forward(self) -> None:
        mujoco.mj_forward(self.model, self.data)

    @property
    def time(self) -> float:
        return float(self.data.time)

    def qpos(self, joint: str) -> float:
        return float(self.data.qpos[self._qadr[joint]])

    def base_pose(self) -> np.ndarray:
        return self.data.qpos[self.base_q].copy()

    def set_base_pose(self, x: float, y: float, yaw: float) -> None:
        """Used at reset only: where the experimenter puts the robot."""
        self.data.qpos[self.base_q] = (x, y, yaw)
        self.data.ctrl[self.base_u] = (x, y, yaw)

    def arm_pose(self) -> np.ndarray:
        return self.data.qpos[self.arm_q].copy()

    def set_arm_pose(self, q) -> None:
        self.data.qpos[self.arm_q] = q
        self.data.ctrl[self.arm_u] = q

    def set_head(self, pan: float, tilt: float) -> None:
        self.data.qpos[self.head_q] = (pan, tilt)
        self.data.ctrl[self.head_u] = (pan, tilt)

    def object_pos(self, name: str) -> np.ndarray:
        return self.data.xpos[self.obj_body[name]].copy()

    def object_up(self, name: str) -> np.ndarray:
        """The object's symmetry axis in the world (z column of its rotation)."""
        return self.data.xmat[self.obj_body[name]].reshape(3, 3)[:, 2].copy()

    def place(self, name: str, x: float, y: float, z: float, yaw: float = 0.0) -> None:
        """Put an object down at rest (set-up and the human feeder only, never mid-motion)."""
        self.model.geom_contype[self.obj_geom[name]] = 1
        self.model.geom_conaffinity[self.obj_geom[name]] = 3
        self.model.body_gravcomp[self.obj_body[name]] = 0.0
        a, v = self.obj_qadr[name], self.obj_vadr[name]
        self.data.qpos[a:a + 3] = (x, y, z)
        self.data.qpos[a + 3:a + 7] = (math.cos(yaw / 2), 0, 0, math.sin(yaw / 2))
        self.data.qvel[v:v + 6] = 0

    def grasp_point(self) -> np.ndarray:
        return self.data.site_xpos[self.grasp_site].copy()

    def held(self) -> str | None:
        for name, e in self.weld.items():
            if self.data.eq_active[e]:
                return name
        return None

    def touching_fingers(self, name: str) -> tuple[bool, bool]:
        g = self.obj_geom[name]
        left = right = False
        d = self.data
        for i in range(d.ncon):
            c = d.contact[i]
            pair = (c.geom1, c.geom2)
            if g in pair:
                other = pair[1] if pair[0] == g else pair[0]
                left |= other == self.fingers[0]
                right |= other == self.fingers[1]
        return left, right

    def robot_contacts(self) -> list[str]:
        """Names of what the robot (base, arm or hand) is touching outside itself."""
        m, d = self.model, self.data
        out = []
        for i in range(d.ncon):
            c = d.contact[i]
            for g, o in ((c.geom1, c.geom2), (c.geom2, c.geom1)):
                if m.geom_contype[g] == 2 and m.geom_contype[o] != 2:
                    out.append(m.geom(o).name or m.body(m.geom_bodyid[o]).name)
        return out

    # ------------------------------------------------------------------ grasping
    def attach(self, name: str) -> None:
        """Hold an object rigidly in the hand at its current relative pose (a firm grip)."""
        m, d = self.model, self.data
        e, b = self.weld[name], self.obj_body[name]
        r1 = d.xmat[self.hand].reshape(3, 3)
        rel = r1.T @ (d.xpos[b] - d.xpos[self.hand])
        qinv = np.zeros(4)
        mujoco.mju_negQuat(qinv, d.xquat[self.hand])
        relq = np.zeros(4)
        mujoco.mju_mulQuat(relq, qinv, d.xquat[b])
        m.eq_data[e, 0:3] = 0
        m.eq_data[e, 3:6] = rel
        m.eq_data[e, 6:10] = relq
        m.eq_data[e, 10] = 1.0
        d.eq_active[e] = 1

    def release(self) -> None:
        self.data.eq_active[list(self.weld.values())] = 0

    # ------------------------------------------------------------------ motion
    def run(self, steps: int) -> None:
        t = time.perf_counter()
        mujoco.mj_step(self.model, self.data, nstep=steps)
        self.step_wall += time.perf_counter() - t
        self.steps += steps
        if self.on_tick is not None:
            self.on_tick()

    def ramp(self, actuators: list[int], goal, duration: float, settle, cap: float) -> bool:
        """Move actuator targets smoothly from where they are to ``goal`` over ``duration``
        seconds, then hold until ``settle()`` is true or ``cap`` more seconds have passed."""
        d = self.data
        start = d.ctrl[actuators].copy()
        goal = np.asarray(goal, float)
        dt = self.model.opt.timestep * CONTROL_STEPS
        n = max(1, int(math.ceil(duration / dt)))
        for k in range(1, n + 1):
            d.ctrl[actuators] = start + smooth(k / n) * (goal - start)
            self.run(CONTROL_STEPS)
        for _ in range(int(math.ceil(cap / dt))):
            if settle():
                return True
            self.run(CONTROL_STEPS)
        return settle()

    def drive_base(self, x: float, y: float, yaw: float) -> bool:
        """Drive the base to a world pose along a straight line while turning."""
        q = self.base_pose()
        yaw = q[2] + wrap(yaw - q[2])  # the short way round
        dist = math.hypot(x - q[0], y - q[1])
        T = max(0.3, dist / BASE_SPEED, abs(yaw - q[2]) / BASE_TURN)
        goal = np.array([x, y, yaw])
        d = self.data

        def settled() -> bool:
            err = d.qpos[self.base_q] - goal
            return (abs(err[0]) < 1e-3 and abs(err[1]) < 1e-3 and abs(err[2]) < 2e-3
                    and float(np.abs(d.qvel[self.base_v]).max()) < 1e-2)
        return self.ramp(self.base_u, goal, T, settled, cap=1.0)

    def move_arm(self, q) -> bool:
        q = np.asarray(q, float)
        cur = self.data.ctrl[self.arm_u]
        T = max(0.2, float(np.max(np.abs(q - cur) / ARM_SPEED)))
        d = self.data

        def settled() -> bool:
            err = np.abs(d.qpos[self.arm_q] - q)
            return (err[0] < 2e-3 and float(err[1:].max()) < 6e-3
                    and float(np.abs(d.qvel[self.arm_v]).max()) < 2e-2)
        return self.ramp(self.arm_u, q, T, settled, cap=1.0)

    def move_head(self, pan: float, tilt: float) -> bool:
        q = np.array([pan, tilt])
        cur = self.data.ctrl[self.head_u]
        T = max(0.2, float(np.max(np.abs(q - cur))) / HEAD_SPEED)
        d = self.data

        def settled() -> bool:
            return float(np.abs(d.qpos[self.head_q] - q).max()) < 2e-3
        return self.ramp(self.head_u, q, T, settled, cap=0.5)

    def move_fingers(self, close: float) -> None:
        """Close (1) or open (0) the gripper; stops early when the fingers stop on an object."""
        target = FINGER_OPEN + close * (FINGER_CLOSED - FINGER_OPEN)
        d = self.data
        va = self._vadr["finger_left"]
        T = max(0.15, abs(target - d.ctrl[self.grip_u]) / 0.3)

        def settled() -> bool:
            return abs(d.qvel[va]) < 5e-3
        # Aim a little past a closed target so the servo saturates at its force limit on contact.
        goal = target - 0.02 if close >= 0.5 else target
        self.ramp([self.grip_u], [goal], T, settled, cap=0.5)
