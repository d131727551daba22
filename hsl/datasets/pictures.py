"""Frames of demonstrations as episode arrays, and camera streams as video files.

``hsl run --frames`` keeps one picture after reset and one after every action next to a
demonstration (:mod:`hsl.demos.frames`); as an episode's ``frames`` they are an (N + 1, H, W,
3) array, frame ``k`` taken after ``k`` actions.  Videos are written with the ffmpeg that
imageio-ffmpeg ships (no system ffmpeg needed, nothing downloaded): AV1 (SVT-AV1, LeRobot's
default codec) where that ffmpeg has the encoder, else H.264.
"""

from __future__ import annotations

import base64
import io
import os
import subprocess
from pathlib import Path
from typing import Sequence

import numpy as np

from ..demos import frames as frame_files
from ..demos.format import Demo
from ..errors import DataError, UsageError

# encoder -> (codec name as LeRobot's info.json gives it, encoder options); LeRobot's defaults
ENCODERS = {"libsvtav1": ("av1", ["-crf", "30", "-g", "2", "-preset", "8",
                                  "-svtav1-params", "fast-decode=1"]),
            "libx264": ("h264", ["-crf", "23", "-g", "2", "-preset", "fast"])}
MAX_VIDEO_BYTES = 2 * 1024**3  # decoded pictures of one import; more is no dataset of ours


def _ffmpeg() -> str:
    try:
        import imageio_ffmpeg
    except ImportError:
        raise UsageError("frames are stored as video: pip install 'hsl[datasets]' "
                         "(imageio-ffmpeg)") from None
    return imageio_ffmpeg.get_ffmpeg_exe()


def demo_frames(demo: Demo, actions: Sequence[str]) -> np.ndarray | None:
    """The frames ``hsl run --frames`` recorded with ``demo``, one per observation, or None."""
    from PIL import Image
    if demo.path is None:
        return None
    got = frame_files.load(demo.path)  # the bounded, checked reader the viewer uses
    if got is None:
        return None
    n = sum(1 for s in demo.steps if s.op in set(actions))
    expect = frame_files.frame_steps(demo.steps, actions, n + 1)
    if got["steps"] != expect:
        raise DataError(f"{frame_files.folder_for(demo.path)}: {len(got['steps'])} frames, "
                        f"not one after reset and one after each of the {n} actions")
    pics = [np.asarray(Image.open(io.BytesIO(base64.b64decode(uri.split(",", 1)[1])))
                       .convert("RGB")) for uri in got["images"]]
    if len({p.shape for p in pics}) > 1:
        raise DataError(f"{frame_files.folder_for(demo.path)}: frames of different sizes")
    return np.stack(pics)


def set_frames(demos: Sequence[Demo], actions: Sequence[str],
               use: bool = True) -> list[np.ndarray | None]:
    """Every demonstration's frames, or none: a dataset's episodes all have them or none do."""
    if not use:
        return [None] * len(demos)
    out = [demo_frames(d, actions) for d in demos]
    have = [f for f in out if f is not None]
    if have and len(have) < len(out):
        raise UsageError(f"{len(have)} of {len(out)} demonstrations have frames: export "
                         "those apart from the others, or leave the frames out",
                         option="frames")
    if len({f.shape[1:] for f in have}) > 1:
        raise UsageError("the demonstrations' frames have different sizes: export them apart")
    return out


def _encoder(ffmpeg: str) -> str:
    listed = subprocess.run([ffmpeg, "-hide_banner", "-encoders"], capture_output=True,
                            text=True, timeout=60).stdout
    for name in ENCODERS:
        if f" {name} " in listed:
            return name
    raise UsageError(f"this ffmpeg has none of the video encoders {', '.join(ENCODERS)}")


def write_video(path: Path, frames: np.ndarray, fps: float) -> dict:
    """Encode (T, H, W, 3) uint8 frames as an mp4 at ``fps``; the stream's LeRobot info."""
    ffmpeg = _ffmpeg()
    encoder = _encoder(ffmpeg)
    codec, options = ENCODERS[encoder]
    t, h, w, _ = frames.shape
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(".tmp-" + path.name)
    cmd = [ffmpeg, "-hide_banner", "-loglevel", "error", "-y", "-f", "rawvideo",
           "-pix_fmt", "rgb24", "-s", f"{w}x{h}", "-r", str(fps), "-i", "-",
           "-c:v", encoder, "-pix_fmt", "yuv420p", *options, "-f", "mp4", str(tmp)]
    # SVT-AV1 prints its configuration whatever ffmpeg's log level: errors only
    env = {**os.environ, "SVT_LOG": "1"}
    r = subprocess.run(cmd, input=np.ascontiguousarray(frames, np.uint8).tobytes(),
                       capture_output=True, env=env, timeout=600 + t)
    if r.returncode != 0:
        tmp.unlink(missing_ok=True)
        raise UsageError(f"{path}: video encoding failed: "
                         f"{r.stderr.decode(errors='replace').strip()[-300:]}")
    os.replace(tmp, path)
    return {"video.height": h, "video.width": w, "video.codec": codec,
            "video.pix_fmt": "yuv420p", "video.is_depth_map": False, "video.fps": fps,
            "video.channels": 3, "has_audio": False}


def read_video(path: Path, count: int, shape: tuple[int, int]) -> np.ndarray:
    """The first ``count`` frames of an mp4, each ``shape`` (height, width) in RGB."""
    h, w = shape
    if count * h * w * 3 > MAX_VIDEO_BYTES:
        raise DataError(f"{path}: {count} frames of {w}x{h} are more than "
                        f"{MAX_VIDEO_BYTES // 2**30} GB")
    _ffmpeg()  # a clear error when imageio-ffmpeg is missing
    import imageio_ffmpeg
    try:
        reader = imageio_ffmpeg.read_frames(str(path), pix_fmt="rgb24")
        meta = next(reader)
        if tuple(meta["size"]) != (w, h):
            raise DataError(f"{path}: frames are {meta['size']}, the metadata says {w}x{h}")
        out = []
        for raw in reader:
            out.append(np.frombuffer(raw, np.uint8).reshape(h, w, 3))
            if len(out) == count:
                break
        reader.close()
    except (OSError, RuntimeError, StopIteration) as e:
        raise DataError(f"{path}: not a readable video ({e})") from None
    if len(out) < count:
        raise DataError(f"{path}: {len(out)} frames, the metadata counts {count}")
    return np.stack(out)


def save_frames(trace: Path, demo: Demo, frames: np.ndarray, actions: Sequence[str]) -> None:
    """Put an imported episode's frames next to its demonstration, as ``hsl run --frames``."""
    frame_files.save(trace, list(frames),
                     frame_files.frame_steps(demo.steps, actions, len(frames)))
