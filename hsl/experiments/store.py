"""The results folder (docs/results/): one NAME.json per experiment, and for a study that is
finished run by run, one NAME/SIZE/RUN.json per finished run (:class:`Records`)."""

from __future__ import annotations

import hashlib
import json
import lzma
from pathlib import Path
from typing import Any, Callable, Iterable

from ..errors import DataError, UsageError
from .base import Context, R, Result, encode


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


def digest(files: Iterable[tuple[str, Path]], also: Iterable[str] = ()) -> str:
    """Which version of the code and data a run was made with: a hash of each named file's
    bytes, in the order given, and of ``also`` (e.g. library versions)."""
    h = hashlib.sha256()
    for name, f in files:
        h.update(name.encode() + b"\0" + f.read_bytes())
    for text in also:
        h.update(text.encode() + b"\0")
    return h.hexdigest()[:12]


# Whether a record made by one job (as it reads from JSON) stands for another
Same = Callable[[dict, dict], bool]

# The files of a robot folder that make its scenes, simulation and oracle (not its docs).
ROBOT_FILES = ("*.py", "*.hsl", "*.yaml", "*.xml")


def sources(label: str, folder: Path | None, patterns: Iterable[str]) -> list[tuple[str, Path]]:
    """The files under ``folder`` matching ``patterns``, named ``label/relative path``, in a
    stable order (for :func:`digest`); none without a folder."""
    if folder is None:
        return []
    found = sorted({f for pattern in patterns for f in Path(folder).rglob(pattern)})
    return [(f"{label}/{f.relative_to(folder)}", f) for f in found]


def _plain(value: Any) -> Any:
    """``value`` as it reads back from its JSON (tuples as lists), so records compare."""
    return json.loads(json.dumps(encode(value)))


class Records:
    """A study's finished runs, one file each: ``{"job": its settings, "code": the digest
    of the code and data it ran with, ...what it recorded}``.  A record is reused only while
    both equal the present run's, so other settings, seeds or sizes, or other code, run it
    anew; each is written as its run ends, atomically, so a study stopped part-way keeps
    every run that finished.  Without a results folder nothing is kept."""

    def __init__(self, ctx: Context, name: str, code: str | Callable[[Any], str]):
        # a folder per size: a quick run's records never replace a full one's
        self.folder = f"{name}/{ctx.size_name}" if ctx.size_name else name
        self.store = Store(ctx.results) if ctx.results is not None else None
        self.code = code  # one digest for every job, or the digest of each job's own code

    def code_of(self, job: Any) -> str:
        """The digest a record of ``job`` must carry."""
        return self.code(job) if callable(self.code) else self.code

    def get(self, key: str, job: Any) -> dict | None:
        """The record of run ``key`` if it was made by ``job`` with this code."""
        return self.check(key, job)[0]

    def check(self, key: str, job: Any,
              same: Same | None = None) -> tuple[dict | None, str | None]:
        """(the record of run ``key`` if it was made by ``job`` with this code, else None;
        why a record that is there is not that one, else None).  ``same(recorded, wanted)``,
        given both jobs as they read from JSON, widens "made by ``job``" (default: equal)."""
        if self.store is None or not self.store.run_path(self.folder, key).exists():
            return None, None
        rec = self.store.load_run(self.folder, key)
        if not isinstance(rec, dict):
            return None, "unreadable"
        want: dict = _plain(job)
        if rec.get("job") != want and not (same and isinstance(rec.get("job"), dict)
                                           and same(rec["job"], want)):
            got: dict = rec["job"] if isinstance(rec.get("job"), dict) else {}
            fields = sorted(k for k in set(got) | set(want) if got.get(k) != want.get(k))
            return None, "other settings: " + ", ".join(
                f"{k} {got.get(k)!r}, now {want.get(k)!r}" for k in fields)
        code = self.code_of(job)
        if rec.get("code") != code:
            return None, ("made before the code digest was recorded" if "code" not in rec
                          else f"other code: digest {rec['code']}, now {code}")
        return rec, None

    def keys(self) -> list[str]:
        """Every run recorded in the folder (reusable or not)."""
        if self.store is None:
            return []
        folder = self.store.folder / self.folder
        return sorted(p.stem for p in folder.glob("*.json")) if folder.is_dir() else []

    # A kept file is read back at most this large (a damaged or hostile one is refused).
    KEPT_MAX = 256 << 20

    def _kept_path(self, name: str) -> Path | None:
        return self.store.folder / self.folder / "kept" / f"{name}.xz" if self.store else None

    def keep(self, name: str, data: bytes) -> None:
        """Keep ``data``, a file a later run needs (a pretraining's policy, for the transfer
        runs that start from it), xz-compressed beside the records: the working folder where
        it was made may be gone by the next sitting, the committed records are not."""
        path = self._kept_path(name)
        if path is None:
            return
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(".tmp")
        tmp.write_bytes(lzma.compress(data, preset=9))
        tmp.replace(path)

    def is_kept(self, name: str) -> bool:
        path = self._kept_path(name)
        return path is not None and path.is_file()

    def kept(self, name: str) -> bytes | None:
        """The file kept as ``name``, or None if there is none or it does not decompress
        whole within :attr:`KEPT_MAX`."""
        path = self._kept_path(name)
        if path is None or not path.is_file():
            return None
        unxz = lzma.LZMADecompressor()
        try:
            data = unxz.decompress(path.read_bytes(), max_length=self.KEPT_MAX)
        except (OSError, lzma.LZMAError):
            return None
        return data if unxz.eof else None

    def put(self, key: str, job: Any, **data: Any) -> None:
        if self.store:
            self.store.save_run(self.folder, key,
                                {"job": _plain(job), "code": self.code_of(job),
                                 **encode(data)})
