"""A pickle reader that admits only what the HIL-MT authors' trace files hold, and runs nothing.

Unpickling calls whatever globals a file names, so :class:`_Unpickler` refuses every global
but ``utils.dicttree.DictTree`` (read as a dict), ``numpy.dtype`` and
``numpy.core.multiarray.scalar``, which it rebuilds itself: numeric dtypes only, the number
decoded from its raw bytes by ``numpy.frombuffer``.
"""

from __future__ import annotations

import io
import pickle
from pathlib import Path
from typing import Any

import numpy

from ..errors import DataError


class RefusedGlobal(pickle.UnpicklingError):
    """A pickle asked for a class or function outside the three the authors' files use."""


class _DictTree(dict):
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
        raise RefusedGlobal(f"refused numpy dtype {code!r} (only numeric dtypes are read)")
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
    ("numpy.core.multiarray", "scalar"): _scalar,
    ("numpy", "dtype"): _dtype,
}


class _Unpickler(pickle.Unpickler):
    def find_class(self, module: str, name: str) -> Any:
        try:
            return _ALLOWED[(module, name)]
        except KeyError:
            raise RefusedGlobal(f"refused global '{module}.{name}' (a HIL-MT trace holds only "
                                "utils.dicttree.DictTree and numpy scalars)") from None


def unpickle(data: bytes) -> Any:
    """The object in ``data``; raises ``pickle.UnpicklingError`` for anything not allowed."""
    return _Unpickler(io.BytesIO(data), encoding="latin1").load()


def load_pickle(path: str | Path) -> tuple[Any, bytes]:
    """Read one trace file safely: its object and its original bytes."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as e:
        raise DataError(f"{path}: cannot read ({e.strerror})") from None
    if not data:
        raise DataError(f"{path}: empty file")
    try:
        return unpickle(data), data
    except RefusedGlobal as e:
        raise DataError(f"{path}: {e}; nothing in it was run") from None
    except (EOFError, pickle.UnpicklingError) as e:
        if isinstance(e, EOFError) or "truncated" in str(e):
            raise DataError(f"{path}: truncated pickle (the file ends early)") from None
        raise DataError(f"{path}: not a readable HIL-MT trace pickle ({e})") from None
    except RecursionError:
        raise DataError(f"{path}: pickle nested too deeply") from None
    except Exception as e:  # any failure of the unpickler on untrusted bytes is bad data
        raise DataError(f"{path}: not a readable HIL-MT trace pickle "
                        f"({type(e).__name__}: {e})") from None
