"""The complete robot of docs/robots.md runs as documented."""

from __future__ import annotations

import re
from pathlib import Path

from hsl.cli.main import main

DOC = Path(__file__).resolve().parents[2] / "docs" / "robots.md"


def test_the_documented_robot_runs(tmp_path, monkeypatch, capsys):
    text = DOC.read_text().split("## A complete robot of your own", 1)[1]
    blocks = dict(zip(("yaml", "python", "hsl"),
                      re.findall(r"```(?:yaml|python|hsl)\n(.*?)```", text, re.S)))
    (tmp_path / "plane").mkdir()
    (tmp_path / "plane" / "robot.yaml").write_text(blocks["yaml"])
    (tmp_path / "plane" / "plane.py").write_text(blocks["python"])
    (tmp_path / "draw.hsl").write_text(blocks["hsl"])
    monkeypatch.chdir(tmp_path)
    assert main(["run", "draw.hsl", "draw", "--robot", "plane", "--teacher", "oracle",
                 "--teacher-option", "spacing=0.2", "--trace", "demos"]) == 0
    assert "1/1 episodes succeeded" in capsys.readouterr().out
    assert main(["run", "draw.hsl", "draw", "--robot", "plane", "--teacher", "oracle",
                 "--teacher-option", "spacng=0.2"]) == 2
    assert "has no option 'spacng'" in capsys.readouterr().err
