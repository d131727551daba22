"""Every experiment of the report, in its order: adding one is one entry here."""

from __future__ import annotations

from typing import Any

from .base import Experiment
from .hrl_report import Hrl
from .imitation import FETCH_RUNS, Imitation, clear_table, fetch, pyramid, scaled, set_table
from .imitation_facts import FACTS
from .real import RealTraces

EXPERIMENTS: dict[str, Experiment[Any]] = {e.name: e for e in (
    # the first size is the one the report holds: 5 of the full study's 10 orders for the
    # tables, 2 on the arm (imitation.scaled), the full study for the pyramids
    Imitation("clear_table", "1. Clear Table", clear_table, FACTS["clear_table"],
              sizes=scaled(5)),
    Imitation("set_table", "2. Set Table after Clear Table (HIL-MT Table III)", set_table,
              FACTS["set_table"], sizes=scaled(5)),
    Imitation("pyramid", "3. Pyramids", pyramid, FACTS["pyramid"]),
    Imitation("fetch", "4. Fetch: reusing low-level skills on harder variants", fetch,
              FACTS["fetch"], sizes=scaled(2), runs=FETCH_RUNS),
    Hrl(),
    RealTraces(),
)}
