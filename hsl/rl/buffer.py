"""An explicit replay buffer of HAC transitions: fixed-size numpy arrays, seeded sampling.

Besides the transitions, each row keeps what its next state achieved (``ag2``), the
attempt sequence it belongs to (``seq``, -1 for none) and where that sequence ends
(``last``), so that hindsight experience replay's "future" goals can be drawn when a
minibatch is sampled (``sample_future``) rather than fixed when the sequence is stored.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

FIELDS = ("s", "a", "r", "s2", "g", "done")
EXTRA = ("ag2", "seq", "last")


@dataclass
class Transition:
    """One transition of one level: ``[state, action, reward, next state, goal, finished]``."""

    s: np.ndarray
    a: np.ndarray
    r: float
    s2: np.ndarray
    g: np.ndarray
    done: bool


class ReplayBuffer:
    """A ring buffer; once full, new transitions overwrite the oldest."""

    def __init__(self, capacity: int, state_dim: int, action_dim: int, goal_dim: int):
        self.capacity = int(capacity)
        self.data: dict[str, np.ndarray] = {
            "s": np.zeros((capacity, state_dim), np.float32),
            "a": np.zeros((capacity, action_dim), np.float32),
            "r": np.zeros((capacity,), np.float32),
            "s2": np.zeros((capacity, state_dim), np.float32),
            "g": np.zeros((capacity, goal_dim), np.float32),
            "done": np.zeros((capacity,), np.float32),
            "ag2": np.zeros((capacity, goal_dim), np.float32),
            "seq": np.full((capacity,), -1, np.int64),
            "last": np.zeros((capacity,), np.int64),
        }
        self.size = 0
        self.next = 0
        self.n_seq = 0

    def add(self, t: Transition, achieved2=None, seq: int = -1) -> int:
        """Store ``t`` (with what its next state achieved, and its sequence); its index."""
        i = self.next
        for k in FIELDS:
            self.data[k][i] = getattr(t, k)
        self.data["ag2"][i] = t.g if achieved2 is None else achieved2
        self.data["seq"][i], self.data["last"][i] = seq, i
        self.next = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)
        return i

    def extend(self, ts) -> None:
        for t in ts:
            self.add(t)

    def new_seq(self) -> int:
        self.n_seq += 1
        return self.n_seq - 1

    def close_seq(self, indices) -> None:
        """The sequence stored at ``indices`` (in order) is complete."""
        if len(indices):
            self.data["last"][np.asarray(indices)] = indices[-1]

    def sample(self, rng: np.random.Generator, batch: int) -> dict[str, np.ndarray]:
        idx = rng.integers(0, self.size, size=batch)
        return {k: self.data[k][idx] for k in FIELDS}

    def sample_future(self, rng: np.random.Generator, batch: int, p: float,
                      threshold: float) -> dict[str, np.ndarray]:
        """A minibatch in which a fraction ``p`` of the rows that belong to a sequence get the
        goal achieved by this or a later transition of it (uniformly), rewards and finished
        recomputed (hindsight experience replay's "future" strategy)."""
        d, cap = self.data, self.capacity
        idx = rng.integers(0, self.size, size=batch)
        out = {k: d[k][idx] for k in FIELDS}
        span = (d["last"][idx] - idx) % cap
        j = (idx + np.floor(rng.random(batch) * (span + 1)).astype(np.int64)) % cap
        ok = (rng.random(batch) < p) & (d["seq"][idx] >= 0) & (d["seq"][j] == d["seq"][idx])
        g = d["ag2"][j[ok]]
        hit = np.linalg.norm(d["ag2"][idx[ok]].astype(np.float64) - g, axis=-1) <= threshold
        out["g"][ok] = g
        out["r"][ok] = np.where(hit, 0.0, -1.0)
        out["done"][ok] = hit
        return out

    def state(self) -> dict:
        """Arrays for a checkpoint (only the filled part)."""
        return {"size": self.size, "next": self.next, "n_seq": self.n_seq,
                **{k: v[:self.size] for k, v in self.data.items()}}

    def load(self, st: dict) -> None:
        n = min(int(st["size"]), self.capacity)
        for k in FIELDS + EXTRA:
            if k in st:
                self.data[k][:n] = np.asarray(st[k])[:n]
        self.size, self.next = n, int(st["next"]) % self.capacity
        self.n_seq = int(st.get("n_seq", 0))
