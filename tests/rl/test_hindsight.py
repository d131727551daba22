"""HAC's transitions for a hand-made trajectory, exactly as the HAC paper and code define them."""

from __future__ import annotations

import numpy as np

from hsl.rl.hindsight import (Pending, action_replay, goal_replay, hindsight_action, penalty,
                              reached, replay_indices)


def _t(tr):
    return (tuple(np.round(tr.s, 6)), tuple(np.round(tr.a, 6)), tr.r, tuple(np.round(tr.s2, 6)),
            tuple(np.round(tr.g, 6)), tr.done)


# A level with goal 1.0 m (threshold 10 cm) that moved 0 -> 0.5 -> 0.95 -> 1.4.
S = [np.array([0.0]), np.array([0.5]), np.array([0.95]), np.array([1.4])]
A = [np.array([0.5]), np.array([0.45]), np.array([0.45])]
G = np.array([1.0])


def test_action_replay_rewards_the_level_goal_only():
    got = [_t(action_replay(S[i], A[i], S[i + 1], G, S[i + 1], 0.1)) for i in range(3)]
    assert got == [((0.0,), (0.5,), -1.0, (0.5,), (1.0,), False),
                   ((0.5,), (0.45,), 0.0, (0.95,), (1.0,), True),
                   ((0.95,), (0.45,), -1.0, (1.4,), (1.0,), False)]


def test_goal_replay_relabels_every_transition_with_each_chosen_goal():
    pending = [Pending(S[i].astype(np.float32), A[i].astype(np.float32),
                       S[i + 1].astype(np.float32), S[i + 1].astype(np.float32))
               for i in range(3)]
    got = [_t(t) for t in goal_replay(pending, [0, 2], 0.1)]
    assert got == [
        # goal = 0.5 (reached by the first transition)
        ((0.0,), (0.5,), 0.0, (0.5,), (0.5,), True),
        ((0.5,), (0.45,), -1.0, (0.95,), (0.5,), False),
        ((0.95,), (0.45,), -1.0, (1.4,), (0.5,), False),
        # goal = 1.4 (the last state: always one of the goals)
        ((0.0,), (0.5,), -1.0, (0.5,), (1.4,), False),
        ((0.5,), (0.45,), -1.0, (0.95,), (1.4,), False),
        ((0.95,), (0.45,), 0.0, (1.4,), (1.4,), True),
    ]


def test_replay_indices_always_include_the_last_state():
    rng = np.random.default_rng(0)
    for n in (1, 2, 3, 10):
        idx = replay_indices(rng, n)
        assert idx[-1] == n - 1 and len(idx) == min(3, n) and idx == sorted(idx)
    assert replay_indices(rng, 0) == []


def test_hindsight_action_is_the_subgoal_only_when_reached():
    sub = np.array([1.0, 2.0])
    assert np.array_equal(hindsight_action(sub, np.array([1.0, 2.005]), 0.01), sub)
    missed = np.array([0.5, 2.0])
    assert np.array_equal(hindsight_action(sub, missed, 0.01), missed)


def test_penalty_is_minus_h_and_finished():
    t = penalty(S[0], A[0], S[1], G, 10)
    assert _t(t) == ((0.0,), (0.5,), -10.0, (0.5,), (1.0,), True)


def test_reached_is_a_euclidean_distance():
    assert reached([0.03, 0.04], [0, 0], 0.05)
    assert not reached([0.03, 0.0401], [0, 0], 0.05)


def _sequences():
    """Two attempt sequences of the trajectory above in one buffer, a penalty between them."""
    from hsl.rl.buffer import ReplayBuffer
    buf = ReplayBuffer(16, 1, 1, 1)
    for _ in range(2):
        seq, rows = buf.new_seq(), []
        for i in range(3):
            rows.append(buf.add(action_replay(S[i], A[i], S[i + 1], G, S[i + 1], 0.1),
                                S[i + 1], seq))
        buf.close_seq(rows)
        buf.add(penalty(S[0], A[0], S[1], G, 10))
    return buf


def test_future_goals_come_from_the_same_sequence_at_or_after_the_transition():
    buf = _sequences()
    b = buf.sample_future(np.random.default_rng(0), 4000, 1.0, 0.1)
    pen = b["r"] == -10
    assert pen.any() and (b["g"][pen] == G).all()  # a penalty keeps its goal
    for s, g, r, done in zip(b["s"][~pen, 0], b["g"][~pen, 0], b["r"][~pen], b["done"][~pen]):
        t = int(np.flatnonzero(np.isclose([0.0, 0.5, 0.95], s))[0])
        assert any(np.isclose(g, S[j + 1][0]) for j in range(t, 3))  # this step or later
        assert done == (abs(S[t + 1][0] - g) <= 0.1) and r == (0.0 if done else -1.0)
    # each reachable future goal turns up (uniform over this and the later steps)
    first = ~pen & np.isclose(b["s"][:, 0], 0.0)
    assert {round(float(x), 2) for x in b["g"][first, 0]} == {0.5, 0.95, 1.4}


def test_without_relabelling_the_sampled_goals_are_the_stored_ones():
    b = _sequences().sample_future(np.random.default_rng(0), 500, 0.0, 0.1)
    assert (b["g"] == G).all()


def test_uncapped_replay_indices_give_k_goals_however_short_the_sequence():
    # HAC's code: at most one goal per transition; the transfer paper's code: always k
    rng = np.random.default_rng(0)
    assert replay_indices(rng, 1, 4) == [0]
    assert replay_indices(rng, 1, 4, capped=False) == [0, 0, 0, 0]
    idx = replay_indices(rng, 5, 4, capped=False)
    assert len(idx) == 4 and idx[-1] == 4 and idx == sorted(idx)
