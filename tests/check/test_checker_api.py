"""The checker's Python API: what a checked Program holds, and how failures are reported."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from hsl.check import analyze, check_file, check_source, read_source
from hsl.check.program import DEFAULT_TOLERANCE
from hsl.errors import HslCheckError, HslSyntaxError, UsageError
from hsl.signature import Field

LAB = Path(__file__).resolve().parent.parent / "data" / "check" / "lab"

SKETCH = """\
robot lab
enum Job { clear, set }

task fetch = Fetch(set, 45 cm)
task sort = Fetch(Job.clear, -1)

skill Fetch(job: Job, reach: real cm) -> (kind: Kind)
    calls Find, Grip
    model timed(3) quadratic | table
    tolerance Find (0, 1 cm)
    tolerance return (0)
{
    Grip(1)
    let kind, px, py = Find(cup, reach)
    return kind
}

skill Find(kind: Kind, reach: real m) -> (kind: Kind, px: real px, py: real px)
    calls Locate, Move
    ?
"""


@pytest.fixture
def program():
    return check_source(SKETCH, "fetch.hsl", LAB)


def test_signatures_and_callees(program):
    fetch = program.skills["Fetch"].sig
    assert fetch.params == (Field("job", "Job"), Field("reach", "real", "m"))
    assert fetch.returns == (Field("kind", "Kind"),)
    assert [(c.name, c.kind) for c in fetch.calls] == [("Find", "skill"), ("Grip", "action")]
    assert dict(fetch.enums) == {"Job": ("clear", "set"), "Kind": ("cup", "plate")}
    assert program.holes == ["Find"]
    assert program.robot == "lab" and program.name == "fetch"


def test_tasks_hold_constant_arguments_in_si(program):
    fetch, sort = program.tasks["fetch"], program.tasks["sort"]
    assert fetch.root == "Fetch" and fetch.args == ("set", pytest.approx(0.45))
    assert sort.args == ("clear", -1.0)


def test_tolerances_are_per_argument_in_si_with_a_default(program):
    fetch = program.skills["Fetch"]
    assert fetch.tolerance("Find") == (0.0, pytest.approx(0.01))
    assert fetch.tolerance(None) == (0.0,)
    assert fetch.tolerance("Grip") == (DEFAULT_TOLERANCE,)
    assert program.skills["Find"].tolerance("Move") == (DEFAULT_TOLERANCE,)


def test_model_specs_are_kept_for_the_learner(program):
    model = program.skills["Fetch"].model
    assert type(model).__name__ == "Choice"
    assert program.skills["Find"].model is None  # the default, quadratic, is the learner's


def test_analyze_returns_warnings_with_the_program_and_none_on_errors():
    warned = SKETCH.replace("    Grip(1)\n", "")
    program, diags = analyze(warned, "w.hsl", LAB)
    assert program is not None
    assert [(d.severity, d.code) for d in diags] == [("warning", "unused-callee")]
    assert check_source(warned, "w.hsl", LAB).skills  # check_source drops warnings

    broken = SKETCH.replace("Grip(1)", "Grip(1, 2)").replace("set, 45 cm", "set")
    program, diags = analyze(broken, "b.hsl", LAB)
    assert program is None
    assert [d.code for d in diags] == ["arity", "arity"]
    assert [d.span.line for d in diags] == sorted(d.span.line for d in diags)


def test_check_source_names_the_first_error_and_how_many_more():
    broken = SKETCH.replace("Grip(1)", "Grip(1, 2)").replace("set, 45 cm", "set")
    with pytest.raises(HslCheckError) as e:
        check_source(broken, "b.hsl", LAB)
    assert str(e.value) == ("b.hsl:4:14: Fetch takes 2 arguments, task fetch gives 1 "
                            "(and 1 more error)")
    assert sum(d.severity == "error" for d in e.value.diagnostics) == 2
    rendered = e.value.render(e.value.sources)
    assert "    task fetch = Fetch(set)\n                 ^~~~~" in rendered


def test_syntax_errors_come_out_of_check_source_as_such():
    with pytest.raises(HslSyntaxError, match="unexpected end of file"):
        check_source("robot lab\nskill A(x: real)", "s.hsl", LAB)


def test_enums_may_repeat_the_robots_only_identically():
    check_source("robot lab\nenum Side { left, right }\n", "e.hsl", LAB)
    with pytest.raises(HslCheckError, match="enum Side differs from robot lab's") as e:
        check_source("robot lab\nenum Side { right, left }\n", "e.hsl", LAB)
    assert e.value.diagnostics[0].code == "enum-mismatch"


def test_ambiguous_enum_members_must_be_qualified():
    text = ("robot lab\nenum Hand { left, right }\n"
            "skill A(s: Side)\n    calls Look\n{\n    if Look() == left {\n        return\n"
            "    }\n}\nskill B()\n{\n    let x = left\n}\n")
    program, diags = analyze(text, "a.hsl", LAB)
    # compared with a Side, `left` is Side.left; on its own it could be either
    assert [(d.span.line, d.code) for d in diags] == [(12, "ambiguous")]
    assert "Hand.left or Side.left" in diags[0].hint


def test_an_unknown_robot_lists_the_bundled_ones():
    program, diags = analyze("robot robby\n", "r.hsl")
    (d,) = diags
    assert d.code == "unknown-robot" and "known robots:" in d.hint and "toy" in d.hint


def test_a_sketch_without_a_robot_checks_on_its_own():
    program = check_source("skill A(x: real) -> (y: real) {\n    return x * 2\n}\n")
    assert program.robot is None and list(program.skills) == ["A"]


def test_reading_files(tmp_path):
    with pytest.raises(UsageError, match="no such file") as e:
        read_source(tmp_path / "missing.hsl")
    assert e.value.exit_code == 2
    with pytest.raises(UsageError, match="is a directory"):
        read_source(tmp_path)
    bad = tmp_path / "bad.hsl"
    bad.write_bytes(b"robot lab\n\xff")
    with pytest.raises(HslSyntaxError, match="not UTF-8"):
        read_source(bad)
    good = tmp_path / "good.hsl"
    good.write_bytes("\ufeffrobot lab\r\nskill A()\r\n    ?\r\n".encode())
    program = check_file(good, LAB)
    assert program.path == str(good) and list(program.skills) == ["A"]


def test_check_file_attaches_the_source_for_rendering(tmp_path):
    f = tmp_path / "x.hsl"
    f.write_text("robot lab\nskill A()\n    calls Mvoe\n    ?\n")
    with pytest.raises(HslCheckError) as e:
        check_file(f, LAB)
    out = e.value.render(e.value.sources)
    assert f"{f}:3:11: error: 'calls' names unknown skill or action 'Mvoe'  [unknown-name]" in out
    assert "        calls Mvoe\n" in out and "did you mean 'Move'?" in out


def test_constant_task_arguments_are_evaluated():
    program = check_source("skill A(x: real) ?\ntask t = A(2 * (1 cm + 1 cm) - -1)\n")
    assert program.tasks["t"].args == (pytest.approx(1.04),)
    with pytest.raises(HslCheckError, match="division by zero"):
        check_source("skill A(x: real) ?\ntask t = A(1 / 0)\n")
    with pytest.raises(HslCheckError, match="expected a constant"):
        check_source("skill A(x: real) ?\ntask t = A(B())\n")
    assert math.isclose(check_source("skill A(x: real) ?\ntask t = A(90 deg)\n")
                        .tasks["t"].args[0], math.pi / 2)


BOOLS = """\
robot lab
task fetch = Go(true)

skill Go(fast: bool) -> (done: bool)
    calls Ahead, Move
{
    while not Ahead(fast) {
        Move(1 + fast)
    }
    return fast and Ahead(false)
}

skill Ahead(fast: bool) -> (ahead: bool)
    calls Sense
{
    let s = Sense()
    return s.goal > s.x
}
"""


def test_bool_values_are_numbers_in_bodies_and_flags_in_signatures():
    program = check_source(BOOLS, "bools.hsl", LAB)
    assert program.skills["Go"].sig.params == (Field("fast", "bool"),)
    assert program.skills["Ahead"].sig.returns == (Field("ahead", "bool"),)
    assert program.tasks["fetch"].args == (1.0,)
    program, diags = analyze(BOOLS.replace("return s.goal > s.x", "return Side.left")
                             .replace("(fast: bool) -> (ahead", "(fast: bool cm) -> (ahead")
                             + "enum bool { yes, no }\n", "b.hsl", LAB)
    assert program is None
    assert [d.message for d in diags] == [
        "only real values carry units", "return value 'ahead' must be bool, got enum Side",
        "'bool' is a built-in type"]
