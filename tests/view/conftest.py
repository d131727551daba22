"""Fixtures for the viewer: real demonstrations of the toy robot, and a headless Chromium."""

from __future__ import annotations

from pathlib import Path

import pytest

from hsl.check import check_file
from hsl.demos.format import save
from hsl.demos.record import header_for
from hsl.interp import run_episode
from hsl.robot import open_robot

REACH = Path(__file__).resolve().parents[2] / "programs" / "examples" / "reach.hsl"


@pytest.fixture(scope="session")
def reach():
    return check_file(REACH)


@pytest.fixture(scope="session")
def reach_demo(reach, tmp_path_factory) -> Path:
    """One oracle demonstration of reach (seed 3) in its own folder."""
    robot = open_robot("toy")
    try:
        ep = run_episode(reach, "reach", robot, seed=3, teacher="oracle", trace=True)
    finally:
        robot.close()
    assert ep.success
    return save(tmp_path_factory.mktemp("demos"), header_for(reach, ep, "oracle"), ep.steps)


@pytest.fixture
def browser():
    from hsl.view import browser as b
    why = b.missing()
    if why:
        pytest.skip(f"no headless browser: {why}")
    with b.chromium(1280, 900) as driver:
        yield driver
        errors = b.console_errors(driver)
        assert not errors, f"the page logged errors: {errors}"
