"""The head camera: pinhole projection, occlusion by ray casting, noise and misses."""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

WIDTH, HEIGHT = 640, 480
MARKER_HALF = 0.04  # half the side of a marker's square
NONE_DISH = ("none", "none", 0.0, 0.0)


@dataclass(frozen=True)
class Camera:
    """The head camera's pose and intrinsics at one instant."""

    pos: np.ndarray
    rot: np.ndarray  # columns: image right, image up, backwards (MuJoCo's camera frame)
    f: float  # focal length in pixels

    @staticmethod
    def of(model, data, cam: int) -> "Camera":
        fovy = math.radians(float(model.cam_fovy[cam]))
        return Camera(data.cam_xpos[cam].copy(), data.cam_xmat[cam].reshape(3, 3).copy(),
                      (HEIGHT / 2) / math.tan(fovy / 2))

    def project(self, p) -> tuple[float, float, float]:
        """(u, v, depth) of a world point; u to the right, v down, as in an image."""
        c = self.rot.T @ (np.asarray(p, float) - self.pos)
        depth = -c[2]
        if depth <= 1e-6:
            return math.nan, math.nan, depth
        return WIDTH / 2 + self.f * c[0] / depth, HEIGHT / 2 - self.f * c[1] / depth, depth

    def ray(self, u: float, v: float) -> np.ndarray:
        """The world direction through pixel (u, v)."""
        c = np.array([(u - WIDTH / 2) / self.f, -(v - HEIGHT / 2) / self.f, -1.0])
        return self.rot @ c

    def unproject_to_plane(self, u: float, v: float, z: float) -> np.ndarray:
        """Where the ray through (u, v) meets the horizontal plane at height z."""
        r = self.ray(u, v)
        t = (z - self.pos[2]) / r[2]
        return self.pos + t * r


def in_image(u: float, v: float, margin: float = 2.0) -> bool:
    return margin <= u <= WIDTH - margin and margin <= v <= HEIGHT - margin


def first_hit(model, data, start, end, exclude_body: int) -> tuple[int, float]:
    """The geom a ray from start towards end hits first, and the fraction of the way."""
    vec = np.asarray(end, float) - start
    geomid = np.array([-1], dtype=np.int32)
    dist = mujoco.mj_ray(model, data, start, vec, None, 1, exclude_body, geomid)
    return int(geomid[0]), (dist if dist >= 0 else math.inf)


def marker_corners(data, body: int) -> np.ndarray:
    """The four corners of a marker, clockwise from top-left as seen from the robot."""
    p = data.xpos[body]
    r = data.xmat[body].reshape(3, 3)
    h = MARKER_HALF
    # The marker's face points along -x of its body (towards the room).
    local = [(-0.0011, h, h), (-0.0011, -h, h), (-0.0011, -h, -h), (-0.0011, h, -h)]
    return np.array([p + r @ np.array(c) for c in local])
