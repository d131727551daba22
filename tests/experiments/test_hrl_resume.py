"""A study's training run stopped part-way continues from its last test's checkpoint, but only
one made for the same job by the same code (hrl.train, on the toy goal task)."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import pytest

from hsl.experiments import hrl
from hsl.experiments.base import decode, encode
from standin_runs import TRAINING_SECONDS, standin_clock

CODE = "digest-of-this-code"


def job(**kw) -> hrl.Job:
    fields = dict(kind="pretrain", program="toy_reach.hsl", task="reach", seed=0, episodes=20,
                  batch=8, updates=2, warmup=8, test_every=5, test_episodes=3)
    return hrl.Job(**{**fields, **kw})


def rows(run: hrl.Run) -> list[tuple]:
    """A run's tests without their wall times (which differ between attempts)."""
    return [(t.episode, t.success, t.subgoal) for t in run.history]


def weights(run: hrl.Run) -> dict:
    """The trained skills of a run's policy file: weights, statistics, training record."""
    return json.loads(open(run.policy).read())["skills"]


def run(j: hrl.Job, out, code: str = CODE) -> hrl.Run:
    """The run's record, its policy file named with the working folder for reading."""
    res = decode(hrl.Run, hrl.train(hrl.Task(j, str(out), code)))
    # a record is committed: it names its policy file inside the working folder, never the
    # folder's place on the machine that ran it
    assert res.policy == f"{j.key}.policy.json" and str(out) not in json.dumps(encode(res))
    return replace(res, policy=str(Path(out) / res.policy))


def interrupt_after(monkeypatch, learns: int) -> None:
    """Ctrl-C in the middle of the run: in the agent's ``learns``-th update round."""
    from hsl.rl import agent as A
    real, n = A.HacAgent.learn, {"k": 0}

    def learn(self):
        n["k"] += 1
        if n["k"] == learns:
            raise KeyboardInterrupt
        return real(self)

    monkeypatch.setattr(A.HacAgent, "learn", learn)


@pytest.fixture(scope="module")
def whole(tmp_path_factory) -> hrl.Run:
    """The run without a stop."""
    return run(job(), tmp_path_factory.mktemp("whole"))


def test_a_stopped_run_continues_from_its_checkpoint_to_the_same_result(
        whole, tmp_path, monkeypatch):
    standin_clock(monkeypatch)
    interrupt_after(monkeypatch, 13)  # after the tests at episodes 5 and 10
    with pytest.raises(KeyboardInterrupt):  # no record of an unfinished run
        run(job(), tmp_path)
    mark = json.loads((tmp_path / "pretrain_reach_0.job.json").read_text())
    assert mark["episode"] == 10 and mark["code"] == CODE
    # what --progress shows of it: where its checkpoint is, and that test's rate
    assert mark["success"] == whole.history[1].success
    assert hrl.under_way(tmp_path, job(), CODE) == {
        k: mark[k] for k in ("episode", "seconds", "cpu_seconds", "success")}
    assert hrl.under_way(tmp_path, job(), "other code") is None
    monkeypatch.undo()
    standin_clock(monkeypatch)
    again = run(job(), tmp_path)
    assert again.resumed_at == 10 and again.episodes == 20
    # the checkpoint holds everything training depends on: the same tests as without a stop
    assert rows(again) == rows(whole)
    assert weights(again) == weights(whole)
    # the cost of both attempts: the mark's (written during the first) and the second's
    assert mark["cpu_seconds"] == mark["seconds"] == TRAINING_SECONDS
    assert again.cpu_seconds == again.seconds == 2 * TRAINING_SECONDS


@pytest.mark.parametrize("change", ["code", "job"])
def test_a_checkpoint_of_other_code_or_another_job_is_not_resumed(
        whole, tmp_path, monkeypatch, change):
    interrupt_after(monkeypatch, 13)
    with pytest.raises(KeyboardInterrupt):
        run(job(), tmp_path)
    monkeypatch.undo()
    again = run(job(), tmp_path, code="other code") if change == "code" else \
        run(job(warmup=4), tmp_path)
    assert again.resumed_at is None and again.history[0].episode == 5


def test_a_run_that_met_its_rate_at_the_checkpoint_is_not_trained_on(tmp_path, monkeypatch):
    j = job(until=0.0)  # any test meets it: the run ends at its first test
    first = run(j, tmp_path)
    assert first.episodes == 5
    from hsl.rl import trainer as T
    monkeypatch.setattr(T.Trainer, "train", lambda *a, **k: pytest.fail("trained on"))
    again = run(j, tmp_path)  # as if the study stopped before recording it
    assert again.resumed_at == 5 and rows(again) == rows(first)


def test_a_damaged_checkpoint_starts_the_run_again(whole, tmp_path, monkeypatch):
    interrupt_after(monkeypatch, 13)
    with pytest.raises(KeyboardInterrupt):
        run(job(), tmp_path)
    monkeypatch.undo()
    (tmp_path / "pretrain_reach_0.policy.json.train.npz").write_bytes(b"not a checkpoint")
    again = run(job(), tmp_path)
    assert again.resumed_at is None and rows(again) == rows(whole)


def test_a_run_cut_off_at_its_cap_trains_on_from_its_checkpoint_when_the_cap_is_raised(
        whole, tmp_path):
    first = run(job(episodes=10), tmp_path)
    assert first.episodes == 10 and first.resumed_at is None
    again = run(job(), tmp_path)  # the cap raised to 20: training never depended on it
    assert again.resumed_at == 10 and again.episodes == 20
    assert rows(again) == rows(whole) and weights(again) == weights(whole)


def test_a_checkpoint_past_a_lowered_cap_is_not_resumed(whole, tmp_path):
    run(job(), tmp_path)  # 20 episodes: its checkpoint holds episode 20
    again = run(job(episodes=10), tmp_path)
    assert again.resumed_at is None and again.episodes == 10
    assert rows(again) == rows(whole)[:2]
