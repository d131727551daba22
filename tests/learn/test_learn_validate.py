"""Validation: folds by demonstration, the validated test, data that can never validate."""

import numpy as np
import pytest
from learnsynth import drive_demos, drive_program, drive_steps, dx_rule, make_demo

from hsl.errors import DataError
from hsl.learn import learn, metrics
from hsl.learn.data import problems
from hsl.learn.skillmodel import make_model


def test_folds_never_split_a_demonstration():
    prog = drive_program()
    p = problems(prog, drive_demos(prog, 25, calls=2))["Drive"]
    split = metrics.splits(p.new, 20, "demo")
    assert len(split) == 20
    for train, test in split:
        assert not set(p.new.group[train]) & set(p.new.group[test])
    assert sorted(np.concatenate([t for _, t in split])) == list(range(p.new.n))
    few = problems(prog, drive_demos(prog, 5))["Drive"]
    assert len(metrics.splits(few.new, 20, "demo")) == 5  # one demonstration per fold


def test_the_authors_folds_by_step_do_split_demonstrations():
    prog = drive_program()
    p = problems(prog, drive_demos(prog, 6), learner="hilmt")["Drive"]
    split = metrics.splits(p.new, 20, "step", seed=0)
    assert len(split) == 20
    assert any(set(p.new.group[tr]) & set(p.new.group[te]) for tr, te in split)


def test_quadratic_rule_validates_and_reports():
    prog = drive_program("quadratic")
    # 10: with 6, some held-out step lies off what the others span in the quadratic's terms
    res = learn(prog, drive_demos(prog, 10))
    r = res.reports["Drive"]
    assert r.validated and res.ok and r.reason == ""
    assert (r.family, r.mode, r.new_demos, r.past_demos) == ("quadratic", "new", 10, 0)
    assert r.op_accuracy == 1.0
    (dx,) = r.columns
    assert dx.name == "Move.dx" and dx.tolerance == 0.01 and dx.rmse < 1e-9 and dx.unit == "m"


def test_linear_family_on_a_quadratic_rule_says_by_how_much_and_that_more_will_not_help():
    prog = drive_program("linear")
    res = learn(prog, drive_demos(prog, 6))
    r = res.reports["Drive"]
    assert not r.validated and not res.ok and res.failed_holes == ["Drive"]
    assert r.reason.startswith("6 demonstrations, RMSE ")
    assert "cm > 1cm (Move.dx); fitted on all of them it still misses" in r.reason
    assert "richer model" in r.reason and "needs more demonstrations" not in r.reason


def test_one_demonstration_cannot_be_cross_validated():
    prog = drive_program()
    r = learn(prog, drive_demos(prog, 1)).reports["Drive"]
    assert not r.validated and "cross-validation needs at least 2" in r.reason


def test_identical_inputs_with_different_choices_never_validate():
    prog = drive_program()
    demos = drive_demos(prog, 4)
    odd = drive_steps("big", 1.0)
    odd[2] = odd[2]._replace(op="Move", op_args=(0.0,))  # after Sense: moves instead
    demos += [make_demo(prog, drive_steps("big", 1.0), "a.jsonl"),
              make_demo(prog, odd, "b.jsonl")]
    r = learn(prog, demos).reports["Drive"]
    assert not r.validated
    assert r.reason.startswith("inputs do not determine the choice: ")
    assert "a.jsonl:4" in r.reason and "b.jsonl:4" in r.reason


def test_identical_inputs_with_spread_arguments_never_validate():
    prog = drive_program()
    demos = [make_demo(prog, drive_steps("big", 1.0, rule=lambda k, g, s=s: s), f"{i}.jsonl")
             for i, s in enumerate([0.0, 0.1, 0.2, 0.3])]
    r = learn(prog, demos).reports["Drive"]
    assert "inputs do not determine Move.dx" in r.reason and "tolerance 1cm" in r.reason


def test_past_data_of_the_same_rule_is_used_first():
    prog = drive_program()
    past = drive_demos(prog, 8, seed=1, prefix="p")
    res = learn(prog, drive_demos(prog, 1, seed=2), past)
    r = res.reports["Drive"]
    assert r.validated and r.mode == "past" and r.past_demos == 8 and r.new_demos == 1


def test_conflicting_past_data_falls_back_to_new_then_joint():
    prog = drive_program()
    other = drive_demos(prog, 8, seed=1, rule=lambda k, g: dx_rule(k, g) + 0.5, prefix="p")
    res = learn(prog, drive_demos(prog, 6, seed=2), other)
    r = res.reports["Drive"]
    assert r.validated and r.mode == "new" and r.past_demos == 0
    assert [t.mode for t in r.tried] == ["past", "new"]
    assert "past data (8 demonstrations) do not fit the new ones" in r.tried[0].reason
    forced = learn(prog, drive_demos(prog, 6, seed=2), other, mode="joint").reports["Drive"]
    assert not forced.validated and forced.mode == "joint"


def test_joint_data_validates_where_new_data_alone_is_too_little():
    prog = drive_program()
    new = drive_demos(prog, 2, seed=2, calls=1)
    past = drive_demos(prog, 8, seed=1, prefix="p")
    assert not learn(prog, new, mode="new").reports["Drive"].validated
    r = learn(prog, new, past, mode="joint").reports["Drive"]
    assert r.validated and r.mode == "joint" and r.past_demos == 8


def test_skills_are_matched_by_name_and_signature():
    prog = drive_program()
    other = drive_program().skills["Drive"].sig
    changed = type(other)(other.name, other.params[:1], other.returns, other.calls, other.enums)
    past = drive_demos(prog, 3, prefix="p")
    for d in past:
        d.header.signatures = {"Drive": changed}
    r = learn(prog, drive_demos(prog, 10), past).reports["Drive"]
    assert r.validated and r.mode == "new"
    assert any("different signature" in n for n in r.notes)
    with pytest.raises(DataError, match="skill Drive changed"):
        learn(prog, past)


def test_choice_picks_the_table_when_inputs_repeat_and_quadratic_otherwise():
    prog = drive_program("table | quadratic")
    rep = [make_demo(prog, drive_steps("big", 1.0) + drive_steps("small", 0.5), f"{i}.jsonl")
           for i in range(4)]
    r = learn(prog, rep).reports["Drive"]
    assert r.validated and r.family == "table" and r.spec == "table | quadratic"
    r = learn(prog, drive_demos(prog, 10)).reports["Drive"]
    assert r.validated and r.family == "quadratic"


def test_authors_argument_models_train_on_the_predicted_operation():
    prog = drive_program("linear")
    p = problems(prog, drive_demos(prog, 6), learner="hilmt")["Drive"]
    hsl = problems(prog, drive_demos(prog, 6))["Drive"]
    m = make_model(p.spec, p.layout, "hilmt").fit(p.new)
    assert set(m.outputs_[1]) == {"all"}  # one regressor over the raw output vector
    ours = make_model(hsl.spec, hsl.layout, "hsl").fit(hsl.new)
    assert set(ours.outputs_[1]) == {"real", "enum"}
    # the same data, the same family: the authors' pipeline is scored on the same test
    for learner in ("hsl", "hilmt"):
        r = learn(prog, drive_demos(prog, 6), learner=learner).reports["Drive"]
        assert not r.validated and "Move.dx" in r.reason


def test_parallel_fits_give_the_same_result_as_one_job():
    prog = drive_program("table | quadratic")
    demos = drive_demos(prog, 8)
    a = learn(prog, demos, jobs=1)
    b = learn(prog, demos, jobs=2)
    ra, rb = a.reports["Drive"], b.reports["Drive"]
    assert ra.columns == rb.columns and ra.validated == rb.validated and ra.family == rb.family
    X = problems(prog, demos)["Drive"].new.X
    ma, mb = a.policy.entries["Drive"].model, b.policy.entries["Drive"].model
    assert np.array_equal(ma.predict(X)[1], mb.predict(X)[1], equal_nan=True)
