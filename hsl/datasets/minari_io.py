"""Minari datasets (gymnasium's offline-RL format) from and to action-level episodes.

Observations and actions are Dict spaces: ``{"id", "values"}`` (which action's returns, -1:
none yet; plus ``"image"``, the frame, where the demonstrations have frames) and ``{"id",
"args"}``.  The hierarchy goes into the per-step ``infos``: Minari stores N + 1 per episode,
and ``infos[t]`` belongs with ``observations[t]``, how action ``t`` was chosen; ``infos[N]``
holds the steps after the last action (its other fields repeat the last action's).  The
vocabulary and each episode's header are in the dataset's description metadata as JSON.  For a robot backed by a
gymnasium environment the environment spec is recorded, so ``recover_environment()`` works.
"""

from __future__ import annotations

import importlib
import json
import warnings
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from ..errors import DataError, UsageError
from .episodes import EpisodeRows, Vocabulary, all_frames

HIER = ("stack", "counters", "args", "prev", "ret", "returns", "return_values", "steps")
MARK = "hsl-vocabulary:"
MAX_FILES = 100_000  # in one dataset's folder


def _need():
    try:
        import gymnasium
        import minari
        import pyarrow  # noqa: F401  (Minari writes its files with it, imported only then)
    except ImportError as e:
        what = "pyarrow" if "pyarrow" in str(e) else "Minari"
        raise UsageError(f"{what} is not installed (pip install 'hsl[datasets]')") from None
    return minari, gymnasium


def _spaces(voc: Vocabulary, image: tuple | None):
    from gymnasium import spaces
    k, w = len(voc.actions), voc.widths
    obs = {"id": spaces.Discrete(k + 1, start=-1),
           "values": spaces.Box(-np.inf, np.inf, (w["obs"],), np.float64)}
    if image is not None:
        obs["image"] = spaces.Box(0, 255, image, np.uint8)
    act = spaces.Dict({"id": spaces.Discrete(k),
                       "args": spaces.Box(-np.inf, np.inf, (w["action"],), np.float64)})
    return spaces.Dict(obs), act


def env_spec(gym_env: dict | str | None):
    """The gymnasium EnvSpec of a robot's environment: an id (``module:id`` imports the module
    that registers it) or ``{id, entry_point, kwargs}``."""
    if not gym_env:
        return None
    _, gymnasium = _need()
    from gymnasium.envs.registration import EnvSpec
    d: dict[str, Any] = {"id": gym_env} if isinstance(gym_env, str) else dict(gym_env)
    module, _, d["id"] = str(d.get("id", "")).rpartition(":")
    if module:  # "package.module:Name-v0", as gymnasium.make takes it: importing registers it
        try:
            importlib.import_module(module)
        except ImportError as e:
            raise UsageError(f"gymnasium environment {module}:{d['id']}: cannot import "
                             f"{module} ({e})") from None
    try:
        spec = gymnasium.spec(d["id"])
    except gymnasium.error.Error:
        if "entry_point" not in d:
            raise UsageError(f"gymnasium environment {d['id']} is not registered (install "
                             "the package that registers it, or give its entry_point)") from None
        return EnvSpec(d["id"], entry_point=d["entry_point"], kwargs=dict(d.get("kwargs", {})))
    if not d.get("kwargs"):
        return spec
    return EnvSpec(spec.id, entry_point=spec.entry_point, kwargs={**spec.kwargs, **d["kwargs"]},
                   max_episode_steps=spec.max_episode_steps)


def write(name: str, episodes: Sequence[EpisodeRows], voc: Vocabulary, *, gym_env=None,
          description: str = "") -> Path:
    """Create Minari dataset ``name`` (under $MINARI_DATASETS_PATH) from the episodes."""
    minari, _ = _need()
    from minari.data_collector.episode_buffer import EpisodeBuffer
    frames = all_frames(episodes)
    image = frames[0].shape[1:] if frames is not None else None
    obs_space, act_space = _spaces(voc, image)
    buffers = []
    for i, ep in enumerate(episodes):
        c = ep.columns
        obs = {"id": np.append(c["obs_id"], ep.final_obs_id).astype(np.int64),
               "values": np.vstack([c["obs"].reshape(ep.n, -1), ep.final_obs.reshape(1, -1)])}
        if frames is not None:
            obs["image"] = frames[i]
        # 2-D even for one value per step: Minari's arrow storage cannot decode 0-d infos
        infos = {k: np.concatenate([c[k], c[k][-1:]]).reshape(ep.n + 1, -1) for k in HIER}
        infos["steps"][-1] = ep.steps_after().reshape(-1)
        buffers.append(EpisodeBuffer(
            id=i, seed=ep.seed, observations=obs,
            actions={"id": c["action_id"].astype(np.int64),
                     "args": c["action"].reshape(ep.n, -1)},
            rewards=list(c["reward"]), terminations=list(c["terminated"]),
            truncations=list(c["truncated"]), infos=infos))
    meta = json.dumps({**voc.to_json(), "episodes": [ep.header for ep in episodes],
                       "success": [ep.success for ep in episodes]}, separators=(",", ":"))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # advice on optional metadata
        try:
            ds = minari.create_dataset_from_buffers(
                name, buffers, env=env_spec(gym_env), observation_space=obs_space,
                action_space=act_space, algorithm_name="hsl demonstrations", author="hsl",
                data_format="arrow",
                description=(description + "\n\n" if description else "") + MARK + meta)
        except ValueError as e:
            raise UsageError(f"minari dataset {name}: {e}") from None
    return Path(ds.spec.data_path).parent


def read(name: str) -> tuple[list[EpisodeRows], Vocabulary]:
    """Episodes and vocabulary of a local Minari dataset; one recorded elsewhere (flat Box
    spaces) has no hierarchy: its vocabulary names no action or skill."""
    minari, _ = _need()
    import pyarrow as pa
    try:
        return _read(minari, name)
    except (OSError, KeyError, IndexError, TypeError, ValueError, AttributeError,
            OverflowError, pa.ArrowException) as e:  # downloaded files: bad data
        raise DataError(f"minari dataset {name}: not readable ({type(e).__name__}: "
                        f"{str(e)[:200]})") from None


def _only_files(name: str) -> None:
    """Refuse a dataset whose folder holds anything but files and folders (a FIFO would block
    Minari's reader, a device would never end): it is downloaded data."""
    from minari.storage.datasets_root_dir import get_dataset_path
    root = get_dataset_path(name)
    for k, p in enumerate(root.rglob("*") if root.is_dir() else ()):
        if k > MAX_FILES:
            raise DataError(f"minari dataset {name}: more than {MAX_FILES:,} files")
        if not (p.is_file() or p.is_dir()):
            raise DataError(f"minari dataset {name}: {p.relative_to(root)} is not a regular "
                            "file")


def _read(minari, name: str) -> tuple[list[EpisodeRows], Vocabulary]:
    _only_files(name)
    try:
        ds = minari.load_dataset(name)
    except (FileNotFoundError, ValueError, KeyError) as e:
        raise DataError(f"minari dataset {name}: {e}") from None
    text = str(ds.storage.metadata.get("description") or "")
    try:
        meta = json.loads(text.split(MARK, 1)[1]) if MARK in text else None
    except ValueError as e:
        raise DataError(f"minari dataset {name}: malformed hsl metadata ({e})") from None
    voc = Vocabulary.from_json(meta) if meta else _foreign_vocabulary(ds)
    episodes = []
    for j, ep in enumerate(ds.iterate_episodes()):
        obs, act = ep.observations, ep.actions
        if meta is None:  # a flat Box dataset recorded elsewhere: one action, the obs values
            obs = {"id": np.zeros(len(obs), np.int64), "values": np.asarray(obs)}
            act = {"id": np.zeros(len(act), np.int64), "args": np.asarray(act)}
        n = len(act["id"])
        cols = {"action_id": np.asarray(act["id"]), "action": np.asarray(act["args"]),
                "obs_id": np.asarray(obs["id"][:n]), "obs": np.asarray(obs["values"][:n]),
                "reward": np.asarray(ep.rewards), "terminated": np.asarray(ep.terminations),
                "truncated": np.asarray(ep.truncations)}
        header, final_steps = {}, None
        if meta is not None:
            try:
                cols.update({k: np.asarray(ep.infos[k][:n]) for k in HIER})
                final_steps = np.asarray(ep.infos["steps"][n])
                header = dict(meta["episodes"][j])
                success = bool(meta["success"][j])
            except (KeyError, IndexError, TypeError, ValueError) as err:
                raise DataError(f"minari dataset {name}: episode {j}: incomplete hsl "
                                f"fields ({err})") from None
            for k in ("prev", "returns"):
                cols[k] = cols[k].reshape(n)
        else:
            success = bool(cols["terminated"][-1])
        frames = np.asarray(obs["image"]) if isinstance(obs, dict) and "image" in obs else None
        episodes.append(EpisodeRows(cols, int(obs["id"][n]), np.asarray(obs["values"][n]),
                                str(header.get("task", name)), header.get("seed"), success,
                                final_steps, header, frames))
    return episodes, voc


def _foreign_vocabulary(ds) -> Vocabulary:
    from gymnasium import spaces
    flat = [isinstance(s, spaces.Box) and len(s.shape) == 1
            for s in (ds.action_space, ds.observation_space)]
    if not all(flat):
        raise DataError("this Minari dataset was not written by hsl and its observation and "
                        "action spaces are not flat boxes: hsl can import such a dataset only "
                        f"as rows of numbers (observation space {ds.observation_space}, "
                        f"action space {ds.action_space})")
    return Vocabulary([], [], [], {"action": ds.action_space.shape[0],
                                   "obs": ds.observation_space.shape[0]})

