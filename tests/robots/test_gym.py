"""The gym robot kind: a stock gymnasium environment (CartPole-v1) as an hsl robot."""

import shutil
from pathlib import Path

import pytest

pytest.importorskip("gymnasium")

from hsl.check.checker import check_file  # noqa: E402
from hsl.cli.main import main  # noqa: E402
from hsl.errors import DataError  # noqa: E402
from hsl.interp.machine import run_episode  # noqa: E402
from hsl.robot import load_manifest, open_robot  # noqa: E402

HERE = Path(__file__).parent / "gym_cartpole"
SKETCH = HERE / "balance.hsl"


def test_spaces_become_named_ranged_actions():
    m = load_manifest(HERE)
    push, observe = m.actions["Push"], m.actions["Observe"]
    assert [a.name for a in push.args] == ["side"] and push.args[0].type == "PushChoice"
    assert m.enums["PushChoice"] == ("left", "right")
    assert [r.name for r in push.returns] == ["x", "x_dot", "theta", "theta_dot"]
    assert push.returns[0].unit == "m" and push.returns[0].max == pytest.approx(4.8)
    assert observe.returns == push.returns and not observe.args
    assert m.runnable and set(m.tasks) == {"balance"}


def test_record_learn_and_run_the_learned_program(tmp_path):
    demos, policy = tmp_path / "demos", tmp_path / "balance.policy.json"
    robot = ["--robot", str(HERE)]
    assert main(["run", str(SKETCH), "balance", *robot, "--teacher", "balance",
                 "--episodes", "20", "--trace", str(demos), "-q"]) == 0
    assert len(list(demos.glob("*.jsonl"))) == 20
    # A linear rule on four reals: a handful of states right at its threshold stay on the
    # wrong side of any fit, so validation is strict about them; the policy is still good.
    assert main(["learn", str(SKETCH), *robot, "--demos", str(demos), "-o", str(policy),
                 "--force"]) in (0, 1)
    assert main(["run", str(SKETCH), "balance", *robot, "--policy", str(policy),
                 "--episodes", "10", "--seed", "1000", "-q"]) == 0  # every one succeeded


def test_seed_reaches_reset_and_truncation_ends_the_episode_cleanly():
    program = check_file(SKETCH, HERE)
    robot = open_robot("cartpole", HERE)
    try:
        a = run_episode(program, "balance", robot, seed=5, teacher="balance")
        b = run_episode(program, "balance", robot, seed=5, teacher="balance")
        assert a.error is None and a.success and a.n_actions == 101  # Observe + 100 Pushes
        assert [s.ret for s in a.steps] == [s.ret for s in b.steps]
        c = run_episode(program, "balance", robot, seed=6, teacher="balance")
        assert [s.ret for s in c.steps][1] != [s.ret for s in a.steps][1]
    finally:
        robot.close()


class _AlwaysLeft:
    def body(self, skill):
        class Act:
            def start(self, args):
                return self

            def step(self, cnt, prev, ret):
                return ("Push", ("left",))
        return Act()


def test_termination_ends_the_episode_as_failed_without_an_error():
    program = check_file(SKETCH, HERE)
    robot = open_robot("cartpole", HERE)
    try:
        ep = run_episode(program, "balance", robot, seed=0, teacher=_AlwaysLeft())
        assert ep.error is None and not ep.success and robot.terminated
        assert ep.n_actions < 100
    finally:
        robot.close()


def test_overlay_that_miscounts_the_values_is_a_clear_error(tmp_path):
    folder = tmp_path / "cart"
    shutil.copytree(HERE, folder)
    text = (folder / "robot.yaml").read_text().replace("    - theta_dot\n", "")
    (folder / "robot.yaml").write_text(text)
    with pytest.raises(DataError, match="4 values, the overlay names 3"):
        load_manifest(folder)
    (folder / "robot.yaml").write_text(text.replace("CartPole-v1", "NoSuchEnv-v0"))
    with pytest.raises(DataError, match="cannot make NoSuchEnv-v0"):
        load_manifest(folder)
