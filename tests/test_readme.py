"""The README's tour shows programs/examples/reach.hsl as shipped."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _code(text: str) -> list[str]:
    lines = (re.sub(r"\s*#.*", "", line).rstrip() for line in text.splitlines())
    return [line for line in lines if line]


def test_the_tour_is_the_shipped_example():
    readme = (ROOT / "README.md").read_text()
    tour = re.search(r"```hsl\n(robot toy.*?)```", readme, re.S).group(1)
    assert _code(tour) == _code((ROOT / "programs" / "examples" / "reach.hsl").read_text())
