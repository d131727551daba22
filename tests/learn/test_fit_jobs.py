"""fit(jobs=N): a lone skill's choice model scores its internal folds side by side, and the
policy is the same as with one job, to the bit."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from hsl.check import check_source
from hsl.demos.format import load_set
from hsl.learn import fit
from hsl.learn import skillmodel

REACH = Path(__file__).resolve().parents[2] / "programs" / "examples" / "reach.hsl"


@pytest.fixture(scope="module")
def choice_program_and_demos(tmp_path_factory, record_reach):
    # Step as a choice between two families: ChoiceModel's internal cross-validation
    text = REACH.read_text().replace("    model linear\n", "    model table | quadratic\n")
    assert "table | quadratic" in text
    demos = load_set(record_reach(tmp_path_factory.mktemp("demos"), range(5)))
    return check_source(text, "reach_choice.hsl"), demos


def test_a_lone_choice_model_fits_its_folds_side_by_side_with_the_same_policy(
        choice_program_and_demos, monkeypatch):
    program, demos = choice_program_and_demos
    one = fit(program, demos, (), "new")
    seen = []
    inner = skillmodel.parallel.iter_jobs

    def spy(work, n_jobs):
        seen.append((len(work), n_jobs))
        return inner(work, n_jobs)

    monkeypatch.setattr(skillmodel.parallel, "iter_jobs", spy)
    two = fit(program, demos, (), "new", jobs=2)
    # Step's folds went to two workers
    assert seen and all(k >= 2 and n == 2 for k, n in seen)
    assert json.dumps(two.to_json(), sort_keys=True) == json.dumps(one.to_json(),
                                                                    sort_keys=True)
    a, b = one.entries["Step"].model, two.entries["Step"].model
    assert a.chosen_ == b.chosen_ and len(a.scores_) == len(b.scores_)
    for s, t in zip(a.scores_, b.scores_):
        assert (s.n, s.op_errors, s.sse.tobytes()) == (t.n, t.op_errors, t.sse.tobytes())
