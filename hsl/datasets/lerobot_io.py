"""LeRobot datasets (format v3.0: parquet tables plus JSON metadata) from and to episodes.

Written with pyarrow alone (LeRobot's own package needs torch).  Layout::

    meta/info.json                           codebase_version, fps, features, path templates
    meta/stats.json                          min, max, mean, std, count per numeric feature
    meta/hsl.json                            hsl's vocabulary: names, widths, signatures
    meta/tasks.parquet                       task_index, task
    meta/episodes/chunk-000/file-000.parquet one row per episode: length, tasks, row range
    data/chunk-000/file-000.parquet          one row per action, every episode
    videos/observation.images.main/chunk-000/file-000.mp4   the frames, where recorded

Columns per action: ``observation.state`` (what the last action returned), ``action`` (its
arguments), the standard ``timestamp``, ``frame_index``, ``episode_index``, ``index``,
``task_index``, ``next.reward``, ``next.done``, and hsl's own: ``observation.id``,
``action.id``, ``next.terminated`` and the hierarchy as ``hsl.*`` (see hsl.datasets.episodes).
Reals are float64 so that a round trip gives back the recorded numbers exactly.  Frames
(``hsl run --frames``) are the video feature ``observation.images.main`` (the robot's default
camera), one frame per row: the picture when the row's action was chosen; the picture after
the last action has no row, so LeRobot does not keep it.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Sequence

import numpy as np

from ..demos.format import write_atomic
from ..errors import DataError, HslError, UsageError
from ..files import read_bytes, read_text
from .episodes import HEADER_KEYS, EpisodeRows, Vocabulary, all_frames
from .pictures import read_video, write_video

VERSION = "v3.0"
DATA = "data/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet"
EPISODES = "meta/episodes/chunk-000/file-000.parquet"
VIDEO = "videos/{video_key}/chunk-{chunk_index:03d}/file-{file_index:03d}.mp4"
CAMERA = "observation.images.main"
VOCABULARY = "meta/hsl.json"
MAX_META_BYTES = 64 * 1024 * 1024  # one JSON metadata file
MAX_TABLE_BYTES = 2 * 1024**3  # one parquet file (LeRobot's own default is 100 MB)
FPS = 1  # actions have no fixed rate: one "frame" per action, timestamps count actions
# column -> episodes' column, dtype
COLUMNS = {"observation.state": ("obs", "float64"), "observation.id": ("obs_id", "int64"),
           "action": ("action", "float64"), "action.id": ("action_id", "int64"),
           "next.reward": ("reward", "float64"), "next.terminated": ("terminated", "bool"),
           "hsl.stack": ("stack", "int64"), "hsl.counters": ("counters", "int64"),
           "hsl.args": ("args", "float64"), "hsl.prev": ("prev", "int64"),
           "hsl.ret": ("ret", "float64"), "hsl.returns": ("returns", "bool"),
           "hsl.return_values": ("return_values", "float64"), "hsl.steps": ("steps", "float64")}


# the columns with several values per row (their features' shapes say how many)
MATRICES = {name for name, (key, _) in COLUMNS.items()
            if key in ("obs", "action", "stack", "counters", "args", "ret", "return_values",
                       "steps")}


def _pa():
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        raise UsageError("pyarrow is not installed (pip install 'hsl[datasets]')") from None
    return pa, pq


def _column(pa, values: np.ndarray, feature: dict):
    """A feature's column: shape [1] is a scalar per row (as LeRobot declares it), shape [k]
    a fixed-size list of k."""
    dtype, (width,) = feature["dtype"], feature["shape"]
    if width == 1:
        return pa.array(values.reshape(-1), type=pa.from_numpy_dtype(np.dtype(dtype)))
    flat = pa.array(values.reshape(-1).astype(dtype), type=pa.from_numpy_dtype(np.dtype(dtype)))
    return pa.FixedSizeListArray.from_arrays(flat, width)


def _tasks_table(pa, tasks: list[str]):
    """meta/tasks.parquet as LeRobot writes it with pandas: the task strings are the index
    (pandas' metadata says so), task_index the column."""
    meta = {"index_columns": ["task"], "column_indexes": [],
            "columns": [{"name": "task_index", "field_name": "task_index",
                         "pandas_type": "int64", "numpy_type": "int64", "metadata": None},
                        {"name": "task", "field_name": "task", "pandas_type": "unicode",
                         "numpy_type": "object", "metadata": None}],
            "creator": {"library": "pyarrow", "version": pa.__version__},
            "pandas_version": "2.2.0"}
    table = pa.table({"task_index": pa.array(range(len(tasks)), pa.int64()),
                      "task": pa.array(tasks, pa.string())})
    return table.replace_schema_metadata({"pandas": json.dumps(meta)})


def features(voc: Vocabulary) -> dict:
    w = voc.widths
    shapes = {"obs": w["obs"], "action": w["action"], "stack": w["stack"],
              "counters": w["counters"], "args": w["args"], "ret": w["ret"],
              "return_values": w["return_values"], "steps": w["steps"] * w["step"]}
    out = {name: {"dtype": dt, "shape": [shapes.get(key, 1)], "names": None}
           for name, (key, dt) in COLUMNS.items()}
    for name in ("timestamp",):
        out[name] = {"dtype": "float32", "shape": [1], "names": None}
    for name in ("frame_index", "episode_index", "index", "task_index"):
        out[name] = {"dtype": "int64", "shape": [1], "names": None}
    out["next.done"] = {"dtype": "bool", "shape": [1], "names": None}
    return out


def _video_feature(frames: np.ndarray, info: dict) -> dict:
    return {"dtype": "video", "shape": list(frames.shape[1:]),
            "names": ["height", "width", "channels"], "info": info}


def write(folder: str | Path, episodes: Sequence[EpisodeRows], voc: Vocabulary) -> Path:
    pa, pq = _pa()
    root = Path(folder)
    if (root / "meta" / "info.json").exists():
        raise UsageError(f"{root}: a LeRobot dataset is already there (choose another -o)")
    tasks = sorted({ep.task for ep in episodes})
    cols: dict[str, list] = {k: [] for k in COLUMNS}
    extra: dict[str, list] = {"timestamp": [], "frame_index": [], "episode_index": [],
                              "task_index": [], "next.done": []}
    frames = all_frames(episodes)
    with_frames = frames is not None
    ep_rows, start = [], 0
    for i, ep in enumerate(episodes):
        for name, (key, _) in COLUMNS.items():
            cols[name].append(ep.columns[key].reshape(ep.n, -1) if key == "steps"
                              else ep.columns[key])
        extra["frame_index"].append(np.arange(ep.n))
        extra["timestamp"].append(np.arange(ep.n, dtype=np.float32) / FPS)
        extra["episode_index"].append(np.full(ep.n, i))
        extra["task_index"].append(np.full(ep.n, tasks.index(ep.task)))
        extra["next.done"].append(ep.columns["terminated"] | ep.columns["truncated"])
        row = {"episode_index": i, "tasks": [ep.task], "length": ep.n,
               "data/chunk_index": 0, "data/file_index": 0,
               "dataset_from_index": start, "dataset_to_index": start + ep.n,
               "meta/episodes/chunk_index": 0, "meta/episodes/file_index": 0,
               "hsl/seed": ep.seed, "hsl/success": ep.success,
               "hsl/final_obs_id": ep.final_obs_id,
               "hsl/final_obs": [float(x) for x in ep.final_obs],
               "hsl/final_steps": [float(x) for x in ep.steps_after().reshape(-1)],
               "hsl/header": json.dumps({k: ep.header.get(k) for k in HEADER_KEYS},
                                        sort_keys=True)}
        if with_frames:  # the rows' frames, one after another in one video file
            row.update({f"videos/{CAMERA}/chunk_index": 0, f"videos/{CAMERA}/file_index": 0,
                        f"videos/{CAMERA}/from_timestamp": start / FPS,
                        f"videos/{CAMERA}/to_timestamp": (start + ep.n) / FPS})
        ep_rows.append(row)
        start += ep.n
    data = {name: np.concatenate(v) for name, v in cols.items()}
    data.update({k: np.concatenate(v) for k, v in extra.items()})
    data["index"] = np.arange(start)
    feats = features(voc)
    table = pa.table({k: _column(pa, data[k], feats[k]) for k in feats})
    stats = {k: _stats(data[k]) for k in feats}
    if frames is not None:
        video = np.concatenate([f[:ep.n] for f, ep in zip(frames, episodes)])
        info = write_video(root / VIDEO.format(video_key=CAMERA, chunk_index=0, file_index=0),
                           video, FPS)
        feats[CAMERA] = _video_feature(video, info)
        stats[CAMERA] = _image_stats(video)
    (root / "data" / "chunk-000").mkdir(parents=True, exist_ok=True)
    (root / "meta" / "episodes" / "chunk-000").mkdir(parents=True, exist_ok=True)
    pq.write_table(table, root / DATA.format(chunk_index=0, file_index=0))
    pq.write_table(pa.Table.from_pylist(ep_rows), root / EPISODES)
    pq.write_table(_tasks_table(pa, tasks), root / "meta" / "tasks.parquet")
    info = {"codebase_version": VERSION, "robot_type": voc.robot or None,
            "total_episodes": len(episodes), "total_frames": start, "total_tasks": len(tasks),
            "chunks_size": 1000, "data_files_size_in_mb": 100, "video_files_size_in_mb": 500,
            "fps": FPS, "splits": {"train": f"0:{len(episodes)}"}, "data_path": DATA,
            "video_path": VIDEO if with_frames else None, "features": feats}
    # the vocabulary in a file of its own: LeRobot drops keys of info.json it does not know
    write_atomic(root / VOCABULARY, json.dumps(voc.to_json(), indent=1).encode())
    write_atomic(root / "meta" / "stats.json", json.dumps(stats, indent=1).encode())
    write_atomic(root / "meta" / "info.json", json.dumps(info, indent=1).encode())
    return root


def _stats(v: np.ndarray) -> dict:
    x = v.astype(np.float64).reshape(len(v), -1)
    return {"min": x.min(0).tolist(), "max": x.max(0).tolist(), "mean": x.mean(0).tolist(),
            "std": x.std(0).tolist(), "count": [len(x)]}


def _image_stats(frames: np.ndarray) -> dict:
    """Per channel, of values scaled to [0, 1], shaped (3, 1, 1) as LeRobot keeps them."""
    x = frames.reshape(-1, 3).astype(np.float64) / 255.0
    def shaped(a):
        return [[[float(c)]] for c in a]
    return {"min": shaped(x.min(0)), "max": shaped(x.max(0)), "mean": shaped(x.mean(0)),
            "std": shaped(x.std(0)), "count": [len(frames)]}


def _frames(root: Path, info: dict, eps_meta: list[dict]) -> list[np.ndarray | None]:
    """Each episode's rows' frames from the camera stream hsl writes (None: no stream)."""
    feat = info.get("features", {}).get(CAMERA)
    if not feat or feat.get("dtype") != "video" or not info.get("video_path"):
        return [None] * len(eps_meta)
    fps = float(feat.get("info", {}).get("video.fps", info.get("fps", FPS)))
    h, w = (int(x) for x in feat["shape"][:2])
    files: dict[tuple, np.ndarray] = {}
    out: list[np.ndarray | None] = []
    try:
        spans = [(int(m[f"videos/{CAMERA}/chunk_index"]), int(m[f"videos/{CAMERA}/file_index"]),
                  round(m[f"videos/{CAMERA}/from_timestamp"] * fps),
                  round(m[f"videos/{CAMERA}/to_timestamp"] * fps)) for m in eps_meta]
    except (KeyError, TypeError, ValueError) as e:
        raise DataError(f"{root}: episodes metadata lacks the video fields ({e})") from None
    ends: dict[tuple, int] = {}
    for c, f, _, b in spans:
        ends[c, f] = max(ends.get((c, f), 0), b)
    for c, f, a, b in spans:
        if (c, f) not in files:
            path = _inside(root, info["video_path"].format(video_key=CAMERA, chunk_index=c,
                                                           file_index=f))
            files[c, f] = read_video(path, ends[c, f], (h, w))
        out.append(files[c, f][a:b])
    return out


def _inside(root: Path, relative: str) -> Path:
    """A file the metadata names, refused unless it is inside the dataset's folder."""
    path = root / relative
    if root.resolve() not in path.resolve().parents:
        raise DataError(f"{root}: the metadata names {relative[:100]!r}, outside the dataset")
    if path.exists() and not path.is_file():  # a FIFO, a device: ffmpeg would wait or not end
        raise DataError(f"{path}: not a regular file")
    return path


def read(folder: str | Path) -> tuple[list[EpisodeRows], Vocabulary]:
    """Episodes of a LeRobot v3 dataset; one recorded elsewhere (``observation.state`` and
    ``action`` only) has no hierarchy: its vocabulary names no action or skill."""
    root = Path(folder)
    pa, _ = _pa()
    try:
        info = _read_info(root)
        ours = (root / VOCABULARY).is_file()
        data, eps_meta, tasks = _read_tables(root)
        voc = _vocabulary(root, info, ours)
        frames = _frames(root, info, eps_meta) if ours else [None] * len(eps_meta)
        return [_episode(root, m, data, tasks, ours, f) for m, f in zip(eps_meta, frames)], voc
    except (KeyError, IndexError, TypeError, ValueError, AttributeError, OverflowError,
            pa.ArrowException) as e:  # downloaded files: whatever they hold is bad data
        raise DataError(f"{root}: not a readable LeRobot dataset ({type(e).__name__}: "
                        f"{str(e)[:200]})") from None


def _read_info(root: Path) -> dict:
    try:
        info = json.loads(read_text(root / "meta" / "info.json", MAX_META_BYTES, "metadata file"))
    except (HslError, ValueError, RecursionError) as e:
        raise DataError(f"{root}: not a LeRobot dataset (meta/info.json: {e})") from None
    if not isinstance(info, dict) or not str(info.get("codebase_version", "")).startswith("v3"):
        version = info.get("codebase_version") if isinstance(info, dict) else None
        raise DataError(f"{root}: LeRobot format {version} is not "
                        "supported (this hsl reads v3.x)")
    return info


def _read_tables(root: Path) -> tuple[dict[str, np.ndarray], list[dict], dict[int, str]]:
    """The data columns hsl reads, the episodes' metadata rows and the task strings."""
    pa, pq = _pa()
    files = sorted((root / "data").glob("chunk-*/file-*.parquet"))
    try:
        table = pa.concat_tables([_table(pa, pq, f) for f in files]) if files else None
        if table is None or not table.num_rows:
            raise DataError(f"{root}: no data files")
        data = {name: _array(table.column(name).to_pylist(), f"{root}: column {name}")
                for name in table.column_names
                if name in COLUMNS or name in ("episode_index", "task_index", "next.done")}
        if "episode_index" not in data:
            raise DataError(f"{root}: the data has no episode_index column")
        for name in MATRICES & set(data):  # a feature of shape [1] is a scalar column
            if data[name].ndim == 1:
                data[name] = data[name].reshape(-1, 1)
        eps_meta = _table(pa, pq, sorted((root / "meta" / "episodes").glob("*/*.parquet"))[0])\
            .to_pylist()
        tasks = dict(zip(*[_table(pa, pq, root / "meta" / "tasks.parquet").column(c).to_pylist()
                           for c in ("task_index", "task")]))
    except (OSError, IndexError, KeyError, pa.ArrowException) as e:
        raise DataError(f"{root}: not a readable LeRobot dataset ({e})") from None
    return data, eps_meta, tasks


def _table(pa, pq, path: Path):
    """One parquet table, read by the bounded reader (a FIFO or a device is refused)."""
    return pq.read_table(pa.BufferReader(read_bytes(path, MAX_TABLE_BYTES, "parquet file")))


def _array(rows: list, where: str) -> np.ndarray:
    """A column's rows as one array; rows of different lengths are no feature of one shape."""
    try:
        out = np.asarray(rows)
    except ValueError:
        raise DataError(f"{where}: rows of different lengths") from None
    if out.dtype == object:
        raise DataError(f"{where}: rows of different lengths or types")
    return out


def _vocabulary(root: Path, info: dict, ours: bool) -> Vocabulary:
    if ours:
        try:
            return Vocabulary.from_json(json.loads(read_text(root / VOCABULARY, MAX_META_BYTES,
                                                             "metadata file")))
        except (HslError, ValueError, RecursionError) as e:
            raise DataError(f"{root / VOCABULARY}: not readable ({e})") from None
    try:
        return Vocabulary([], [], [], {k: int(info["features"][name]["shape"][0])
                                       for k, name in (("obs", "observation.state"),
                                                       ("action", "action"))})
    except (KeyError, TypeError, ValueError, IndexError):
        raise DataError(f"{root}: this LeRobot dataset has no 1-D observation.state and "
                        "action features: hsl imports only those") from None


def _episode(root: Path, m: dict, data: dict[str, np.ndarray], tasks: dict[int, str],
             ours: bool, frames) -> EpisodeRows:
    rows = data["episode_index"] == m["episode_index"]
    n = int(rows.sum())
    if not n:
        raise DataError(f"{root}: episode {m['episode_index']} has no rows in the data")
    cols = {key: data[name][rows] for name, (key, _) in COLUMNS.items() if name in data}
    cols.setdefault("action_id", np.zeros(n, np.int64))
    cols.setdefault("obs_id", np.zeros(n, np.int64))
    cols.setdefault("reward", np.zeros(n))
    done = data["next.done"][rows] if "next.done" in data else np.eye(n, dtype=bool)[-1]
    cols.setdefault("terminated", done)
    cols["truncated"] = done & ~cols["terminated"]
    task = tasks.get(int(data["task_index"][rows][0]), "") if "task_index" in data else ""
    final = np.asarray(m.get("hsl/final_obs") or cols["obs"][-1])
    try:
        header = json.loads(m["hsl/header"]) if ours and m.get("hsl/header") else {}
    except ValueError as e:
        raise DataError(f"{root}: episode {m['episode_index']}: malformed hsl/header "
                        f"({e})") from None
    steps = np.asarray(m["hsl/final_steps"]) if ours and m.get("hsl/final_steps") else None
    return EpisodeRows(cols, int(m.get("hsl/final_obs_id", 0)), final, task, m.get("hsl/seed"),
                   bool(m.get("hsl/success", done[-1])), steps, header, frames)
