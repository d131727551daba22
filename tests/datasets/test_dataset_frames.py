"""Frames recorded with `hsl run --frames` go into the datasets and come back, aligned with the
actions: frame t of an episode is the robot as it was when action t was chosen."""

import json
from pathlib import Path

import numpy as np
import pytest

from hsl.cli.main import main
from hsl.demos import frames as frame_files
from hsl.demos.format import load_set

ROOT = Path(__file__).resolve().parents[2]
REACH = ROOT / "programs" / "examples" / "reach.hsl"
H, W = 240, 320  # hsl run --frames' picture size


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    out = tmp_path_factory.mktemp("frames") / "demos"
    assert main(["run", str(REACH), "reach", "--teacher", "oracle", "--episodes", "3",
                 "--trace", str(out), "--frames", "-q"]) == 0
    return out


def _cart_column(img: np.ndarray) -> float:
    """Where the toy robot draws its cart: the red bar's mean column."""
    r, g, b = (img[..., k].astype(int) for k in range(3))
    cols = np.nonzero((r > 150) & (g < 110) & (b < 110))[1]
    return float(cols.mean())


def _expected_columns(demo) -> list[float]:
    """The cart's column after 0, 1, ... actions, from what the actions returned."""
    xs = [0.0] + [s.ret[0] for s in demo.steps if s.prev in ("Move", "Sense")]
    assert len(xs) == 1 + sum(s.op in ("Move", "Sense") for s in demo.steps)
    return [np.clip(x / 5.0, 0, 1) * (W - 1) for x in xs]


def _originals(demo) -> list[np.ndarray]:
    import base64
    import io

    from PIL import Image
    got = frame_files.load(demo.path)
    return [np.asarray(Image.open(io.BytesIO(base64.b64decode(u.split(",", 1)[1]))))
            for u in got["images"]]


def test_minari_keeps_every_frame_as_an_observation(recorded, tmp_path, monkeypatch):
    minari = pytest.importorskip("minari")
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    assert main(["export", "minari", str(recorded), "-o", "hsl/frames-v0"]) == 0
    ds = minari.load_dataset("hsl/frames-v0")
    assert ds.observation_space["image"].shape == (H, W, 3)
    demos = load_set(recorded)
    for demo, ep in zip(demos, ds.iterate_episodes()):
        images = ep.observations["image"]
        n = len(ep.actions["id"])
        assert images.shape == (n + 1, H, W, 3)  # after reset, then after each action
        # Minari keeps image observations as JPEG (its default): close, not equal
        assert np.abs(images.astype(int) - np.stack(_originals(demo))).mean() < 3
        cols = [_cart_column(im) for im in images]
        assert np.allclose(cols, _expected_columns(demo), atol=3)
    assert main(["import", "minari", "hsl/frames-v0", "--program", str(REACH),
                 "-o", str(tmp_path / "back")]) == 0
    for demo, back in zip(demos, load_set(tmp_path / "back")):
        a, b = frame_files.load(demo.path), frame_files.load(back.path)
        assert b["steps"] == a["steps"]


def test_lerobot_stores_the_frames_as_a_video_stream(recorded, tmp_path):
    pq = pytest.importorskip("pyarrow.parquet")
    pytest.importorskip("imageio_ffmpeg")
    from hsl.datasets.pictures import read_video
    out = tmp_path / "le"
    assert main(["export", "lerobot", str(recorded), "-o", str(out)]) == 0
    info = json.loads((out / "meta" / "info.json").read_text())
    cam = "observation.images.main"
    feat = info["features"][cam]
    assert feat["dtype"] == "video" and feat["shape"] == [H, W, 3]
    assert feat["names"] == ["height", "width", "channels"]
    assert feat["info"]["video.codec"] in ("av1", "h264")
    assert feat["info"]["video.fps"] == info["fps"]
    assert info["video_path"] == "videos/{video_key}/chunk-{chunk_index:03d}/file-{file_index:03d}.mp4"
    data = pq.read_table(out / info["data_path"].format(chunk_index=0, file_index=0))
    assert cam not in data.column_names  # a video feature lives in videos/, not in the table
    stats = json.loads((out / "meta" / "stats.json").read_text())
    assert np.asarray(stats[cam]["mean"]).shape == (3, 1, 1)
    eps = pq.read_table(out / "meta" / "episodes" / "chunk-000" / "file-000.parquet").to_pylist()
    path = out / info["video_path"].format(video_key=cam, chunk_index=0, file_index=0)
    video = read_video(path, info["total_frames"], (H, W))
    demos = load_set(recorded)
    for demo, m in zip(demos, eps):
        a, b = (round(m[f"videos/{cam}/{k}_timestamp"] * info["fps"]) for k in ("from", "to"))
        assert (a, b) == (m["dataset_from_index"], m["dataset_to_index"])
        frames = video[a:b]
        assert len(frames) == m["length"]  # one per row: the frame its action was chosen at
        originals = np.stack(_originals(demo))[:len(frames)]
        assert np.abs(frames.astype(int) - originals).mean() < 6  # lossy, but the same picture
        cols = [_cart_column(im) for im in frames]
        assert np.allclose(cols, _expected_columns(demo)[:len(frames)], atol=3)
    assert main(["import", "lerobot", str(out), "--program", str(REACH),
                 "-o", str(tmp_path / "back")]) == 0
    for demo, back in zip(demos, load_set(tmp_path / "back")):
        a, b = frame_files.load(demo.path), frame_files.load(back.path)
        assert b["steps"] == a["steps"][:-1]  # all but the picture after the last action


def test_frames_of_some_demonstrations_only_are_a_clear_error(recorded, tmp_path, capsys):
    import shutil
    part = tmp_path / "part"
    shutil.copytree(recorded, part)
    shutil.rmtree(next(part.glob("*.frames")))
    capsys.readouterr()
    assert main(["export", "lerobot", str(part), "-o", str(tmp_path / "le")]) == 2
    err = capsys.readouterr().err
    assert "2 of 3 demonstrations have frames" in err and "Traceback" not in err
    assert "(--no-frames)" in err
    assert main(["export", "lerobot", str(part), "-o", str(tmp_path / "le"),
                 "--no-frames"]) == 0
    assert json.loads((tmp_path / "le" / "meta" / "info.json").read_text())["video_path"] is None
