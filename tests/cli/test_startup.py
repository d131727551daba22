"""The command line imports only what the command being run needs."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from hsl.cli.main import COMMANDS, _command_in, build_parser

ROOT = Path(__file__).resolve().parents[2]
TABLE = str(ROOT / "programs" / "table.hsl")
# Libraries that take a second or more to import between them; no sketch-editing command needs one.
HEAVY = ("sklearn", "scipy", "mujoco", "matplotlib", "numpy", "PIL", "joblib", "fastapi")
# Imported only to check a manifest not seen unchanged before (hsl.schema), or to edit.
NOT_FOR_A_KNOWN_MANIFEST = ("pydantic", "pygls", "lsprotocol")

PROBE = """
import json, sys
from hsl.cli.main import main
try:
    code = main(sys.argv[1:])
except SystemExit as e:
    code = e.code
watched = set(json.loads(HEAVY))
loaded = sorted({m for m in sys.modules if m in watched}
                | {m.split('.')[0] for m in sys.modules} & watched)
print(json.dumps({"code": code, "loaded": loaded}), file=sys.stderr)
"""


def _probe(*argv: str, cache: Path | None = None, watched=HEAVY + NOT_FOR_A_KNOWN_MANIFEST) -> dict:
    src = PROBE.replace("json.loads(HEAVY)", f"json.loads({json.dumps(json.dumps(watched))})")
    env = {**os.environ, **({"XDG_CACHE_HOME": str(cache)} if cache else {})}
    r = subprocess.run([sys.executable, "-c", src, *argv], capture_output=True, text=True,
                       cwd=ROOT, timeout=600, env=env)
    return json.loads(r.stderr.strip().splitlines()[-1])


@pytest.mark.parametrize("argv", [
    ["--help"],
    ["check", TABLE],
    ["--color", "never", "check", TABLE],
    ["fmt", "--check", TABLE],
    ["graph", TABLE],
])
def test_editing_commands_import_no_heavy_library(argv, tmp_path):
    first = _probe(*argv, cache=tmp_path)
    assert first["code"] == 0
    assert set(first["loaded"]) <= {"pydantic"}, f"hsl {' '.join(argv)} imported {first['loaded']}"
    again = _probe(*argv, cache=tmp_path)  # the manifest passed the schema the first time
    assert again["loaded"] == [], f"hsl {' '.join(argv)} imported {again['loaded']}"


def test_fmt_reads_no_manifest_and_runs_no_checker():
    # Formatting is a parse and a print: the checker, the robot manifest and YAML are not needed.
    out = _probe("fmt", "--check", TABLE, watched=("hsl.check", "hsl.robot", "yaml"))
    assert out["code"] == 0
    assert out["loaded"] == []


def test_experiment_help_and_one_studys_progress_import_no_learner(tmp_path):
    # the registry makes an experiment when it is looked up: its learners are not imported
    # to list the experiments, nor to read the HRL study's records
    learners = ("sklearn", "scipy", "mujoco", "matplotlib", "jax")
    assert _probe("experiment", "--help", watched=learners)["loaded"] == []
    out = _probe("experiment", "hrl", "--size", "paper", "--progress", "--out",
                 str(tmp_path / "out"), watched=learners)
    assert out["code"] == 0 and out["loaded"] == []


@pytest.mark.parametrize("command", ["learn", "curve"])
def test_learning_commands_help_imports_no_learner(command):
    # their help lists the validation rules (hsl.learn.rules), which need no scikit-learn
    out = _probe(command, "--help", watched=("sklearn", "scipy", "mujoco", "matplotlib", "jax"))
    assert out["code"] == 0 and out["loaded"] == []


def test_learning_commands_still_get_their_libraries():
    # The probe itself must be able to see a heavy import, or the tests above prove nothing:
    # looking up an imitation experiment makes it, which imports its learner
    out = _probe("experiment", "clear_table", "--progress")
    assert out["code"] == 2 and "sklearn" in out["loaded"]


def test_every_command_in_the_table_builds_its_own_parser():
    for name, (_module, help_line) in COMMANDS.items():
        sub = build_parser(name)._subparsers._group_actions[0]
        assert name in sub.choices
        assert sub.choices[name].add_help, f"{name}: still the placeholder"
        shown = {a.dest: a.help for a in sub._choices_actions}
        assert shown[name] == help_line


def test_help_lists_every_command_without_importing_them():
    sub = build_parser(None)._subparsers._group_actions[0]
    assert list(sub.choices) == list(COMMANDS)
    assert not any(p.add_help for p in sub.choices.values())  # placeholders only


def test_the_command_word_skips_global_options():
    assert _command_in(["--color", "never", "check", "x.hsl"]) == "check"
    assert _command_in(["--color=always", "fmt", "-"]) == "fmt"
    assert _command_in(["--version"]) is None
    assert _command_in([]) is None
