"""`hsl graph`: the call graph as DOT (HIL-MT Fig. 3 styling), rendering through Graphviz."""

from __future__ import annotations

import os
import re
import stat
import sys
from pathlib import Path

import pytest

from hsl.check import check_source
from hsl.check.graph import ACTION_COLOUR, SKILL_COLOUR, call_graph, to_dot
from hsl.cli.main import main

LAB = Path(__file__).resolve().parent.parent / "data" / "check" / "lab"

SKETCH = """\
robot lab
task fetch = Fetch(2)

skill Fetch(n: real)
    calls Find, Grip, Noop
{
    let kind, px, py = Find(cup)
    Grip(1)
}

skill Find(kind: Kind) -> (kind: Kind, px: real px, py: real px)
    calls Locate, Move
    ?
"""


@pytest.fixture
def dot():
    return to_dot(call_graph(check_source(SKETCH, "fetch.hsl", LAB)))


def attrs(dot: str, node: str) -> str:
    m = re.search(rf'^    "{node}" \[(.*)\];$', dot, re.M)
    assert m, node
    return m.group(1)


def test_nodes_are_styled_like_the_paper(dot):
    assert dot.startswith('digraph "fetch" {')
    assert f'fillcolor="{SKILL_COLOUR}"' in dot.splitlines()[2]  # skills: the default
    assert "dashed" not in attrs(dot, "Fetch")
    assert "dashed" in attrs(dot, "Find")  # a hole
    for action in ("Grip", "Noop", "Locate", "Move"):
        assert f'fillcolor="{ACTION_COLOUR}"' in attrs(dot, action)
    assert "Sense" not in dot  # actions nobody may call are left out
    assert 'tooltip="Find(kind: Kind) -> (kind: Kind, px: real px, py: real px) (hole)"' \
        in attrs(dot, "Find")


def test_edges_follow_the_calls_lists(dot):
    edges = re.findall(r'^    "([^"]+)" -> "([^"]+)"(.*);$', dot, re.M)
    assert [(a, b) for a, b, _ in edges] == [
        ("Fetch", "Find"), ("Fetch", "Grip"), ("Fetch", "Noop"), ("Find", "Locate"),
        ("Find", "Move"), ("task fetch", "Fetch")]
    styles = {(a, b): s for a, b, s in edges}
    assert "dashed" in styles[("Fetch", "Noop")]  # listed but never called by the body
    assert styles[("Fetch", "Grip")] == ""
    assert styles[("Find", "Move")] == ""  # a hole may call anything it lists
    assert "dotted" in styles[("task fetch", "Fetch")]


def test_the_graph_data(dot):
    g = call_graph(check_source(SKETCH, "fetch.hsl", LAB))
    assert [(n.name, n.kind, n.hole) for n in g.nodes][:2] == [("Fetch", "skill", False),
                                                              ("Find", "skill", True)]
    assert g.node("task fetch").kind == "task"


def test_bundled_programs_graph(capsys):
    root = Path(__file__).resolve().parents[2]
    for path in sorted((root / "programs").rglob("*.hsl")):
        assert main(["graph", str(path)]) == 0
        out = capsys.readouterr().out
        assert out.startswith("digraph ") and out.rstrip().endswith("}")
        assert out.count("{") == out.count("}")


def test_hsl_graph_writes_dot_to_a_file(tmp_path, capsys):
    src = tmp_path / "fetch.hsl"
    src.write_text(SKETCH)
    out = tmp_path / "g.dot"
    assert main(["graph", "--robot", str(LAB), str(src), "-o", str(out)]) == 0
    assert out.read_text().startswith('digraph "fetch"')


def test_rendering_without_graphviz_says_how_to_install_it(tmp_path, monkeypatch, capsys):
    src = tmp_path / "fetch.hsl"
    src.write_text(SKETCH)
    monkeypatch.setenv("PATH", str(tmp_path / "empty"))
    assert main(["graph", "--robot", str(LAB), str(src), "-o", str(tmp_path / "g.png")]) == 2
    err = capsys.readouterr().err
    assert "Graphviz's 'dot' program is not installed" in err
    assert "apt-get install graphviz" in err and "brew install graphviz" in err
    assert not (tmp_path / "g.png").exists()


@pytest.mark.skipif(os.name != "posix", reason="the stand-in for dot is a shell script")
def test_rendering_runs_dot_with_the_format_of_the_suffix(tmp_path, monkeypatch, capsys):
    # A stand-in `dot` that records its arguments and copies its input to the -o file.
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    fake = bin_dir / "dot"
    fake.write_text(f"#!{sys.executable}\nimport sys\nargs = sys.argv[1:]\n"
                    "open(args[args.index('-o') + 1], 'w').write(' '.join(args) + '\\n' + "
                    "sys.stdin.read())\n")
    fake.chmod(fake.stat().st_mode | stat.S_IXUSR)
    monkeypatch.setenv("PATH", str(bin_dir))
    src = tmp_path / "fetch.hsl"
    src.write_text(SKETCH)
    out = tmp_path / "g.svg"
    assert main(["graph", "--robot", str(LAB), str(src), "-o", str(out)]) == 0
    first, rest = out.read_text().split("\n", 1)
    assert first == f"-Tsvg -o {out}"
    assert rest.startswith('digraph "fetch"')
    assert f"wrote {out}" in capsys.readouterr().err


def test_failing_dot_and_unknown_formats_are_reported(tmp_path, monkeypatch, capsys):
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    fake = bin_dir / "dot"
    fake.write_text(f"#!{sys.executable}\nimport sys\nsys.stderr.write('syntax error')\n"
                    "sys.exit(1)\n")
    fake.chmod(fake.stat().st_mode | stat.S_IXUSR)
    monkeypatch.setenv("PATH", str(bin_dir))
    src = tmp_path / "fetch.hsl"
    src.write_text(SKETCH)
    assert main(["graph", "--robot", str(LAB), str(src), "-o", str(tmp_path / "g.pdf")]) == 1
    assert "could not render" in capsys.readouterr().err
    assert main(["graph", "--robot", str(LAB), str(src), "-o", str(tmp_path / "g.jpg")]) == 2
    assert "unknown output format '.jpg'" in capsys.readouterr().err


def test_a_sketch_with_errors_gets_diagnostics_not_a_graph(tmp_path, capsys):
    src = tmp_path / "bad.hsl"
    src.write_text("robot lab\nskill A()\n    calls Mvoe\n    ?\n")
    assert main(["--color", "never", "graph", "--robot", str(LAB), str(src)]) == 1
    captured = capsys.readouterr()
    assert captured.out == "" and "unknown skill or action 'Mvoe'" in captured.err
