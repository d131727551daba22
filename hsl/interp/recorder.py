"""The trace of one episode, recorded as plain values and built into ``Step`` records when read.

A ``Step`` is a named tuple, and Python's garbage collector never untracks a tuple subclass
(only exact tuples), so a trace of ``Step`` objects makes every young and full collection of a
long run walk all of it: that cost more than the records themselves.  The machine therefore
writes two flat lists of untracked values (strings, numbers and the argument tuples it holds
anyway) and :meth:`Recorder.steps` builds the ``Step`` list once, on first read.

Consecutive steps of one frame share its skill, arguments and depth, and each step's ``cnt``
and ``prev`` follow from the step before it (``cnt + 1``, the previous operation), so those are
written once per run of steps (a *head*), and per step only the operation, its arguments and
the returns the body resumed with.
"""

from __future__ import annotations

import gc
from functools import partial
from itertools import chain, repeat

from ..demos.format import Step

HEAD = 6  # skill, args, cnt, prev, depth, index of the run's first step
OP = 3  # op, op_args, ret (None for "no returns yet", the () of a frame's first step)


class Recorder:
    """Written by the machine (``heads`` and ``ops``, :data:`HEAD` and :data:`OP` values a
    record), read through :meth:`steps`."""

    __slots__ = ("heads", "ops", "_steps")

    def __init__(self) -> None:
        self.heads: list = []
        self.ops: list = []
        self._steps: list[Step] | None = None

    def steps(self) -> list[Step]:
        """The recorded steps as ``Step`` records, built on the first call."""
        if self._steps is None or len(self._steps) * OP != len(self.ops):
            # The new records refer only to values the trace holds, so they close no cycle:
            # the collector is paused while they are made, else the collections that many new
            # objects trigger walk the growing list again and again (3-4x the building's cost).
            collecting = gc.isenabled()
            gc.disable()
            try:
                self._steps = _build(self.heads, self.ops)
            finally:
                if collecting:
                    gc.enable()
        return self._steps

    def __eq__(self, other) -> bool:  # defining it leaves the class unhashable, like a list
        return isinstance(other, Recorder) and self.steps() == other.steps()


def _build(heads: list, ops: list) -> list[Step]:
    make = partial(tuple.__new__, Step)  # Step(...) without its Python-level __new__
    out: list[Step] = []
    add, grow = out.append, out.extend
    total = len(ops) // OP
    for h in range(0, len(heads), HEAD):
        skill, args, cnt, prev, depth, start = heads[h:h + HEAD]
        end = heads[h + HEAD + HEAD - 1] if h + HEAD < len(heads) else total
        if end - start == 1:  # a call or a return between two others: deep recursion's steps
            i = start * OP
            ret = ops[i + 2]
            add(make((skill, args, cnt, prev, () if ret is None else ret, ops[i], ops[i + 1],
                      depth)))
        elif end > start:  # else the body failed before its first operation
            names = ops[start * OP:end * OP:OP]
            rets = ops[start * OP + 2:end * OP:OP]
            if rets[0] is None:
                rets[0] = ()
            grow(map(make, zip(repeat(skill), repeat(args), range(cnt, cnt + end - start),
                               chain((prev,), names), rets, names,
                               ops[start * OP + 1:end * OP:OP], repeat(depth))))
    return out
