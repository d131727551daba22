"""Shared by the tests of hsl.rl."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
TOY = ROOT / "programs" / "rl" / "toy_reach.hsl"
DATA_DIR = Path(__file__).resolve().parent / "data"
# hsl train's defaults (the paper's code's settings: its one level is HER's DDPG, 3 x 256) but
# for a smaller minibatch and fewer updates, to keep the suite fast: measured on seed 0, the
# defaults alone reach 90% at 200 episodes in 34 CPU s, these 94% at 200 in 12 CPU s.
FAST = ["--batch", "128", "--updates", "20", "--test-episodes", "50", "-q"]


def report(path) -> dict:
    doc = json.loads(Path(path).read_text())
    return {n: d["report"] for n, d in doc["skills"].items()}


def bench_module(name: str):
    """bench/NAME.py loaded as a module (the benchmarks are scripts, not a package)."""
    spec = importlib.util.spec_from_file_location(name, ROOT / "bench" / f"{name}.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod
