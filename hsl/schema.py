"""Schemas of the files users write or hand over: robot manifests and demonstration headers.

A misspelled key (``actoins:``, ``max_step:``) is refused with its file and line, instead of
surfacing later as "unknown action".  pydantic models with ``extra="forbid"`` state the keys
and their types; it is imported on first use, and a manifest that passed once unchanged is
not checked again (hsl.cache), so `hsl check` does not pay for pydantic on every run.  The
meaning of the values (units, enum types, adapters) is checked where they are used (hsl.robot,
hsl.demos.format).
"""

from __future__ import annotations

import hashlib
from functools import cache
from pathlib import Path
from typing import Any

from . import cache as user_cache
from .errors import DataError, did_you_mean


# Manifests remembered as passed (the newest); one more checks the oldest again, nothing worse.
MAX_STAMPS = 256


@cache
def _models():
    from pydantic import BaseModel, ConfigDict, Field

    class Strict(BaseModel):
        model_config = ConfigDict(extra="forbid")

    class Arg(Strict):
        name: str
        type: str = "real"
        unit: str | None = None
        min: float | None = None
        max: float | None = None
        doc: str = ""

    class Action(Strict):
        doc: str = ""
        args: list[str | Arg] | None = None
        returns: list[str | Arg] | None = None

    class Task(Strict):
        doc: str = ""
        max_steps: int = Field(100_000, ge=1)

    class Manifest(Strict):
        hsl_robot: int
        name: str | None = None
        doc: str = ""
        adapter: str | None = None
        enums: dict[str, list[str]] | None = None
        actions: dict[str, Action | None] | None = None
        tasks: dict[str, Task | None] | None = None
        teachers: list[str] | None = None
        # a robot kind (hsl.robot.KINDS) and its own section, checked by the kind's module
        kind: str | None = None
        gym: dict[str, Any] | None = None
        # the gymnasium environment of its data (hsl export minari): an id, or id per task
        gymnasium: str | dict[str, Any] | None = None

    class Header(Strict):
        hsl_demo: int
        program: str
        signature_hash: str = ""
        signatures: dict[str, Any]
        robot: str
        task: str
        seed: int | None = None
        teacher: str | None = None
        outcome: dict[str, Any] | None = None
        versions: dict[str, Any] | None = None
        source: dict[str, Any] | None = None

    keys = {k for m in (Arg, Action, Task, Manifest) for k in m.model_fields}
    return Manifest, Header, sorted(keys), sorted(Header.model_fields)


def check_manifest(raw: dict, text: str, path: Path) -> None:
    """Refuse a manifest with an unknown key or a value of the wrong type: DataError."""
    stamp, digest = _passed_stamp(path, text)
    if stamp is not None and _read(stamp) == digest:
        return  # this very text, under this very schema, passed before
    from pydantic import ValidationError
    manifest, _, keys, _ = _models()
    try:
        manifest.model_validate(raw)
    except ValidationError as e:
        err = _first(e)
        line = _yaml_line(text, err["loc"])
        raise DataError(f"{path}:{line}: error: {_message(err, keys)}" if line else
                        f"{path}: error: {_message(err, keys)}") from None
    if stamp is not None:
        new = not stamp.exists()
        user_cache.write_text(stamp, digest)
        if new:
            user_cache.prune(stamp.parent, "manifest-*.passed", MAX_STAMPS)


def _passed_stamp(path: Path, text: str) -> tuple[Path | None, str]:
    """The cache file noting the last text of ``path`` that passed, and this text's digest.

    The digest covers this module's source, so a changed schema checks every manifest
    again; one file per manifest, at most MAX_STAMPS of them, bounds the folder's size."""
    h = hashlib.sha256(Path(__file__).read_bytes())
    h.update(text.encode("utf-8"))
    folder = user_cache.cache_dir()
    if folder is None:
        return None, h.hexdigest()
    where = hashlib.sha256(str(Path(path).resolve()).encode("utf-8")).hexdigest()[:16]
    return folder / f"manifest-{where}.passed", h.hexdigest()


def _read(path: Path) -> str | None:
    try:
        return path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return None


def check_header(obj: dict, where: str) -> None:
    """Refuse a demonstration header (line 1) with an unknown key or a mistyped value."""
    from pydantic import ValidationError
    _, header, _, keys = _models()
    try:
        header.model_validate(obj)
    except ValidationError as e:
        raise DataError(f"{where}:1: error: header: {_message(_first(e), keys)}") from None


def _first(e) -> dict:
    """The error to report: an unknown key if there is one (the likeliest mistake)."""
    errs = e.errors()
    # of `str | Arg`, the Arg branch's complaint is the useful one
    errs = [x for x in errs if "str" not in x["loc"]] or errs
    return next((x for x in errs if x["type"] == "extra_forbidden"), errs[0])


def _message(err: dict, keys: list[str]) -> str:
    loc = [str(x) for x in err["loc"] if not _is_union_branch(x)]
    where = ".".join(loc[:-1])
    if err["type"] == "extra_forbidden":
        hint = did_you_mean(loc[-1], keys)
        return (f"unknown key '{loc[-1]}'" + (f" in {where}" if where else "")
                + (f"; {hint}" if hint else ""))
    return f"{'.'.join(loc) or 'the file'}: {err['msg']}"


def _is_union_branch(x) -> bool:
    # pydantic names the member of `str | Arg` it tried; not a key of the file
    return x in ("str", "Arg")


def _yaml_line(text: str, loc) -> int | None:
    """The 1-based line of the key or item at ``loc`` in a YAML document."""
    import yaml
    try:
        node = yaml.compose(text)
    except yaml.YAMLError:
        return None
    line = None
    for part in loc:
        if isinstance(node, yaml.MappingNode):
            hit = next(((k, v) for k, v in node.value if k.value == str(part)), None)
            if hit is None:
                continue  # a union branch name
            line, node = hit[0].start_mark.line + 1, hit[1]
        elif isinstance(node, yaml.SequenceNode) and isinstance(part, int) \
                and part < len(node.value):
            node = node.value[part]
            line = node.start_mark.line + 1
    return line
