"""The fetch robot's named cameras, the default one, and what a camera can see.

A camera is a MuJoCo free camera: (look-at point, distance, azimuth, elevation).  The default,
``left``, looks from the robot's left and from the table's far end (azimuth 240, 45 degrees
down): every variant moves its cube along +y towards the goal, so the hand is behind the cube
or beside it, never between it and the camera, and the obstacle lies between cube and camera,
low enough not to hide it.  From the far end the arm's start pose, over the table's middle
and reaching in from the robot's side, stands beside the cube in the picture rather than in
front of it (looking from 255 degrees, the former ``left``, it hid the cube for the first
Moves).  ``side`` (the default before that) looks from the cube's side: there the hand hides
the cube during every +y push, the crossing itself.  :func:`in_view` casts rays from a camera
to cube, goal and obstacle; tests/robots/test_fetch_views.py and bench/fetch_views.py check the
default with it at the start and every Move of oracle episodes.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

CAMERAS = {
    "side": ((1.30, 0.78, 0.42), 1.25, 90.0, -42.0),
    "left": ((1.27, 0.74, 0.42), 1.15, 240.0, -45.0),
    "front": ((1.30, 0.75, 0.42), 1.15, 180.0, -62.0),
    "top": ((1.30, 0.75, 0.40), 1.15, 180.0, -89.0),
    "robot": ((1.30, 0.75, 0.55), 2.5, 132.0, -14.0),  # gymnasium-robotics' default view
}
DEFAULT = "left"
VISIBLE = np.array([1, 1, 1, 0, 0, 0], dtype=np.uint8)  # the geom groups MuJoCo draws


def free_camera(name: str) -> mujoco.MjvCamera:
    lookat, distance, azimuth, elevation = CAMERAS[name]
    cam = mujoco.MjvCamera()
    cam.lookat[:] = lookat
    cam.distance, cam.azimuth, cam.elevation = distance, azimuth, elevation
    return cam


def pose(name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The camera's position and its forward, right and up unit vectors (MuJoCo's free camera:
    it looks along (cos az cos el, sin az cos el, sin el) from ``distance`` before its look-at
    point)."""
    lookat, distance, azimuth, elevation = CAMERAS[name]
    az, el = math.radians(azimuth), math.radians(elevation)
    forward = np.array([math.cos(az) * math.cos(el), math.sin(az) * math.cos(el), math.sin(el)])
    right = np.cross(forward, (0.0, 0.0, 1.0))
    right /= np.linalg.norm(right)
    return np.asarray(lookat) - distance * forward, forward, right, np.cross(right, forward)


def sees(model, data, name: str, point, geoms=(), aspect: float = 4 / 3,
         slack: float = 0.03) -> bool:
    """``point`` is in the camera's frame and the ray to it meets nothing first, or first one
    of ``geoms`` (ids: the object whose point it is), or nothing nearer than ``slack`` short of
    it (a marker's own radius, the table under it)."""
    pos, forward, right, up = pose(name)
    d = np.asarray(point, float) - pos
    depth = float(d @ forward)
    half = math.tan(math.radians(model.vis.global_.fovy) / 2)
    if depth <= 0 or abs(d @ up) > half * depth or abs(d @ right) > half * aspect * depth:
        return False
    dist = float(np.linalg.norm(d))
    hit = np.array([-1], dtype=np.int32)
    t = mujoco.mj_ray(model, data, pos, d / dist, VISIBLE, 1, -1, hit)
    return t < 0 or t >= dist - slack or int(hit[0]) in set(geoms)


def sees_box(model, data, name: str, geom: int, least: int = 2) -> bool:
    """At least ``least`` points of a box geom's faces turned towards the camera (each face's
    centre and four corners, 5 mm in) are seen: part of the object in view, not merely its
    centre, and a cube held by the fingers, its top under the palm, by its sides."""
    centre = data.geom_xpos[geom]
    rot = data.geom_xmat[geom].reshape(3, 3)
    half = model.geom_size[geom]
    eye = pose(name)[0]
    seen = 0
    for axis in range(3):
        for sign in (-1.0, 1.0):
            normal = sign * rot[:, axis]
            face = centre + half[axis] * normal
            if normal @ (eye - face) <= 0:  # turned away
                continue
            u, v = [rot[:, a] * (half[a] - 0.005) for a in range(3) if a != axis]
            inward = face - 0.001 * normal
            points = [inward] + [inward + su * u + sv * v for su in (-1, 1) for sv in (-1, 1)]
            seen += sum(sees(model, data, name, p, (geom,)) for p in points)
            if seen >= least:
                return True
    return False


def in_view(env, name: str) -> tuple[bool, bool, bool]:
    """Whether camera ``name`` sees the cube, the goal and the obstacle of a fetch environment
    (``env.unwrapped``) as it stands.  The goal counts as seen when the cube is at it (within
    the tasks' 5 cm: a placed cube, held by the hand, covers its marker); a task without an
    obstacle sees it always."""
    m, d = env.model, env.data
    cube = m.geom("object0").id
    goal = bool(np.linalg.norm(d.geom_xpos[cube] - env.goal) < 0.05
                or sees(m, d, name, env.goal, (cube,)))
    return sees_box(m, d, name, cube), goal, _sees_obstacle(env, name)


def _sees_obstacle(env, name: str) -> bool:
    m, d = env.model, env.data
    landmarks = getattr(env, "landmarks", {})
    if "gap" in landmarks:  # the hole: some of it, its middle or an edge, along its length
        g0, g1, _, top = landmarks["gap"]
        return any(sees(m, d, name, (x, y, top + 0.005), slack=0.01)
                   for x in np.arange(1.08, 1.41, 0.04) for y in (g0 + 0.004, (g0 + g1) / 2,
                                                                 g1 - 0.004))
    for geom in ("gate", "wall", "block"):  # the variants' obstacles
        gid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, geom)
        if gid >= 0:
            return sees_box(m, d, name, gid)
    return True
