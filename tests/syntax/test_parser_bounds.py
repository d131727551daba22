"""Long tokens and big files: the sketch reader is linear in the file's size and refuses files
over its limit at once (timings of the limits themselves are in bench/check_scaling.py)."""

from __future__ import annotations

import time

import pytest

from hsl.check import check_file, check_source
from hsl.errors import HslError, HslSyntaxError
from hsl.syntax.parser import MAX_BYTES, _bracket_problem


def _cpu(f) -> float:
    t = time.process_time()
    f()
    return time.process_time() - t


def test_a_long_token_is_scanned_in_linear_time():
    # Growing the word one character at a time took 165 s for 2 MB; a linear scan, well
    # under a second however loaded the machine.
    text = "skill A() {\n  " + "x" * (2 * 1024 * 1024) + "\n"
    assert _cpu(lambda: _bracket_problem(text)) < 1.0
    assert _bracket_problem(text)[1] == "missing '}' to close skill A opened at 1:1"


def _check(text: str) -> None:
    try:
        check_source(text, "big.hsl")
    except HslError:
        pass


@pytest.mark.parametrize("shape", ["token", "brackets", "arguments"])
def test_checking_grows_linearly_up_to_the_limit(shape):
    def make(n: int) -> str:
        if shape == "token":
            return "robot toy\nskill A() {\n  " + "x" * n + "\n}\n"
        if shape == "brackets":
            return "robot toy\ntask t = A(" + "(" * n + "\n"
        return "robot toy\ntask t = A(" + "1," * (n // 2) + "1)\n"
    _check(make(1000))  # the grammar is built once, not timed
    small = min(_cpu(lambda: _check(make(MAX_BYTES // 8))) for _ in range(2))
    large = min(_cpu(lambda: _check(make(MAX_BYTES - 100))) for _ in range(2))
    # 8 times the text: about 8 times the time when linear, 64 when quadratic.
    assert large < 24 * max(small, 0.01), (small, large)


def test_a_file_over_the_limit_is_refused_before_parsing(tmp_path):
    path = tmp_path / "big.hsl"
    path.write_text("robot toy\nskill A() {\n  " + "x" * (2 * 1024 * 1024) + "\n}\n")
    t = time.process_time()
    with pytest.raises(HslSyntaxError) as e:
        check_file(path)
    assert time.process_time() - t < 0.5
    assert f"sketches are limited to {MAX_BYTES}" in e.value.diagnostics[0].message
