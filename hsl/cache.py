"""The user's cache folder: results hsl can derive again from files the user has.

It holds the parser's LALR tables and a note of which manifests already passed the schema
(so `hsl check` need not import pydantic for a manifest it saw unchanged).  Deleting the
folder costs only time; where it cannot be created (a read-only home), nothing is cached.
"""

from __future__ import annotations

import os
from pathlib import Path


def cache_dir() -> Path | None:
    """``$XDG_CACHE_HOME/hsl`` (default ``~/.cache/hsl``), created private to the user; or
    None when it cannot be created."""
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    folder = Path(base) / "hsl"
    try:
        folder.mkdir(mode=0o700, parents=True, exist_ok=True)
    except OSError:
        return None
    return folder


def write_text(path: Path, text: str) -> None:
    """Replace ``path`` whole, or leave it as it was (a full disk, a read-only folder):
    a reader never sees half a file, and a cache that cannot be written is no error."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, path)
    except OSError:
        tmp.unlink(missing_ok=True)


def prune(folder: Path, pattern: str, keep: int) -> None:
    """Delete all but the ``keep`` newest files of ``folder`` matching ``pattern``, so that
    notes about files long gone (a test's temporary robot) do not pile up."""
    try:
        found = sorted(folder.glob(pattern), key=lambda p: p.stat().st_mtime_ns, reverse=True)
        for old in found[keep:]:
            old.unlink(missing_ok=True)
    except OSError:
        pass
