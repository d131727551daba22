"""MuJoCo's passive viewer beside the terminal, for the keyboard teacher.

The viewer shows the robot's own model and data; it is refreshed after every action and,
while the person jogs (which moves the robot without an action), about 30 times a second
from a thread of its own.  A window needs a display: without one :func:`viewed` refuses, and
says the web teacher's page needs none.
"""

from __future__ import annotations

import os
import sys
import threading

from ..errors import UsageError
from .offer import teleop_of

REFRESH = 1 / 30  # s between refreshes while the robot waits for the person


def has_display() -> bool:
    return sys.platform == "darwin" or bool(os.environ.get("DISPLAY")
                                            or os.environ.get("WAYLAND_DISPLAY"))


def viewed(robot) -> Viewed:
    """``robot`` shown in a passive viewer; a UsageError when there is no display."""
    if not has_display():
        raise UsageError("the viewer opens a window, and there is no display here (DISPLAY "
                         "is not set); the web teacher shows the robot in a browser instead",
                         option="viewer")
    return Viewed(robot)


class Viewed:
    """A robot whose MuJoCo scene a passive viewer shows (a new one per reset's model)."""

    def __init__(self, robot):
        self._robot = robot
        self._viewer = None
        self._model = None
        self._stop = threading.Event()
        self._thread = None

    def __getattr__(self, name):
        return getattr(self._robot, name)

    def reset(self, task, seed=None):
        out = self._robot.reset(task, seed)
        scene = teleop_of(self._robot).mujoco()
        if scene is None:
            raise UsageError(f"robot {self._robot.manifest.name} offers no MuJoCo scene to "
                             "show in a viewer", option="viewer")
        model, data = scene
        if model is not self._model:
            self._close_viewer()
            import mujoco.viewer
            self._viewer = mujoco.viewer.launch_passive(model, data)
            self._model = model
            self._stop.clear()
            self._thread = threading.Thread(target=self._refresh, daemon=True)
            self._thread.start()
        return out

    def act(self, name, args):
        out = self._robot.act(name, args)
        if self._viewer is not None:
            self._viewer.sync()
        return out

    def _refresh(self) -> None:
        while not self._stop.wait(REFRESH):
            v = self._viewer
            if v is None or not v.is_running():
                return
            v.sync()

    def _close_viewer(self) -> None:
        self._stop.set()
        if self._viewer is not None:
            self._viewer.close()
        self._viewer = None

    def close(self) -> None:
        self._close_viewer()
        self._robot.close()
