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
