"""Minari datasets (gymnasium's offline-RL format) from and to action-level episodes.

Observations and actions are Dict spaces: ``{"id", "values"}`` (which action's returns, -1:
none yet) and ``{"id", "args"}``; the hierarchy goes into the per-step ``infos`` (Minari
stores N+1 infos per episode, one for the reset; the reset's row repeats the first action's).
The vocabulary is in the dataset's description metadata as JSON.  For a robot backed by a
gymnasium environment the environment spec is recorded, so ``recover_environment()`` works.
"""

from __future__ import annotations

import importlib
import json
import warnings
from pathlib import Path
from typing import Sequence

import numpy as np

from ..errors import DataError, UsageError
from .episodes import Episode, Vocabulary

HIER = ("stack", "counters", "args", "prev", "ret", "returns", "return_values")
MARK = "hsl-vocabulary:"


def _need():
    try:
        import gymnasium
        import minari
    except ImportError:
        raise UsageError("Minari is not installed (pip install 'hsl[datasets]')") from None
    return minari, gymnasium


def _spaces(voc: Vocabulary):
    from gymnasium import spaces
    k, w = len(voc.actions), voc.widths
    obs = spaces.Dict({"id": spaces.Discrete(k + 1, start=-1),
                       "values": spaces.Box(-np.inf, np.inf, (w["obs"],), np.float64)})
    act = spaces.Dict({"id": spaces.Discrete(k),
                       "args": spaces.Box(-np.inf, np.inf, (w["action"],), np.float64)})
    return obs, act


def env_spec(gym_env: dict | str | None):
    """The gymnasium EnvSpec of a robot's environment: an id (``module:id`` imports the module
    that registers it) or ``{id, entry_point, kwargs}``."""
    if not gym_env:
        return None
    _, gymnasium = _need()
    from gymnasium.envs.registration import EnvSpec
    d = {"id": gym_env} if isinstance(gym_env, str) else dict(gym_env)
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


def write(name: str, episodes: Sequence[Episode], voc: Vocabulary, *, gym_env=None,
          description: str = "") -> Path:
    """Create Minari dataset ``name`` (under $MINARI_DATASETS_PATH) from the episodes."""
    minari, _ = _need()
    from minari.data_collector.episode_buffer import EpisodeBuffer
    obs_space, act_space = _spaces(voc)
    buffers = []
    for i, ep in enumerate(episodes):
        c = ep.columns
        obs_id = np.append(c["obs_id"], ep.final_obs_id).astype(np.int64)
        obs_val = np.vstack([c["obs"].reshape(ep.n, -1), ep.final_obs.reshape(1, -1)])
        # 2-D even for one value per step: Minari's arrow storage cannot decode 0-d infos
        infos = {k: np.concatenate([c[k][:1], c[k]]).reshape(ep.n + 1, -1) for k in HIER}
        buffers.append(EpisodeBuffer(
            id=i, seed=ep.seed, observations={"id": obs_id, "values": obs_val},
            actions={"id": c["action_id"].astype(np.int64),
                     "args": c["action"].reshape(ep.n, -1)},
            rewards=list(c["reward"]), terminations=list(c["terminated"]),
            truncations=list(c["truncated"]), infos=infos))
    meta = json.dumps({**voc.to_json(), "tasks": [ep.task for ep in episodes],
                       "success": [ep.success for ep in episodes],
                       "seeds": [ep.seed for ep in episodes]}, separators=(",", ":"))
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


def read(name: str, action: str | None = None) -> tuple[list[Episode], Vocabulary]:
    """Episodes and vocabulary of a local Minari dataset; one recorded elsewhere (flat Box
    spaces) is read as calls of ``action`` returning the observation."""
    minari, _ = _need()
    try:
        ds = minari.load_dataset(name)
    except (FileNotFoundError, ValueError) as e:
        raise DataError(f"minari dataset {name}: {e}") from None
    text = str(ds.storage.metadata.get("description") or "")
    meta = json.loads(text.split(MARK, 1)[1]) if MARK in text else None
    voc = Vocabulary.from_json(meta) if meta else _foreign_vocabulary(ds, action)
    episodes = []
    for j, e in enumerate(ds.iterate_episodes()):
        obs, act = e.observations, e.actions
        if meta is None:  # a flat Box dataset recorded elsewhere: one action, the obs values
            obs = {"id": np.zeros(len(obs), np.int64), "values": np.asarray(obs)}
            act = {"id": np.zeros(len(act), np.int64), "args": np.asarray(act)}
        n = len(act["id"])
        cols = {"action_id": np.asarray(act["id"]), "action": np.asarray(act["args"]),
                "obs_id": np.asarray(obs["id"][:n]), "obs": np.asarray(obs["values"][:n]),
                "reward": np.asarray(e.rewards), "terminated": np.asarray(e.terminations),
                "truncated": np.asarray(e.truncations)}
        if meta is not None:
            cols.update({k: np.asarray(e.infos[k][1:]) for k in HIER})
            for k in ("prev", "returns"):
                cols[k] = cols[k].reshape(n)
        task = meta["tasks"][j] if meta else name
        success = bool(meta["success"][j]) if meta else bool(cols["terminated"][-1])
        seed = meta["seeds"][j] if meta else None
        episodes.append(Episode(cols, int(obs["id"][n]), np.asarray(obs["values"][n]), task,
                                seed, success))
    return episodes, voc


def _foreign_vocabulary(ds, action) -> Vocabulary:
    from gymnasium import spaces
    if not (isinstance(ds.action_space, spaces.Box) and
            isinstance(ds.observation_space, spaces.Box)):
        raise DataError("this Minari dataset's spaces are not flat boxes: give it the "
                        "layout hsl writes (an observation and action Dict of id and values)")
    if not action:
        raise UsageError("this Minari dataset was not written by hsl: name the sketch's "
                         "action its actions are (--action NAME)")
    return Vocabulary([action], [], [], {"action": ds.action_space.shape[0],
                                      "obs": ds.observation_space.shape[0]})

