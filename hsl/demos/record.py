"""Turning an episode into a demonstration file (the trace phase)."""

from __future__ import annotations

import platform
from importlib import metadata
from pathlib import Path

from ..check.program import Program
from .format import Header, save

_PACKAGES = ("hsl", "numpy", "mujoco", "scikit-learn", "lark")


def versions() -> dict[str, str]:
    out = {"python": platform.python_version()}
    for p in _PACKAGES:
        try:
            out[p] = metadata.version(p)
        except metadata.PackageNotFoundError:
            pass
    return out


def header_for(program: Program, episode, teacher: str | None, extra: dict | None = None) -> Header:
    return Header(program=program.name, signatures=program.signatures,
                  robot=program.robot or "", task=episode.task, seed=episode.seed,
                  outcome=episode.outcome, versions=versions(), teacher=teacher,
                  source={"kind": "hsl run", **(extra or {})})


def save_episode(folder: str | Path, program: Program, episode, teacher: str | None,
                 extra: dict | None = None) -> Path:
    """Write one episode's trace atomically into a demonstration set (a folder)."""
    return save(folder, header_for(program, episode, teacher, extra), episode.steps)
