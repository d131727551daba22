"""The results folder (docs/results/): one NAME.json per experiment, and for a study that is
finished run by run, one NAME/RUN.json per finished run."""

from __future__ import annotations

import json
from pathlib import Path
from ..errors import DataError, UsageError
from .base import R, Result


def dumps(doc: dict) -> str:
    """The one layout of every results file (stable keys, so a rerun diffs line by line)."""
    return json.dumps(doc, indent=1, sort_keys=True) + "\n"


class Store:
    def __init__(self, folder: Path):
        self.folder = Path(folder)

    def path(self, name: str) -> Path:
        return self.folder / f"{name}.json"

    def has(self, name: str) -> bool:
        return self.path(name).exists()

    def load(self, name: str, kind: type[R]) -> R:
        path = self.path(name)
        try:
            doc = json.loads(path.read_text())
        except FileNotFoundError:
            raise UsageError(f"{path}: no results of hsl experiment {name}: run it first",
                             option="report_only") from None
        except (OSError, ValueError) as e:
            raise DataError(f"{path}: not a results file ({type(e).__name__}: {e})") from None
        return kind.from_json(doc, str(path))

    def save(self, name: str, result: Result) -> Path:
        self.folder.mkdir(parents=True, exist_ok=True)
        path = self.path(name)
        path.write_text(dumps(result.to_json()))
        return path

    # ------------------------------------------------------------------ per-run results

    def run_path(self, name: str, key: str) -> Path:
        return self.folder / name / f"{key}.json"

    def load_run(self, name: str, key: str) -> dict | None:
        """A finished run's record, or None if there is none (or it is unreadable: it reruns)."""
        try:
            return json.loads(self.run_path(name, key).read_text())
        except (OSError, ValueError):
            return None

    def save_run(self, name: str, key: str, doc: dict) -> Path:
        path = self.run_path(name, key)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(".tmp")
        tmp.write_text(dumps(doc))
        tmp.replace(path)  # a run stopped while writing leaves no half a record
        return path
