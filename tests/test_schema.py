"""Manifest schema checks: a manifest that passed once unchanged is not checked again."""

from __future__ import annotations

import pytest

from hsl import schema
from hsl.errors import DataError
from hsl.robot import load_manifest

MANIFEST = """\
hsl_robot: 1
name: plane
actions:
  Mark: {args: [{name: x, unit: m}]}
"""


@pytest.fixture
def plane(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    folder = tmp_path / "plane"
    folder.mkdir()
    (folder / "robot.yaml").write_text(MANIFEST)
    return folder


def _no_pydantic(monkeypatch):
    def refuse():
        raise AssertionError("the schema was checked again")
    monkeypatch.setattr(schema, "_models", refuse)


def test_a_manifest_that_passed_is_not_checked_again(plane, monkeypatch):
    load_manifest(plane)
    _no_pydantic(monkeypatch)
    assert load_manifest(plane).actions["Mark"].args[0].unit == "m"


def test_an_edited_manifest_is_checked_again(plane):
    load_manifest(plane)
    (plane / "robot.yaml").write_text(MANIFEST.replace("actions:", "actoins:"))
    with pytest.raises(DataError, match="robot.yaml:3: error: unknown key 'actoins'"):
        load_manifest(plane)


def test_a_refused_manifest_is_refused_every_time(plane):
    (plane / "robot.yaml").write_text(MANIFEST.replace("name:", "nme:"))
    for _ in range(2):
        with pytest.raises(DataError, match="unknown key 'nme'"):
            load_manifest(plane)


def test_without_a_cache_folder_every_manifest_is_checked(plane, tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("a file where the cache folder would go")
    monkeypatch.setenv("XDG_CACHE_HOME", str(blocker))
    load_manifest(plane)
    (plane / "robot.yaml").write_text(MANIFEST.replace("name:", "nme:"))
    with pytest.raises(DataError, match="unknown key 'nme'"):
        load_manifest(plane)


def test_only_the_newest_passes_are_remembered(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    monkeypatch.setattr(schema, "MAX_STAMPS", 2)
    for i in range(4):
        folder = tmp_path / f"plane{i}"
        folder.mkdir()
        (folder / "robot.yaml").write_text(MANIFEST)
        load_manifest(folder)
    assert len(list((tmp_path / "cache" / "hsl").glob("manifest-*.passed"))) == 2
