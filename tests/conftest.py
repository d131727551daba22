"""Shared fixtures: sketches checked against the bundled pure-Python toy robot."""

from __future__ import annotations

import pytest

from hsl.check import check_source
from hsl.robot import open_robot


@pytest.fixture
def toy():
    robot = open_robot("toy")
    yield robot
    robot.close()


@pytest.fixture
def sketch():
    """check_source with a `robot toy` header added."""
    def make(body: str, path: str = "t.hsl"):
        return check_source("robot toy\n" + body, path)
    return make


def _hostile_steps(line: str) -> dict[str, str]:
    """The audit's hostile step lines, made from one good step line of a demonstration."""
    import json
    step = json.loads(line)
    mark = 0.123456789  # a placeholder replaced by number literals json.dumps cannot write

    def args(first) -> str:
        return json.dumps({**step, "args": [first] + step["args"][1:]})

    return {
        "integer 10**309 in args": args(10**309),
        "integer of 4301 digits": args(mark).replace(str(mark), "9" * 4301),
        "depth 1e400": json.dumps({**step, "depth": mark}).replace(str(mark), "1e400"),
        "cnt 10**4000": json.dumps({**step, "cnt": mark}).replace(str(mark), "1" + "0" * 4000),
        "args 1e308": args(1e308),
        "args NaN": args(mark).replace(str(mark), "NaN"),
        "args -Infinity": args(mark).replace(str(mark), "-Infinity"),
        "nested 100000 deep": args(mark).replace(str(mark), "[" * 100_000 + "]" * 100_000),
    }


@pytest.fixture(scope="session")
def hostile_steps():
    """name -> function(good step line) -> hostile step line (huge numbers, deep nesting)."""
    return lambda line: _hostile_steps(line)
