"""Step semantics of the call-stack machine (HIL-MT Fig. 2) on the toy robot."""

from __future__ import annotations

import gc
import sys

import pytest

from hsl.demos.format import Step
from hsl.interp import run_episode

MOVE_HOME = """
task count = Top(2)

skill Top(k: real) calls Home, Move {
    Home()
    let n = 0
    while n < k {
        Move(0.5)
        n = n + 1
    }
}

skill Home() calls Noop, Move {
    Noop()
    Move(0)
    Noop()
}
"""


def test_counters_prev_and_returns_follow_fig2(sketch, toy):
    ep = run_episode(sketch(MOVE_HOME), "count", toy, seed=0)
    assert ep.error is None and ep.success
    assert ep.steps == [
        Step("Top", (2.0,), 0, None, (), "Home", (), 0),
        Step("Home", (), 0, None, (), "Noop", (), 1),
        Step("Home", (), 1, "Noop", (), "Move", (0.0,), 1),
        Step("Home", (), 2, "Move", (0.0,), "Noop", (), 1),
        Step("Home", (), 3, "Noop", (), None, (), 1),
        Step("Top", (2.0,), 1, "Home", (), "Move", (0.5,), 0),
        Step("Top", (2.0,), 2, "Move", (0.5,), "Move", (0.5,), 0),
        Step("Top", (2.0,), 3, "Move", (1.0,), None, (), 0),
    ]
    assert ep.n_steps == 8 and ep.n_actions == 5


def test_a_trace_allocates_no_collected_object_per_step(sketch, toy):
    """Tracing stays cheap: a long traced loop leaves no object per step for Python's garbage
    collector to walk (a list of Step named tuples left one each); its steps are built when
    read, the same as ever."""
    prog = sketch("task count = L()\nskill L() calls Noop {\n    let n = 0\n"
                  "    while n < 5000 {\n        Noop()\n        n = n + 1\n    }\n}")
    gc.collect()
    gc.disable()
    try:
        before = len(gc.get_objects())
        ep = run_episode(prog, "count", toy, trace=True)
        grown = len(gc.get_objects()) - before
    finally:
        gc.enable()
    assert ep.n_steps == 5001 and grown < 500
    assert ep.steps[:2] == [Step("L", (), 0, None, (), "Noop", (), 0),
                            Step("L", (), 1, "Noop", (), "Noop", (), 0)]
    assert ep.steps[-1] == Step("L", (), 5000, "Noop", (), None, (), 0)


def test_calls_inside_expressions_are_steps_in_order(sketch, toy):
    prog = sketch("""
task count = A()
skill A() calls B, Move {
    let y = B(1) + B(2) * B(3)
    if y == 7 and B(4) == 4 { Move(0.25) }
}
skill B(v: real) -> (v: real) { return v }
""")
    ep = run_episode(prog, "count", toy)
    top = [(s.cnt, s.op, s.op_args) for s in ep.steps if s.skill == "A"]
    assert top == [(0, "B", (1.0,)), (1, "B", (2.0,)), (2, "B", (3.0,)), (3, "B", (4.0,)),
                   (4, "Move", (0.25,)), (5, None, ())]


def test_while_condition_call_is_reevaluated_and_ends_loop(sketch, toy):
    prog = sketch("""
task count = A()
skill A() calls Below {
    let n = 0
    while Below(n, 3) { n = n + 1 }
}
skill Below(n: real, k: real) -> (ok: real) { return n < k }
""")
    ep = run_episode(prog, "count", toy)
    calls = [s.op_args for s in ep.steps if s.skill == "A" and s.op]
    assert calls == [(0.0, 3.0), (1.0, 3.0), (2.0, 3.0), (3.0, 3.0)]


def test_destructuring_and_enum_returns(sketch, toy):
    prog = sketch("""
task reach = A()
skill A() -> (s: Side) calls Look, Sense {
    let (x, _) = Sense()
    let s = Look()
    if s == left { return right }
    return s
}
""")
    ep = run_episode(prog, "reach", toy, seed=1)
    assert ep.returned == ("right",)
    assert ep.steps[-1] == Step("A", (), 2, "Look", ("right",), None, ("right",), 0)


DEEP = """
task count = Down(DEPTH)
skill Down(n: real) calls Down, Noop {
    if n > 0 { Down(n - 1) } else { Noop() }
}
"""


def test_deep_recursion_never_touches_python_recursion_limit(sketch, toy):
    depth = sys.getrecursionlimit() * 20
    prog = sketch(DEEP.replace("DEPTH", str(depth)))
    ep = run_episode(prog, "count", toy, trace=False, max_depth=depth + 5, max_steps=10**7)
    assert ep.error is None, ep.error and ep.error.render()
    assert ep.n_steps == 2 * (depth + 1) and ep.n_actions == 1


def test_depth_limit_is_a_clear_error(sketch, toy):
    ep = run_episode(sketch(DEEP.replace("DEPTH", "1000")), "count", toy, max_depth=50)
    assert not ep.success
    assert "call depth limit of 50" in ep.error.message
    assert len(ep.error.stack) == 50
    # the interpreter names the run option; only the command line names its flag
    assert ep.error.option == "max_depth" and "--max-depth" not in ep.error.render()
    from hsl.cli.flags import with_flags
    assert "(--max-depth N)" in with_flags(ep.error).render()


def test_step_budget_ends_an_endless_loop(sketch, toy):
    prog = sketch("task count = A()\nskill A() calls Noop {\n while true { Noop() }\n}")
    ep = run_episode(prog, "count", toy, max_steps=100)
    assert "step budget of 100" in ep.error.message
    assert ep.n_steps == 101


def test_division_by_zero_reports_hsl_line_and_stack(sketch, toy):
    prog = sketch("""
task count = A(0)
skill A(z: real) calls B {
    B(z)
}
skill B(z: real) calls Noop {
    Noop()
    let q = 1 / z
}
""")
    ep = run_episode(prog, "count", toy)
    text = ep.error.render()
    assert ep.error.message == "division by zero"
    assert [(e.skill, e.line) for e in ep.error.stack] == [("A", 5), ("B", 9)]
    assert "t.hsl:9: error: division by zero" in text
    assert "in B(0)" in text and "Traceback" not in text


def test_action_argument_out_of_range(sketch, toy):
    prog = sketch("task count = A()\nskill A() calls Move {\n    Move(20 m)\n}")
    ep = run_episode(prog, "count", toy)
    assert "Move: argument 'dx' = 2000cm is out of range [-1000cm, 1000cm]" in ep.error.message
    assert ep.error.stack[-1].line == 4


def test_hole_without_body_says_how_to_fill_it(sketch, toy):
    prog = sketch("task reach = A()\nskill A() calls Step { Step() }\nskill Step() ?")
    ep = run_episode(prog, "reach", toy)
    assert ep.error.message == "Step has no body"
    assert "holes need a teacher or a policy" in ep.error.render()


class _Scripted:
    """A body that plays back fixed operations, as a teacher or learned model would."""

    def __init__(self, ops):
        self.ops, self.seen = ops, []

    def start(self, args):
        self.seen.append(("start", args))
        return self

    def step(self, cnt, prev, ret):
        self.seen.append((cnt, prev, ret))
        return self.ops[cnt]


class _Policy:
    def __init__(self, bodies):
        self.bodies = bodies

    def body(self, name):
        return self.bodies.get(name)


HOLE = "task reach = A()\nskill A() calls Step { Step(1) }\n" \
       "skill Step(g: real) -> (x: real) calls Move, Sense ?"



def test_non_coded_bodies_see_exactly_the_fig2_inputs(sketch, toy):
    body = _Scripted([("Move", (0.5,)), ("Sense", ()), (None, (7,))])
    ep = run_episode(sketch(HOLE), "reach", toy, seed=0, policy=_Policy({"Step": body}))
    assert ep.error is None
    assert body.seen[0] == ("start", (1.0,))
    assert body.seen[1:] == [(0, None, ()), (1, "Move", (0.5,)), (2, "Sense", (0.5, toy.goal))]
    ret = [s for s in ep.steps if s.skill == "Step" and s.op is None]
    assert ret[0].op_args == (7.0,) and isinstance(ret[0].op_args[0], float)
    assert ep.kinds["Step"] == "learned" and ep.kinds["A"] == "coded"


def test_pre_executed_teacher_op_is_recorded_not_repeated(sketch, toy):
    body = _Scripted([("Move", (0.3,), (42.0,)), (None, (1.0,))])
    ep = run_episode(sketch(HOLE), "reach", toy, policy=_Policy({"Step": body}))
    assert toy.x == 0.0  # the robot was not moved by the interpreter
    assert ep.steps[1].op == "Move" and ep.steps[2].ret == (42.0,)


@pytest.mark.parametrize("ops, message", [
    ([("Look", ())], "chose Look, which is not in its 'calls' list"),
    ([("Move", (1, 2))], "argument of Move: expected 1 values, got 2"),
    ([("Move", ("far",))], "'dx' must be a number"),
    ([(None, ())], "Step returned: expected 1 values, got 0"),
    (["junk"], "not an operation"),
])
def test_bad_operations_from_models_are_runtime_errors(sketch, toy, ops, message):
    ep = run_episode(sketch(HOLE), "reach", toy, policy=_Policy({"Step": _Scripted(ops)}))
    assert message in ep.error.message
    assert ep.error.stack[-1].skill == "Step [learned]"


def test_teacher_fills_holes_and_same_seed_gives_same_trace(toy):
    from hsl.check import check_file
    prog = check_file("programs/examples/reach.hsl")
    a = run_episode(prog, "reach", toy, seed=5, teacher="oracle", teacher_options={"error": 0.01})
    b = run_episode(prog, "reach", toy, seed=5, teacher="oracle", teacher_options={"error": 0.01})
    c = run_episode(prog, "reach", toy, seed=6, teacher="oracle", teacher_options={"error": 0.01})
    assert a.steps == b.steps and a.steps != c.steps
    assert a.kinds["Step"] == "teacher"


def test_unknown_task_is_a_usage_error(sketch, toy):
    from hsl.errors import UsageError
    with pytest.raises(UsageError, match="no task 'cuont'; did you mean 'count'"):
        run_episode(sketch(MOVE_HOME), "cuont", toy)


def test_rounding_just_outside_an_action_range_is_clipped_not_an_error(sketch, toy):
    body = _Scripted([("Move", (10 + 1e-12,)), (None, (0.0,))])
    ep = run_episode(sketch(HOLE), "reach", toy, policy=_Policy({"Step": body}))
    assert ep.error is None and toy.x == 10.0
    body = _Scripted([("Move", (10.001,)), (None, (0.0,))])
    ep = run_episode(sketch(HOLE), "reach", toy, policy=_Policy({"Step": body}))
    assert "out of range" in ep.error.message


def test_coded_fast_path_counts_like_the_trace(sketch, toy):
    """Coded bodies run their actions in one loop (no record unless tracing): the counts,
    the returns read back from actions and the outcome are those of the traced run."""
    prog = sketch("""
task reach = A(3)
skill A(k: real) -> (x: real) calls B, Move, Sense, Noop {
    let n = 0
    while n < k {
        let (x, g) = Sense()
        Move(B(g - x) / k)
        Noop()
        n = n + 1
    }
    let (x, _) = Sense()
    return x
}
skill B(d: real) -> (d: real) calls Noop { Noop()
    return d }
""")
    on = run_episode(prog, "reach", toy, seed=3, trace=True)
    off = run_episode(prog, "reach", toy, seed=3, trace=False)
    assert on.error is None and off.error is None
    assert off.steps == [] and len(on.steps) == on.n_steps == off.n_steps == 3 * 6 + 2
    assert on.n_actions == off.n_actions == 3 * 4 + 1
    # each pass moves a third of the distance left: (2/3)**3 of it remains
    assert on.returned == off.returned
    assert abs(off.returned[0] - toy.goal * (1 - (2 / 3) ** 3)) < 1e-9


def test_action_error_in_a_coded_body_counts_the_failing_step(sketch, toy):
    prog = sketch("task count = A()\nskill A() calls Move, Noop {\n    Noop()\n    Move(20 m)\n}")
    for trace in (True, False):
        ep = run_episode(prog, "count", toy, trace=trace)
        assert "out of range" in ep.error.message and ep.error.stack[-1].line == 5
        assert ep.n_steps == 2 and ep.n_actions == 1
        assert len(ep.steps) == (2 if trace else 0)


class _Raising(_Scripted):
    """A body whose second step raises ``error`` from a function compiled as ``filename``."""

    def __init__(self, error, filename):
        super().__init__([("Move", (0.5,))])
        ns = {}
        exec(compile(f"def boom():\n    raise {error}\n", filename, "exec"), ns)
        self.boom = ns["boom"]

    def step(self, cnt, prev, ret):
        return self.boom() if cnt else super().step(cnt, prev, ret)


@pytest.mark.parametrize("error", ["TypeError('bad operand')", "ValueError('bad value')"])
def test_a_python_error_is_the_sketchs_only_inside_generated_code(sketch, toy, error):
    prog = sketch(HOLE)
    ep = run_episode(prog, "reach", toy, policy=_Policy({"Step": _Raising(error, "<hsl t.hsl:A>")}))
    assert "bad" in ep.error.message and "Traceback" not in ep.error.render()
    with pytest.raises((TypeError, ValueError), match="bad"):  # hsl's own mistake: not hidden
        run_episode(prog, "reach", toy, policy=_Policy({"Step": _Raising(error, "learned.py")}))


# ------------------------------------------------------------------ the termination hook

class _Ending(_Scripted):
    """A body whose every invocation records how the interpreter terminated it."""

    def __init__(self, name, ops, log):
        super().__init__(ops)
        self.name, self.log = name, log

    def start(self, args):
        body = self

        class Act:
            def step(self, cnt, prev, ret):
                return body.ops[min(cnt, len(body.ops) - 1)]

            def terminate(self, status):
                body.log.append((body.name, status))
        return Act()


TWO_HOLES = "task reach = A()\nskill A() calls B ?\nskill B() calls Move ?"


def _two(log, a_ops, b_ops):
    return _Policy({"A": _Ending("A", a_ops, log), "B": _Ending("B", b_ops, log)})


def test_a_returning_invocation_is_terminated_once(sketch, toy):
    log = []
    ep = run_episode(sketch(TWO_HOLES), "reach", toy,
                     policy=_two(log, [("B", ()), (None, ())], [("Move", (0.1,)), (None, ())]))
    assert ep.error is None and log == [("B", "returned"), ("A", "returned")]


def test_the_step_limit_and_errors_terminate_every_open_invocation_innermost_first(sketch, toy):
    log = []
    forever = [("Move", (0.0,))]
    ep = run_episode(sketch(TWO_HOLES), "reach", toy, max_steps=20,
                     policy=_two(log, [("B", ())], forever))
    assert ep.error.option == "max_steps" and log == [("B", "step_limit"), ("A", "step_limit")]
    log.clear()
    ep = run_episode(sketch(TWO_HOLES), "reach", toy,
                     policy=_two(log, [("B", ())], [("Look", ())]))
    assert ep.error is not None and log == [("B", "error"), ("A", "error")]


def test_the_episodes_end_terminates_every_open_invocation(sketch, toy, monkeypatch):
    from hsl.robot import EpisodeEnd
    real, calls = toy.act, []

    def act(name, args):
        calls.append(name)
        if len(calls) == 3:
            raise EpisodeEnd("truncated")
        return real(name, args)
    monkeypatch.setattr(toy, "act", act)
    log = []
    ep = run_episode(sketch(TWO_HOLES), "reach", toy,
                     policy=_two(log, [("B", ())], [("Move", (0.0,))]))
    assert ep.error is None and log == [("B", "episode_end"), ("A", "episode_end")]
