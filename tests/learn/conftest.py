"""Fixtures of the learner's tests."""

import pytest
from learnsynth import drive_demos, drive_program
from threadpoolctl import threadpool_limits

from hsl.learn import learn


@pytest.fixture(autouse=True)
def _one_blas_thread():
    # Tiny fits on a shared 2-core machine: threaded BLAS only adds contention.
    with threadpool_limits(1, user_api="blas"):
        yield


@pytest.fixture(scope="session")
def learned(tmp_path_factory):
    """(program, learn result, saved policy path): Drive learned from 10 demonstrations."""
    prog = drive_program("timed linear | quadratic")
    res = learn(prog, drive_demos(prog, 10))
    path = res.policy.save(tmp_path_factory.mktemp("p") / "drive.policy.json")
    return prog, res, path
