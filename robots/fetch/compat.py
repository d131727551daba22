"""gymnasium-robotics' joint helpers on the mujoco hsl pins (see robots/fetch/README.md).

gymnasium-robotics 1.4 reads a joint's width with ``joint_type in (mjJNT_HINGE, mjJNT_SLIDE)``.
From mujoco 3.12 on (pybind11 3.1) the enum's ``==`` against a ``numpy.int32`` from
``model.jnt_type`` is False, so that test fails and its Fetch environments assert at ``reset``.
hsl pins mujoco 4.0.1 because the hsr scene is tuned to it (on 3.11 its clear_table oracle fails),
so these four helpers compare integers instead; everything else is gymnasium-robotics' own.

``patch_gymnasium_robotics()`` puts them into gymnasium-robotics' ``mujoco_utils`` (its
``robot_get_obs`` and its environments look them up there at call time), so that its stock ids
(``FetchPush-v4``...) and hsl's variants run; ``hsl.robots.fetch.envs`` calls it on import.
"""

from __future__ import annotations

import contextlib
import io

import mujoco
import numpy as np

# gymnasium-robotics prints a notice about its Adroit hand environments to stderr on import.
with contextlib.redirect_stderr(io.StringIO()):
    from gymnasium_robotics.utils import mujoco_utils as _stock

# Width of a joint's qpos and qvel by type; hinge and slide are 1 wide.
_QPOS = {int(mujoco.mjtJoint.mjJNT_FREE): 7, int(mujoco.mjtJoint.mjJNT_BALL): 4}
# gymnasium-robotics reads 4 velocities for a ball joint in get_joint_qvel (3 in set): kept.
_QVEL_GET = {int(mujoco.mjtJoint.mjJNT_FREE): 6, int(mujoco.mjtJoint.mjJNT_BALL): 4}
_QVEL_SET = {int(mujoco.mjtJoint.mjJNT_FREE): 6, int(mujoco.mjtJoint.mjJNT_BALL): 3}
_SCALAR = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))


def _joint(model, name: str, widths: dict, address) -> slice:
    joint_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
    if joint_id == -1:
        raise KeyError(f"Joint with name '{name}' is not part of the model!")
    kind = int(model.jnt_type[joint_id])
    if kind not in widths and kind not in _SCALAR:
        raise ValueError(f"joint {name} has an unknown type {kind}")
    start = int(address[joint_id])
    return slice(start, start + widths.get(kind, 1))


def _set(target, where: slice, name: str, value) -> None:
    value = np.array(value)
    if where.stop - where.start > 1 and value.shape != (where.stop - where.start,):
        raise ValueError(f"Value has incorrect shape {name}: {value}")
    target[where] = value


def set_joint_qpos(model, data, name, value):
    _set(data.qpos, _joint(model, name, _QPOS, model.jnt_qposadr), name, value)


def set_joint_qvel(model, data, name, value):
    _set(data.qvel, _joint(model, name, _QVEL_SET, model.jnt_dofadr), name, value)


def get_joint_qpos(model, data, name):
    return data.qpos[_joint(model, name, _QPOS, model.jnt_qposadr)].copy()


def get_joint_qvel(model, data, name):
    return data.qvel[_joint(model, name, _QVEL_GET, model.jnt_dofadr)].copy()


FIXED = {f.__name__: f for f in (set_joint_qpos, set_joint_qvel, get_joint_qpos, get_joint_qvel)}


def patch_gymnasium_robotics() -> None:
    """Make gymnasium-robotics' own Fetch ids run on this mujoco (idempotent).

    Replaces its four joint helpers by the integer-comparing ones above; they agree with the
    originals wherever the originals work.
    """
    for name, f in FIXED.items():
        setattr(_stock, name, f)
