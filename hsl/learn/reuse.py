"""Fits reused where the same model meets the same training rows again.

A curve (hsl.learn.curve) refits every skill on every fold each time a demonstration is
added, and the inner cross-validation of ``A | B`` fits each option inside every outer fold.
Up to 20 demonstrations a fold holds out one, so the same training sets come back: the inner
fold that holds out h inside the outer fold that holds out g trains on what the one that holds
out g inside h trains on, and the outer fold that holds out the newest demonstration trains
on the whole previous prefix, whose inner folds were the previous prefix's outer folds.
Measured on ``hsl experiment set_table --orders 1``: 59,113 fits of skill models, 39,723 of
them distinct, the repeats 69 of the 143 s the fits took.

A fit is a deterministic function of the model (family, layout, learner) and the rows it is
fitted to (inputs, operations, targets), so under :func:`reusing` a ``SkillModel`` fitted to
rows a model of the same kind was fitted to before takes that fit's state: the same numbers,
with no fitting.  Each memo keeps a bounded number of fits, the least recently used dropped.
"""

from __future__ import annotations

import contextlib
import contextvars
import hashlib
from collections import OrderedDict
from typing import Any, Iterator

import numpy as np

SIZE = 8192  # fits kept per memo: a curve's reuses come within about one prefix's fits


class FitMemo:
    """Fitted states by (model key, digest of the training rows)."""

    def __init__(self, size: int = SIZE) -> None:
        self.size = size
        self.fits: OrderedDict[tuple, Any] = OrderedDict()
        self.hits = self.misses = 0

    def get(self, key: tuple) -> Any:
        state = self.fits.get(key)
        if state is None:
            self.misses += 1
            return None
        self.fits.move_to_end(key)
        self.hits += 1
        return state

    def put(self, key: tuple, state: Any) -> None:
        self.fits[key] = state
        if len(self.fits) > self.size:
            self.fits.popitem(last=False)


_MEMO: contextvars.ContextVar[FitMemo | None] = contextvars.ContextVar("hsl_fit_memo",
                                                                       default=None)


@contextlib.contextmanager
def reusing(memo: FitMemo) -> Iterator[FitMemo]:
    """Fits made in this context (this thread or task) are kept in, and taken from, ``memo``."""
    token = _MEMO.set(memo)
    try:
        yield memo
    finally:
        _MEMO.reset(token)


def current() -> FitMemo | None:
    return _MEMO.get()


def rows_digest(*arrays: np.ndarray) -> bytes:
    """A digest of the arrays' dtypes, shapes and bytes: equal exactly for equal arrays."""
    h = hashlib.blake2b(digest_size=20)
    for a in arrays:
        a = np.ascontiguousarray(a)
        h.update(f"{a.dtype.str}{a.shape}".encode())
        h.update(a.data)
    return h.digest()
