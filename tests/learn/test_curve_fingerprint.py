"""The curve protocol (the experiments' learning) must give the same results after speed
work: every order's count, each skill's first count and mode, the blockers, under both
rules.  The fingerprints were computed before it, with hsl.learn as it was."""

import hashlib
import importlib
import json

import pytest
from learnsynth import drive_demos, drive_program, dx_rule

from hsl.learn import curve
from hsl.learn.rules import RULES

curve_mod = importlib.import_module("hsl.learn.curve")  # the module, not the function


def _shifted(k, g):  # past demonstrations that disagree with the new ones
    return dx_rule(k, g) + 0.3 * g


# name -> (model clause, mode, noise, rule of the past data, counts by rule, fingerprint)
CASES = {
    "past agrees": ("timed linear | quadratic", "auto", 0.0, dx_rule,
                    {"determined": [None, 5], "pooled": [None, 5]}, "ab65d9fb275e4bb2"),
    "joint, noisy": ("table | quadratic", "joint", 0.004, dx_rule,
                     {"determined": [2, 2], "pooled": [2, 2]}, "1d0041df54c6eaaf"),
    "past disagrees": ("quadratic", "auto", 0.0, _shifted,
                       {"determined": [None, None], "pooled": [None, 4]}, "4ed6f50a85747b67"),
    "never": ("linear", "new", 0.0, dx_rule,
              {"determined": [None, None], "pooled": [None, None]}, "a4dcf8f594eb29ab"),
}


def fingerprint(c) -> str:
    out = {rule: [[o.count, sorted((k, list(v)) for k, v in o.first.items()), list(o.blockers),
                   list(o.order)] for o in orders] for rule, orders in c.by_rule.items()}
    return hashlib.sha256(json.dumps(out, sort_keys=True).encode()).hexdigest()[:16]


@pytest.mark.parametrize("name", sorted(CASES))
def test_curve_results_are_unchanged(name):
    model, mode, noise, past_rule, counts, digest = CASES[name]
    prog = drive_program(model)
    new = drive_demos(prog, 6, seed=3, noise=noise, calls=2)
    past = drive_demos(prog, 4, seed=11, rule=past_rule, prefix="p", calls=2)
    c = curve(prog, new, past, mode=mode, orders=2, seed=0, rules=tuple(RULES))
    assert {r: [o.count for o in v] for r, v in c.by_rule.items()} == counts
    assert fingerprint(c) == digest


def test_curves_of_other_modes_share_results_and_give_the_same():
    """The studies of one set of demonstrations share a CurveMemo: a curve takes what another
    found (no fit of its own where it has it) and its results are those of a curve alone."""
    prog = drive_program("table | quadratic")
    new = drive_demos(prog, 6, seed=3, noise=0.004, calls=2)
    past = drive_demos(prog, 4, seed=11, rule=dx_rule, prefix="p", calls=2)
    memo = curve_mod.CurveMemo()
    alone = {m: curve(prog, new, past, mode=m, orders=2, seed=0, rules=tuple(RULES))
             for m in ("auto", "joint")}
    shared = {m: curve(prog, new, past, mode=m, orders=2, seed=0, rules=tuple(RULES),
                       memo=memo) for m in ("auto", "joint")}
    for m in alone:
        assert fingerprint(shared[m]) == fingerprint(alone[m])
    (results,) = memo.results.values()
    assert any(mode == "joint" for _, _, mode in results)
    calls = []
    real = curve_mod.evaluate
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(curve_mod, "evaluate", lambda *a, **k: calls.append(1) or real(*a, **k))
        again = curve(prog, new, past, mode="joint", orders=2, seed=0, rules=tuple(RULES),
                      memo=memo)
    assert not calls and fingerprint(again) == fingerprint(alone["joint"])
