"""Videos: optimised GIFs and slow motion for robots with short episodes."""

from pathlib import Path

import numpy as np
from PIL import Image

from hsl.render import Recorder, write_video


def _frames(n=20, size=(48, 64)):
    rng = np.random.default_rng(0)
    background = rng.integers(0, 255, (*size, 3), dtype=np.uint8)  # a busy, static scene
    out = []
    for k in range(n):
        f = background.copy()
        f[10:20, 2 + 2 * k: 12 + 2 * k] = (255, 0, 0)  # a small moving square
        out.append(f)
    return out


def test_gif_shares_one_palette_and_stores_only_what_changes(tmp_path):
    frames = _frames()
    path = write_video(frames, tmp_path / "v.gif", fps=25)
    naive = tmp_path / "naive.gif"
    images = [Image.fromarray(f) for f in frames]
    images[0].save(naive, save_all=True, append_images=images[1:], duration=40, optimize=False)
    assert path.stat().st_size < naive.stat().st_size / 3
    gif = Image.open(path)
    assert gif.n_frames == len(frames) and gif.info["duration"] == 40


class _Robot:
    video_slowdown = 4.0

    def __init__(self):
        self.hook = None

    def set_frame_hook(self, callback, fps=10.0, size=(480, 360)):
        self.hook = (callback, fps)

    def reset(self, task, seed=None):
        pass

    def render(self, w, h, camera=None):
        return np.zeros((h, w, 3), np.uint8)


def test_a_robot_asking_for_slow_motion_gets_frames_more_often_than_they_play(tmp_path):
    robot = _Robot()
    rec = Recorder(robot, Path(tmp_path / "v.gif"), size=(32, 24))
    rec.robot.reset("t", 0)
    assert rec.fps == 25.0 and robot.hook[1] == 100.0  # 4x: every 0.01 s, played at 25 fps
    plain = Recorder(object.__new__(type("R", (), {"set_frame_hook": _Robot.set_frame_hook})),
                     Path(tmp_path / "w.gif"))
    assert plain.fps == 10.0 and plain.slowdown == 1.0
