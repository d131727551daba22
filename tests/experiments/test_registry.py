"""An experiment is one record of the Experiment shape: adding one is one registry entry."""

from __future__ import annotations

import json
from dataclasses import dataclass, field

from hsl.cli import experiment as experiment_cli
from hsl.cli.main import main
from hsl.experiments import registry
from hsl.experiments.base import Result

CPU_READINGS = (10.0, 12.5)  # the command's CPU seconds before and after the run, stand-ins


@dataclass(kw_only=True)
class TinyResult(Result):
    value: int


@dataclass(frozen=True)
class Tiny:
    name: str = "tiny"
    title: str = "9. A tiny experiment"
    sizes: dict = field(default_factory=lambda: {"full": 3, "quick": 1})
    result: type = TinyResult
    alone: bool = False

    def run(self, ctx, size):
        return TinyResult(experiment=self.name, title=self.title, command="", size_name="",
                          seconds=0.0, value=size)

    def figures(self, result, img):
        return []

    def section(self, result):
        return f"**Tiny.** The value is {result.value}."


def test_a_new_experiment_is_one_entry(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(registry, "EXPERIMENTS", {"tiny": Tiny()})
    # The command's CPU clock as stand-in readings before and after the run: no clock is
    # read, and the recorded value is their difference.
    readings = iter(CPU_READINGS)
    monkeypatch.setattr(experiment_cli, "_cpu", lambda local: next(readings))
    docs = tmp_path / "docs"
    assert main(["experiment", "tiny", "--quick", "--out", str(tmp_path / "out"),
                 "--docs", str(docs)]) == 0
    res = json.loads((docs / "results" / "tiny.json").read_text())
    assert res["title"] == "9. A tiny experiment" and res["value"] == 1 and res["schema"] == 2
    assert res["command"] == "hsl experiment tiny --quick --jobs 1"
    assert res["cpu_seconds"] == CPU_READINGS[1] - CPU_READINGS[0]
    text = (docs / "results.md").read_text()
    assert "## 9. A tiny experiment" in text and "**Tiny.** The value is 1." in text
    assert f"{res['cpu_seconds']} s of CPU" in text
    capsys.readouterr()


def test_every_registered_experiment_has_the_shape():
    for name, e in registry.EXPERIMENTS.items():
        assert e.name == name and e.sizes and issubclass(e.result, Result)
        assert all(callable(getattr(e, m)) for m in ("run", "figures", "section"))
