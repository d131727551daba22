"""Reading single key presses for keyboard teachers, from a terminal or any text stream."""

from __future__ import annotations

import os
import sys

# Escape sequences of the keys a jogging teacher uses.
_SEQUENCES = {"[A": "up", "[B": "down", "[C": "right", "[D": "left",
              "OA": "up", "OB": "down", "OC": "right", "OD": "left"}
_NAMES = {"\r": "enter", "\n": "enter", "\x7f": "backspace", "\x08": "backspace",
          "\t": "tab", " ": "space"}


class KeyReader:
    """Key presses as names: a printable character itself, or 'enter', 'backspace', 'up',
    'down', 'left', 'right', 'esc', 'space', 'tab'; None at the end of the input.

    ``stream`` defaults to standard input.  On a terminal, use the reader as a context manager
    so that keys arrive one at a time without echo (cbreak mode) and the terminal is restored
    afterwards; any other stream (a file, io.StringIO in tests) is read as it is.
    """

    def __init__(self, stream=None):
        self.stream = stream
        self._saved = None
        self._depth = 0

    def _source(self):
        return self.stream if self.stream is not None else sys.stdin

    def _fd(self) -> int | None:
        src = self._source()
        try:
            fd = src.fileno()
        except (AttributeError, OSError, ValueError):
            return None
        return fd if os.isatty(fd) else None

    def __enter__(self) -> "KeyReader":
        self._depth += 1
        fd = self._fd()
        if fd is not None and self._depth == 1:
            import termios
            import tty
            self._saved = termios.tcgetattr(fd)
            tty.setcbreak(fd)
        return self

    def __exit__(self, *exc) -> None:
        self._depth -= 1
        fd = self._fd()
        if fd is not None and self._depth == 0 and self._saved is not None:
            import termios
            termios.tcsetattr(fd, termios.TCSADRAIN, self._saved)
            self._saved = None

    def _char(self) -> str:
        fd = self._fd()
        if fd is not None:
            b = os.read(fd, 1)
            return b.decode("utf-8", "replace") if b else ""
        return self._source().read(1)

    def read_key(self) -> str | None:
        ch = self._char()
        if ch == "":
            return None
        if ch == "\x1b":
            nxt = self._char()
            if nxt in ("[", "O"):
                seq = nxt + self._char()
                return _SEQUENCES.get(seq, "esc")
            return "esc"
        return _NAMES.get(ch, ch)
