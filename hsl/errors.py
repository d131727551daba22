"""Diagnostics and the exception hierarchy shared by every phase of hsl."""

from __future__ import annotations

import difflib
from dataclasses import dataclass, field
from typing import Iterable, Mapping, Sequence


@dataclass(frozen=True, slots=True)
class Span:
    """A source range; lines and columns are 1-based, the end column is exclusive."""

    line: int
    col: int
    end_line: int
    end_col: int

    @staticmethod
    def point(line: int, col: int, width: int = 1) -> "Span":
        return Span(line, col, line, col + max(width, 1))

    def to(self, other: "Span") -> "Span":
        return Span(self.line, self.col, other.end_line, other.end_col)

    def __str__(self) -> str:
        return f"{self.line}:{self.col}"


NO_SPAN = Span(0, 0, 0, 0)


@dataclass(frozen=True, slots=True)
class Diagnostic:
    """One message about a source file, rendered the way mypy renders its own."""

    path: str
    span: Span
    severity: str  # "error" | "warning" | "note"
    message: str
    code: str = ""
    hint: str | None = None

    def header(self) -> str:
        where = f"{self.path}:{self.span.line}:{self.span.col}" if self.span.line else self.path
        code = f"  [{self.code}]" if self.code else ""
        return f"{where}: {self.severity}: {self.message}{code}"

    def render(self, source: str | None = None, color: bool = False) -> str:
        out = [self.header()]
        if source is not None and self.span.line:
            out.extend(_excerpt(source, self.span))
        if self.hint:
            out.append(f"{self.path}:{self.span.line}:{self.span.col}: note: {self.hint}"
                       if self.span.line else f"{self.path}: note: {self.hint}")
        text = "\n".join(out)
        if color:
            tint = {"error": "\x1b[31m", "warning": "\x1b[33m", "note": "\x1b[36m"}[self.severity]
            first, _, rest = text.partition("\n")
            text = first.replace(f"{self.severity}:", f"{tint}{self.severity}:\x1b[0m", 1) + (
                "\n" + rest if rest else "")
        return text


_MAX_EXCERPT = 160


def _excerpt(source: str, span: Span) -> list[str]:
    lines = source.splitlines()
    if not 1 <= span.line <= len(lines):
        return []
    text = lines[span.line - 1].expandtabs(1)
    start = span.col - 1
    width = (span.end_col - span.col) if span.end_line == span.line else len(text) - start
    width = max(1, min(width, max(1, len(text) - start)))
    # Very long lines (a minified or generated file) are cut around the caret.
    offset = 0
    if len(text) > _MAX_EXCERPT:
        offset = max(0, start - _MAX_EXCERPT // 2)
        text = ("..." if offset else "") + text[offset:offset + _MAX_EXCERPT] + "..."
        start = start - offset + (3 if offset else 0)
        width = min(width, _MAX_EXCERPT // 2)
    text = "".join(ch if ch.isprintable() or ch == " " else "?" for ch in text)
    return ["    " + text, "    " + " " * start + "^" + "~" * (width - 1)]


def did_you_mean(name: str, candidates: Iterable[str]) -> str | None:
    """A "did you mean" hint for a misspelt name, or None when nothing is close."""
    pool = sorted(set(candidates))
    close = difflib.get_close_matches(name, pool, n=3, cutoff=0.6)
    if not close:
        lowered = {c.lower(): c for c in pool}
        if name.lower() in lowered:
            close = [lowered[name.lower()]]
    if not close:
        return None
    return "did you mean " + " or ".join(f"'{c}'" for c in close) + "?"


class HslError(Exception):
    """Root of every error hsl reports to a user; never shown as a Python traceback."""

    exit_code = 1

    def __init__(self, message: str, diagnostics: Sequence[Diagnostic] = (),
                 sources: Mapping[str, str] | None = None,
                 option: str | tuple[str, ...] | None = None):
        super().__init__(message)
        self.message = message
        self.diagnostics = list(diagnostics)
        # The text of every file a diagnostic points into, so that render() can quote it.
        self.sources: dict[str, str] = dict(sources or {})
        # The options that would change the outcome, by their names in the library (a
        # parameter such as ``robot_dir``, a RunOptions field): library messages name no
        # command-line flag, the command line adds each option's flag (hsl.cli.flags).
        self.options: tuple[str, ...] = (option,) if isinstance(option, str) \
            else tuple(option or ())

    @property
    def option(self) -> str | None:
        """The first of :attr:`options`, or None."""
        return self.options[0] if self.options else None

    def render(self, sources: dict[str, str] | None = None, color: bool = False) -> str:
        if not self.diagnostics:
            return f"error: {self.message}"
        sources = {**self.sources, **(sources or {})}
        return "\n".join(d.render(sources.get(d.path), color) for d in self.diagnostics)


class HslSyntaxError(HslError):
    """The text of a sketch cannot be parsed."""


class HslCheckError(HslError):
    """A sketch parses but is not a valid program (unknown names, arity, types...)."""


class UsageError(HslError):
    """The command line or a referenced file is wrong (exit code 2)."""

    exit_code = 2


class DataError(HslError):
    """A demonstration, policy or manifest file is malformed or does not match."""


@dataclass(frozen=True, slots=True)
class StackEntry:
    """One frame of the hsl call stack, innermost last."""

    skill: str
    args: tuple
    path: str
    line: int
    units: tuple[str, ...] = ()  # SI unit per argument: shown as `hsl trace show` does

    def render(self) -> str:
        from .units import show
        units = tuple(self.units) + ("",) * (len(self.args) - len(self.units))
        args = ", ".join(show(a, u) if u else _fmt_value(a) for a, u in zip(self.args, units))
        where = f"{self.path}:{self.line}" if self.line else self.path
        return f"  {where}: in {self.skill}({args})"


def _fmt_value(v) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


class HslRuntimeError(HslError):
    """Running a program failed; carries the hsl call stack, not Python's."""

    def __init__(self, message: str, stack: Sequence[StackEntry] = (), hint: str | None = None,
                 option: str | None = None):
        super().__init__(message, option=option)  # a RunOptions field
        self.stack = list(stack)
        self.hint = hint

    def render(self, sources: dict[str, str] | None = None, color: bool = False) -> str:
        out = []
        if self.stack:
            out.append("hsl call stack (innermost last):")
            out.extend(e.render() for e in self.stack)
        top = self.stack[-1] if self.stack else None
        where = f"{top.path}:{top.line}: " if top and top.line else ""
        out.append(f"{where}error: {self.message}")
        if self.hint:
            out.append(f"{where}note: {self.hint}")
        return "\n".join(out)


@dataclass
class DiagnosticSink:
    """Collects diagnostics of one file so that a phase can report all of them at once."""

    path: str
    items: list[Diagnostic] = field(default_factory=list)

    def error(self, span: Span, message: str, code: str, hint: str | None = None) -> None:
        self.items.append(Diagnostic(self.path, span, "error", message, code, hint))

    def warning(self, span: Span, message: str, code: str, hint: str | None = None) -> None:
        self.items.append(Diagnostic(self.path, span, "warning", message, code, hint))

    @property
    def has_errors(self) -> bool:
        return any(d.severity == "error" for d in self.items)

    def sorted(self) -> list[Diagnostic]:
        return sorted(self.items, key=lambda d: (d.span.line, d.span.col))
