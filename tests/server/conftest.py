"""Fixtures for the server tests: the real server per module, toy demonstrations."""

from __future__ import annotations

from pathlib import Path

import pytest

from hsl.check import check_file
from hsl.demos.format import encode
from hsl.demos.record import header_for
from hsl.interp import run_episode
from hsl.robot import open_robot

REACH = Path(__file__).resolve().parents[2] / "programs" / "examples" / "reach.hsl"


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    # Imported here: without the server extra it skips the module that asked for a server.
    from live_server import start_server

    s = start_server(tmp_path_factory.mktemp("server"), "--train-workers", "1")
    yield s
    s.stop()


@pytest.fixture(scope="session")
def reach():
    return check_file(REACH)


@pytest.fixture(scope="session")
def reach_text() -> str:
    return REACH.read_text()


@pytest.fixture(scope="session")
def toy_demos(reach):
    """Make demonstrations of reach on the toy robot with the oracle teacher: seed -> text."""
    robot = open_robot("toy")
    made: dict[int, str] = {}

    def make(seed: int) -> str:
        if seed not in made:
            ep = run_episode(reach, "reach", robot, seed=seed, teacher="oracle", trace=True)
            assert ep.success
            made[seed] = encode(header_for(reach, ep, "oracle", {"command": "test"}),
                                ep.steps).decode()
        return made[seed]
    yield make
    robot.close()
