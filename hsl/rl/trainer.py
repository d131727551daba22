"""The training loop of ``hsl train``: episodes, tests, checkpoints, transfer, resume.

Every ``test_every`` training episodes the greedy policy runs ``test_episodes`` held-out
episodes (seeds from hsl.seeds.EVAL_SEED, as every held-out episode of hsl) and the task's
success rate is recorded; the policy file and a checkpoint of everything else (optimiser
states, target networks, replay buffers, random generators; numpy arrays, no pickle) are then
written atomically, so an interruption or a failure keeps the last one.
"""

from __future__ import annotations

import io
import json
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable

import numpy as np

from ..check.rl import rl_specs
from ..demos.format import write_atomic
from ..errors import DataError, HslError, UsageError
from ..interp.bodies import Bodies, choose_bodies
from ..interp.machine import run_episode
from ..learn.data import encoding
from ..learn.features import make_layout
from ..learn.policy import Entry, Policy
from ..seeds import EVAL_SEED, train_seed
from .policyio import HacModel

if TYPE_CHECKING:
    from ..check.program import Program
    from ..robot import Robot
    from .agent import HacConfig

CKPT_SCHEMA = 1


class TrainFailed(HslError):
    """Training stopped on an error; what was trained before it is kept."""


@dataclass
class TrainResult:
    episodes: int
    history: list[dict] = field(default_factory=list)  # one row per test
    policy: Policy | None = None
    stopped: str = "done"  # done | until | interrupted


def load_init(paths, program, only=()) -> tuple[dict[str, HacModel], dict[str, Entry]]:
    """Skills from other policies, matched by name and signature: (RL holes, other skills);
    with ``only``, just those skills (the paper transfers the action level alone)."""
    hac: dict[str, HacModel] = {}
    other: dict[str, Entry] = {}
    for path in paths:
        pol = Policy.load(path, program, shared=True, only=only)
        for name, e in pol.entries.items():
            if isinstance(e.model, HacModel):
                hac[name] = e.model
            else:
                other[name] = e
    return hac, other


@dataclass
class Trainer:
    program: Program
    task: str
    robot: Robot
    config: HacConfig
    seed: int = 0
    init: tuple = ()
    init_skills: tuple = ()  # take only these skills from ``init``
    freeze: tuple = ()
    out: Path | None = None
    progress: Callable[[str], None] | None = None

    def __post_init__(self):
        from .agent import HacAgent
        from ..rlspec import hide_end_goal
        self.specs = rl_specs(self.program)
        if self.config.hide_goal:
            self.specs = hide_end_goal(self.specs)
        if not self.specs:
            holes = ", ".join(self.program.holes) or "none"
            raise UsageError(f"{self.program.path} has no hole learned by reinforcement (holes: "
                             f"{holes}); give a hole a clause such as 'reinforce goal (x) "
                             "achieved (x) within 1 cm budget 10 observe Sense'")
        if self.task not in self.program.tasks:
            raise UsageError(f"{self.program.path} has no task '{self.task}' (tasks: "
                             f"{', '.join(self.program.tasks) or 'none'})")
        for f in self.freeze:
            if f not in self.specs:
                raise UsageError(f"cannot freeze {f}: not a hole learned by reinforcement "
                                 f"here ({', '.join(sorted(self.specs))})")
        init_hac, self.fixed = load_init(self.init, self.program, self.init_skills)
        for f in self.freeze:
            if f not in init_hac:
                raise UsageError(f"cannot freeze {f}: no initial policy has it; a frozen "
                                 "skill must start from a trained one")
        for name in init_hac:
            if init_hac[name].spec != self.specs[name]:
                raise DataError(f"initial policy: skill {name} was trained with another "
                                "reinforce clause (goal, threshold, budget or range differ)")
        self.agent = HacAgent(self.specs, self.config, self.seed, init_hac, self.freeze)
        fixed = Policy(self.program.name, "hsl", self.fixed) if self.fixed else None
        self.base = choose_bodies(self.program, policy=fixed)
        missing = [h for h in self.program.holes
                   if h not in self.specs and self.base.get(h) is None]
        if missing:
            raise UsageError(f"{', '.join(missing)}: a hole without a 'reinforce' clause needs "
                             "a model from an initial policy (one learned from "
                             "demonstrations)")
        self.episode = 0
        self.history: list[dict] = []

    # ------------------------------------------------------------------ episodes

    def run(self, ctx, seed: int):
        table, kinds = dict(self.base.table), dict(self.base.kinds)
        for name, b in self.agent.bodies(ctx).items():
            table[name], kinds[name] = b, "learned"
        bs = Bodies(self.program, table, kinds, has_policy=True)
        return run_episode(self.program, self.task, self.robot, seed=seed, bodies=bs, trace=False)

    def evaluate(self, n: int) -> dict:
        from .agent import Rollout
        ok = 0
        stats: dict[str, list[int]] = {}  # level -> [subgoals given, reached]
        for i in range(n):
            ctx = Rollout(test=True)
            ep = self.run(ctx, EVAL_SEED + i)
            ok += bool(ep.success)
            for name, (calls, hit) in ctx.stats.items():
                s = stats.setdefault(name, [0, 0])
                s[0] += calls
                s[1] += hit
        return {"success": ok / max(n, 1),
                "subgoal": {k: (v[1] / v[0] if v[0] else 0.0) for k, v in stats.items()}}

    def train(self, episodes: int, test_every: int, test_episodes: int,
              until: float | None = None, until_skill: str | None = None) -> TrainResult:
        """Train to ``episodes`` in all; with ``until``, stop once the test success rate (of
        the task, or how often ``until_skill`` reached its goal) reaches it."""
        from .agent import Rollout, TrainingError
        res = TrainResult(self.episode, self.history)
        t0 = time.perf_counter()
        try:
            while self.episode < episodes:
                ctx = Rollout(test=False)
                self.run(ctx, train_seed(self.seed, self.episode))
                self.agent.learn()
                self.episode += 1
                if self.episode % test_every == 0 or self.episode == episodes:
                    row = {"episode": self.episode, **self.evaluate(test_episodes),
                           "wall": round(time.perf_counter() - t0, 2)}
                    self.history.append(row)
                    self.checkpoint()
                    self._say(row)
                    rate = row["success"] if until_skill is None else \
                        row["subgoal"].get(until_skill, 0.0)
                    if until is not None and rate >= until:
                        res.stopped = "until"
                        break
        except KeyboardInterrupt:
            res.stopped = "interrupted"
            self._say(None, f"interrupted at episode {self.episode}; "
                      + (f"kept the checkpoint of episode {self.history[-1]['episode']}"
                         if self.history else "nothing was tested yet, nothing saved"))
        except TrainingError as e:
            kept = (f"the policy of episode {self.history[-1]['episode']} is kept in {self.out}"
                    if self.history and self.out else "nothing was saved")
            raise TrainFailed(f"training stopped at episode {self.episode + 1}: {e}; {kept}",
                              ) from None
        res.episodes, res.policy = self.episode, self.policy()
        return res

    def _say(self, row, text: str | None = None) -> None:
        if self.progress is None:
            return
        if text is None:
            sub = "  ".join(f"{k} {100 * v:.0f}%" for k, v in sorted(row["subgoal"].items()))
            text = (f"episode {row['episode']}: test success {100 * row['success']:.0f}% "
                    f"({sub} reached)  {row['wall']:.0f}s")
        self.progress(text)

    # ------------------------------------------------------------------ files

    def policy(self) -> Policy:
        enc = encoding("hsl")
        last: dict[str, Any] = self.history[-1] if self.history else {"success": 0.0,
                                                                       "subgoal": {}}
        entries = dict(self.fixed)
        for name in self.specs:
            sig = self.program.signatures[name]
            lv = self.agent.levels[name]
            trained = {"episodes": self.episode, "updates": lv.updates, "task": self.task,
                       "test_success": last["success"],
                       "reached": last["subgoal"].get(name, 0.0)}
            entries[name] = Entry(sig, make_layout(sig, enc), self.agent.model(name, trained),
                                  last["success"] >= 0.9, "rl", trained)
        return Policy(self.program.name, "hsl", entries)

    def ckpt_path(self) -> Path:
        return Path(str(self.out) + ".train.npz")

    def checkpoint(self) -> None:
        if self.out is None:
            return
        from .update import flatten
        arrays: dict[str, Any] = {}  # savez's keywords: array names
        meta: dict[str, Any] = {"schema": CKPT_SCHEMA, "episode": self.episode,
                                "task": self.task, "seed": self.seed, "history": self.history,
                                "config": asdict(self.config), "levels": {}}
        for k, (name, lv) in enumerate(sorted(self.agent.levels.items())):
            for i, x in enumerate(flatten(lv.state)):
                arrays[f"L{k}_state_{i}"] = x
            for key, x in lv.buffer.state().items():
                arrays[f"L{k}_buf_{key}"] = np.asarray(x)
            if lv.norm is not None:
                arrays[f"L{k}_norm_mean"], arrays[f"L{k}_norm_std"] = lv.norm
            for key, x in lv.stats.state().items():
                arrays[f"L{k}_stats_{key}"] = x
            meta["levels"][name] = {"index": k, "hash": self.program.signatures[name].hash,
                                    "rng": lv.rng.bit_generator.state, "updates": lv.updates,
                                    "invocations": lv.invocations, "reached": lv.reached}
        arrays["meta"] = np.asarray(json.dumps(meta))
        buf = io.BytesIO()
        np.savez(buf, **arrays)
        self.policy().save(self.out)
        write_atomic(self.ckpt_path(), buf.getvalue())

    def resume(self) -> None:
        from .update import unflatten
        from ..files import Missing
        from .ckptcheck import open_checkpoint
        path = self.ckpt_path()
        try:  # bounded, checked: the arrays (by name) and the metadata
            z, meta = open_checkpoint(path)
        except Missing:
            raise UsageError(f"no checkpoint {path} to resume from (train once without "
                             "resuming first)") from None
        if meta.get("schema") != CKPT_SCHEMA or meta.get("task") != self.task or \
                set(meta.get("levels", {})) != set(self.agent.levels):
            raise DataError(f"{path}: a checkpoint of another task or sketch; start again "
                            "instead of resuming")
        try:
            for name, m in meta["levels"].items():
                lv, k = self.agent.levels[name], m["index"]
                if m["hash"] != self.program.signatures[name].hash:
                    raise ValueError(f"skill {name} changed")
                n = sum(1 for key in z if key.startswith(f"L{k}_state_"))
                lv.state = unflatten(lv.state, [z[f"L{k}_state_{i}"] for i in range(n)])
                pre = f"L{k}_buf_"
                lv.buffer.load({key[len(pre):]: z[key] for key in z if key.startswith(pre)})
                lv.rng.bit_generator.state = m["rng"]
                if f"L{k}_norm_mean" in z:
                    lv.norm = (z[f"L{k}_norm_mean"], z[f"L{k}_norm_std"])
                if f"L{k}_stats_n" in z:
                    lv.stats.load({key: z[f"L{k}_stats_{key}"] for key in ("n", "sum", "sumsq")})
                lv.updates, lv.invocations, lv.reached = m["updates"], m["invocations"], \
                    m["reached"]
                lv.actor_np = self.agent.acting(lv)
        except (KeyError, ValueError, TypeError) as e:
            raise DataError(f"{path}: checkpoint does not fit this sketch ({e})") from None
        self.episode, self.history = int(meta["episode"]), list(meta["history"])
        self.agent.episodes = self.episode
