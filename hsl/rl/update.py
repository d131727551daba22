"""HAC's gradient updates for one level, as pure functions (JAX + optax; the ``rl`` extra).

A level's training state is one pytree: online and target actor and critic, and the two
optimiser states.  ``update`` maps (state, batch) to (new state, metrics) without side
effects; ``soft_update`` moves the targets a fraction ``tau`` towards the online networks.

Bellman target (DDPG with HAC's bound):  y = r + gamma (1 - finished) Q'(s', g, pi'(s', g)),
clipped to [-H, 0], where Q' and pi' are the target networks.  The authors' code computes y
with the online networks by default and gives the target-network variant as an option; hsl
uses target networks by default (DDPG's, for stability; ``Hyper.target_nets`` False: the
online ones) and updates them after each batch of updates (as the authors' code does).

``learn_step`` is what training calls once per level and episode: normalising the sampled
transitions, the whole stack of updates and the targets' soft update in one compiled call
(one host-to-device copy of the samples, one call's overhead, no retracing: every argument
that changes is an array of a fixed shape).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from functools import partial

# One XLA thread per process unless the user says otherwise: the updates are small matrix
# products where a thread pool costs more in hand-offs than it gains, and training scales by
# running one process per core (seeds, runs of a study) instead.  Read when JAX starts.
os.environ.setdefault("XLA_FLAGS", "--xla_cpu_multi_thread_eigen=false "
                      "intra_op_parallelism_threads=1")

import jax  # noqa: E402
import jax.numpy as jnp  # noqa: E402
import numpy as np  # noqa: E402
import optax  # noqa: E402

from .nets import actor, critic, mlp, normalize  # noqa: E402


@dataclass(frozen=True)
class Hyper:
    budget: int  # H: the critic's values lie in [-H, 0]
    gamma: float = 0.98
    tau: float = 0.05
    lr_actor: float = 1e-3
    lr_critic: float = 1e-3
    action_l2: float = 0.0  # penalty on the mean squared action (HER's Fetch agent: 1.0)
    linear_q: bool = False  # the critic's output unbounded (HER's), else HAC's sigmoid
    target_nets: bool = True  # bootstrap from the target networks (DDPG's), else the online
    terminal: bool = True  # a finished transition's target is its reward (HAC's); False:
    # every target bootstraps (hindsight experience replay's DDPG, whose only bound is the clip)
    q_clip: float = 0.0  # targets clipped to [-q_clip, 0]; 0: [-H, 0]
    # penalty on the mean squared actor output before its tanh: keeps it off the flat tails,
    # where its gradient vanishes and a subgoal stays at its range's bound for every state
    pre_l2: float = 0.0
    # weight of the actor's imitation of its own successes (``actor_loss``): 0 is DDPG's loss
    self_imitation: float = 0.0


def init_state(params: dict, hyper: Hyper) -> dict:
    a = jax.tree_util.tree_map(jnp.asarray, params["actor"])
    c = jax.tree_util.tree_map(jnp.asarray, params["critic"])
    return {"actor": a, "critic": c, "actor_t": a, "critic_t": c,
            "opt_a": optax.adam(hyper.lr_actor).init(a),
            "opt_c": optax.adam(hyper.lr_critic).init(c)}


def targets(st: dict, batch: dict, hyper: Hyper):
    """The clipped Bellman targets of a batch (no gradient flows through them), from the
    target networks or, as HAC's code does by default, the online ones."""
    pa, pc = ("actor_t", "critic_t") if hyper.target_nets else ("actor", "critic")
    a2 = actor(jnp, st[pa], batch["s2"], batch["g"])
    q2 = critic(jnp, st[pc], batch["s2"], batch["g"], a2, hyper.budget, hyper.linear_q)
    done = batch["done"] if hyper.terminal else 0.0
    y = batch["r"] + hyper.gamma * (1.0 - done) * q2
    low = float(hyper.q_clip or hyper.budget)
    return jax.lax.stop_gradient(jnp.clip(y, -low, 0.0))


def critic_loss(cp, st, batch, y, hyper: Hyper):
    q = critic(jnp, cp, batch["s"], batch["g"], batch["a"], hyper.budget, hyper.linear_q)
    return jnp.mean((q - y) ** 2)


def actor_loss(ap, cp, batch, hyper: Hyper):
    pre = mlp(jnp, ap, jnp.concatenate([batch["s"], batch["g"]], axis=-1))
    a = jnp.tanh(pre)  # nets.actor
    q = critic(jnp, cp, batch["s"], batch["g"], a, hyper.budget, hyper.linear_q)
    loss = -jnp.mean(q) + hyper.action_l2 * jnp.mean(a * a) + \
        hyper.pre_l2 * jnp.mean(pre * pre)
    if hyper.self_imitation:
        loss = loss + hyper.self_imitation * imitation_loss(pre, q, cp, batch, hyper)
    return loss


IMITATE_MAX = 0.995  # the tanh's input of an imitated action lies within ±atanh of this


def imitation_loss(pre, q_pi, cp, batch, hyper: Hyper):
    """The actor's pull towards the stored actions that reached their goal in one step
    (reward 0) wherever the critic rates them above the actor's own action: the Q-filtered
    behaviour cloning of Nair et al. (2018), with the level's hindsight successes as the
    demonstrations.  The critic's -H plateau gives the actor no gradient towards a subgoal it
    has never proposed, such as a lifted cube's for a goal in the air, even once the critic
    rates that subgoal highly; this term carries the critic's judgement of actions the level
    below did reach.  Measured in the tanh's input, so that a saturated output is pulled back
    too (its gradient through the tanh is 0)."""
    sg = jax.lax.stop_gradient
    q_a = critic(jnp, cp, batch["s"], batch["g"], batch["a"], hyper.budget, hyper.linear_q)
    keep = sg(((batch["r"] == 0.0) & (q_a > q_pi)).astype(jnp.float32))
    target = jnp.arctanh(jnp.clip(batch["a"], -IMITATE_MAX, IMITATE_MAX))
    per_row = jnp.mean((pre - sg(target)) ** 2, axis=-1)
    return jnp.sum(keep * per_row) / jnp.maximum(jnp.sum(keep), 1.0)


@partial(jax.jit, static_argnums=2)
def update(st: dict, batch: dict, hyper: Hyper):
    """One gradient step of the critic, then of the actor against the updated critic."""
    y = targets(st, batch, hyper)
    lc, gc = jax.value_and_grad(critic_loss)(st["critic"], st, batch, y, hyper)
    uc, opt_c = optax.adam(hyper.lr_critic).update(gc, st["opt_c"], st["critic"])
    c = optax.apply_updates(st["critic"], uc)
    la, ga = jax.value_and_grad(actor_loss)(st["actor"], c, batch, hyper)
    ua, opt_a = optax.adam(hyper.lr_actor).update(ga, st["opt_a"], st["actor"])
    a = optax.apply_updates(st["actor"], ua)
    new = {**st, "actor": a, "critic": c, "opt_a": opt_a, "opt_c": opt_c}
    return new, {"critic_loss": lc, "actor_loss": la}


@partial(jax.jit, static_argnums=1)
def soft_update(st: dict, tau: float) -> dict:
    mix = partial(jax.tree_util.tree_map, lambda t, o: (1.0 - tau) * t + tau * o)
    return {**st, "actor_t": mix(st["actor_t"], st["actor"]),
            "critic_t": mix(st["critic_t"], st["critic"])}


def to_numpy(tree) -> dict:
    return jax.tree_util.tree_map(lambda x: np.asarray(x, np.float32), tree)


def flatten(st: dict) -> list[np.ndarray]:
    """The arrays of a training state, in a fixed order (checkpoints)."""
    return [np.asarray(x) for x in jax.tree_util.tree_leaves(st)]


def unflatten(template: dict, leaves: list) -> dict:
    treedef = jax.tree_util.tree_structure(template)
    old = jax.tree_util.tree_leaves(template)
    if len(old) != len(leaves) or any(np.shape(a) != np.shape(b) for a, b in zip(old, leaves)):
        raise ValueError("the checkpoint does not fit this level's networks")
    return jax.tree_util.tree_unflatten(treedef, [jnp.asarray(x) for x in leaves])


@partial(jax.jit, static_argnums=2)
def update_many(st: dict, batches: dict, hyper: Hyper):
    """``update`` over a stack of batches (leading axis), in one compiled loop."""
    def body(s, b):
        return update.__wrapped__(s, b, hyper)
    st, metrics = jax.lax.scan(body, st, batches)
    return st, jax.tree_util.tree_map(lambda m: m[-1], metrics)


@partial(jax.jit, static_argnums=(3, 4))
def learn_step(st: dict, raw: dict, norm: tuple, hyper: Hyper, tau: float):
    """Normalise a stack of raw minibatches (leading axis: updates) by ``norm`` (mean, std),
    apply ``update`` to each in turn, then move the targets ``tau`` of the way."""
    s, g = normalize(norm, raw["s"], raw["g"], jnp)
    s2, _ = normalize(norm, raw["s2"], raw["g"], jnp)
    # jax.jit keeps the function it compiles as __wrapped__ (functools.wraps); its types omit it
    st, metrics = update_many.__wrapped__(  # type: ignore[attr-defined]
        st, {**raw, "s": s, "g": g, "s2": s2}, hyper)
    return soft_update.__wrapped__(st, tau), metrics  # type: ignore[attr-defined]
