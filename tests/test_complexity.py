"""No function of hsl, of the bundled robots or programs' Python, of the benchmarks or of the
tests is more complex than 20 (cyclomatic complexity, radon's measure): one past that no
longer fits a reader's head, and is split into helpers that each say what they do."""

from __future__ import annotations

from pathlib import Path

from radon.complexity import cc_visit

ROOT = Path(__file__).resolve().parents[1]
LIMIT = 20


def complexities(root: Path, base: Path = ROOT):
    """(file:line name, complexity) of every function and method under root, the file named
    relative to base."""
    for path in sorted(root.rglob("*.py")):
        for block in cc_visit(path.read_text(encoding="utf-8")):
            for f in [block, *getattr(block, "methods", ())]:
                yield f"{path.relative_to(base)}:{f.lineno} {f.fullname}", f.complexity


def test_the_measure_sees_a_complex_function(tmp_path):
    branches = "".join(f"    if x == {i}:\n        return {i}\n" for i in range(LIMIT))
    (tmp_path / "m.py").write_text(f"def f(x):\n{branches}    return -1\n")
    assert list(complexities(tmp_path, tmp_path)) == [("m.py:1 f", LIMIT + 1)]


def test_no_function_is_more_complex_than_the_limit():
    over = [f"{where} ({n})" for top in ("hsl", "robots", "programs", "bench", "tests")
            for where, n in complexities(ROOT / top) if n > LIMIT]
    assert not over, f"split these into helpers (cyclomatic complexity > {LIMIT}): {over}"
