"""The papers' own figures, one table: what every section of the report compares with.

HIL-MT (*Multi-Task Hierarchical Imitation Learning for Home Automation*), Table III:
demonstrations until every skill validates on the real robot, keyed by (new task, past tasks
joined by +, data mode), as the paper prints them.
*Transfer of Hierarchical Reinforcement Learning Structures for Robotic Manipulation Tasks*,
Figs. 5-6: episodes until 90% (pretraining) and 50% (variants) test
success, and its protocol.
"""

from __future__ import annotations

from typing import Any

HILMT: dict[tuple[str, str | None, str], str] = {
    ("clear_table", None, "auto"): "11.2",
    ("set_table", "clear_table", "past"): "failed",
    ("set_table", "clear_table", "new"): "19 ± 0.3",
    ("set_table", "clear_table", "joint"): "failed",
    ("set_table", "clear_table", "auto"): "11.6 ± 0.25",
    ("pyramid2", None, "auto"): "16.5",
    ("pyramid3", None, "auto"): "8.2",
    ("pyramid4", None, "auto"): "5",
    ("pyramid4", "pyramid3", "auto"): "2.7",
    ("pyramid4", "pyramid3", "joint"): "2.7",
    ("pyramid5", "pyramid1+pyramid2+pyramid3+pyramid4", "past"): "0 (zero-shot)",
}

HRL: dict[str, Any] = {
    "title": "Transfer of Hierarchical Reinforcement Learning Structures for Robotic Manipulation Tasks",
    # episodes of pretraining until 90% test success on the base task (Fig. 5)
    "pretrain": {"push": 2200, "pick_and_place": 5500},
    # episodes until 50% test success on each variant (Fig. 6); None: no number given
    "to50": {"push_gate": {"transfer": 3300, "scratch": 4900},
             "push_gap": {"transfer": None, "scratch": None},
             "pick_and_place_wall": {"transfer": None, "scratch": None},
             "pick_and_place_table": {"transfer": None, "scratch": None}},
    "notes": {"push_gap": "no lasting gain from transfer; both learn to skip the cube over "
              "the gap", "pick_and_place_wall": "scratch barely progresses in 5,000; "
              "transferred improves at once", "pick_and_place_table": "scratch barely "
              "progresses in 5,000; transferred improves at once"},
    # the protocol: runs per scenario and kind, episodes per variant run, the test, minibatch,
    # the pretraining's stop and the variants' measure (episodes to this test success)
    "protocol": {"runs": 16, "episodes": 5000, "test_every": 100, "test_episodes": 100,
                 "batch": 1024, "until": 0.9, "threshold": 0.5},
}



# The same figures by the names the sections' commentary uses (``{paper[set_table/auto]}``).
HILMT_NAMED = {
    "clear_table": HILMT[("clear_table", None, "auto")],
    **{f"set_table/{m}": HILMT[("set_table", "clear_table", m)]
       for m in ("past", "new", "joint", "auto")},
    **{t: HILMT[(t, None, "auto")] for t in ("pyramid2", "pyramid3", "pyramid4")},
    "pyramid4/after pyramid3": HILMT[("pyramid4", "pyramid3", "auto")],
}


def hilmt_cell(task: str, past: str | None, mode: str) -> str:
    """The paper's count for one study, as the report's tables print it ("–": none)."""
    return HILMT.get((task, past, mode), "–")
