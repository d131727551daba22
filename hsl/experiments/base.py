"""What every experiment is: the :class:`Experiment` protocol, the :class:`Result` it returns,
and the :class:`Context` it runs in.

An experiment runs at one of its sizes and returns a typed result (a dataclass that turns into
JSON and back, with a schema version); its figures and its report section are functions of
that result alone, so the report can be rebuilt from the committed JSON without running
anything.  The command line (hsl.cli.experiment) is the only caller: it parses, prints, opens
a cluster and stores the results.
"""

from __future__ import annotations

import dataclasses
import types
import typing
from dataclasses import dataclass
from pathlib import Path
from typing import (Any, Callable, ClassVar, Iterator, Mapping, Protocol, Sequence, TypeVar,
                    runtime_checkable)

from ..errors import DataError

# The layout of docs/results/*.json.  A change of layout raises it and migrates the committed
# files once; a file of another version is refused, not read half-right.
SCHEMA = 2

Markdown = str


@dataclass(kw_only=True)
class Result:
    """What every result records about the run that made it; experiments add their data."""

    experiment: str
    title: str
    command: str  # the command that reproduces it
    size_name: str  # the size it ran at, and any stated change to it
    seconds: float  # wall time of the command
    # user + system CPU time of the command and of its worker processes on this machine
    # (None: not measured, or the work ran on a cluster): on a shared machine the wall time
    # says more about the load than about the work
    cpu_seconds: float | None = None
    run_seconds: float | None = None  # the runs' own times summed, where runs are reused
    ran_as: str | None = None  # how it ran, where that was not the command alone

    schema: ClassVar[int] = SCHEMA

    def to_json(self) -> dict:
        return {"schema": SCHEMA, **encode(self)}

    @classmethod
    def from_json(cls, doc: Mapping, where: str = "result"):
        version = doc.get("schema") if isinstance(doc, Mapping) else None
        if version != SCHEMA:
            raise DataError(f"{where}: results of schema {version}, this hsl reads schema "
                            f"{SCHEMA} (rerun the experiment)")
        try:
            return decode(cls, {k: v for k, v in doc.items() if k != "schema"})
        except (TypeError, KeyError, ValueError) as e:
            raise DataError(f"{where}: not a result of this experiment ({e})") from None


def encode(x: Any) -> Any:
    """A dataclass (nested dataclasses, lists, tuples, dicts) as JSON values."""
    if dataclasses.is_dataclass(x) and not isinstance(x, type):
        return {f.name: encode(getattr(x, f.name)) for f in dataclasses.fields(x)}
    if isinstance(x, (list, tuple)):
        return [encode(v) for v in x]
    if isinstance(x, dict):
        return {k: encode(v) for k, v in x.items()}
    return x


def decode(tp: Any, value: Any) -> Any:
    """The value of type ``tp`` that :func:`encode` turned into ``value``."""
    if dataclasses.is_dataclass(tp) and isinstance(tp, type):
        return _decode_fields(tp, value)
    origin, args = typing.get_origin(tp), typing.get_args(tp)
    if origin in (typing.Union, types.UnionType):
        if value is None:
            return None
        inner = [a for a in args if a is not type(None)]
        return decode(inner[0], value) if len(inner) == 1 else value
    if origin is list:
        return [decode(args[0], v) for v in value] if args else list(value)
    if origin is tuple:
        return tuple(decode(args[0], v) for v in value) if args else tuple(value)
    if origin is dict:
        return {k: decode(args[1], v) for k, v in value.items()} if args else dict(value)
    return value


def _decode_fields(tp: type, value: Any) -> Any:
    hints = typing.get_type_hints(tp)
    names = {f.name for f in dataclasses.fields(tp) if f.init}
    unknown = set(value) - names
    if unknown:
        raise KeyError(f"unknown field(s) {', '.join(sorted(unknown))} of {tp.__name__}")
    return tp(**{k: decode(hints[k], v) for k, v in value.items()})


def run_each(fn: Callable, items: Sequence, jobs: int) -> Iterator[tuple[int, Any]]:
    """``(i, fn(items[i]))`` for every item as it finishes, one task each: in this process with
    one job, else on this machine's cores or on the cluster the command opened (``jobs ==
    -1``: every worker)."""
    from ..learn.parallel import iter_finished
    yield from iter_finished([(fn, (item,)) for item in items], jobs)


@dataclass
class Context:
    """Where an experiment writes and reads, how wide it runs, and where it says what it does."""

    out: Path  # its working folder (recordings, policies), not the committed results
    jobs: int  # parallel tasks (-1: every worker of the cluster)
    log: Callable[[str], None] = lambda s: None
    data: Path | None = None  # an input folder the experiment needs (the authors' traces)
    robot_dir: str | None = None  # a robot folder instead of the bundled one
    results: Path | None = None  # the committed results folder, for per-run results
    size_name: str = ""  # the size it runs at (per-run results are kept per size)
    # only these of a study's named runs (``--runs``), the others taken from its stored
    # result; None: every run
    runs: frozenset[str] | None = None


R = TypeVar("R", bound=Result)


class Experiment(Protocol[R]):
    """One experiment of the papers, rerun: ``hsl experiment NAME``.  ``R`` is its result type;
    members are read-only (an experiment is a frozen dataclass)."""

    @property
    def name(self) -> str: ...  # also the name of its docs/results/NAME.json

    @property
    def title(self) -> str: ...  # its section's heading in docs/results.md

    @property
    def sizes(self) -> Mapping[str, Any]: ...  # size name -> a frozen dataclass of how much

    @property
    def result(self) -> type[R]: ...  # the type its run returns and the store reads

    @property
    def alone(self) -> bool: ...  # runs only when named (hours of training, outside data)

    def run(self, ctx: Context, size: Any) -> R: ...

    def figures(self, result: R, img: Path) -> list[str]: ...

    def section(self, result: R) -> Markdown: ...


@runtime_checkable
class Recorded(Protocol):
    """An experiment whose runs are recorded one by one (a study of several sittings): what it
    has recorded so far can be read without running anything (``--progress``)."""

    def progress(self, ctx: Context, size: Any) -> tuple[Any, Result]:
        """(its progress: a dataclass with a ``text()``, the result made of the recorded
        runs)."""
        ...
