"""The HAC agent: one level per RL hole, each with its networks, optimiser and replay buffer.

Levels act through skill bodies (the interpreter drives them like any other body); a
``Rollout`` carries what one episode's levels share: whether it is a test episode, which
subgoals are being tested, and each level's counts.  The interpreter terminates every
invocation (hsl.robot.Activation), also one the episode's end or a failure cut short, which
then stores what it recorded.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .body import HacActivation, to_action, to_norm
from .buffer import ReplayBuffer
from .hindsight import (Pending, action_replay, future_replay, goal_replay, hindsight_action,
                        penalty, reached, replay_indices)
from .nets import RunningNorm, init_level, measure_norm
from .policyio import HacModel
from ..rlspec import HacSpec
from .config import BEFORE, HacConfig  # noqa: F401  (hsl.rl.agent.HacConfig, as before)


class TrainingError(Exception):
    """Training cannot go on (the losses or weights stopped being finite)."""


@dataclass
class Level:
    spec: HacSpec
    state: dict  # the training pytree (hsl.rl.update.init_state)
    actor_np: dict  # numpy copy of the online actor, for acting
    norm: tuple | None  # input statistics (hsl.rl.nets.normalize) the actor acts with
    buffer: ReplayBuffer
    rng: np.random.Generator
    stats: RunningNorm
    frozen: bool = False
    invocations: int = 0
    reached: int = 0
    updates: int = 0
    losses: dict = field(default_factory=dict)

    def store(self, ts, achieved2=None, seq: int = -1) -> int:
        """Transitions into the buffer, their states and goals into the running statistics;
        the index of the last one."""
        i = -1
        for t in ts:
            i = self.buffer.add(t, achieved2, seq)
        self.observe(ts)
        return i

    def observe(self, ts) -> None:
        """The states and goals of ``ts`` into the running statistics (one call)."""
        if ts:
            self.stats.add(np.asarray([t.s for t in ts] + [t.s2 for t in ts]),
                           np.asarray([t.g for t in ts] * 2))


@dataclass
class Rollout:
    """What the levels of one episode share."""

    test: bool
    tested: dict = field(default_factory=dict)  # skill -> whether its next call is a test
    stats: dict = field(default_factory=dict)  # skill -> [invocations, goal reached]
    active: list = field(default_factory=list)  # the open invocations, outermost first
    # skill -> whether its last call used its whole budget without reaching its goal
    maxed: dict = field(default_factory=dict)
    moves: int = 0  # robot actions chosen so far


class TrainActivation(HacActivation):
    """An RL hole that explores, records HAC's transitions, and tests subgoals."""

    def __init__(self, agent: "HacAgent", level: Level, ctx: Rollout, args: tuple):
        super().__init__(level.spec, level.actor_np, args, level.norm)
        self.agent, self.level, self.ctx = agent, level, ctx
        self.tested = ctx.tested.pop(level.spec.skill, False)
        self.child_tested = False
        self.pending: list[Pending] = []
        self.stored: list[int] = []  # buffer rows of this invocation's action replays
        self.seq = level.buffer.new_seq()
        self.done = False
        top = agent.config.test_top_budget
        if ctx.test and top and level.spec.skill in agent.top:
            self.budget = top  # the paper's code: the top level goes on to the episode's end
        ctx.active.append(self)

    def _greedy(self) -> bool:
        return self.ctx.test or self.tested or self.level.frozen

    def choose(self, state, goal) -> np.ndarray:
        lv, cfg = self.level, self.agent.cfg(self.level.spec)
        if self._greedy():
            a = super().choose(state, goal)
        elif lv.rng.random() < cfg.random_action:
            a = lv.rng.uniform(-1.0, 1.0, lv.spec.action_dim).astype(np.float32)
        else:
            a = super().choose(state, goal) + lv.rng.normal(0, cfg.noise, lv.spec.action_dim)
            a = np.clip(a, -1.0, 1.0).astype(np.float32)
        child = self.spec.child
        if child is not None:
            self.child_tested = self.tested or (not self.ctx.test and
                                                lv.rng.random() < cfg.test_subgoal)
            self.ctx.tested[child] = self.child_tested
        else:
            self.ctx.moves += 1
        return np.asarray(a, np.float32)

    def out_of_moves(self) -> bool:
        limit = self.agent.config.max_actions
        return bool(limit) and self.ctx.moves >= limit

    def after(self, state, achieved, obs) -> None:
        if self.ctx.test or self.level.frozen:
            return
        spec, lv = self.spec, self.level
        # called once a step of this level has acted: its state and action are set
        assert self.state is not None and self.action is not None
        ha, missed = self.action, False
        if spec.child is not None:
            child = self.agent.levels[spec.child].spec
            got = obs[list(child.achieved)]
            subgoal = np.asarray(to_action(spec, self.action), np.float32)
            missed = not reached(got, subgoal, child.threshold)
            ha = to_norm(spec, hindsight_action(subgoal, got, child.threshold))
        her = self.agent.cfg(spec).relabel == "her"
        self.stored.append(lv.store(
            [action_replay(self.state, ha, state, self.goal, achieved, spec.threshold)],
            achieved, self.seq if her else -1))
        self.pending.append(Pending(self.state, ha, state, achieved))
        # HAC penalises a tested subgoal the level below missed with its budget used up, not
        # one it left because a goal above was reached first
        if self.child_tested and missed and self.ctx.maxed.pop(spec.child, True):
            lv.store([penalty(self.state, self.action, state, self.goal, spec.budget)])

    def goal_above(self, obs) -> bool:
        if not self.agent.config.stop_above:
            return False
        above = self.ctx.active[:self.ctx.active.index(self)]
        return any(a.goal is not None and a.spec.observe == self.spec.observe and
                   reached(obs[list(a.spec.achieved)], a.goal, a.spec.threshold)
                   for a in above)

    def terminate(self, status: str) -> None:
        """The interpreter's end of this invocation (hsl.robot.Activation): however it ended,
        a return, the episode's end or a failure, what it recorded goes to the buffer."""
        self.finish()

    def finish(self) -> None:
        if self.done:
            return
        self.done = True
        self.ctx.active.remove(self)
        self.ctx.maxed[self.spec.skill] = self.n_actions >= self.budget and not self.reached
        lv = self.level
        st = self.ctx.stats.setdefault(self.spec.skill, [0, 0])
        st[0] += 1
        st[1] += int(self.reached)
        if not self.ctx.test:
            lv.invocations += 1
            lv.reached += int(self.reached)
        if self.ctx.test or lv.frozen:
            return
        cfg = self.agent.cfg(self.spec)
        if cfg.relabel == "her":
            lv.buffer.close_seq(self.stored)
            # The statistics see relabelled goals as the minibatches will (HER's normaliser).
            lv.observe(future_replay(lv.rng, self.pending, cfg.future_k, self.spec.threshold))
        elif cfg.relabel == "future":
            lv.store(future_replay(lv.rng, self.pending, cfg.future_k, self.spec.threshold))
        else:
            idx = replay_indices(lv.rng, len(self.pending), cfg.replay_k,
                                 capped=cfg.relabel != "hac-k")
            lv.store(goal_replay(self.pending, idx, self.spec.threshold))


@dataclass(frozen=True)
class _TrainBody:
    agent: "HacAgent"
    level: Level
    ctx: Rollout

    def start(self, args: tuple) -> TrainActivation:
        return TrainActivation(self.agent, self.level, self.ctx, args)


class HacAgent:
    """Every RL hole of a sketch trained together, as HAC trains its levels."""

    def __init__(self, specs: dict[str, HacSpec], config: HacConfig, seed: int,
                 init: dict[str, HacModel] | None = None, frozen=()):
        from . import update as U  # JAX: only when training
        self.U = U
        self.config = config
        self.levels: dict[str, Level] = {}
        self.episodes = 0  # training episodes seen by learn()
        depth = _depths(specs)
        # the subgoal levels no RL level calls: their test budget may differ
        # (test_top_budget); a one-level sketch's level keeps its budget, as HER's episode
        self.top = {n for n in set(specs) - {s.child for s in specs.values()}
                    if specs[n].child is not None}
        for k, (name, spec) in enumerate(sorted(specs.items())):
            lc = config.level(spec)
            params = init_level(seed * 1000 + k, spec.state_dim, spec.goal_dim, spec.action_dim,
                                lc.hidden)
            norm = None
            if init and name in init:
                params = {"actor": init[name].actor, "critic": init[name].critic}
                norm = init[name].norm
            hyper = self.hyper(spec)
            # Transitions per invocation: about 1.5 + k per action (action replay, tests, k
            # relabelled goals; "her": 1.5), an invocation per call of the level above.
            per_act = 1.5 + {"her": 0, "future": lc.future_k}.get(lc.relabel, lc.replay_k)
            per_ep = int(per_act * spec.budget) * _calls_per_episode(specs, name, depth)
            cap = max(10_000, min(per_ep * lc.episodes_stored, 2_000_000))
            self.levels[name] = Level(
                spec, U.init_state(params, hyper), U.to_numpy(params["actor"]), norm,
                ReplayBuffer(cap, spec.state_dim, spec.action_dim, spec.goal_dim),
                np.random.default_rng([seed, k]), RunningNorm(spec.state_dim + spec.goal_dim),
                frozen=name in frozen)

    def cfg(self, spec: HacSpec) -> HacConfig:
        """The settings of one level (HacConfig.level)."""
        return self.config.level(spec)

    def hyper(self, spec: HacSpec):
        c = self.cfg(spec)
        l2 = c.action_l2 if spec.child is None else 0.0  # subgoals are not penalised
        return self.U.Hyper(spec.budget, c.gamma, c.tau, c.lr, c.lr, l2, c.linear_q,
                            c.target_nets, c.terminal, c.q_clip, c.pre_l2,
                            c.self_imitation)

    def acting(self, lv: Level) -> dict:
        """The numpy actor a level acts with: the online one, or its target (act_target)."""
        return self.U.to_numpy(lv.state["actor_t" if self.cfg(lv.spec).act_target
                                        else "actor"])

    def bodies(self, ctx: Rollout) -> dict:
        return {n: _TrainBody(self, lv, ctx) for n, lv in self.levels.items()}

    def learn(self) -> None:
        """The updates after a training episode (every ``learn_every``), then the target
        networks' soft update."""
        U = self.U
        self.episodes += 1
        if self.episodes % self.config.learn_every:
            return
        for name, lv in self.levels.items():
            c = self.cfg(lv.spec)
            if lv.frozen or lv.buffer.size < c.warmup:
                continue
            if c.norm == "running":
                lv.norm = lv.stats.norm()
            elif c.norm == "frozen" and lv.norm is None:
                b = lv.buffer.data
                lv.norm = measure_norm(b["s"][:lv.buffer.size], b["g"][:lv.buffer.size])
            n = c.batch * c.updates
            raw = lv.buffer.sample_future(lv.rng, n, c.future_p, lv.spec.threshold) \
                if c.relabel == "her" else lv.buffer.sample(lv.rng, n)
            raw = {k: v.reshape(c.updates, c.batch, *v.shape[1:]) for k, v in raw.items()}
            st, metrics = U.learn_step(lv.state, raw, lv.norm, self.hyper(lv.spec), c.tau)
            losses = {k: float(v) for k, v in metrics.items()}
            if not all(np.isfinite(v) for v in losses.values()):
                raise TrainingError(f"skill {name}: the losses are no longer finite "
                                    f"({', '.join(f'{k} {v}' for k, v in losses.items())})")
            lv.state, lv.losses = st, losses
            lv.actor_np = self.acting(lv)
            lv.updates += c.updates

    def model(self, name: str, trained: dict) -> HacModel:
        lv = self.levels[name]
        return HacModel(lv.spec, lv.actor_np, self.U.to_numpy(lv.state["critic"]), trained,
                        lv.norm)


def _depths(specs: dict[str, HacSpec]) -> dict[str, int]:
    """0 for the lowest level, one more per level above (by the action callee chain)."""
    out = {}
    for name in specs:
        d, cur, seen = 0, specs[name], set()
        while cur.child in specs and cur.child not in seen:
            seen.add(cur.child)
            cur, d = specs[cur.child], d + 1
        out[name] = d
    return out


def _calls_per_episode(specs, name, depth) -> int:
    """Invocations of a level per episode, at most: the budgets of the levels above."""
    n = 1
    for other, s in specs.items():
        if s.child == name:
            n *= s.budget * _calls_per_episode(specs, other, depth)
    return n
