"""Another run's training continued with a row's settings: a copy of its checkpoint goes on
training under bench/rl_ablations.py CONFIG's HacConfig fields (its sketch's skills must be
the run's), so that a change can be measured where a run stalled, against the same run
continued unchanged.  The curve (the run's earlier tests, then the new ones) is written to
docs/results/rl_ablations/NAME-sSEED.json after every test, like the ablations' own.

    python bench/rl_continue.py CONFIG --from POLICY --name NAME --episodes N [--seed S]

e.g. the HRL study's pick-and-place pretraining of seed 0, stalled at 60% at its cap of
8,000 episodes, continued with and without Top's self-imitation:

    python bench/rl_continue.py pick-sil --name pick-sil-from-8000 --episodes 9000 \\
        --from out/experiments/paper/hrl/pretrain_pick_and_place_0.policy.json
    python bench/rl_continue.py pick-paper-table --name pick-from-8000 --episodes 9000 \\
        --from out/experiments/paper/hrl/pretrain_pick_and_place_0.policy.json
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
import time
from dataclasses import asdict, replace
from pathlib import Path

import rl_ablations as R


def run(config: str, src: Path, name: str, episodes: int, seed: int) -> Path:
    from hsl.check import check_file
    from hsl.rl.config import HacConfig
    from hsl.rl.trainer import Trainer
    from hsl.robot import open_robot
    program, task, fields, _ = R.CONFIGS[config]
    cfg = replace(HacConfig(), **fields)
    R.CKPT.mkdir(parents=True, exist_ok=True)
    policy = R.CKPT / f"{name}-s{seed}.policy.json"
    if not Path(str(policy) + ".train.npz").exists():  # a first call: copy the run's state
        shutil.copy(src, policy)
        shutil.copy(str(src) + ".train.npz", str(policy) + ".train.npz")
    out = R.path_of(name, seed)
    before = json.loads(out.read_text()).get("cpu_seconds", 0) if out.exists() else 0
    doc = {"config": name, "settings": config, "from": src.name, "program": program,
           "task": task, "seed": seed, "episodes": episodes, "test_every": R.TEST_EVERY,
           "test_episodes": R.TEST_EPISODES, "hac_config": asdict(cfg), "finished": False}
    t0 = time.process_time()

    def save(line: str) -> None:
        print(line, flush=True)
        R.save_curve(out, doc, tr.history, before + time.process_time() - t0)

    prog = check_file(R.ROOT / program)
    robot = open_robot(prog.manifest.name)
    try:
        tr = Trainer(prog, task, robot, cfg, seed=seed, progress=save, out=policy)
        tr.resume()
        print(f"continuing at episode {tr.episode}", flush=True)
        tr.train(episodes, R.TEST_EVERY, R.TEST_EPISODES)
    finally:
        robot.close()
    doc["finished"] = True
    save(f"{out.name}: done")
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("config", choices=sorted(R.CONFIGS))
    ap.add_argument("--from", dest="src", type=Path, required=True,
                    help="policy file of the run to continue (its checkpoint beside it)")
    ap.add_argument("--name", required=True, help="the curve's name")
    ap.add_argument("--episodes", type=int, required=True, help="train until this episode")
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    run(a.config, a.src, a.name, a.episodes, a.seed)
    return 0


if __name__ == "__main__":
    sys.exit(main())
