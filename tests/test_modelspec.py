"""The model-family registry: one set of rules for sketches and policy files."""

from __future__ import annotations

import subprocess
import sys

import pytest

from hsl import modelspec as M
from hsl.errors import DataError


@pytest.mark.parametrize("clause, text", [
    ("linear", "linear"), ("quadratic", "quadratic"), ("poly(3)", "poly(3)"), ("table", "table"),
    ("timed(4) linear", "timed(4) linear"), ("linear | timed table", "linear | timed table")])
def test_the_checker_resolves_the_clause_into_the_spec_the_learner_uses(sketch, clause, text):
    p = sketch(f"task reach = S()\nskill S() calls Move model {clause} ?\n")
    spec = p.skills["S"].spec
    assert spec.text == text
    assert M.from_json(M.to_json(spec), "policy") == spec  # and policy files round-trip it


@pytest.mark.parametrize("bad", [{"timed": {"family": "poly", "degree": 1}, "cap": 0},
                                 {"family": "poly", "degree": 7},
                                 {"family": "table", "degree": 3},
                                 {"timed": {"timed": {"family": "table", "degree": 0}}}])
def test_policy_files_follow_the_checker_rules(bad):
    with pytest.raises(DataError):
        M.from_json(bad, "policy")


def test_timed_zero_is_refused_by_the_checker_too(sketch):
    from hsl.errors import HslCheckError
    with pytest.raises(HslCheckError, match="at least 1"):
        sketch("task reach = S()\nskill S() calls Move model timed(0) linear ?\n")


def test_checking_a_sketch_imports_no_scikit_learn():
    code = ("import sys; from hsl.check import check_source; "
            "check_source('robot toy\\ntask reach = S()\\nskill S() calls Move model poly(2) ?\\n',"
            " 't.hsl'); print('sklearn' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_every_family_names_estimators_the_learner_has():
    from hsl.learn import estimators
    for f in M.FAMILIES.values():
        assert hasattr(estimators, f.classifier) and hasattr(estimators, f.regressor)
