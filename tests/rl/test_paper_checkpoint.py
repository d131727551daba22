"""bench/paper_checkpoint.py: its TensorFlow-bundle reader on a tiny bundle built here by hand
(prefix-compressed keys, restart points, two data blocks, checksums), its two networks' input
and output rules, and the paper's test episode on a stand-in environment."""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np
import pytest

from rlcommon import bench_module


@pytest.fixture(scope="module")
def pc():
    return bench_module("paper_checkpoint")


# ---- a minimal writer of the format: LevelDB's table layout and protobuf's wire format -------

def _varint(n: int) -> bytes:
    out = bytearray()
    while True:
        out.append((n & 0x7F) | (0x80 if n > 0x7F else 0))
        n >>= 7
        if not n:
            return bytes(out)


def _field(num: int, value) -> bytes:
    if isinstance(value, bytes):
        return _varint(num << 3 | 2) + _varint(len(value)) + value
    return _varint(num << 3) + _varint(value)


def _block(entries, restart_every=2) -> bytes:
    """Keys share their prefix with the one before, except at every 2nd (a restart point)."""
    out, restarts, prev = b"", [], b""
    for i, (key, value) in enumerate(entries):
        shared = 0
        if i % restart_every:
            while shared < min(len(key), len(prev)) and key[shared] == prev[shared]:
                shared += 1
        else:
            restarts.append(len(out))
        out += _varint(shared) + _varint(len(key) - shared) + _varint(len(value))
        out += key[shared:] + value
        prev = key
    return out + b"".join(struct.pack("<I", r) for r in restarts) + \
        struct.pack("<I", len(restarts))


def _table(chunks, magic: int, block_type: int = 0) -> bytes:
    buf, index = b"", []

    def put(block: bytes) -> bytes:
        nonlocal buf
        handle = _varint(len(buf)) + _varint(len(block))
        buf += block + bytes([block_type]) + b"\0\0\0\0"  # type byte and an unchecked CRC
        return handle

    for chunk in chunks:
        index.append((chunk[-1][0], put(_block(chunk))))
    handles = put(_block([])) + put(_block(index))  # metaindex (empty), index
    return buf + handles + b"\0" * (40 - len(handles)) + struct.pack("<Q", magic)


TENSORS = {"a/bias": np.array([1.5, -2.0, 0.25], np.float32),
           "a/kernel": np.arange(6, dtype=np.float32).reshape(2, 3),
           "count": np.array([12345.0]),
           "step": np.array(7, np.int64)}
DTYPE = {np.dtype(np.float32): 1, np.dtype(np.float64): 2, np.dtype(np.int64): 9}


def _bundle(pc, tmp_path, block_type=0, magic=None) -> Path:
    data, entries = b"", [(b"", _field(1, 1) + _field(3, _field(1, 1)))]  # header: 1 shard
    for name, t in TENSORS.items():
        raw = t.tobytes()
        shape = b"".join(_field(2, _field(1, d)) for d in t.shape)
        proto = _field(1, DTYPE[t.dtype]) + _field(2, shape) + _field(4, len(data)) + \
            _field(5, len(raw)) + _varint(6 << 3 | 5) + struct.pack("<I", pc.masked(pc.crc32c(raw)))
        entries.append((name.encode(), proto))
        data += raw
    prefix = tmp_path / "model.ckpt-3"
    (tmp_path / "model.ckpt-3.data-00000-of-00001").write_bytes(data)
    (tmp_path / "model.ckpt-3.index").write_bytes(
        _table([entries[:1], entries[1:]], pc.MAGIC if magic is None else magic, block_type))
    return prefix


def test_crc32c_is_castagnoli(pc):
    assert pc.crc32c(b"123456789") == 0xE3069283  # the standard check value


def test_reads_every_tensor_of_a_hand_built_bundle(pc, tmp_path):
    ck = pc.read_checkpoint(_bundle(pc, tmp_path))
    assert set(ck) == set(TENSORS)
    for name, t in TENSORS.items():
        assert ck[name].dtype == t.dtype and ck[name].shape == t.shape, name
        assert np.array_equal(ck[name], t), name


def test_a_changed_byte_of_a_tensor_fails_its_checksum(pc, tmp_path):
    prefix = _bundle(pc, tmp_path)
    data = Path(str(prefix) + ".data-00000-of-00001")
    raw = bytearray(data.read_bytes())
    raw[13] ^= 1
    data.write_bytes(bytes(raw))
    with pytest.raises(pc.CheckpointError, match="a/kernel.*checksum"):
        pc.read_checkpoint(prefix)


@pytest.mark.parametrize("kind, message", [("compressed", "compressed"), ("magic", "magic")])
def test_what_it_cannot_read_is_an_error(pc, tmp_path, kind, message):
    prefix = _bundle(pc, tmp_path, **({"block_type": 1} if kind == "compressed" else
                                      {"magic": 12345}))
    with pytest.raises(pc.CheckpointError, match=message):
        pc.read_checkpoint(prefix)


def test_a_missing_checkpoint_is_a_message(pc, tmp_path, capsys):
    assert pc.main([str(tmp_path / "none")]) == 2
    assert capsys.readouterr().err.startswith("error: cannot read the checkpoint")


# ---- the networks and the episode ------------------------------------------------------------

def _nets(top_bias=(0.0, 0.0, 0.0), seed=0) -> dict:
    rng = np.random.default_rng(seed)
    ck = {}
    sizes = [28, 256, 256, 256, 4]
    for k in range(4):
        ck[f"DDPG_layer_0/main/pi/_{k}/kernel"] = rng.normal(0, 0.1, sizes[k:k + 2])
        ck[f"DDPG_layer_0/main/pi/_{k}/bias"] = np.zeros(sizes[k + 1])
    for s, n in (("o_stats", 25), ("g_stats", 3)):
        ck[f"DDPG_layer_0/{s}/mean"], ck[f"DDPG_layer_0/{s}/std"] = np.zeros(n), np.ones(n)
    sizes = [28, 64, 64, 64, 3]
    for k in range(1, 5):
        ck[f"actor_1_target_fc_{k}/weights"] = np.zeros(sizes[k - 1:k + 1])
        ck[f"actor_1_target_fc_{k}/biases"] = np.zeros(sizes[k])
    ck["actor_1_target_fc_4/biases"] = np.array(top_bias, float)
    return ck


def test_the_subgoal_level_spans_the_codes_box(pc):
    state, goal = np.zeros(25), np.zeros(3)
    assert np.allclose(pc.SubgoalLevel(_nets())(state, goal), [1.3, 0.75, 0.75])
    assert np.allclose(pc.SubgoalLevel(_nets((30, 30, -30)))(state, goal), [1.55, 1.1, 0.4])


def test_the_action_level_clips_its_normalised_inputs_at_5(pc):
    low, state, goal = pc.ActionLevel(_nets()), np.zeros(25), np.zeros(3)

    def act(x):
        s = state.copy()
        s[0] = x
        return low(s, goal)

    assert np.array_equal(act(100.0), act(5.0))
    assert not np.allclose(act(1.0), act(2.0))


class StandIn:
    """The cube stays where it starts; counts the actions."""

    def __init__(self, cube, goal):
        self.cube, self.goal, self.steps = np.array(cube), np.array(goal), 0

    def _obs(self):
        state = np.zeros(25)
        state[3:6] = self.cube
        return {"observation": state, "desired_goal": self.goal}

    def reset(self, seed):
        return self._obs(), {}

    def step(self, action):
        self.steps += 1
        return self._obs(), 0.0, False, False, {}


def test_the_end_goal_counts_only_with_the_subgoal_reached(pc):
    """check_goals stops at the first level whose goal is missed: a cube resting on its goal
    while Top's subgoal is elsewhere is no success, and Top proposes every 10 actions."""
    low, top = pc.ActionLevel(_nets()), pc.SubgoalLevel(_nets())  # subgoal: the box's centre
    env = StandIn([1.3, 0.75, 0.425], [1.3, 0.75, 0.425])
    ep = pc.paper_episode(env, 0, low, top)
    assert (ep["success"], ep["reached_any"], ep["reached_end"]) == (False, True, True)
    assert env.steps == 50 and len(ep["subgoals"]) == 5
    env = StandIn([1.3, 0.75, 0.75], [1.3, 0.75, 0.75])  # cube, goal and subgoal together
    ep = pc.paper_episode(env, 0, low, top)
    assert ep["success"] and env.steps == 1 and len(ep["subgoals"]) == 1


def test_the_action_level_alone_runs_all_50_actions(pc):
    env = StandIn([1.3, 0.75, 0.425], [1.3, 0.75, 0.425])
    ep = pc.paper_episode(env, 0, pc.ActionLevel(_nets()), None)
    assert env.steps == 50 and ep["reached_end"] and not ep["subgoals"]
