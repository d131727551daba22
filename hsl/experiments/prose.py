"""Commentary as Markdown templates (hsl/experiments/notes/NAME.md) whose numbers come from the
results: every number is a ``{field}`` read from the result's JSON (``r``), from facts the
experiment derives from it (``f``), or from the papers' table (``paper``).  A number written
into a template's text is refused (:func:`literal_numbers`, held by a test), so a rerun can
never leave the prose citing the previous run."""

from __future__ import annotations

import re
import string
from importlib import resources
from typing import Mapping


# Numbers that are part of a name, not a measurement: a robot, a figure of a paper.
NAMES = ("7-DoF", "Fig. 5", "Fig. 6", "Fig. 7", "Fig. 8", "Figs. 5-6")
_CODE = re.compile(r"`[^`]*`")  # commands and file names in backticks are names too
_NUMBER = re.compile(r"(?<![A-Za-z_\d.,])\d+(?:[.,]\d+)*")


MISSING = "No commentary for this result"


def template(name: str) -> str:
    return resources.files(__package__).joinpath("notes", f"{name}.md").read_text()


_FOR = re.compile(r"\A<!-- written for: (\w+) -->\n")


def render(name: str, fields: Mapping, size: str | None = None) -> str:
    """The commentary of experiment ``name`` with its fields filled in (no trailing newline).

    A template that says which size of run it was written for (a first line ``<!-- written
    for: SIZE -->``) describes that run's shape in words; for a result of another ``size``
    it is not filled in, and the section says so instead of describing the wrong run."""
    text = template(name)
    written = _FOR.match(text)
    if written:
        if size is not None and size != written.group(1):
            return (f"*{MISSING}: notes/{name}.md was written for a `--size "
                    f"{written.group(1)}` run, this one is `--size {size}`.*")
        text = text[written.end():]
    try:
        return string.Formatter().vformat(text, (), dict(fields)).rstrip("\n")
    except (KeyError, IndexError, TypeError, ValueError) as e:
        # A result of another shape than the one the commentary was written from: the
        # report says so where the commentary would be, rather than fail or guess.
        return (f"*{MISSING} (notes/{name}.md cites a number this result does not have: "
                f"{type(e).__name__} {e}); rewrite it from this run's numbers.*")


def words(values) -> str:
    """1, 2 and 3: a list as the prose says it."""
    v = [str(x) for x in values]
    return v[0] if len(v) == 1 else ", ".join(v[:-1]) + " and " + v[-1]


def literal_numbers(text: str) -> list[str]:
    """The numbers written into a template's own text (outside its fields, its code spans and
    :data:`NAMES`): what the prose would cite without the result saying it."""
    literal = "".join(lit for lit, _, _, _ in string.Formatter().parse(text))
    literal = _CODE.sub("", literal)
    for n in NAMES:
        literal = literal.replace(n, "")
    return _NUMBER.findall(literal)
