"""The VS Code extension's manifest points at files that exist and at `hsl lsp`."""

from __future__ import annotations

import json
from pathlib import Path

VSCODE = Path(__file__).resolve().parents[2] / "editors" / "vscode"


def test_manifest_contributes_the_language_grammar_and_server():
    pkg = json.loads((VSCODE / "package.json").read_text())
    (lang,) = pkg["contributes"]["languages"]
    assert lang["extensions"] == [".hsl"]
    assert (VSCODE / lang["configuration"]).is_file()
    (grammar,) = pkg["contributes"]["grammars"]
    tm = json.loads((VSCODE / grammar["path"]).read_text())
    assert tm["scopeName"] == grammar["scopeName"] == "source.hsl"
    assert (VSCODE / pkg["main"]).is_file()
    assert pkg["contributes"]["configuration"]["properties"]["hsl.server.command"][
        "default"] == ["hsl", "lsp"]
    assert "vscode-languageclient" in pkg["dependencies"]
    lock = json.loads((VSCODE / "package-lock.json").read_text())
    assert "node_modules/vscode-languageclient" in lock["packages"]


def test_language_configuration_knows_hsl_comments_and_brackets():
    conf = json.loads((VSCODE / "language-configuration.json").read_text())
    assert conf["comments"]["lineComment"] == "#"
    assert ["{", "}"] in conf["brackets"] and ["(", ")"] in conf["brackets"]
