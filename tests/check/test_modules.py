"""Modules, named returns and constants: resolution, identity, running, learnability, tools."""

from __future__ import annotations

from pathlib import Path

import pytest

from hsl.check import analyze, check_file
from hsl.check.checker import analyze_modules
from hsl.check.graph import call_graph, to_dot
from hsl.cli.main import main
from hsl.errors import HslCheckError
from hsl.interp.machine import run_episode
from hsl.robot import open_robot

ROOT = Path(__file__).resolve().parents[2]

WALK = """\
robot toy
const STEP = 25 cm
const PAIR = (1 cm, 2 cm)

skill Step(x: real m, goal: real m) -> (x: real m, goal: real m)
    calls Move, Sense
    model linear
    tolerance Move (1 cm)
    ?
"""

MAIN = """\
robot toy
from walk import Step, STEP
task reach = Reach(10)

skill Reach(tries: real)
    calls Sense, Step, Move
    model quadratic
{
    let s = Sense()
    let n = 0
    while n < tries and (s.x - s.goal) * (s.x - s.goal) > 0.0001 {
        if s.goal - s.x > STEP {
            s = Step(s.x + STEP, s.goal)
        } else {
            s = Step(s.x, s.goal)
        }
        n = n + 1
    }
}
"""


def write(folder: Path, files: dict[str, str]) -> None:
    for name, text in files.items():
        p = folder / name
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text, encoding="utf-8")


@pytest.fixture(autouse=True)
def no_search_path(monkeypatch):
    monkeypatch.delenv("HSL_PATH", raising=False)


def test_an_imported_skill_is_the_same_skill_as_a_copy(tmp_path):
    write(tmp_path, {"walk.hsl": WALK, "main.hsl": MAIN})
    imported = check_file(tmp_path / "main.hsl")
    copied = check_file(tmp_path / "walk.hsl")
    assert list(imported.skills) == ["Reach", "Step"]
    assert imported.skills["Step"].sig.hash == copied.skills["Step"].sig.hash
    assert imported.skills["Step"].path.endswith("walk.hsl")


def test_resolution_order_file_folder_then_robot_folder_then_search_path(tmp_path, monkeypatch):
    robot = tmp_path / "robot"
    write(robot, {"robot.yaml": (ROOT / "robots" / "toy" / "robot.yaml").read_text(),
                  "walk.hsl": WALK.replace("25 cm", "26 cm")})
    extra = tmp_path / "extra"
    write(extra, {"walk.hsl": WALK.replace("25 cm", "27 cm")})
    write(tmp_path, {"sk/main.hsl": MAIN})

    def step_const() -> float:
        result = analyze_modules((tmp_path / "sk/main.hsl").read_text(),
                                 str(tmp_path / "sk/main.hsl"), robot)
        assert result.program is not None, result.diagnostics
        return result.program.skills["Reach"].consts["STEP"]

    monkeypatch.setenv("HSL_PATH", str(extra))
    assert step_const() == pytest.approx(0.26)  # the robot's folder before the search path
    (robot / "walk.hsl").unlink()
    assert step_const() == pytest.approx(0.27)  # then $HSL_PATH
    write(tmp_path, {"sk/walk.hsl": WALK})
    assert step_const() == pytest.approx(0.25)  # the importing file's folder first


def test_a_module_reached_twice_is_checked_once_and_is_one_definition(tmp_path):
    write(tmp_path, {"walk.hsl": WALK,
                     "a.hsl": "robot toy\nfrom walk import Step\n"
                              "skill A() -> (x: real m, goal: real m)\n calls Step\n ?\n",
                     "main.hsl": "robot toy\nfrom walk import Step\nimport a\n"
                                 "skill M()\n calls A, Step\n ?\n"})
    result = analyze_modules((tmp_path / "main.hsl").read_text(), str(tmp_path / "main.hsl"))
    assert result.program is not None, result.diagnostics
    assert sorted(result.program.skills) == ["A", "M", "Step"]
    assert len(result.modules) == 3


def test_a_sketch_with_imports_runs_and_reads_fields(tmp_path):
    write(tmp_path, {"walk.hsl": WALK, "main.hsl": MAIN})
    program = check_file(tmp_path / "main.hsl")
    robot = open_robot("toy")
    episode = run_episode(program, "reach", robot, seed=3, teacher="oracle")
    assert episode.success
    assert {s.skill for s in episode.steps} == {"Reach", "Step"}


def test_tuple_constants_spread_into_arguments_and_tolerances(tmp_path):
    write(tmp_path, {"main.hsl": """\
robot toy
const NEAR = (0.5 cm)
const DX = (10 cm, NEAR)
task reach = Go()
skill Go()
    calls Move, Sense, Hole
{
    let s = Sense()
    Hole(DX)
}
skill Hole(a: real m, b: real m)
    calls Move
    tolerance Move (NEAR)
    ?
"""})
    program = check_file(tmp_path / "main.hsl")
    assert program.skills["Hole"].tolerances["Move"] == pytest.approx((0.005,))
    assert program.skills["Go"].consts["DX"] == pytest.approx((0.1, 0.005))


def _warnings(body: str) -> list[str]:
    _, diags = analyze("robot toy\n" + body, "t.hsl")
    return [d.message for d in diags if d.code == "unlearnable"]


def test_a_field_of_the_previous_callees_returns_is_an_input_of_an_older_one_is_not():
    fresh = """\
skill Go()
    calls Sense, Move
{
    let s = Sense()
    Move(s.goal - s.x)
}
"""
    stale = fresh.replace("    Move(s.goal - s.x)", "    Move(1)\n    Move(s.goal - s.x)")
    assert _warnings(fresh) == []
    (message,) = _warnings(stale)
    assert "'s.goal'" in message and "Sense()" in message


def test_definitions_across_modules_for_an_editor(tmp_path):
    write(tmp_path, {"walk.hsl": WALK, "main.hsl": MAIN})
    program = check_file(tmp_path / "main.hsl")
    defs = program.definitions[str(tmp_path / "main.hsl")]
    assert defs["Step"].kind == "skill" and defs["Step"].path.endswith("walk.hsl")
    assert (defs["Step"].span.line, defs["Step"].span.col) == (5, 7)
    assert defs["STEP"].kind == "const" and defs["Reach"].path.endswith("main.hsl")
    assert defs["Move"].kind == "action"


def test_errors_in_an_imported_file_are_quoted_from_that_file(tmp_path):
    write(tmp_path, {"walk.hsl": WALK.replace("calls Move, Sense", "calls Move, Sens"),
                     "main.hsl": MAIN})
    with pytest.raises(HslCheckError) as e:
        check_file(tmp_path / "main.hsl")
    out = e.value.render()
    assert "has errors" in out
    assert f"{tmp_path / 'walk.hsl'}:6:17: error: 'calls' names unknown skill" in out
    assert "    calls Move, Sens\n" in out  # the excerpt comes from walk.hsl's own text


def test_graph_groups_skills_by_module(tmp_path):
    write(tmp_path, {"walk.hsl": WALK, "main.hsl": MAIN})
    graph = call_graph(check_file(tmp_path / "main.hsl"))
    assert graph.node("Step").module.endswith("walk.hsl")
    dot = to_dot(graph, modules=True)
    assert dot.count("subgraph cluster_") == 2 and "walk.hsl" in dot
    assert "subgraph" not in to_dot(graph)


def test_every_fetch_sketch_imports_one_library(capsys):
    sketches = sorted([*(ROOT / "programs").glob("push*.hsl"),
                       *(ROOT / "programs").glob("pick_and_place*.hsl")])
    assert len(sketches) == 6
    for path in sketches:
        program = check_file(path)
        paths = {program.skills[s].path for s in ("Reach", "Where", "Step")}
        assert len(paths) == 1 and paths.pop().endswith("robots/fetch/skills.hsl"), path
    assert main(["graph", "--modules", str(sketches[0])]) == 0
    assert "skills.hsl" in capsys.readouterr().out


def test_hsl_check_quotes_each_file_in_its_own_diagnostics(tmp_path, capsys, monkeypatch):
    write(tmp_path, {"walk.hsl": WALK.replace("calls Move, Sense", "calls Move, Sens"),
                     "main.hsl": MAIN})
    monkeypatch.chdir(tmp_path)
    assert main(["--color", "never", "check", "main.hsl"]) == 1
    err = capsys.readouterr().err
    assert "main.hsl:2:6: error: module walk (walk.hsl) has errors  [import-error]" in err
    assert "walk.hsl:6:17: error: 'calls' names unknown skill or action 'Sens'" in err
    assert "    calls Move, Sens\n" in err


# A library skill whose parameter is an enum of the library: callers need not import the enum.
GO = """\
robot toy
enum Way { back, ahead }

skill Go(way: Way, dx: real m)
    calls Move
{
    if way == ahead {
        Move(dx)
    } else {
        Move(-dx)
    }
}
"""


def test_a_callees_enum_resolves_in_the_callees_module(tmp_path):
    write(tmp_path, {"go.hsl": GO, "main.hsl": """\
robot toy
from go import Go
task count = Twice()

skill Twice()
    calls Go, Hole
{
    Go(ahead, 2 m)
    Hole()
}

skill Hole()
    calls Go
    ?
"""})
    program = check_file(tmp_path / "main.hsl")
    # The hole's signature knows Way's members (learning encodes them, running checks them),
    # as if the sketch had imported Way.
    assert dict(program.skills["Hole"].sig.enums) == {"Way": ("back", "ahead")}
    imported = (tmp_path / "main.hsl").read_text().replace("from go import Go",
                                                           "from go import Go, Way")
    write(tmp_path, {"imported.hsl": imported})
    assert check_file(tmp_path / "imported.hsl").skills["Hole"].sig.hash == \
        program.skills["Hole"].sig.hash

    class Teacher:  # the hole's body: Go(back, 1 m), then return
        def body(self, skill):
            return self

        def start(self, args):
            return self

        def step(self, cnt, prev, ret):
            return ("Go", ("back", 1.0)) if cnt == 0 else (None, ())

        def line(self):
            return 0
    robot = open_robot("toy")
    episode = run_episode(program, "count", robot, seed=0, teacher=Teacher())
    assert episode.error is None, episode.error  # the machine took 'back' as a Way
    assert robot.x == pytest.approx(1.0)


def test_a_callees_enum_not_imported_is_named_bare_and_a_clash_is_an_error(tmp_path):
    main_text = """\
robot toy
from go import Go
enum Way { up, down }
task count = Once()

skill Once()
    calls Go
{
    Go(Way.ahead, 2 m)
}
"""
    write(tmp_path, {"go.hsl": GO, "main.hsl": main_text.replace("enum Way { up, down }\n", ""),
                     "clash.hsl": main_text})
    with pytest.raises(HslCheckError) as e:
        check_file(tmp_path / "main.hsl")
    out = e.value.render()
    assert f"{tmp_path / 'main.hsl'}:8:8: error: unknown enum 'Way'" in out
    assert "        Go(Way.ahead, 2 m)\n           ^~~" in out
    assert "write the member bare ('ahead') or import Way" in out
    with pytest.raises(HslCheckError) as e:
        check_file(tmp_path / "clash.hsl")
    out = e.value.render()
    assert f"{tmp_path / 'clash.hsl'}:7:11: error: Go takes or returns the enum Way of " in out
    assert "(back, ahead), not the enum Way this file has (up, down)" in out
