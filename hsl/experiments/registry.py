"""Every experiment of the report, in its order: adding one is one entry here."""

from __future__ import annotations

from collections.abc import Callable, Iterator, MutableMapping
from typing import Any

from .base import Experiment


def _clear_table() -> Experiment[Any]:
    # the first size is the one the report holds: 5 of the full study's 10 orders for the
    # tables, 2 on the arm (imitation.scaled), the full study for the pyramids
    from .imitation import Imitation, clear_table, scaled
    from .imitation_facts import FACTS
    return Imitation("clear_table", "1. Clear Table", clear_table, FACTS["clear_table"],
                     sizes=scaled(5))


def _set_table() -> Experiment[Any]:
    from .imitation import Imitation, scaled, set_table
    from .imitation_facts import FACTS
    return Imitation("set_table", "2. Set Table after Clear Table (HIL-MT Table III)",
                     set_table, FACTS["set_table"], sizes=scaled(5))


def _pyramid() -> Experiment[Any]:
    from .imitation import Imitation, pyramid
    from .imitation_facts import FACTS
    return Imitation("pyramid", "3. Pyramids", pyramid, FACTS["pyramid"])


def _fetch() -> Experiment[Any]:
    from .imitation import FETCH_RUNS, Imitation, fetch, scaled
    from .imitation_facts import FACTS
    return Imitation("fetch", "4. Fetch: reusing low-level skills on harder variants", fetch,
                     FACTS["fetch"], sizes=scaled(2), runs=FETCH_RUNS)


def _hrl() -> Experiment[Any]:
    from .hrl_report import Hrl
    return Hrl()


def _hilmt_real() -> Experiment[Any]:
    from .real import RealTraces
    return RealTraces()


class Experiments(MutableMapping[str, Experiment[Any]]):
    """The experiments by name, in the report's order, each made when first looked up: what
    makes one imports its learners (scikit-learn takes seconds to import), which `hsl
    experiment --help` and one study's `--progress` do not need."""

    def __init__(self, makers: dict[str, Callable[[], Experiment[Any]]]) -> None:
        self._makers = dict(makers)
        self._made: dict[str, Experiment[Any]] = {}

    def __getitem__(self, name: str) -> Experiment[Any]:
        if name not in self._made:
            e = self._makers[name]()  # KeyError for a name not registered
            assert e.name == name, (e.name, name)
            self._made[name] = e
        return self._made[name]

    def __setitem__(self, name: str, e: Experiment[Any]) -> None:
        self._makers.setdefault(name, lambda: e)
        self._made[name] = e

    def __delitem__(self, name: str) -> None:
        del self._makers[name]
        self._made.pop(name, None)

    def __iter__(self) -> Iterator[str]:
        return iter(self._makers)

    def __len__(self) -> int:
        return len(self._makers)


EXPERIMENTS = Experiments({
    "clear_table": _clear_table,
    "set_table": _set_table,
    "pyramid": _pyramid,
    "fetch": _fetch,
    "hrl": _hrl,
    "hilmt_real": _hilmt_real,
})
