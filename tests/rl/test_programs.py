"""The bundled fetch sketches: the action level trained alone is the hierarchies' action level."""

from __future__ import annotations

from hsl.check import check_file
from hsl.check.rl import rl_specs
from rlcommon import ROOT

RL = ROOT / "programs" / "rl"


def test_fetch_reach_trains_the_reach_that_fetch_push_calls():
    # --init matches skills by name and signature and refuses another reinforce clause, so
    # the pretraining sketch must declare Reach exactly as the push hierarchy does.
    alone, push = check_file(RL / "fetch_reach.hsl"), check_file(RL / "fetch_push.hsl")
    assert alone.signatures["Reach"].hash == push.signatures["Reach"].hash
    assert rl_specs(alone)["Reach"] == rl_specs(push)["Reach"]


def test_fetch_subgoals_are_reachable_gripper_positions():
    # Top's subgoal box: over the table (x 1.05-1.55 m, y 0.40-1.10 m) and no lower than the
    # gripper resting on it in the push tasks (0.416 m), so that no subgoal is out of reach.
    for name in ("fetch_push.hsl", "fetch_pick.hsl"):
        top = rl_specs(check_file(RL / name))["Top"]
        assert top.child == "Reach"
        assert 1.05 <= top.low[0] and top.high[0] <= 1.6 and 0.4 <= top.low[1]
        assert top.high[1] <= 1.1 and 0.41 <= top.low[2] <= 0.416
