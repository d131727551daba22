"""The two helpers of the public API that are not one existing function (see hsl/__init__)."""

from __future__ import annotations

from pathlib import Path

from .check.program import Program
from .demos.format import Demo, load_set
from .demos.record import save_episode as _save


def load_demos(folder: str | Path, program: Program | None = None,
               task: str | None = None) -> list[Demo]:
    """Every demonstration in ``folder``; with ``program``, refused (DataError) unless its
    skills' signatures match the program's; with ``task``, that task's only."""
    return load_set(folder, program.signatures if program is not None else None, task)


def save_episode(folder: str | Path, program: Program, episode,
                 teacher: str | None = None) -> Path:
    """Write an episode's trace into a demonstration folder; the file's path."""
    return _save(folder, program, episode, teacher)
