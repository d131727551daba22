"""An explicit replay buffer of HAC transitions: fixed-size numpy arrays, seeded sampling."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

FIELDS = ("s", "a", "r", "s2", "g", "done")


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
        self.data = {
            "s": np.zeros((capacity, state_dim), np.float32),
            "a": np.zeros((capacity, action_dim), np.float32),
            "r": np.zeros((capacity,), np.float32),
            "s2": np.zeros((capacity, state_dim), np.float32),
            "g": np.zeros((capacity, goal_dim), np.float32),
            "done": np.zeros((capacity,), np.float32),
        }
        self.size = 0
        self.next = 0

    def add(self, t: Transition) -> None:
        i = self.next
        for k in FIELDS:
            self.data[k][i] = getattr(t, k)
        self.next = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def extend(self, ts) -> None:
        for t in ts:
            self.add(t)

    def sample(self, rng: np.random.Generator, batch: int) -> dict[str, np.ndarray]:
        idx = rng.integers(0, self.size, size=batch)
        return {k: v[idx] for k, v in self.data.items()}

    def state(self) -> dict:
        """Arrays for a checkpoint (only the filled part)."""
        return {"size": self.size, "next": self.next,
                **{k: v[:self.size] for k, v in self.data.items()}}

    def load(self, st: dict) -> None:
        n = min(int(st["size"]), self.capacity)
        for k in FIELDS:
            self.data[k][:n] = np.asarray(st[k])[:n]
        self.size, self.next = n, int(st["next"]) % self.capacity
