"""DDPG + hindsight experience replay on gymnasium-robotics' FetchPush-v4, outside hsl's
interpreter: the reference that hsl's flat agent (programs/rl/fetch_flat.hsl) is measured
against (docs/learning.md).

The environment is driven directly (``gymnasium.make``, its dict observation, 50-step
episodes, success = the last step's ``is_success``) with OpenAI baselines' HER settings for
one worker: 3 x 256 networks, minibatch 256, 40 updates every 2 episodes, polyak 0.95,
learning rate 1e-3, gamma 0.98, targets clipped to [-1/(1-gamma), 0], action L2 1.0,
Gaussian noise 0.2, random actions 0.3, "future" goals with k = 4 (p = 0.8) drawn when a
minibatch is sampled, a running normaliser (clip 5, eps 0.01) and observations clipped to
200.  Everything between the environment and the gradient step is this file's own: an
episode buffer, the goal sampling, the normaliser, exploration and tests.  The gradient
step is chosen by ``--core``: ``hsl`` is hsl.rl.update's (a linear critic, no terminal
transitions), ``own`` is this file's (baselines' layout: Glorot-initialised layers, zero
biases), so that a difference between the two says which side a defect is on.

Two options put one of hsl's own rules into the reference, to find which of them makes hsl's
flat agent learn later (docs/learning.md): ``--end-at-goal`` ends an episode (training and
test) after the first step that brings the cube within 5 cm of the goal, as an RL hole
returns once its goal is reached, and makes every transition whose (possibly relabelled)
goal is reached terminal, as hsl stores them; minibatches then draw transitions, not
episodes, uniformly, as hsl's buffer does.  ``--stats hsl`` feeds the normaliser what hsl's
feeds it: both states of every stored transition with its goal, and of 4 "future"
relabellings of each (``hsl.rl.hindsight.future_replay``), instead of one future-relabelled
sample per step.

Training and test episodes use the seeds hsl train uses (hsl.seeds), so both agents see the
same cubes and goals.  Tests: 50 greedy episodes every 100, as bench/rl_ablations.py.  The
curve goes to docs/results/rl_ablations/her-reference[-own]-sSEED.json after every test (the
same format, so ``bench/rl_ablations.py --table`` lists it); a checkpoint to
out/rl_ablations/ (not committed) lets a run cut short continue.

    XLA_FLAGS="--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1" \\
        nice -n 5 python bench/her_reference.py --seed 0 [--core own] [--episodes 2000]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from dataclasses import asdict, dataclass
from functools import partial
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "docs" / "results" / "rl_ablations"
CKPT = ROOT / "out" / "rl_ablations"
T = 50  # steps per episode (FetchPush-v4's time limit)


@dataclass(frozen=True)
class Her:
    """Baselines' her config for Fetch, one worker."""

    hidden: int = 256
    layers: int = 3
    batch: int = 256
    updates: int = 40
    episodes_per_cycle: int = 2
    polyak: float = 0.95
    lr: float = 1e-3
    gamma: float = 0.98
    action_l2: float = 1.0
    noise: float = 0.2
    random: float = 0.3
    future_p: float = 0.8  # 1 - 1 / (1 + k), k = 4
    norm_clip: float = 5.0
    norm_eps: float = 0.01
    clip_obs: float = 200.0
    buffer_episodes: int = 20_000  # 1e6 transitions
    threshold: float = 0.05
    end_at_goal: bool = False  # hsl's episode end at the goal, terminal transitions
    stats: str = "baselines"  # what the normaliser sees: "baselines" or "hsl"


def make_env():
    from hsl.robots.fetch.compat import patch_gymnasium_robotics
    patch_gymnasium_robotics()  # gymnasium-robotics' Fetch ids on this mujoco
    import gymnasium
    import gymnasium_robotics
    gymnasium.register_envs(gymnasium_robotics)
    return gymnasium.make("FetchPush-v4")


class Normaliser:
    """Running mean and deviation per input (float64 sums)."""

    def __init__(self, n: int, eps: float, clip: float):
        self.eps, self.clip = eps, clip
        self.sum, self.sumsq, self.count = np.zeros(n), np.zeros(n), 0

    def update(self, x) -> None:
        x = np.asarray(x, np.float64).reshape(-1, self.sum.size)
        self.sum += x.sum(0)
        self.sumsq += (x * x).sum(0)
        self.count += len(x)

    def stats(self):
        mean = self.sum / max(self.count, 1)
        var = np.maximum(self.eps ** 2, self.sumsq / max(self.count, 1) - mean ** 2)
        return mean.astype(np.float32), np.sqrt(var).astype(np.float32)


class EpisodeBuffer:
    """Whole episodes: o and ag have T + 1 rows (the last state included), u and g T; ``n``
    the steps each episode took (T unless it ended at the goal)."""

    def __init__(self, n: int, dims: dict):
        self.n, self.size, self.next = n, 0, 0
        self.d = {"o": np.zeros((n, T + 1, dims["o"]), np.float32),
                  "ag": np.zeros((n, T + 1, dims["g"]), np.float32),
                  "g": np.zeros((n, T, dims["g"]), np.float32),
                  "u": np.zeros((n, T, dims["u"]), np.float32),
                  "n": np.zeros(n, np.int64)}

    def add(self, ep: dict) -> None:
        steps = len(ep["u"])
        for k, v in ep.items():
            self.d[k][self.next, :len(v)] = v
        self.d["n"][self.next] = steps
        self.next = (self.next + 1) % self.n
        self.size = min(self.size + 1, self.n)

    def draw(self, rng, batch: int, size: int) -> tuple:
        """(episode, step) of ``batch`` transitions: episodes then steps uniformly while every
        episode has T steps (baselines' sampling), else transitions uniformly (hsl's)."""
        steps = self.d["n"][:size]
        if (steps == T).all():
            return rng.integers(0, size, batch), rng.integers(0, T, batch)
        ends = np.cumsum(steps)
        k = rng.integers(0, ends[-1], batch)
        e = np.searchsorted(ends, k, side="right")
        return e, k - (ends[e] - steps[e])

    def sample(self, rng, batch: int, cfg: Her, size: int | None = None) -> dict:
        """Transitions with "future" goals for a fraction future_p of them: the goal achieved
        at a uniformly chosen later step of the same episode (t + 1 .. its last)."""
        e, t = self.draw(rng, batch, size or self.size)
        d = self.d
        out = {"o": d["o"][e, t], "o2": d["o"][e, t + 1], "u": d["u"][e, t],
               "g": d["g"][e, t].copy(), "ag2": d["ag"][e, t + 1]}
        her = rng.random(batch) < cfg.future_p
        future = t + 1 + np.floor(rng.random(batch) * (d["n"][e] - t)).astype(np.int64)
        out["g"][her] = d["ag"][e[her], future[her]]
        far = np.linalg.norm(out["ag2"] - out["g"], axis=-1) > cfg.threshold
        out["r"] = -far.astype(np.float32)
        # hsl's rule: a transition that reaches its goal ends the bootstrapping there
        out["done"] = (~far).astype(np.float32) if cfg.end_at_goal else np.zeros_like(out["r"])
        return out

    def hsl_stats(self, rng, cfg: Her, k: int = 4) -> tuple:
        """The rows hsl's normaliser gets from the episodes in this buffer: s and s' of every
        transition with its goal, and of k future relabellings of it (goals achieved at a
        uniformly chosen step t + 1 .. the episode's last)."""
        obs, goals = [], []
        for i in range(self.size):
            n = int(self.d["n"][i])
            o, o2 = self.d["o"][i, :n], self.d["o"][i, 1:n + 1]
            fut = self.d["ag"][i, rng.integers(np.arange(n)[:, None] + 1, n + 1, (n, k))]
            for g in (self.d["g"][i, :n], *np.moveaxis(fut, 1, 0)):
                obs += [o, o2]
                goals += [g, g]
        return np.concatenate(obs), np.concatenate(goals)


# ---------------------------------------------------------------- the gradient step

def own_core(cfg: Her, dims: dict, seed: int):
    """Baselines' DDPG: Glorot-uniform layers with zero biases, a tanh actor, a linear
    critic on (o, g, u), targets clipped to [-1/(1-gamma), 0], action L2 on the actor."""
    import jax
    import jax.numpy as jnp
    import optax

    def init(key, sizes):
        p = []
        for n_in, n_out in zip(sizes[:-1], sizes[1:]):
            key, k = jax.random.split(key)
            lim = np.sqrt(6.0 / (n_in + n_out))
            p.append((jax.random.uniform(k, (n_in, n_out), minval=-lim, maxval=lim),
                      jnp.zeros(n_out)))
        return p

    def mlp(p, x):
        for i, (w, b) in enumerate(p):
            x = x @ w + b
            if i < len(p) - 1:
                x = jax.nn.relu(x)
        return x

    pi = lambda p, o, g: jnp.tanh(mlp(p, jnp.concatenate([o, g], -1)))  # noqa: E731
    q = lambda p, o, g, u: mlp(p, jnp.concatenate([o, g, u], -1))[..., 0]  # noqa: E731
    hid = [cfg.hidden] * cfg.layers
    ka, kc = jax.random.split(jax.random.PRNGKey(seed))
    a = init(ka, [dims["o"] + dims["g"], *hid, dims["u"]])
    c = init(kc, [dims["o"] + dims["g"] + dims["u"], *hid, 1])
    opt = optax.adam(cfg.lr)
    st = {"a": a, "c": c, "at": a, "ct": c, "oa": opt.init(a), "oc": opt.init(c)}
    clip_return = 1.0 / (1.0 - cfg.gamma)

    def one(st, b):
        u2 = pi(st["at"], b["o2"], b["g"])
        y = b["r"] + cfg.gamma * (1.0 - b["done"]) * q(st["ct"], b["o2"], b["g"], u2)
        y = jax.lax.stop_gradient(jnp.clip(y, -clip_return, 0.0))
        lc, gc = jax.value_and_grad(lambda c: jnp.mean((q(c, b["o"], b["g"], b["u"]) - y) ** 2)
                                    )(st["c"])
        uc, oc = opt.update(gc, st["oc"], st["c"])
        c = optax.apply_updates(st["c"], uc)

        def la(a):
            u = pi(a, b["o"], b["g"])
            return -jnp.mean(q(c, b["o"], b["g"], u)) + cfg.action_l2 * jnp.mean(u * u)
        lval, ga = jax.value_and_grad(la)(st["a"])
        ua, oa = opt.update(ga, st["oa"], st["a"])
        return {**st, "a": optax.apply_updates(st["a"], ua), "c": c, "oa": oa, "oc": oc}, \
            (lc, lval)

    @jax.jit
    def learn(st, batches):
        st, (lc, la) = jax.lax.scan(one, st, batches)
        mix = partial(jax.tree_util.tree_map, lambda t, o: cfg.polyak * t + (1 - cfg.polyak) * o)
        return {**st, "at": mix(st["at"], st["a"]), "ct": mix(st["ct"], st["c"])}, lc[-1]

    def step(st, b):  # b: normalised arrays, leading axis the updates
        return learn(st, {k: jnp.asarray(v) for k, v in b.items()})

    def act(st, o, g):
        return np.asarray(pi(st["a"], o, g))

    return st, step, act, lambda st: jax.tree_util.tree_leaves(st)


def hsl_core(cfg: Her, dims: dict, seed: int):
    """hsl.rl.update's gradient step with the same settings (a linear critic, budget 50 as the
    target clip, terminal transitions only with ``end_at_goal``); hsl.rl.nets'
    initialisation."""
    from hsl.rl import update as U
    from hsl.rl.nets import actor, init_level
    params = init_level(seed, dims["o"], dims["g"], dims["u"], (cfg.hidden,) * cfg.layers)
    hyper = U.Hyper(round(1.0 / (1.0 - cfg.gamma)), cfg.gamma, 1 - cfg.polyak, cfg.lr, cfg.lr,
                    cfg.action_l2, True)
    st = U.init_state(params, hyper)
    ident = None  # inputs arrive normalised already

    def step(st, b):
        raw = {"s": b["o"], "g": b["g"], "s2": b["o2"], "a": b["u"], "r": b["r"],
               "done": b["done"]}
        st, m = U.learn_step(st, raw, ident, hyper, 1 - cfg.polyak)
        return st, m["critic_loss"]

    cache = {}

    def act(st, o, g):  # numpy copies of the actor, once per round of updates
        if cache.get("of") is not st["actor"]:
            cache.update(of=st["actor"], p=U.to_numpy(st["actor"]))
        return actor(np, cache["p"], o, g)

    return st, step, act, U.flatten


CORES = {"hsl": hsl_core, "own": own_core}


# ---------------------------------------------------------------- the run

class Agent:
    def __init__(self, cfg: Her, dims: dict, seed: int, core: str):
        self.cfg, self.rng = cfg, np.random.default_rng(seed)
        self.st, self._step, self._act, self.leaves = CORES[core](cfg, dims, seed)
        self.norm_o = Normaliser(dims["o"], cfg.norm_eps, cfg.norm_clip)
        self.norm_g = Normaliser(dims["g"], cfg.norm_eps, cfg.norm_clip)
        self.buffer = EpisodeBuffer(cfg.buffer_episodes, dims)

    def prep(self, o, g):
        """Clipped observations, normalised and clipped inputs."""
        c = self.cfg
        o = np.clip(o, -c.clip_obs, c.clip_obs)
        g = np.clip(g, -c.clip_obs, c.clip_obs)
        (mo, so), (mg, sg) = self.norm_o.stats(), self.norm_g.stats()
        return (np.clip((o - mo) / so, -c.norm_clip, c.norm_clip).astype(np.float32),
                np.clip((g - mg) / sg, -c.norm_clip, c.norm_clip).astype(np.float32))

    def act(self, o, g, explore: bool) -> np.ndarray:
        on, gn = self.prep(o[None], g[None])
        u = self._act(self.st, on, gn)[0]
        if explore:
            c = self.cfg
            u = np.clip(u + c.noise * self.rng.standard_normal(u.shape), -1.0, 1.0)
            if self.rng.random() < c.random:
                u = self.rng.uniform(-1.0, 1.0, u.shape)
        return u.astype(np.float32)

    def store(self, episodes: list[dict]) -> None:
        for ep in episodes:
            self.buffer.add(ep)
        # Baselines' normaliser update: the new episodes' transitions, with future goals.
        tmp = EpisodeBuffer(len(episodes), {"o": episodes[0]["o"].shape[1],
                                            "g": episodes[0]["g"].shape[1],
                                            "u": episodes[0]["u"].shape[1]})
        for ep in episodes:
            tmp.add(ep)
        if self.cfg.stats == "hsl":
            o, g = tmp.hsl_stats(self.rng, self.cfg)
        else:
            b = tmp.sample(self.rng, sum(len(ep["u"]) for ep in episodes), self.cfg)
            o, g = b["o"], b["g"]
        self.norm_o.update(np.clip(o, -self.cfg.clip_obs, self.cfg.clip_obs))
        self.norm_g.update(np.clip(g, -self.cfg.clip_obs, self.cfg.clip_obs))

    def learn(self) -> float:
        """One round of updates; the last critic loss."""
        c = self.cfg
        b = self.buffer.sample(self.rng, c.batch * c.updates, c)
        o, g = self.prep(b["o"], b["g"])
        o2, _ = self.prep(b["o2"], b["g"])
        batches = {"o": o, "g": g, "o2": o2, "u": b["u"], "r": b["r"], "done": b["done"]}
        batches = {k: v.reshape(c.updates, c.batch, *v.shape[1:]) for k, v in batches.items()}
        self.st, loss = self._step(self.st, batches)
        return float(loss)


def rollout(env, agent: Agent, seed: int, explore: bool):
    obs, _ = env.reset(seed=seed)
    ep = {"o": [obs["observation"]], "ag": [obs["achieved_goal"]], "g": [], "u": []}
    info = {}
    for _ in range(T):
        g = obs["desired_goal"]
        u = agent.act(obs["observation"], g, explore)
        obs, _, _, _, info = env.step(u)
        ep["o"].append(obs["observation"])
        ep["ag"].append(obs["achieved_goal"])
        ep["g"].append(g)
        ep["u"].append(u)
        if agent.cfg.end_at_goal and np.linalg.norm(
                obs["achieved_goal"] - g) <= agent.cfg.threshold:
            break  # hsl's RL hole returns once its goal is reached
    return {k: np.asarray(v, np.float32) for k, v in ep.items()}, bool(info.get("is_success"))


def test(env, agent: Agent, n: int) -> float:
    from hsl.seeds import EVAL_SEED
    return sum(rollout(env, agent, EVAL_SEED + i, False)[1] for i in range(n)) / n


def path_of(core: str, seed: int, cfg: Her = Her()) -> Path:
    name = "her-reference" + ("" if core == "hsl" else "-" + core) + \
        ("-end" if cfg.end_at_goal else "") + ("" if cfg.stats == "baselines" else "-hslstats")
    return OUT / f"{name}-s{seed}.json"


def save_ckpt(path: Path, agent: Agent, episode: int, doc: dict) -> None:
    arrays = {f"st{i}": np.asarray(x) for i, x in enumerate(agent.leaves(agent.st))}
    b = agent.buffer
    arrays.update({f"buf_{k}": v[:b.size] for k, v in b.d.items()})
    for name, nm in (("no", agent.norm_o), ("ng", agent.norm_g)):
        arrays[f"{name}_sum"], arrays[f"{name}_sumsq"] = nm.sum, nm.sumsq
        arrays[f"{name}_count"] = np.asarray(nm.count)
    meta = {"episode": episode, "size": b.size, "next": b.next,
            "rng": agent.rng.bit_generator.state, "doc": doc}
    arrays["meta"] = np.asarray(json.dumps(meta))
    tmp = path.with_suffix(".tmp.npz")
    np.savez(tmp, **arrays)
    tmp.replace(path)


def load_ckpt(path: Path, agent: Agent) -> tuple[int, dict]:
    import jax
    z = np.load(path)
    meta = json.loads(str(z["meta"]))
    leaves, treedef = jax.tree_util.tree_flatten(agent.st)
    agent.st = jax.tree_util.tree_unflatten(
        treedef, [jax.numpy.asarray(z[f"st{i}"]) for i in range(len(leaves))])
    b = agent.buffer
    b.size, b.next = meta["size"], meta["next"]
    b.d["n"][:b.size] = T  # checkpoints of before the episode lengths were kept
    for k in b.d:
        if f"buf_{k}" in z:
            b.d[k][:b.size] = z[f"buf_{k}"]
    for name, nm in (("no", agent.norm_o), ("ng", agent.norm_g)):
        nm.sum, nm.sumsq = z[f"{name}_sum"], z[f"{name}_sumsq"]
        nm.count = int(z[f"{name}_count"])
    agent.rng.bit_generator.state = meta["rng"]
    return meta["episode"], meta["doc"]


def run(seed: int, episodes: int, core: str, test_every: int = 100, tests: int = 50,
        cfg: Her = Her()) -> Path:
    from hsl.seeds import train_seed
    out = path_of(core, seed, cfg)
    if out.exists():
        prev = json.loads(out.read_text())
        if prev.get("finished") and prev["curve"] and prev["curve"][-1][0] >= episodes:
            print(f"{out.name}: finished already")
            return out
    env = make_env()
    obs, _ = env.reset(seed=0)
    dims = {"o": obs["observation"].size, "g": obs["desired_goal"].size,
            "u": env.action_space.shape[0]}
    agent = Agent(cfg, dims, seed, core)
    CKPT.mkdir(parents=True, exist_ok=True)
    ckpt = CKPT / f"{out.stem}.npz"
    doc = {"config": out.stem.rsplit("-s", 1)[0], "program": "bench/her_reference.py",
           "task": "FetchPush-v4", "seed": seed, "episodes": episodes,
           "test_every": test_every, "test_episodes": tests, "core": core,
           "her_config": asdict(cfg), "xla_flags": os.environ.get("XLA_FLAGS", ""),
           "finished": False, "curve": [], "train_success": [], "cpu_seconds": 0.0}
    episode = 0
    if ckpt.exists():  # a run cut short, or a finished one extended to more episodes
        episode, doc = load_ckpt(ckpt, agent)
        doc["episodes"] = episodes
        print(f"resumed at episode {episode}", flush=True)
    t0, cpu0 = time.process_time(), doc["cpu_seconds"]
    ok = []
    while episode < episodes:
        eps = []
        for _ in range(cfg.episodes_per_cycle):
            ep, success = rollout(env, agent, train_seed(seed, episode), True)
            eps.append(ep)
            ok.append(success)
            episode += 1
        agent.store(eps)
        loss = agent.learn()
        if episode % test_every == 0 or episode >= episodes:
            rate = test(env, agent, tests)
            doc["curve"].append([episode, rate])
            doc["train_success"].append([episode, float(np.mean(ok))])
            doc["cpu_seconds"] = round(cpu0 + time.process_time() - t0, 1)
            doc["finished"] = episode >= episodes
            ok = []
            save_ckpt(ckpt, agent, episode, doc)
            OUT.mkdir(parents=True, exist_ok=True)
            tmp = out.with_suffix(".tmp")
            tmp.write_text(json.dumps(doc) + "\n")
            tmp.replace(out)
            print(f"episode {episode}: test success {100 * rate:.0f}%  train "
                  f"{100 * doc['train_success'][-1][1]:.0f}%  critic loss {loss:.4f}  "
                  f"{doc['cpu_seconds']:.0f} CPU s", flush=True)
    env.close()
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--episodes", type=int, default=2000)
    ap.add_argument("--core", choices=sorted(CORES), default="hsl")
    ap.add_argument("--test-every", type=int, default=100)
    ap.add_argument("--tests", type=int, default=50)
    ap.add_argument("--end-at-goal", action="store_true",
                    help="hsl's episode end at the goal and terminal transitions")
    ap.add_argument("--stats", choices=("baselines", "hsl"), default="baselines",
                    help="what the normaliser sees (hsl: s and s' of every transition, 4 "
                    "relabelled goals each)")
    a = ap.parse_args()
    run(a.seed, a.episodes, a.core, a.test_every, a.tests,
        Her(end_at_goal=a.end_at_goal, stats=a.stats))
    return 0


if __name__ == "__main__":
    sys.exit(main())
