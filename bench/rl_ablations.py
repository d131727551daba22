"""The learning-speed ablations of hsl train (docs/learning.md): one training run per call,
its test curve written to docs/results/rl_ablations/CONFIG-sSEED.json after every test, so
that a run cut short keeps its curve and a finished one is never run again; the training
checkpoint goes to out/rl_ablations/ (not committed), and a run cut short continues from it
when called again.

    python bench/rl_ablations.py CONFIG --seed S [--episodes N]
    python bench/rl_ablations.py --table          # the table of every curve saved

Each CONFIG is one row of CONFIGS: a sketch, a task and the HacConfig fields that differ from
hsl train's defaults (the transfer paper's code's settings).  The rows measured before those
became the defaults pin the defaults of before (hsl.rl.config.BEFORE), and the rows measured
before Top's self-imitation became a default pin it off (NO_SIL).  "today" rows are the
agent as it was before the learning-speed fixes (statistics frozen on the first transitions,
the end goal in every level's state, subgoal test rate 0.2); each "no-..." row undoes one
fix.
Run niced, one process per core at most:

    XLA_FLAGS="--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1" \\
        nice -n 19 python bench/rl_ablations.py flat-her --seed 0
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from dataclasses import asdict, replace
from pathlib import Path

from hsl.rl.config import BEFORE, HacConfig

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "docs" / "results" / "rl_ablations"
CKPT = ROOT / "out" / "rl_ablations"

# Rows measured before hsl train's defaults became the transfer paper's code's settings run
# with the defaults of before (BEFORE, every field whose default changed) and Top's budget 5
# (the *_top5 sketches, fetch_push.hsl and fetch_pick.hsl as they were), so each row still
# runs the agent it measured; the paper rows (push-paper*, pick-paper*) name their settings
# against today's defaults.
TODAY = {**BEFORE, "norm": "frozen", "hide_goal": False, "test_subgoal": 0.2,
         "stop_above": False}
# The one-factor push rows at minibatch 256 were measured before a level returned at a goal
# above its own (stop_above): they keep that episode end, so each compares with its curves.
B256 = {**BEFORE, "batch": 256, "stop_above": False}
# Hindsight experience replay's Fetch agent (OpenAI baselines' her config, one worker).
HER = {**BEFORE, "relabel": "her", "action_l2": 1.0, "hidden": (256, 256, 256), "batch": 256,
       "learn_every": 2, "noise": 0.2, "random_action": 0.3,
       "episodes_stored": 13_334}  # 1e6 transitions of 75 per episode (HER: 1e6)
FLAT, PUSH, PICK = "programs/rl/fetch_flat.hsl", "programs/rl/fetch_push_top5.hsl", \
    "programs/rl/fetch_pick_top5.hsl"
PUSH_PAPER = "programs/rl/fetch_push_paper.hsl"  # Top: 10 subgoals, the paper's code's box
PUSH_PAPER_TABLE = "programs/rl/fetch_push_paper_table.hsl"  # the same, on the table
PICK_PAPER = "programs/rl/fetch_pick_paper.hsl"  # Top: 10 subgoals in fetch_pick's box
# The transfer paper's code's settings are hsl train's defaults (HacConfig's docstring and
# comments cite them) but for Top's inputs, which that code feeds raw.
# The rows measured before Top's self-imitation became a default (HacConfig.self_imitation)
# run without it: NO_SIL, and the action level's fields as they were then.
ACTION_LEVEL_BEFORE_SIL = tuple(p for p in HacConfig().action_level if p[0] != "self_imitation")
NO_SIL = {"self_imitation": 0.0, "action_level": ACTION_LEVEL_BEFORE_SIL}
PAPER = {"norm": "none", **NO_SIL}
CONFIGS = {
    # the flat one-level agent: the shared core's sanity check (and reaching, its first step)
    "reach-default": ("programs/rl/fetch_reach.hsl", "push", {**BEFORE, "batch": 256}, 300),
    "flat-today": (FLAT, "push", {**TODAY, "batch": 256}, 2000),
    "flat-default": (FLAT, "push", {**BEFORE, "batch": 256}, 2000),
    "flat-her": (FLAT, "push", HER, 2000),
    "flat-her-linear": (FLAT, "push", {**HER, "linear_q": True}, 2000),
    # goals relabelled when stored (4 per transition), HER's settings otherwise
    "flat-her-stored": (FLAT, "push", {**HER, "relabel": "future"}, 2000),
    "flat-stored": (FLAT, "push", {**BEFORE, "batch": 256, "relabel": "future",
                                   "action_l2": 1.0}, 2000),
    # today's flat agent: hsl train's defaults, the paper's code's action level alone
    "flat-paper": (FLAT, "push", NO_SIL, 2000),
    # two-level HAC, push pretraining: hsl train's defaults of before, then one factor at a
    # time
    "push-today": (PUSH, "push", {**TODAY, "batch": 256}, 3000),
    "push-default": (PUSH, "push", BEFORE, 3000),
    # HAC's episode end off: a level goes on to its own goal or budget (hsl before)
    "push-no-stop-above": (PUSH, "push", {**BEFORE, "stop_above": False}, 3000),
    # HAC's code's Bellman targets: the online networks, no target networks
    "push-online": (PUSH, "push", {**BEFORE, "target_nets": False}, 3000),
    "push-b256": (PUSH, "push", B256, 3000),
    "push-frozen-norm": (PUSH, "push", {**B256, "norm": "frozen"}, 3000),
    "push-goal-seen": (PUSH, "push", {**B256, "hide_goal": False}, 3000),
    "push-lambda-0.2": (PUSH, "push", {**B256, "test_subgoal": 0.2}, 3000),
    "push-her-relabel": (PUSH, "push", {**B256, "relabel": "her"}, 3000),
    "push-l2": (PUSH, "push", {**B256, "action_l2": 1.0}, 3000),
    "push-l2-her": (PUSH, "push", {**B256, "action_l2": 1.0, "relabel": "her"}, 3000),
    "pick-default": (PICK, "pick_and_place", BEFORE, 6000),
    # the transfer paper's code's settings, both levels (PAPER), in its subgoal box
    "push-paper": (PUSH_PAPER, "push", PAPER, 3000),
    # one factor: Top with running input statistics (hsl's) instead of the raw inputs
    "push-paper-top-norm": (PUSH_PAPER, "push", NO_SIL, 3000),
    # and Top's subgoals on the table at the resting cube's height (fetch_push.hsl's box), out
    # of the box's corners in the air where push-paper-top-norm's seeds 1 and 2 were caught:
    # hsl train's defaults on fetch_push.hsl before Top's self-imitation
    "push-paper-table": (PUSH_PAPER_TABLE, "push", NO_SIL, 3000),
    # pick and place with push-paper-table's settings: Top's subgoals in fetch_pick.hsl's box
    # (hsl train's defaults on fetch_pick.hsl before Top's self-imitation)
    "pick-paper-table": (PICK_PAPER, "pick_and_place", NO_SIL, 6000),
    # Top's z saturated at its box's floor in pick-paper-table (its floor 0.5 cm below a
    # resting cube): the paper's code's box (floor 2.5 cm below), and fetch_pick's with its
    # floor 7.5 cm below the cube
    "pick-box-paper": ("programs/rl/fetch_pick_box_paper.hsl", "pick_and_place", NO_SIL,
                       6000),
    "pick-box-low": ("programs/rl/fetch_pick_box_low.hsl", "pick_and_place", NO_SIL, 6000),
    # the transfer paper's code's exact settings for pick and place: Top's raw inputs in its
    # box up to 1.1 m (PAPER, as push-paper)
    "pick-paper": ("programs/rl/fetch_pick_box_paper.hsl", "pick_and_place", PAPER, 6000),
    # Top's z saturated at its box's floor (bench/rl_critic_probe.py pick-paper-table --level
    # Top: before tanh about -37 after 8,000 episodes): a penalty on Top's actor output before
    # its tanh keeps it off the flat tails (MoveCube unpenalised)
    "pick-pre-l2-0.1": (PICK_PAPER, "pick_and_place", {**NO_SIL, "pre_l2": 0.1, "action_level": (
        *ACTION_LEVEL_BEFORE_SIL, ("pre_l2", 0.0))}, 6000),
    "pick-pre-l2-1": (PICK_PAPER, "pick_and_place", {**NO_SIL, "pre_l2": 1.0, "action_level": (
        *ACTION_LEVEL_BEFORE_SIL, ("pre_l2", 0.0))}, 6000),
    # hsl train's defaults now: Top's actor imitates its own hindsight successes where its
    # critic rates them above its action (HacConfig.self_imitation; the action level not). In
    # pick-paper-table's pretraining Top's critic rated the end goal as a subgoal far above
    # the actor's subgoal at the box's floor for goals in the air (Q about -0.5 against -10),
    # a plateau the actor's gradient cannot cross
    "pick-sil": (PICK_PAPER, "pick_and_place", {}, 8000),
    "push-sil": (PUSH_PAPER_TABLE, "push", {}, 3000),
    # self-imitation at both levels: the action level imitating its own hindsight successes
    # too, as Nair et al.'s agent imitates its demonstrations (it might speed up learning to
    # lift, which sets pick and place's pace once Top imitates)
    "pick-sil-both": (PICK_PAPER, "pick_and_place", {"action_level": (
        *ACTION_LEVEL_BEFORE_SIL, ("self_imitation", 1.0))}, 8000),
    # the replay buffers hold 3,000 episodes of the most an episode can store
    # (HacConfig.episodes_stored), the paper's code's 10^7 transitions never fill; in pick and
    # place about 5,600 of Top's episodes and 7,100 of MoveCube's, less than its pretraining's
    # 6,200-9,200. 10,000 keeps every episode of Top's, and MoveCube's up to the agent's cap
    # of 2,000,000 transitions (about 8,600)
    "pick-sil-buffer": (PICK_PAPER, "pick_and_place", {"episodes_stored": 10000}, 8000),
}
TEST_EVERY, TEST_EPISODES = 100, 50


def path_of(name: str, seed: int) -> Path:
    return OUT / f"{name}-s{seed}.json"


def save_curve(out: Path, doc: dict, history: list[dict], cpu_seconds: float) -> None:
    """A run's curve so far (its tests' success and subgoals reached, its CPU time) into
    ``doc``, written atomically to ``out``: a run cut short keeps the curve of its last test."""
    doc.update(curve=[[r["episode"], r["success"]] for r in history],
               reached=[[r["episode"], r["subgoal"]] for r in history],
               cpu_seconds=round(cpu_seconds, 1))
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(".tmp")
    tmp.write_text(json.dumps(doc, indent=None) + "\n")
    tmp.replace(out)


def run(name: str, seed: int, episodes: int | None) -> Path:
    from hsl.check import check_file
    from hsl.rl.agent import HacConfig
    from hsl.rl.trainer import Trainer
    from hsl.robot import open_robot
    program, task, fields, default_episodes = CONFIGS[name]
    episodes = episodes or default_episodes
    out = path_of(name, seed)
    if out.exists():
        prev = json.loads(out.read_text())
        if prev.get("finished") and (prev.get("curve") or [[0]])[-1][0] >= episodes:
            print(f"{out.name}: finished already")
            return out
    cfg = replace(HacConfig(), **fields)
    prog = check_file(ROOT / program)
    robot = open_robot(prog.manifest.name)
    t0 = time.process_time()
    doc = {"config": name, "program": program, "task": task, "seed": seed,
           "episodes": episodes, "test_every": TEST_EVERY, "test_episodes": TEST_EPISODES,
           "hac_config": asdict(cfg), "xla_flags": os.environ.get("XLA_FLAGS", ""),
           "finished": False}

    def save(line: str) -> None:
        print(line, flush=True)
        save_curve(out, doc, tr.history, doc.get("cpu_before", 0) + time.process_time() - t0)

    CKPT.mkdir(parents=True, exist_ok=True)
    policy = CKPT / f"{name}-s{seed}.policy.json"
    try:
        tr = Trainer(prog, task, robot, cfg, seed=seed, progress=save, out=policy)
        if tr.ckpt_path().exists():
            tr.resume()
            doc["cpu_before"] = json.loads(out.read_text()).get("cpu_seconds", 0) \
                if out.exists() else 0
            print(f"resumed at episode {tr.episode}", flush=True)
        tr.train(episodes, TEST_EVERY, TEST_EPISODES)
    finally:
        robot.close()
    doc["finished"] = True
    save(f"{out.name}: done")
    return out


def first(curve, rate: float):
    return next((e for e, s in curve if s >= rate), None)


def table() -> str:
    rows = {}
    for p in sorted(OUT.glob("*.json")):
        d = json.loads(p.read_text())
        rows.setdefault(d["config"], []).append(d)
    out = ["| config | seed | episodes | to 50% | to 90% | final (last 3 tests) | goals reached "
           "at the last test | CPU s |", "|---|---|---|---|---|---|---|---|"]
    # CONFIGS' rows in their order, then other benches' curves (bench/her_reference.py)
    for name in [*CONFIGS, *sorted(set(rows) - set(CONFIGS))]:
        for d in sorted(rows.get(name, []), key=lambda d: d["seed"]):
            c = d.get("curve", [])
            last = c[-3:]
            fin = sum(s for _, s in last) / len(last) if last else float("nan")
            done = c[-1][0] if c else 0
            ran = f"{done}" + ("" if d["finished"] else f" of {d['episodes']} (unfinished)")
            lv = (d.get("reached") or [[0, {}]])[-1][1]
            reach = ", ".join(f"{k} {100 * v:.0f}%" for k, v in sorted(lv.items())) or "-"
            out.append(f"| {name} | {d['seed']} | {ran} | {first(c, 0.5) or '-'} | "
                       f"{first(c, 0.9) or '-'} | {100 * fin:.0f}% | {reach} | "
                       f"{d['cpu_seconds']:.0f} |")
    return "\n".join(out)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("config", nargs="?", choices=sorted(CONFIGS))
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--episodes", type=int)
    ap.add_argument("--table", action="store_true")
    a = ap.parse_args()
    if a.table or a.config is None:
        print(table())
        return 0
    run(a.config, a.seed, a.episodes)
    return 0


if __name__ == "__main__":
    sys.exit(main())
