"""The transfer study's vocabulary (:mod:`.hrl`): its scenarios and agents, its sizes, the
jobs (training runs) a size is made of, and what a run records (:class:`Run`, its tests)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

from ..errors import UsageError
from .base import Result
from .gap import GapStudy

SCENARIOS = (("push_gate", "push"), ("push_gap", "push"),
             ("pick_and_place_wall", "pick_and_place"), ("pick_and_place_table", "pick_and_place"))
LOW = "MoveCube"  # the action level: what is transferred


class Agent(NamedTuple):
    """Which agent a study trains: its sketch per base task (programs/rl, its variants share
    it) and whether it runs hsl train's defaults of before (hsl.rl.config.BEFORE)."""

    sketches: dict
    before: bool


AGENTS = {
    # hsl train's defaults, the transfer paper's code's settings, Top's budget 10
    "default": Agent({"push": "fetch_push.hsl", "pick_and_place": "fetch_pick.hsl"}, False),
    # what the stored scaled study ran: the defaults of before and Top's budget 5
    "before": Agent({"push": "fetch_push_top5.hsl", "pick_and_place": "fetch_pick_top5.hsl"},
                    True),
}
KINDS = ("transfer", "scratch")


@dataclass(frozen=True)
class HrlSize:
    seeds: int  # runs per scenario and kind (scratch, transfer)
    pretrain_seeds: int  # pretraining runs per base task; transfer seed s starts from s % this
    pretrain: int  # at most this many episodes of both levels on a base task ...
    until: float  # ... stopped at this test success rate ...
    criterion: str  # ... of the task ("task") or of the action level reaching its subgoals
    episodes: int  # training episodes per variant run
    test_every: int
    test_episodes: int
    # minibatch, updates per level and episode, warm-up: 0 is hsl train's default (HacConfig)
    batch: int
    updates: int
    warmup: int
    variants: tuple[str, ...]
    pretrain_caps: tuple[tuple[str, int], ...] = ()  # base tasks whose cap is not ``pretrain``
    agent: str = "default"  # a key of AGENTS

    def __post_init__(self):
        # fewer seeds than pretrainings (--seeds 1): one pretraining per transfer seed at most
        object.__setattr__(self, "pretrain_seeds", min(self.pretrain_seeds, self.seeds))

    def cap(self, base: str) -> int:
        """The pretraining's episode cap on base task ``base``."""
        return dict(self.pretrain_caps).get(base, self.pretrain)


ALL = tuple(s[0] for s in SCENARIOS)
PUSH = ("push_gate", "push_gap")
# paper (the default: what docs/results.md holds, a study under way): the paper's protocol
# (Figs. 5-6) on all four variants with hsl train's defaults (the paper's code's settings):
# 5 seeds, a pretraining per seed and base task to 90% test success (at most 4,000 episodes
# on push, 12,000 on pick and place: the paper's agent needed 2,200 and 5,500; hsl's passed
# 90% at 6,200-9,200, four seeds of five after the 8,000 of before, which would have sent a
# MoveCube short of the protocol's 90% into their transfer runs), 5,000 episodes per
# variant run, tests of 50 episodes every 100.
# scaled: the study docs/results.md held before, what fitted two cores in about 2 hours:
# push variants, one 10,000-episode pretraining for every transfer seed, 3,000 episodes per
# variant run, minibatch 256, with hsl train's defaults of before and Top's budget 5.
SIZES = {
    "paper": HrlSize(5, 5, 4000, 0.9, "task", 5000, 100, 50, 0, 0, 0, ALL,
                     pretrain_caps=(("pick_and_place", 12000),)),
    "scaled": HrlSize(5, 1, 10000, 0.9, "task", 3000, 250, 20, 256, 40, 1024, PUSH,
                      agent="before"),
    "quick": HrlSize(1, 1, 300, 0.9, LOW, 0, 50, 10, 64, 10, 256, ()),
}


@dataclass(frozen=True)
class Job:
    """One training run: everything that decides its result (a finished run of an equal job
    is reused, not rerun)."""

    kind: str  # pretrain, scratch or transfer
    program: str  # a sketch of programs/rl
    task: str
    seed: int
    episodes: int
    batch: int  # these three: 0 is hsl train's default
    updates: int
    warmup: int
    test_every: int
    test_episodes: int
    init: tuple[str, ...] = ()  # the pretraining runs (keys) whose action level it starts from
    until: float | None = None
    until_skill: str | None = None
    robot_dir: str | None = None
    agent: str = "default"  # a key of AGENTS

    @property
    def key(self) -> str:
        return f"{self.kind}_{self.task}_{self.seed}"


@dataclass
class Test:
    """One test of a training run (a row of hsl train's history)."""

    episode: int  # training episodes before it
    success: float  # the task's success rate on the held-out test episodes
    subgoal: dict[str, float]  # per level: how often it reached the subgoals it was given
    wall: float  # seconds since the run started


NO_TEST = Test(0, 0.0, {}, 0.0)  # what a run that was never tested reports


@dataclass
class Run:
    """What one training run recorded: its test history and what it cost."""

    kind: str
    task: str
    seed: int
    init: list[str]  # the policy files it started from, their names in the working folder
    program: str
    policy: str  # the policy file it wrote, its name in the working folder
    episodes: int
    history: list[Test]
    error: str | None
    seconds: float
    reused: bool = False
    cpu_seconds: float | None = None  # the worker process's CPU time (records before: none)
    resumed_at: int | None = None  # the episode of the checkpoint it continued from, if any
    # what computed it (provenance.platform: packages, vector instructions; records before:
    # none): the same seed elsewhere is not always the same run
    platform: dict[str, str] | None = None

    @property
    def last(self) -> Test:
        return self.history[-1] if self.history else NO_TEST


@dataclass(kw_only=True)
class HrlResult(Result):
    size: HrlSize
    pretrain: list[Run]
    training: list[Run]
    push_gap: GapStudy | None = None  # seed 0's transferred agent, with its critic
    push_gap_ends: dict[str, GapStudy] = field(default_factory=dict)  # summed over seeds


def jobs(size: HrlSize, robot_dir=None) -> tuple[list[Job], list[Job], list[Job]]:
    """The pretraining runs (one per base task and seed), the scratch and the transfer runs;
    transfer seed s starts from the pretraining of its base task with seed s % pretrain_seeds."""
    unknown = [v for v in size.variants if v not in ALL]
    if unknown:
        raise UsageError(f"variants: {', '.join(unknown)} is not a variant of the study "
                         f"({', '.join(ALL)})")
    if size.agent not in AGENTS:
        raise UsageError(f"agent: {size.agent} is not an agent of the study "
                         f"({', '.join(AGENTS)})")
    sketches = AGENTS[size.agent].sketches
    common = dict(batch=size.batch, updates=size.updates, warmup=size.warmup,
                  test_every=size.test_every, test_episodes=size.test_episodes,
                  robot_dir=robot_dir, agent=size.agent)
    bases = sorted({b for v, b in SCENARIOS if v in size.variants}) or ["push"]
    pre = [Job("pretrain", sketches[b], b, s, size.cap(b), until=size.until,
               until_skill=None if size.criterion == "task" else size.criterion, **common)
           for b in bases for s in range(size.pretrain_seeds)]
    variant = {kind: [Job(kind, sketches[b], v, s, size.episodes,
                          init=(f"pretrain_{b}_{s % size.pretrain_seeds}",)
                          if kind == "transfer" else (), **common)
                      for v, b in SCENARIOS if v in size.variants
                      for s in range(size.seeds)] for kind in KINDS}
    return pre, variant["scratch"], variant["transfer"]


def line(r: Run) -> str:
    last = r.last
    return (f"{r.kind} {r.task} seed {r.seed}: {r.episodes} episodes, test success "
            f"{100 * last.success:.0f}%, {LOW} {100 * last.subgoal.get(LOW, 0):.0f}% "
            f"({r.seconds} s)" + (f"; {r.error}" if r.error else ""))


def episodes_to(history: list[Test], rate: float = 0.5, shift: int = 0) -> int | None:
    """Training episodes until the test success rate first reaches ``rate``."""
    for row in history:
        if row.success >= rate:
            return row.episode + shift
    return None
