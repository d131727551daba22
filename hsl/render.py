"""Pictures of runs: a PNG of a scene, and episodes recorded as GIF or MP4 (headless)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .errors import UsageError
from .headless import ensure_headless_gl

VIDEO_SUFFIXES = (".gif", ".mp4")


def write_png(image: np.ndarray, path: str | Path) -> Path:
    from PIL import Image
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(np.asarray(image, dtype=np.uint8)).save(path)
    return path


def write_video(frames: list[np.ndarray], path: str | Path, fps: float = 10.0) -> Path:
    path = Path(path)
    if not frames:
        raise UsageError("nothing to record: the episode produced no frames")
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.suffix == ".gif":
        _write_gif(frames, path, fps)
        return path
    if path.suffix == ".mp4":
        try:
            import imageio_ffmpeg
        except ImportError:
            raise UsageError("writing .mp4 needs imageio-ffmpeg: pip install 'hsl[video]' "
                             "(or record a .gif)") from None
        h, w = frames[0].shape[:2]
        writer = imageio_ffmpeg.write_frames(str(path), (w - w % 2, h - h % 2), fps=fps,
                                             macro_block_size=1, quality=7)
        writer.send(None)
        for f in frames:
            writer.send(np.ascontiguousarray(f[: h - h % 2, : w - w % 2]))
        writer.close()
        return path
    raise UsageError(f"{path}: record to .gif or .mp4")


GIF_COLOURS = 128  # one palette for the whole video, from a sample of its frames


def _write_gif(frames: list[np.ndarray], path: Path, fps: float) -> None:
    """An optimised GIF: one shared palette without dithering, so that a pixel that does not
    change keeps its index and Pillow stores only each frame's changed rectangle."""
    from PIL import Image
    sample = frames[:: max(1, len(frames) // 8)][:8]
    mosaic = Image.fromarray(np.concatenate([np.asarray(f, np.uint8) for f in sample]))
    palette = mosaic.quantize(GIF_COLOURS, method=Image.Quantize.MEDIANCUT)
    images = [Image.fromarray(np.asarray(f, np.uint8)).quantize(
        palette=palette, dither=Image.Dither.NONE) for f in frames]
    images[0].save(path, save_all=True, append_images=images[1:],
                   duration=max(20, int(round(1000 / fps))), loop=0, optimize=True)


class _RenderingRobot:
    """A robot wrapper that keeps a frame after reset and after every action."""

    def __init__(self, robot, frames: list, size: tuple[int, int], rate: float,
                 camera: str | None = None):
        self._robot, self._frames, self._size, self._rate = robot, frames, size, rate
        self._camera = camera

    def __getattr__(self, name):
        return getattr(self._robot, name)

    def _grab(self) -> None:
        self._frames.append(np.asarray(self._robot.render(*self._size, camera=self._camera)).copy())

    def reset(self, task, seed=None):
        self._robot.reset(task, seed)
        hook = getattr(self._robot, "set_frame_hook", None)
        if hook is not None:  # the adapter can offer frames during physics, not only between
            extra = {"camera": self._camera} if self._camera is not None else {}
            hook(self._frames.append, fps=self._rate, size=self._size, **extra)
        self._grab()

    def act(self, name, args):
        out = self._robot.act(name, args)
        if getattr(self._robot, "set_frame_hook", None) is None:
            self._grab()
        return out


class Recorder:
    """Records one episode of a robot; use ``recorder.robot`` in place of the robot.

    ``camera`` names one of the robot's cameras (None: its default for the task).  A robot
    whose episodes are short may ask for slow motion (``video_slowdown``, e.g. 4 for
    fetch, whose episodes last 2 s): frames are taken that many times more often in
    simulated time than they are played.
    """

    def __init__(self, robot, path: Path, size: tuple[int, int] = (480, 360),
                 fps: float | None = None, slowdown: float | None = None,
                 camera: str | None = None):
        if path.suffix not in VIDEO_SUFFIXES:
            raise UsageError(f"{path}: a video's file name must end in .gif or .mp4",
                             option="render")
        ensure_headless_gl()
        slow = float(slowdown) if slowdown else float(getattr(robot, "video_slowdown", 1.0))
        fps = fps or (25.0 if slow > 1 else 10.0)
        self.path, self.fps, self.slowdown = path, fps, slow
        self.frames: list[np.ndarray] = []
        self.robot = _RenderingRobot(robot, self.frames, size, fps * slow, camera)

    def finish(self) -> Path:
        hook = getattr(self.robot._robot, "set_frame_hook", None)
        if hook is not None:
            hook(None)
        return write_video(self.frames, self.path, self.fps)
