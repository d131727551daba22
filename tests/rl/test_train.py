"""hsl train end to end: the toy cart learns its goal; bad input ends with a clear error and
keeps what was trained; checkpoints, resume, transfer and frozen skills."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("jax")

from hsl.check import check_file  # noqa: E402
from hsl.cli.main import main  # noqa: E402
from hsl.learn.policy import Policy  # noqa: E402

from rlcommon import DATA_DIR, FAST, ROOT, TOY, report  # noqa: E402


def test_the_toy_cart_learns_to_reach_its_goal(toy_policy):
    rep = report(toy_policy)["Reach"]
    assert rep["test_success"] >= 0.9
    assert rep["episodes"] <= 1500


def test_the_policy_runs_with_numpy_alone(toy_policy, tmp_path):
    # jax and optax made unimportable: hsl run --policy must not need them.
    code = ("import sys; sys.modules['jax'] = None; sys.modules['optax'] = None\n"
            "from hsl.cli.main import main\n"
            f"sys.exit(main(['run', {str(TOY)!r}, 'reach', '--policy', {str(toy_policy)!r}, "
            "'--episodes', '20', '--seed', '90000']))")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert p.returncode in (0, 1), p.stderr  # 1: not every episode succeeded
    assert "episodes succeeded" in p.stdout and "Traceback" not in p.stderr


def test_a_saved_policy_acts_as_the_trained_one(toy_policy):
    from hsl.rl.nets import actor
    program = check_file(TOY)
    pol = Policy.load(toy_policy, program)
    again = Policy.from_json(json.loads(json.dumps(pol.to_json())), program)
    a, b = pol.entries["Reach"].model, again.entries["Reach"].model
    rng = np.random.default_rng(0)
    s, g = rng.uniform(0, 5, (50, 2)).astype("f4"), rng.uniform(0, 5, (50, 1)).astype("f4")
    assert np.array_equal(actor(np, a.actor, s, g), actor(np, b.actor, s, g))
    # and it steps the same way as a body
    act = pol.body("Reach").start((2.0,))
    assert act.step(0, None, ()) == ("Sense", ())
    op = act.step(1, "Sense", (0.0, 2.0))
    assert op[0] == "Move" and op == again.body("Reach").start((2.0,)).step(1, "Sense", (0.0, 2.0))


def test_a_level_acts_once_even_when_its_goal_is_already_reached(toy_policy):
    # HAC's loop: a subgoal that is already reached still costs the level above a call and
    # the robot a step, so proposing where things already are gains nothing.
    act = Policy.load(toy_policy, check_file(TOY)).body("Reach").start((2.0,))
    assert act.step(0, None, ()) == ("Sense", ())
    assert act.step(1, "Sense", (2.0, 2.0))[0] == "Move"
    assert act.step(2, "Move", (2.0,)) == ("Sense", ())
    name, returns = act.step(3, "Sense", (2.0, 2.0))
    assert name is None and returns == (2.0,) and act.reached


def test_no_rl_hole_is_a_usage_error(tmp_path, capsys):
    rc = main(["train", str(ROOT / "programs/examples/reach.hsl"), "reach",
               "-o", str(tmp_path / "p.json")])
    assert rc == 2
    assert "no hole learned by reinforcement" in capsys.readouterr().err


def test_a_reinforce_clause_without_a_goal_is_a_check_error(tmp_path, capsys):
    src = TOY.read_text().replace("goal (target) ", "")
    bad = tmp_path / "bad.hsl"
    bad.write_text(src)
    assert main(["train", str(bad), "reach", "-o", str(tmp_path / "p.json")]) == 1
    err = capsys.readouterr().err
    assert "[rl-missing]" in err and "no goal (ARGS)" in err
    assert not (tmp_path / "p.json").exists()


def test_init_from_another_sketch_is_refused(toy_policy, tmp_path, capsys):
    other = tmp_path / "other.hsl"
    other.write_text(TOY.read_text().replace("(target: real m)", "(target: real m, v: real m)")
                     .replace("goal (target)", "goal (target, v)")
                     .replace("achieved (x)", "achieved (x, goal)")
                     .replace("-> (x: real m)", "").replace("Reach(goal)", "Reach(goal, goal)"))
    rc = main(["train", str(other), "reach", "-o", str(tmp_path / "p.json"),
               "--init", str(toy_policy), "--episodes", "1"])
    assert rc == 1
    err = capsys.readouterr().err
    assert "from another sketch" in err and "Reach" in err


def test_nan_losses_stop_training_and_keep_the_last_policy(tmp_path, monkeypatch, capsys):
    import hsl.rl.update as U
    out = tmp_path / "p.json"
    real = U.learn_step
    calls = {"n": 0}

    def poisoned(st, batches, norm, hyper, tau):
        calls["n"] += 1
        st, m = real(st, batches, norm, hyper, tau)
        if calls["n"] > 12:
            m = {k: v * float("nan") for k, v in m.items()}
        return st, m

    monkeypatch.setattr(U, "learn_step", poisoned)
    rc = main(["train", str(TOY), "reach", "-o", str(out), "--episodes", "100",
               "--test-every", "10", "--batch", "8", "--updates", "1", "--test-episodes", "2",
               "--warmup", "8",
               "-q"])
    assert rc == 1
    err = capsys.readouterr().err
    assert "no longer finite" in err and "is kept in" in err
    rep = report(out)["Reach"]  # the last good policy, loadable
    assert rep["episodes"] == 10
    Policy.load(out, check_file(TOY))


def test_ctrl_c_keeps_the_last_checkpoint_and_resume_continues(tmp_path, monkeypatch):
    from hsl.rl import agent as A
    out = tmp_path / "p.json"
    real = A.HacAgent.learn
    n = {"k": 0}

    def interrupt(self):
        n["k"] += 1
        if n["k"] == 15:
            raise KeyboardInterrupt
        return real(self)

    monkeypatch.setattr(A.HacAgent, "learn", interrupt)
    args = ["train", str(TOY), "reach", "-o", str(out), "--test-every", "5",
            "--batch", "8", "--updates", "1", "--test-episodes", "2", "-q"]
    assert main(args + ["--episodes", "30"]) == 130
    assert report(out)["Reach"]["episodes"] in (10, 14)
    monkeypatch.setattr(A.HacAgent, "learn", real)
    assert main(args + ["--episodes", "20", "--resume"]) == 0
    assert report(out)["Reach"]["episodes"] == 20


def test_resume_without_a_checkpoint_is_a_usage_error(tmp_path, capsys):
    rc = main(["train", str(TOY), "reach", "-o", str(tmp_path / "p.json"), "--resume"])
    assert rc == 2 and "no checkpoint" in capsys.readouterr().err


def test_frozen_skills_keep_their_weights(toy_policy, tmp_path):
    out = tmp_path / "frozen.json"
    rc = main(["train", str(TOY), "reach", "-o", str(out), "--init", str(toy_policy),
               "--freeze", "Reach", "--episodes", "5", "--test-every", "5", *FAST])
    assert rc == 0
    program = check_file(TOY)
    a = Policy.load(toy_policy, program).entries["Reach"].model.actor
    b = Policy.load(out, program).entries["Reach"].model.actor
    assert all(np.array_equal(a[k], b[k]) for k in a)


def test_coded_imitation_and_rl_skills_mix(toy_policy, tmp_path):
    """Where is learned from demonstrations (runs of a sketch where it is coded), Reach comes
    from the toy policy by transfer, Go is coded."""
    demos = tmp_path / "demos"
    coded = DATA_DIR / "where_coded.hsl"
    mixed = DATA_DIR / "mixed.hsl"
    assert main(["run", str(coded), "reach", "--policy", str(toy_policy), "--episodes", "4",
                 "--trace", str(demos)]) in (0, 1)
    where = tmp_path / "where.json"
    assert main(["learn", str(mixed), "--demos", str(demos), "--skills", "Where",
                 "-o", str(where), "-q"]) == 0
    out = tmp_path / "mixed.json"
    reach = tmp_path / "reach_only.json"
    _only(toy_policy, "Reach", reach)
    rc = main(["train", str(mixed), "reach", "-o", str(out), "--init", str(where),
               "--init", str(reach), "--freeze", "Reach", "--episodes", "10", "--test-every", "10",
               *FAST])
    assert rc == 0
    rep = report(out)
    assert set(rep) == {"Where", "Reach"} and rep["Reach"]["test_success"] >= 0.8


def _only(src, skill, dst):
    from hsl.learn.policy import digest
    doc = json.loads(src.read_text())
    doc["skills"] = {skill: doc["skills"][skill]}
    doc["digest"] = digest(doc)
    dst.write_text(json.dumps(doc))


def test_train_without_the_rl_extra_says_how_to_get_it(tmp_path):
    code = ("import sys; sys.modules['jax'] = None; sys.modules['optax'] = None\n"
            "from hsl.cli.main import main\n"
            f"sys.exit(main(['train', {str(TOY)!r}, 'reach', '-o', {str(tmp_path / 'p.json')!r}]))")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert p.returncode == 2 and "pip install 'hsl[rl]'" in p.stderr, p.stderr
