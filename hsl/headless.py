"""Choosing a headless OpenGL backend: cheap enough to run first thing in every command."""

from __future__ import annotations

import os


def ensure_headless_gl() -> None:
    """Pick a headless OpenGL backend for MuJoCo unless the user chose one."""
    if "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY"):
        os.environ["MUJOCO_GL"] = "egl"
        os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
