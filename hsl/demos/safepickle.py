"""A pickle reader that admits only what the HIL-MT authors' trace files hold, and runs nothing.

Unpickling calls whatever globals a file names, so :class:`_Unpickler` refuses every global
but ``utils.dicttree.DictTree`` (read as a dict), ``numpy.dtype`` and
``numpy.core.multiarray.scalar``, which it rebuilds itself: numeric dtypes only, the number
decoded from its raw bytes by ``numpy.frombuffer``.

What it admits cannot be changed by a pickle: a BUILD opcode sets attributes on whatever it is
given, so the allowed class refuses new attributes and the allowed functions are frozen
callables.  Before unpickling, the file's size and every memo index are bounded (the C
unpickler allocates its memo up to the largest index it is told to store).
"""

from __future__ import annotations

import io
import pickle
import pickletools
from pathlib import Path
from typing import Any, Literal

import numpy

from ..errors import DataError
from ..files import read_bytes


MAX_BYTES = 16 * 1024 * 1024  # the authors' largest trace is far smaller
_MEMO_OPS = frozenset({"PUT", "BINPUT", "LONG_BINPUT"})


class RefusedGlobal(pickle.UnpicklingError):
    """A pickle asked for a class or function outside the three the authors' files use."""


def describe(v: Any) -> str:
    """A few words about an untrusted value, in time and space independent of its size (an
    unpickled object may be nested thousands deep or share parts exponentially)."""
    if v is None or isinstance(v, (bool, float)):
        return repr(v)
    if isinstance(v, int):
        return repr(v) if v.bit_length() <= 64 else f"an integer of {v.bit_length()} bits"
    if isinstance(v, (str, bytes)):
        return repr(v) if len(v) <= 40 else f"{v[:30]!r}... ({len(v)} characters)"
    try:
        return f"a {type(v).__name__} of {len(v)} items"
    except TypeError:
        return f"a {type(v).__name__}"


class _Frozen(type):
    """The metaclass of the allowed class: a pickle cannot set attributes on it."""

    def __setattr__(cls, name, value):
        raise pickle.UnpicklingError(f"a pickle tried to change {cls.__name__}")

    def __delattr__(cls, name):
        raise pickle.UnpicklingError(f"a pickle tried to change {cls.__name__}")


class _Function:
    """An allowed function as the unpickler hands it out: callable, but with no attribute a
    pickle could set (a function's ``__defaults__`` or ``__code__`` would be)."""

    __slots__ = ("_call",)

    def __init__(self, call) -> None:
        object.__setattr__(self, "_call", call)

    def __call__(self, *args):
        return self._call(*args)

    def __setattr__(self, name, value):
        raise pickle.UnpicklingError("a pickle tried to change an allowed function")

    def __delattr__(self, name):
        self.__setattr__(name, None)


class _DictTree(dict, metaclass=_Frozen):
    """The authors' ``utils.dicttree.DictTree`` read as a plain dict: its items are its state."""

    __slots__ = ()

    def __setstate__(self, state: Any) -> None:
        if not isinstance(state, dict) or not all(isinstance(k, str) for k in state):
            raise pickle.UnpicklingError("a DictTree's state must be a mapping with text keys")
        self.update(state)


# Numeric dtypes only: an object dtype would let numpy hand back whatever the pickle holds.
_DTYPES = frozenset({"f2", "f4", "f8", "i1", "i2", "i4", "i8", "u1", "u2", "u4", "u8", "b1"})


class _DType:
    """What ``numpy.dtype(code, align, copy)`` plus its pickled state say, checked."""

    __slots__ = ("code", "order")
    order: Literal["<", ">", "|", "="]

    def __init__(self, code: str) -> None:
        self.code = code
        self.order = "="

    def __setstate__(self, state: Any) -> None:
        if not (isinstance(state, tuple) and len(state) >= 2 and state[1] in ("<", ">", "|", "=")):
            raise pickle.UnpicklingError(f"unexpected state for numpy dtype {self.code}")
        self.order = state[1]

    def numpy(self) -> numpy.dtype:
        dt = numpy.dtype(self.code)
        return dt.newbyteorder(self.order) if self.order in "<>" else dt


def _dtype(code: Any, align: Any = False, copy: Any = True) -> _DType:
    if isinstance(code, bytes):
        code = code.decode("latin1")
    if code not in _DTYPES:
        raise RefusedGlobal(f"refused numpy dtype {describe(code)} (only numeric dtypes are "
                            "read)")
    return _DType(code)


def _scalar(dtype: Any, data: Any = None) -> float | int | bool:
    """``numpy.core.multiarray.scalar``: one number decoded from its raw bytes by numpy."""
    if not isinstance(dtype, _DType):
        raise pickle.UnpicklingError("numpy scalar without a numeric dtype")
    raw = data.encode("latin1") if isinstance(data, str) else data
    dt = dtype.numpy()
    if not isinstance(raw, bytes) or len(raw) != dt.itemsize:
        raise pickle.UnpicklingError(f"numpy {dtype.code} scalar with malformed data")
    return numpy.frombuffer(raw, dtype=dt)[0].item()


_ALLOWED = {
    ("utils.dicttree", "DictTree"): _DictTree,
    ("numpy.core.multiarray", "scalar"): _Function(_scalar),
    ("numpy", "dtype"): _Function(_dtype),
}


class _Unpickler(pickle.Unpickler):
    def find_class(self, module: str, name: str) -> Any:
        try:
            return _ALLOWED[(module, name)]
        except KeyError:
            raise RefusedGlobal(f"refused global '{module}.{name}' (a HIL-MT trace holds only "
                                "utils.dicttree.DictTree and numpy scalars)") from None


def _check_memo(data: bytes) -> None:
    """Refuse memo indices no pickler writes: it numbers what it stores 0, 1, 2, ..., so an
    index is below the number of opcodes, itself below the file's size."""
    try:
        for op, arg, _ in pickletools.genops(data):
            if op.name in _MEMO_OPS and not (isinstance(arg, int) and 0 <= arg < len(data)):
                raise pickle.UnpicklingError(f"memo index {describe(arg)} in a pickle of "
                                             f"{len(data)} bytes")
            if op.name == "STOP":
                return
    except ValueError as e:  # what genops cannot walk, the unpickler must not read either
        if any(w in str(e) for w in ("exhausted", "but only", "not enough data")):
            raise EOFError from None
        raise pickle.UnpicklingError(f"malformed ({_cut(str(e))})") from None


def unpickle(data: bytes) -> Any:
    """The object in ``data``; raises ``pickle.UnpicklingError`` for anything not allowed."""
    _check_memo(data)
    return _Unpickler(io.BytesIO(data), encoding="latin1").load()


def load_pickle(path: str | Path) -> tuple[Any, bytes]:
    """Read one trace file safely: its object and its original bytes."""
    path = Path(path)
    data = read_bytes(path, MAX_BYTES, "trace pickle")
    if not data:
        raise DataError(f"{path}: empty file")
    try:
        return unpickle(data), data
    except RefusedGlobal as e:
        raise DataError(f"{path}: {e}; nothing in it was run") from None
    except (EOFError, pickle.UnpicklingError) as e:
        if isinstance(e, EOFError) or "truncated" in str(e):
            raise DataError(f"{path}: truncated pickle (the file ends early)") from None
        raise DataError(f"{path}: not a readable HIL-MT trace pickle ({_cut(str(e))})") \
            from None
    except RecursionError:
        raise DataError(f"{path}: pickle nested too deeply") from None
    except Exception as e:  # any failure of the unpickler on untrusted bytes is bad data
        raise DataError(f"{path}: not a readable HIL-MT trace pickle "
                        f"({type(e).__name__}: {_cut(str(e))})") from None


def _cut(text: str, n: int = 200) -> str:
    return text if len(text) <= n else text[:n] + "..."
