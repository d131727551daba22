"""Fixtures of the learner's tests."""

import pytest
from threadpoolctl import threadpool_limits


@pytest.fixture(autouse=True)
def _one_blas_thread():
    # Tiny fits on a shared 2-core machine: threaded BLAS only adds contention.
    with threadpool_limits(1, user_api="blas"):
        yield
