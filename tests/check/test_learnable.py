"""The learnability warning: choices that depend on returns older than the previous call."""

from __future__ import annotations

from hsl.check import analyze


def warnings(body: str) -> list[str]:
    program, diags = analyze("robot toy\n" + body, "t.hsl")
    assert program is not None, [d.render() for d in diags]
    return [f"{d.span.line}: {d.message}" for d in diags if d.code == "unlearnable"]


def test_using_an_observation_after_a_later_call_is_flagged():
    out = warnings("""
skill A() calls Sense, Move {
    let x, goal = Sense()
    Move(1)
    Move(goal - x)
}""")
    assert out == ["6: the call of Move of A depends on 'goal' from Sense() at line 4, which a "
                   "learned model will not see"]


def test_fresh_returns_and_arguments_are_fine():
    assert warnings("""
skill A(k: real) calls Sense, Move {
    let x, goal = Sense()
    Move(goal - x)
    let y = Move(k * 2)
    if y > 1 { Move(-y) }
}""") == []


def test_loop_state_refreshed_each_iteration_is_fine_and_stale_loop_state_is_not():
    assert warnings("""
skill A() calls Sense, Step {
    let x, goal = Sense()
    while x < goal { x, goal = Step(x, goal) }
}
skill Step(x: real, goal: real) -> (x: real, goal: real) ?""") == []
    out = warnings("""
skill A() calls Sense, Step {
    let x, goal = Sense()
    while x < goal { x = Step(x, goal) }
}
skill Step(x: real, goal: real) -> (x: real) ?""")
    assert len(out) == 1 and out[0].startswith("5: the call of Step of A depends on 'goal'")


def test_returning_a_stale_value_and_held_operands_are_flagged():
    out = warnings("""
skill A() -> (v: real) calls Sense, Move {
    let x, goal = Sense()
    Move(0)
    return x
}""")
    assert out == ["6: the value returned of A depends on 'x' from Sense() at line 4, which a "
                   "learned model will not see"]
    out = warnings("""
skill A() calls Move {
    Move(Move(1) + Move(2))
}""")
    assert len(out) == 1 and "'Move()' result" in out[0]


def test_bundled_example_is_learnable():
    _, diags = analyze(open("programs/examples/reach.hsl").read(), "reach.hsl")
    assert [d for d in diags if d.code == "unlearnable"] == []
