"""The AST utilities: walk, iter_child_nodes and a span-blind compare."""

from __future__ import annotations

from hsl.syntax import ast as A
from hsl.syntax.parser import parse

TEXT = """\
robot toy
skill Go(n: real)
    calls Sense, Move
{
    let (x, goal) = Sense()
    if n > 1 { Move(goal - x) } elif n < 0 { Move(-1) } else { Move(Sense2()) }
}
"""


def test_walk_visits_every_call_in_source_order():
    module = parse(TEXT)
    calls = [n.callee.text for n in A.walk(module) if isinstance(n, A.Call)]
    assert calls == ["Sense", "Move", "Move", "Move", "Sense2"]


def test_iter_child_nodes_looks_into_tuples_of_pairs():
    stmt = parse(TEXT).skills[0].body.stmts[1]
    kinds = [type(k).__name__ for k in A.iter_child_nodes(stmt)]
    assert kinds == ["Binary", "Block", "Binary", "Block", "Block"]


def test_compare_ignores_positions_but_not_content():
    a = parse(TEXT, "a.hsl")
    b = parse("\n\n" + TEXT.replace("    ", "  "), "b.hsl")
    assert a != b and A.compare(a, b)
    assert not A.compare(a, parse(TEXT.replace("n > 1", "n > 2")))
    assert not A.compare(a, parse(TEXT.replace("Move(-1)", "Move(1)")))
