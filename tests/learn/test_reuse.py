"""A curve fits no skill model twice to the same rows (hsl.learn.reuse), and a reused fit is
the fit itself."""

import numpy as np
from learnsynth import drive_demos, drive_program

from hsl.learn import curve, reuse
from hsl.learn.data import problems
from hsl.learn.skillmodel import SkillModel


def test_a_curve_fits_each_model_to_each_set_of_rows_once(monkeypatch):
    prog = drive_program("table | quadratic")  # an inner cross-validation in every fold
    new = drive_demos(prog, 6, seed=3, calls=2)
    fitted, real = [], SkillModel._fit

    def counting(self, data):
        fitted.append((self.spec, self.learner, reuse.rows_digest(data.X, data.op, data.Y)))
        return real(self, data)
    monkeypatch.setattr(SkillModel, "_fit", counting)
    curve(prog, new, mode="new", orders=2, seed=0)
    assert len(fitted) > 100 and len(set(fitted)) == len(fitted)


def test_a_reused_fit_predicts_as_a_fresh_one():
    prog = drive_program("quadratic")
    p = next(iter(problems(prog, drive_demos(prog, 4, seed=5, noise=0.01)).values()))
    fresh = SkillModel(p.spec, p.layout).fit(p.new)
    memo = reuse.FitMemo()
    with reuse.reusing(memo):
        first = SkillModel(p.spec, p.layout).fit(p.new)
        again = SkillModel(p.spec, p.layout).fit(p.new)
        other = SkillModel(p.spec, p.layout).fit(p.new.take(p.new.group == p.new.group[0]))
    assert (memo.hits, memo.misses) == (1, 2) and again.chooser_ is first.chooser_
    assert other.chooser_ is not first.chooser_
    for m in (first, again):
        np.testing.assert_array_equal(m.predict_ops(p.new.X), fresh.predict_ops(p.new.X))
        np.testing.assert_array_equal(m.predict_outputs(p.new.X, p.new.op),
                                      fresh.predict_outputs(p.new.X, p.new.op))
    memo = reuse.FitMemo(size=1)  # bounded: the least recently used fit is dropped
    with reuse.reusing(memo):
        SkillModel(p.spec, p.layout).fit(p.new)
        SkillModel(p.spec, p.layout).fit(p.new.take(p.new.group == p.new.group[0]))
        SkillModel(p.spec, p.layout).fit(p.new)
    assert (memo.hits, memo.misses) == (0, 3) and len(memo.fits) == 1
