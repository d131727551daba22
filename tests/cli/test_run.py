"""`hsl run` and `hsl trace show` end to end on the toy robot."""

from __future__ import annotations

import json

from hsl.cli.main import main
from hsl.demos.format import load_set


def test_run_traces_episodes_and_summarises(tmp_path, capsys):
    code = main(["run", "programs/examples/reach.hsl", "reach", "--teacher", "oracle",
                 "--episodes", "3", "--seed", "4", "--trace", str(tmp_path)])
    out = capsys.readouterr().out
    assert code == 0
    assert "episode 3/3 seed 6: success" in out
    assert "3/3 episodes succeeded (100%)" in out
    demos = load_set(tmp_path)
    assert sorted(d.header.seed for d in demos) == [4, 5, 6]


def test_run_json_lines(capsys):
    assert main(["run", "programs/examples/reach.hsl", "reach", "--teacher", "oracle",
                 "--json", "--episodes", "2"]) == 0
    out = capsys.readouterr()
    lines = [json.loads(x) for x in out.out.splitlines()]  # stdout is JSON only
    assert [x["seed"] for x in lines] == [0, 1] and all(x["success"] for x in lines)
    assert "2/2 episodes succeeded" in out.err


def test_run_without_teacher_fails_with_hsl_stack_not_python(capsys):
    assert main(["run", "programs/examples/reach.hsl", "reach"]) == 1
    err = capsys.readouterr().err
    assert "error: Step has no body" in err and "in Reach(10)" in err
    assert "(--teacher NAME or --policy FILE)" in err  # the command line adds its flags
    assert "Traceback" not in err


def test_usage_errors_exit_2(capsys, tmp_path):
    assert main(["run", "programs/examples/reach.hsl", "raech"]) == 2
    assert "did you mean 'reach'" in capsys.readouterr().err
    assert main(["run", str(tmp_path / "missing.hsl"), "reach"]) == 2
    assert main(["run", "programs/examples/reach.hsl", "reach", "--teacher-option", "x"]) == 2


def test_trace_show_prints_table_ii_with_units(tmp_path, capsys):
    main(["run", "programs/examples/reach.hsl", "reach", "--teacher", "oracle", "--seed", "2",
          "--trace", str(tmp_path)])
    (path,) = tmp_path.iterdir()
    capsys.readouterr()
    # a wide table whatever the terminal (pytest-xdist's workers say COLUMNS=80)
    assert main(["trace", "show", str(path), "--skill", "Step", "--width", "160"]) == 0
    out = capsys.readouterr().out
    header = [c.strip() for c in out.splitlines()[2].split("|")]
    assert header == ["Active skill (arguments)", "Step", "Prev. callee (returns)",
                      "Operation (arguments)"]
    assert "Step(0cm, " in out and "| Move(" in out and "return (" in out
    assert "Reach(" not in out.split("\n", 3)[3]
