"""HAC's updates: target networks, the Q-value bound, numpy inference equal to JAX's."""

from __future__ import annotations

import numpy as np
import pytest

jax = pytest.importorskip("jax")
import jax.numpy as jnp  # noqa: E402

from hsl.rl import nets  # noqa: E402
from hsl.rl import update as U  # noqa: E402

H = 10


def _batch(rng, n=64, r=-1.0):
    return {"s": rng.normal(size=(n, 3)).astype("f4"), "a": rng.uniform(-1, 1, (n, 2)).astype("f4"),
            "r": np.full(n, r, "f4"), "s2": rng.normal(size=(n, 3)).astype("f4"),
            "g": rng.normal(size=(n, 2)).astype("f4"), "done": np.zeros(n, "f4")}


@pytest.fixture
def state():
    return U.init_state(nets.init_level(0, 3, 2, 2), U.Hyper(H))


def _leaves(t):
    return [np.asarray(x) for x in jax.tree_util.tree_leaves(t)]


def test_update_moves_online_networks_and_not_targets(state):
    new, m = U.update(state, _batch(np.random.default_rng(0)), U.Hyper(H))
    for k in ("actor_t", "critic_t"):
        assert all(np.array_equal(a, b) for a, b in zip(_leaves(new[k]), _leaves(state[k])))
    for k in ("actor", "critic"):
        assert not all(np.array_equal(a, b) for a, b in zip(_leaves(new[k]), _leaves(state[k])))
    assert np.isfinite(float(m["critic_loss"])) and np.isfinite(float(m["actor_loss"]))


def test_soft_update_is_tau_of_the_way(state):
    st, _ = U.update(state, _batch(np.random.default_rng(1)), U.Hyper(H))
    moved = U.soft_update(st, 0.05)
    for k, on in (("actor_t", "actor"), ("critic_t", "critic")):
        for t_new, t_old, o in zip(_leaves(moved[k]), _leaves(st[k]), _leaves(st[on])):
            assert np.allclose(t_new, 0.95 * t_old + 0.05 * o, rtol=0, atol=1e-7)
        assert all(np.array_equal(a, b) for a, b in zip(_leaves(moved[on]), _leaves(st[on])))


def test_bellman_targets_stay_within_minus_h_and_zero(state):
    rng = np.random.default_rng(2)
    hyper = U.Hyper(H)
    assert np.allclose(np.asarray(U.targets(state, _batch(rng, r=5.0), hyper)), 0.0)
    assert np.allclose(np.asarray(U.targets(state, _batch(rng, r=-100.0), hyper)), -H)
    b = _batch(rng)
    b["done"][:] = 1.0
    assert np.allclose(np.asarray(U.targets(state, b, hyper)), -1.0)  # finished: y = r


def test_critic_is_bounded_and_starts_optimistic(state):
    rng = np.random.default_rng(3)
    b = _batch(rng, 256)
    q = np.asarray(nets.critic(jnp, state["critic"], b["s"], b["g"], b["a"], H))
    assert np.allclose(q, nets.Q_INIT, atol=0.01)
    big = {k: v * 1e3 for k, v in state["critic"].items()}
    q = np.asarray(nets.critic(jnp, big, b["s"], b["g"], b["a"], H))
    assert (q <= 0).all() and (q >= -H).all()


def test_numpy_inference_equals_jax(state):
    rng = np.random.default_rng(4)
    st = state
    for _ in range(5):
        st, _ = U.update(st, _batch(rng), U.Hyper(H))
    b = _batch(rng, 100)
    a_np = nets.actor(np, U.to_numpy(st["actor"]), b["s"], b["g"])
    a_jx = np.asarray(nets.actor(jnp, st["actor"], b["s"], b["g"]))
    assert np.allclose(a_np, a_jx, atol=1e-6)
    q_np = nets.critic(np, U.to_numpy(st["critic"]), b["s"], b["g"], b["a"], H)
    q_jx = np.asarray(nets.critic(jnp, st["critic"], b["s"], b["g"], b["a"], H))
    assert np.allclose(q_np, q_jx, atol=1e-5)


def test_update_many_equals_repeated_updates(state):
    rng = np.random.default_rng(5)
    bs = [_batch(rng) for _ in range(3)]
    st = state
    for b in bs:
        st, _ = U.update(st, b, U.Hyper(H))
    stacked = {k: np.stack([b[k] for b in bs]) for k in bs[0]}
    many, _ = U.update_many(state, stacked, U.Hyper(H))
    for a, b in zip(_leaves(st["actor"]), _leaves(many["actor"])):
        assert np.allclose(a, b, atol=1e-5)


def test_learn_step_is_normalise_update_many_then_soft_update(state):
    rng = np.random.default_rng(6)
    bs = [_batch(rng) for _ in range(3)]
    raw = {k: np.stack([b[k] for b in bs]) for k in bs[0]}
    norm = (rng.normal(size=5).astype("f4"), rng.uniform(0.5, 2.0, 5).astype("f4"))
    s, g = nets.normalize(norm, raw["s"], raw["g"])
    s2, _ = nets.normalize(norm, raw["s2"], raw["g"])
    ref, _ = U.update_many(state, {**raw, "s": s, "g": g, "s2": s2}, U.Hyper(H))
    ref = U.soft_update(ref, 0.05)
    got, _ = U.learn_step(state, raw, norm, U.Hyper(H), 0.05)
    for k in ("actor", "critic", "actor_t", "critic_t"):
        for a, b in zip(_leaves(ref[k]), _leaves(got[k])):
            assert np.allclose(a, b, atol=1e-5)


def test_the_action_penalty_adds_the_mean_squared_action(state):
    b = _batch(np.random.default_rng(1))
    ap = {**state["actor"], "W3": state["actor"]["W3"] * 300.0}  # actions far from 0
    plain = float(U.actor_loss(ap, state["critic"], b, U.Hyper(H)))
    pen = float(U.actor_loss(ap, state["critic"], b, U.Hyper(H, action_l2=2.0)))
    a = np.asarray(nets.actor(jnp, ap, b["s"], b["g"]))
    assert float(np.mean(a * a)) > 0.01
    assert pen - plain == pytest.approx(2.0 * float(np.mean(a * a)), rel=1e-4)


def test_a_linear_critic_is_unbounded_and_starts_near_the_optimistic_value(state):
    b = _batch(np.random.default_rng(2))
    q = np.asarray(nets.critic(jnp, state["critic"], b["s"], b["g"], b["a"], H, linear=True))
    assert np.allclose(q, nets.Q_INIT, atol=0.05)
    big = {**state["critic"], "b3": state["critic"]["b3"] - 100.0}
    assert (np.asarray(nets.critic(jnp, big, b["s"], b["g"], b["a"], H, linear=True)) < -H).all()


def test_online_targets_bootstrap_from_the_online_networks(state):
    # HAC's code's default: y = r + gamma Q(s', g, pi(s', g)) with the networks being trained
    st, _ = U.update(state, _batch(np.random.default_rng(5)), U.Hyper(H))  # online != target
    b = _batch(np.random.default_rng(6))
    online = {**st, "actor_t": st["actor"], "critic_t": st["critic"]}
    y_online = np.asarray(U.targets(st, b, U.Hyper(H, target_nets=False)))
    assert np.allclose(y_online, np.asarray(U.targets(online, b, U.Hyper(H))), atol=1e-6)
    assert not np.allclose(y_online, np.asarray(U.targets(st, b, U.Hyper(H))), atol=1e-6)


def test_without_the_terminal_mask_a_finished_transition_bootstraps(state):
    # hindsight experience replay's DDPG (the transfer paper's action level): y = r + gamma Q'
    # for every transition, a reached goal included
    b = _batch(np.random.default_rng(7), r=0.0)
    b["done"][:] = 1.0
    masked = np.asarray(U.targets(state, b, U.Hyper(H)))
    assert np.allclose(masked, 0.0)  # finished: y = r
    y = np.asarray(U.targets(state, b, U.Hyper(H, terminal=False)))
    a2 = nets.actor(jnp, state["actor_t"], b["s2"], b["g"])
    q2 = np.asarray(nets.critic(jnp, state["critic_t"], b["s2"], b["g"], a2, H))
    assert (q2 < -0.01).all() and np.allclose(y, 0.98 * q2, atol=1e-6)


def test_q_clip_replaces_minus_h_as_the_targets_lower_bound(state):
    b = _batch(np.random.default_rng(8), r=-100.0)
    assert np.allclose(np.asarray(U.targets(state, b, U.Hyper(H))), -H)
    assert np.allclose(np.asarray(U.targets(state, b, U.Hyper(H, q_clip=50.0))), -50.0)


def test_the_pre_tanh_penalty_pulls_a_saturated_actor_back(state):
    """An actor whose output sits deep in tanh's tail gets no gradient from the critic (the
    subgoal stays at its bound for every state); pre_l2 gives it one, towards the middle."""
    p = dict(state["actor"])
    last = f"b{nets.n_layers(p) - 1}"
    p[last] = jnp.full_like(p[last], -30.0)  # every output at its range's lower bound
    batch = _batch(np.random.default_rng(4))

    def bias_grad(pre_l2: float) -> np.ndarray:
        g = jax.grad(U.actor_loss)(p, state["critic"], batch, U.Hyper(H, pre_l2=pre_l2))
        return np.asarray(g[last])

    assert np.all(np.abs(bias_grad(0.0)) < 1e-9)  # dead: the critic cannot move it
    assert np.all(bias_grad(1.0) < -10.0)  # descent raises the output towards 0


def _saturated_actor(state, value: float = -30.0):
    p = dict(state["actor"])
    last = f"b{nets.n_layers(p) - 1}"
    p[last] = jnp.full_like(p[last], value)  # every output at its range's lower bound
    return p, last


def test_self_imitation_pulls_a_saturated_actor_to_a_success_the_critic_rates_higher(state):
    """A saturated actor on the critic's plateau has no gradient (above); the imitation term
    pulls it towards stored actions that reached their goal (reward 0), but only where the
    critic rates them above the actor's action (the Q filter) and never towards a failure."""
    p, last = _saturated_actor(state)
    rng = np.random.default_rng(5)
    success = {**_batch(rng, r=0.0), "a": np.full((64, 2), 0.9, "f4")}
    failure = {**success, "r": np.full(64, -1.0, "f4")}

    def bias_grad(batch, critic, weight=1.0) -> np.ndarray:
        g = jax.grad(U.actor_loss)(p, critic, batch, U.Hyper(H, self_imitation=weight))
        return np.asarray(g[last])

    def critic_rising(sign: float) -> dict:
        """A critic whose Q rises (sign 1) or falls (-1) with the action's sum where it is
        positive, and is flat where it is not (the actor's action, -1, -1)."""
        c = {k: jnp.zeros_like(v) for k, v in state["critic"].items()}
        n = nets.n_layers(c)
        c["W0"] = c["W0"].at[-2:, :].set(1.0)  # only the action's two inputs
        for i in range(1, n - 1):
            c[f"W{i}"] = jnp.full_like(c[f"W{i}"], 1.0 / c[f"W{i}"].shape[0])
        c[f"W{n - 1}"] = jnp.full_like(c[f"W{n - 1}"], -sign)
        return c

    up = critic_rising(1.0)
    assert np.all(bias_grad(success, up) < -1.0)  # descent raises the output towards 0.9
    assert np.all(np.abs(bias_grad(success, up, 0.0)) < 1e-9)  # off: DDPG's dead gradient
    assert np.all(np.abs(bias_grad(failure, up)) < 1e-9)  # not a success: not imitated
    # the critic rates the stored action below the actor's: filtered out
    assert np.all(np.abs(bias_grad(success, critic_rising(-1.0))) < 1e-9)
