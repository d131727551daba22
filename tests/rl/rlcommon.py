"""Shared by the tests of hsl.rl."""

from __future__ import annotations

import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
TOY = ROOT / "programs" / "rl" / "toy_reach.hsl"
DATA_DIR = Path(__file__).resolve().parent / "data"
# Small batches and few updates: the toy's one-dimensional level learns in a few hundred
# episodes this way (HAC's 1024 x 40 is for the Fetch tasks).
FAST = ["--batch", "128", "--updates", "20", "--test-episodes", "50", "-q"]


def report(path) -> dict:
    doc = json.loads(Path(path).read_text())
    return {n: d["report"] for n, d in doc["skills"].items()}
