"""HAC's transitions (Levy et al., "Learning Multi-Level Hierarchies with Hindsight"), as pure
functions of what one level saw.  A transition is ``[s, a, r, s', g, finished]``; rewards are
0 when the level's goal is reached (then ``finished``: the Bellman target stops there) and -1
otherwise; a tested subgoal that the level below missed costs ``-H`` (the level's budget).

* Hindsight **action** transitions: the action is replaced by what the level below actually
  achieved (unless it reached the proposed subgoal), so higher levels learn as if the lower
  ones were already optimal.
* Hindsight **goal** transitions: after a level's attempts, a few of the states it reached
  (the last one always) become the goal of every transition of that attempt sequence, with
  rewards recomputed: sparse rewards become informative.
* **Subgoal testing** penalties: a subgoal proposed for testing (the lower levels then act
  without noise) that was not reached gets reward ``-H`` and ``finished``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .buffer import Transition

REPLAY_GOALS = 3  # goals drawn per attempt sequence (the last state reached is one of them)


def reached(achieved, goal, threshold: float) -> bool:
    """Euclidean distance within the threshold (FetchPush's 5 cm is a distance)."""
    d = np.asarray(achieved, np.float64) - np.asarray(goal, np.float64)
    return bool(np.sqrt(np.dot(d, d)) <= threshold)


def reward(achieved, goal, threshold: float) -> tuple[float, bool]:
    ok = reached(achieved, goal, threshold)
    return (0.0 if ok else -1.0), ok


def hindsight_action(subgoal, child_achieved, child_threshold: float) -> np.ndarray:
    """The subgoal if the level below reached it, else the subgoal it did reach."""
    if reached(child_achieved, subgoal, child_threshold):
        return np.asarray(subgoal, np.float32)
    return np.asarray(child_achieved, np.float32)


def action_replay(s, action, s2, goal, achieved2, threshold: float) -> Transition:
    """The hindsight action transition, judged against the level's own goal."""
    r, done = reward(achieved2, goal, threshold)
    return Transition(np.asarray(s, np.float32), np.asarray(action, np.float32), r,
                      np.asarray(s2, np.float32), np.asarray(goal, np.float32), done)


@dataclass(frozen=True)
class Pending:
    """A goal replay transition waiting for its goal: state, hindsight action, next state and
    what the next state achieves (in the level's goal space)."""

    s: np.ndarray
    a: np.ndarray
    s2: np.ndarray
    achieved2: np.ndarray


def replay_indices(rng: np.random.Generator, n: int, k: int = REPLAY_GOALS,
                   capped: bool = True) -> list[int]:
    """Which reached states serve as hindsight goals: k - 1 at random and the last; at most
    n of them (HAC's code), or exactly k however short the sequence (``capped`` False: the
    transfer paper's code, whose draws may repeat a state)."""
    if n == 0:
        return []
    if capped:
        k = min(k, n)
    idx = list(rng.integers(0, n, size=k - 1)) + [n - 1]
    return sorted(int(i) for i in idx)


def goal_replay(pending: list[Pending], indices, threshold: float) -> list[Transition]:
    """For each chosen index, every transition of the sequence with that state's achieved value
    as its goal (as the authors' code does: all transitions of the sequence, not only earlier
    ones)."""
    out = []
    for i in indices:
        g = pending[i].achieved2
        for p in pending:
            r, done = reward(p.achieved2, g, threshold)
            out.append(Transition(p.s, p.a, r, p.s2, np.asarray(g, np.float32), done))
    return out


def future_replay(rng: np.random.Generator, pending: list[Pending], k: int,
                  threshold: float) -> list[Transition]:
    """Hindsight experience replay's "future" goals: for each transition, k goals drawn from
    what this or a later transition of the sequence achieved, with rewards recomputed."""
    out, n = [], len(pending)
    for t, p in enumerate(pending):
        for j in rng.integers(t, n, size=k):
            g = pending[int(j)].achieved2
            r, done = reward(p.achieved2, g, threshold)
            out.append(Transition(p.s, p.a, r, p.s2, np.asarray(g, np.float32), done))
    return out


def penalty(s, subgoal, s2, goal, budget: int) -> Transition:
    """A tested subgoal that the level below missed: reward -H, finished."""
    return Transition(np.asarray(s, np.float32), np.asarray(subgoal, np.float32),
                      -float(budget), np.asarray(s2, np.float32), np.asarray(goal, np.float32),
                      True)
