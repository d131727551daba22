"""The transfer paper's own trained agent, run in hsl's simulator: does it solve pick and place?

The paper's repository publishes TensorFlow checkpoints of its two-level HAC agent.  This script
reads one without TensorFlow (a tensor bundle: an SSTable ``.index`` of ``BundleEntryProto``s
over raw little-endian tensors in ``.data-00000-of-00001``, every tensor's masked CRC32C
checked), rebuilds the two networks of its code and runs its test episode, greedy, on
gymnasium-robotics' FetchPickAndPlace-v4 or FetchPush-v4 (the 25-number observation of gym's
v1), held-out seeds from ``hsl.seeds.EVAL_SEED``:

* action level (``baselineDDPG.py``, main network): OpenAI baselines' DDPG actor, 3 x 256 ReLU,
  inputs ``clip((x - mean) / std, -5, 5)`` of the state and of the subgoal by its o_stats and
  g_stats, output ``tanh`` (the action bounds are 1);
* subgoal level (``actor.py``, the TARGET network as the code's ``use_target`` says): 3 x 64
  ReLU on the raw state and end goal (its normalisers are stored but unused), output
  ``tanh(x) * half-range + centre`` of the box x 1.05-1.55, y 0.4-1.1, z 0.4-1.1;
* an episode (``layer.py``'s ``train`` in test mode): Top proposes a subgoal, the action level
  acts until the cube (clipped into the box) is within 5 cm of it, 10 actions, or the
  episode's 50; Top proposes again until 50 actions or until ``check_goals`` says both levels'
  goals are reached (it stops at the first level not reached, so the end goal counts only when
  the current subgoal is reached too): that is the code's test success.

Printed: the code's success, the cube within 5 cm of the goal at the last action and at any
action, split by goals on the table (z < 0.45) and in the air; Top's subgoal heights on air
goals and how saturated its tanh is; the normalisers' statistics.  ``--lower-only`` runs the
action level alone with the end goal as its subgoal for all 50 actions; ``--lower CKPT`` takes
the action level from another checkpoint (the repository's lower-level-only one).

    nice -n 19 python bench/paper_checkpoint.py CKPT [--env pick|push] [--episodes 200]
        [--lower-only] [--lower CKPT] [--list]

CKPT is a checkpoint prefix of the paper's repository, e.g. its
HAC/tl_models/full_model/FetchPickAndPlace-v1/HAC.ckpt-109 (both levels after 5,500 episodes)
or HAC/tl_models/full_model/FetchPush-v1/HAC.ckpt-43 (push, 2,200 episodes).  Never commit
the checkpoints or weights converted from them.
"""

from __future__ import annotations

import argparse
import struct
import sys
import time
from pathlib import Path

import numpy as np

MAGIC = 0xDB4775248B80FB57  # an SSTable footer's last 8 bytes
DTYPES = {1: "<f4", 2: "<f8", 3: "<i4", 9: "<i8"}  # TensorFlow's DataType: float, double, ...
ENVS = {"pick": "FetchPickAndPlace-v4", "push": "FetchPush-v4"}
AIR = 0.45  # a goal centre above this is in the air (a resting cube's centre: 0.425 m)
THRESHOLD = 0.05  # init_runs.py: end goal and subgoal thresholds
BOX = np.array([[1.05, 1.55], [0.4, 1.1], [0.4, 1.1]])  # init_runs.py: subgoal_bounds
MAX_ACTIONS, TIME_SCALE = 50, 10  # run.py: FLAGS.max_actions, FLAGS.time_scale
NORM_CLIP = 5.0  # baselineDDPG.py: norm_clip


class CheckpointError(Exception):
    """A checkpoint this reader cannot read faithfully."""


# ---- reading a tensor bundle ----------------------------------------------------------------

def _varint(buf: bytes, i: int) -> tuple[int, int]:
    value = shift = 0
    while True:
        if i >= len(buf):
            raise CheckpointError("a varint runs past its buffer")
        byte = buf[i]
        i += 1
        value |= (byte & 0x7F) << shift
        shift += 7
        if byte < 0x80:
            return value, i


def _block(table: bytes, handle: bytes) -> list[tuple[bytes, bytes]]:
    """The (key, value) entries of the block a BlockHandle (two varints) points at."""
    offset, i = _varint(handle, 0)
    size, _ = _varint(handle, i)
    if offset + size + 5 > len(table):
        raise CheckpointError("a block handle points past the end of the index")
    if table[offset + size] != 0:  # the trailer's type byte: 0 = stored, 1 = snappy
        raise CheckpointError(f"block at {offset} is compressed (type {table[offset + size]})")
    data = table[offset:offset + size]
    restarts = struct.unpack_from("<I", data, size - 4)[0]
    end = size - 4 - 4 * restarts  # entries stop where the restart offsets begin
    entries, key, i = [], b"", 0
    while i < end:  # each key shares a prefix with the one before (reset at restart points)
        shared, i = _varint(data, i)
        unshared, i = _varint(data, i)
        length, i = _varint(data, i)
        key = key[:shared] + data[i:i + unshared]
        i += unshared
        entries.append((key, data[i:i + length]))
        i += length
    return entries


def sstable(table: bytes) -> list[tuple[bytes, bytes]]:
    """Every (key, value) of a LevelDB-format table, in key order."""
    if len(table) < 48 or struct.unpack_from("<Q", table, len(table) - 8)[0] != MAGIC:
        raise CheckpointError("not an SSTable (no footer magic)")
    footer = table[-48:]
    _, i = _varint(footer, 0)  # the metaindex handle: offset, size (unused)
    _, i = _varint(footer, i)
    return [entry for _, handle in _block(table, footer[i:])
            for entry in _block(table, handle)]


def _fields(msg: bytes) -> dict[int, list]:
    """A protobuf message's fields by number (varints as ints, the rest as bytes)."""
    out: dict[int, list] = {}
    i = 0
    while i < len(msg):
        tag, i = _varint(msg, i)
        wire = tag & 7
        if wire == 0:
            value, i = _varint(msg, i)
        elif wire == 2:
            n, i = _varint(msg, i)
            value, i = msg[i:i + n], i + n
        elif wire in (1, 5):
            n = 8 if wire == 1 else 4
            value, i = int.from_bytes(msg[i:i + n], "little"), i + n
        else:
            raise CheckpointError(f"protobuf wire type {wire} is not expected here")
        out.setdefault(tag >> 3, []).append(value)
    return out


def bundle_entry(value: bytes) -> dict:
    """A BundleEntryProto: dtype 1, shape 2 (dims 2, each size 1), shard_id 3, offset 4,
    size 5, crc32c 6 (fixed32), slices 7 (partitioned variables: not supported)."""
    f = _fields(value)
    if 7 in f:
        raise CheckpointError("a sliced (partitioned) tensor")
    dims = _fields(f[2][0]).get(2, []) if 2 in f else []
    return {"dtype": f.get(1, [0])[0], "shape": tuple(_fields(d).get(1, [0])[0] for d in dims),
            "shard": f.get(3, [0])[0], "offset": f.get(4, [0])[0], "size": f.get(5, [0])[0],
            "crc": f.get(6, [None])[0]}


def _crc32c_table() -> list[int]:
    table = []
    for n in range(256):
        c = n
        for _ in range(8):
            c = (c >> 1) ^ 0x82F63B78 if c & 1 else c >> 1
        table.append(c)
    return table


_CRC = _crc32c_table()


def crc32c(data: bytes) -> int:
    c = 0xFFFFFFFF
    for byte in data:
        c = _CRC[(c ^ byte) & 0xFF] ^ (c >> 8)
    return c ^ 0xFFFFFFFF


def masked(crc: int) -> int:
    """LevelDB's and TensorFlow's mask of a stored CRC."""
    return ((((crc >> 15) | (crc << 17)) & 0xFFFFFFFF) + 0xA282EAD8) & 0xFFFFFFFF


def read_checkpoint(prefix: str | Path) -> dict[str, np.ndarray]:
    """Every tensor of a single-shard TensorFlow V2 checkpoint, by variable name."""
    prefix = str(prefix)
    try:
        table = Path(prefix + ".index").read_bytes()
        data = Path(prefix + ".data-00000-of-00001").read_bytes()
    except OSError as e:
        raise CheckpointError(f"cannot read the checkpoint {prefix}: {e.strerror}") from None
    entries = sstable(table)
    header = _fields(entries[0][1]) if entries and entries[0][0] == b"" else None
    if header is None or header.get(1, [1])[0] != 1 or header.get(2, [0])[0] != 0:
        raise CheckpointError("the bundle header is missing or not one little-endian shard")
    tensors = {}
    for key, value in entries[1:]:
        e = bundle_entry(value)
        if e["dtype"] not in DTYPES:
            raise CheckpointError(f"{key.decode()}: dtype {e['dtype']} is not supported")
        raw = data[e["offset"]:e["offset"] + e["size"]]
        if len(raw) != e["size"] or (e["crc"] is not None and masked(crc32c(raw)) != e["crc"]):
            raise CheckpointError(f"{key.decode()}: its bytes do not match the stored checksum")
        tensors[key.decode()] = np.frombuffer(raw, DTYPES[e["dtype"]]).reshape(e["shape"])
    return tensors


# ---- the two networks, as the paper's code builds them --------------------------------------

def _mlp(x: np.ndarray, layers: list[tuple[np.ndarray, np.ndarray]]) -> np.ndarray:
    """Dense layers with ReLU between them; the last layer's output before its tanh."""
    for k, (w, b) in enumerate(layers):
        x = x @ w + b
        if k < len(layers) - 1:
            x = np.maximum(x, 0.0)
    return x


def _need(ck: dict, names: list[str], what: str) -> list[np.ndarray]:
    missing = [n for n in names if n not in ck]
    if missing:
        raise CheckpointError(f"no {what} in this checkpoint (missing {missing[0]})")
    return [ck[n].astype(np.float64) for n in names]


class ActionLevel:
    """baselineDDPG.py's actor: DDPG_layer_0/main/pi/_0.._3 over the normalised state and goal."""

    def __init__(self, ck: dict):
        s = "DDPG_layer_0/"
        self.layers = [tuple(_need(ck, [f"{s}main/pi/_{k}/kernel", f"{s}main/pi/_{k}/bias"],
                                   "action level")) for k in range(4)]
        self.o_mean, self.o_std, self.g_mean, self.g_std = _need(
            ck, [s + "o_stats/mean", s + "o_stats/std", s + "g_stats/mean", s + "g_stats/std"],
            "action level normaliser")

    def __call__(self, state: np.ndarray, goal: np.ndarray) -> np.ndarray:
        o = np.clip((state - self.o_mean) / self.o_std, -NORM_CLIP, NORM_CLIP)
        g = np.clip((goal - self.g_mean) / self.g_std, -NORM_CLIP, NORM_CLIP)
        return np.tanh(_mlp(np.concatenate([o, g]), self.layers))  # max_u = 1, offset 0


class SubgoalLevel:
    """actor.py's target network, actor_1_target_fc_1.._4, on the raw state and end goal."""

    def __init__(self, ck: dict):
        self.layers = [tuple(_need(ck, [f"actor_1_target_fc_{k}/weights",
                                        f"actor_1_target_fc_{k}/biases"], "subgoal level"))
                       for k in range(1, 5)]
        self.half = (BOX[:, 1] - BOX[:, 0]) / 2
        self.centre = BOX[:, 1] - self.half

    def pre_tanh(self, state: np.ndarray, goal: np.ndarray) -> np.ndarray:
        return _mlp(np.concatenate([state, goal]), self.layers)

    def __call__(self, state: np.ndarray, goal: np.ndarray) -> np.ndarray:
        return np.tanh(self.pre_tanh(state, goal)) * self.half + self.centre


# ---- the test episode of the paper's code ----------------------------------------------------

def _near(a: np.ndarray, b: np.ndarray) -> bool:
    return bool(np.linalg.norm(a - b) <= THRESHOLD)


def paper_episode(env, seed: int, low: ActionLevel, top: SubgoalLevel | None) -> dict:
    """One greedy test episode; with ``top`` None the end goal is the action level's subgoal
    for all 50 actions."""
    obs, _ = env.reset(seed=seed)
    state, goal = obs["observation"], obs["desired_goal"]
    out = {"goal_z": float(goal[2]), "subgoals": [], "pre_tanh": [], "reached_any": False,
           "success": False, "cube_top": float(state[5])}
    steps = 0
    while steps < MAX_ACTIONS:
        if top is None:
            subgoal = goal
        else:
            subgoal = top(state, goal)
            out["subgoals"].append(subgoal)
            out["pre_tanh"].append(top.pre_tanh(state, goal))
        for _ in range(MAX_ACTIONS if top is None else TIME_SCALE):
            obs, *_ = env.step(low(state, subgoal))
            state, steps = obs["observation"], steps + 1
            cube = state[3:6]
            out["reached_any"] |= _near(cube, goal)
            out["cube_top"] = max(out["cube_top"], float(cube[2]))
            sub_ok = _near(np.clip(cube, BOX[:, 0], BOX[:, 1]), subgoal)  # project_state_to_subgoal
            out["success"] = top is not None and sub_ok and _near(cube, goal)  # check_goals
            if (top is not None and sub_ok) or steps >= MAX_ACTIONS:
                break
        if out["success"]:
            break
    out["reached_end"], out["cube_z"] = _near(state[3:6], goal), float(state[5])
    return out


def make_env(name: str):
    from hsl.robots.fetch.compat import patch_gymnasium_robotics
    patch_gymnasium_robotics()  # gymnasium-robotics' Fetch ids on this mujoco
    import gymnasium
    import gymnasium_robotics
    gymnasium.register_envs(gymnasium_robotics)
    return gymnasium.make(name)


# ---- reports ---------------------------------------------------------------------------------

def _rate(eps: list[dict], key: str) -> str:
    n = sum(e[key] for e in eps)
    return f"{n}/{len(eps)} ({100 * n / len(eps):.0f}%)" if eps else "-"


def _top_line(name: str, group: list[dict]) -> str:
    """Top's subgoal heights on a group of episodes and how far out on its tanh they are."""
    sub = np.array([s for e in group for s in e["subgoals"]])
    pre = np.abs(np.array([p for e in group for p in e["pre_tanh"]]))
    return (f"  Top on {name} goals: {len(sub)} subgoals, z mean {sub[:, 2].mean():.3f} "
            f"(min {sub[:, 2].min():.3f}, max {sub[:, 2].max():.3f}), "
            f"z > 0.5: {100 * (sub[:, 2] > 0.5).mean():.0f}%; first subgoal's z mean "
            f"{np.mean([e['subgoals'][0][2] for e in group]):.3f}; |pre-tanh| > 2 "
            f"(x, y, z): {', '.join(f'{100 * v:.0f}%' for v in (pre > 2).mean(0))}")


def report(eps: list[dict], top: bool) -> None:
    groups = [("all", eps), ("table", [e for e in eps if e["goal_z"] < AIR]),
              ("air", [e for e in eps if e["goal_z"] >= AIR])]
    keys = (["success"] if top else []) + ["reached_end", "reached_any"]
    for name, group in groups:
        print(f"  {name:5} goals: " + ", ".join(f"{k} {_rate(group, k)}" for k in keys))
    missed = [e for e in groups[2][1] if not e["reached_end"]]
    if groups[2][1]:
            print(f"  air goals missed: {len(missed)}; the cube lifted above {AIR} m in "
              f"{sum(e['cube_top'] > AIR for e in missed)}, on the table (z < 0.44) at the "
              f"end in {sum(e['cube_z'] < 0.44 for e in missed)}")
    for name, group in groups[1:] if top else []:
        if group:
            print(_top_line(name, group))


def describe(ck: dict) -> None:
    for name in sorted(ck):
        print(f"  {name:45} {ck[name].dtype} {list(ck[name].shape)}")


def stats(ck: dict) -> None:
    """The action level's normaliser: how many inputs it saw, their means and deviations."""
    def show(x):
        return np.array2string(x, precision=3, suppress_small=True, max_line_width=110)
    for s in ("o_stats", "g_stats"):
        mean, std = ck.get(f"DDPG_layer_0/{s}/mean"), ck.get(f"DDPG_layer_0/{s}/std")
        if mean is not None:
            count = float(ck[f"DDPG_layer_0/{s}/count"][0])
            print(f"  action level {s}: count {count:.0f}\n    mean {show(mean)}\n"
                  f"    std  {show(std)}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("checkpoint", help="a checkpoint prefix of the paper's repository, e.g. "
                    "HAC/tl_models/full_model/FetchPickAndPlace-v1/HAC.ckpt-109")
    ap.add_argument("--env", choices=sorted(ENVS), default="pick")
    ap.add_argument("--episodes", type=int, default=200)
    ap.add_argument("--lower-only", action="store_true",
                    help="the action level alone, the end goal its subgoal for 50 actions")
    ap.add_argument("--lower", help="take the action level from this checkpoint")
    ap.add_argument("--list", action="store_true", help="list the variables and stop")
    args = ap.parse_args(argv)
    try:
        ck = read_checkpoint(args.checkpoint)
        if args.list:
            describe(ck)
            return 0
        low = ActionLevel(read_checkpoint(args.lower) if args.lower else ck)
        top = None if args.lower_only else SubgoalLevel(ck)
    except CheckpointError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    stats(read_checkpoint(args.lower) if args.lower else ck)
    from hsl.seeds import EVAL_SEED
    env, cpu = make_env(ENVS[args.env]), time.process_time()
    eps = [paper_episode(env, EVAL_SEED + i, low, top) for i in range(args.episodes)]
    print(f"{ENVS[args.env]}, {args.episodes} held-out episodes from seed {EVAL_SEED}, "
          f"{'action level alone' if top is None else 'both levels'} "
          f"({time.process_time() - cpu:.0f} CPU s):")
    report(eps, top is not None)
    return 0


if __name__ == "__main__":
    sys.exit(main())
