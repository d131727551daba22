"""Policy files: JSON round trip, refused when tampered or stale, served as skill bodies."""

import json

import numpy as np
import pytest
from learnsynth import DRIVE, drive_program

from hsl.check import check_source
from hsl.errors import DataError
from hsl.learn import Policy
from hsl.learn.policy import digest
from hsl.robot import Activation, Body


def test_round_trip_predicts_the_same(learned):
    prog, res, path = learned
    back = Policy.load(path, prog)
    assert back.skills == ["Drive"] and back.validated("Drive")
    a, b = res.policy.body("Drive").start(("big", 1.25)), back.body("Drive").start(("big", 1.25))
    for cnt, prev, ret in [(0, None, ()), (1, "Move", (0.4,)), (2, "Sense", (0.4, 1.25))]:
        assert a.step(cnt, prev, ret) == b.step(cnt, prev, ret)


def test_a_policy_body_follows_the_robot_protocol(learned):
    prog, _, path = learned
    body = Policy.load(path, prog).body("Drive")
    assert isinstance(body, Body)
    act = body.start(("big", 1.5))
    assert isinstance(act, Activation)
    callee, (dx,) = act.step(0, None, ())
    assert callee == "Move" and isinstance(dx, float)
    assert abs(dx - (0.5 * 1.5 ** 2 - 0.25 * 1.5 + 1.0)) < 0.01
    assert act.step(1, "Move", (dx,)) == ("Sense", ())
    assert act.step(2, "Sense", (dx, 1.5)) == (None, ("big",))  # an enum member name
    assert Policy.load(path, prog).body("Nope") is None


def test_a_counter_beyond_training_does_not_crash(learned):
    prog, _, path = learned
    act = Policy.load(path, prog).body("Drive").start(("small", 0.5))
    for cnt in (3, 57, 10 ** 9):
        callee, args = act.step(cnt, "Sense", (0.1, 0.5))
        assert callee in (None, "Move", "Sense") and all(np.isfinite(a) for a in args
                                                         if isinstance(a, float))


def test_the_file_is_plain_json_with_a_digest(learned):
    _, _, path = learned
    doc = json.loads(path.read_text())
    assert doc["hsl_policy"] == 1 and doc["digest"] == digest(doc)
    assert doc["skills"]["Drive"]["signature_hash"] == drive_program().skills["Drive"].sig.hash


def _edit(path, tmp_path, change, redigest=False):
    doc = json.loads(path.read_text())
    change(doc)
    if redigest:
        doc["digest"] = digest(doc)
    out = tmp_path / "edited.json"
    out.write_text(json.dumps(doc))
    return out


def test_a_tampered_file_is_refused(learned, tmp_path):
    prog, _, path = learned

    def bump(doc):
        coef = doc["skills"]["Drive"]["model"]["model"]["chooser"]
        coef["params"]["cap"] = 5 if "cap" in coef["params"] else None
        doc["skills"]["Drive"]["validated"] = not doc["skills"]["Drive"]["validated"]
    with pytest.raises(DataError, match="modified after it was written"):
        Policy.load(_edit(path, tmp_path, bump), prog)


def test_a_re_digested_but_inconsistent_model_is_refused(learned, tmp_path):
    prog, _, path = learned

    def break_shape(doc):
        model = doc["skills"]["Drive"]["model"]
        model["model"]["outputs"] = model["model"]["outputs"][:1]
    with pytest.raises(DataError, match="skill Drive: malformed model"):
        Policy.load(_edit(path, tmp_path, break_shape, redigest=True), prog)

    def foreign_class(doc):
        doc["skills"]["Drive"]["model"]["model"]["chooser"]["type"] = "subprocess.Popen"
    with pytest.raises(DataError, match="unknown estimator"):
        Policy.load(_edit(path, tmp_path, foreign_class, redigest=True), prog)


def test_a_policy_for_a_different_sketch_names_the_skill_that_changed(learned):
    _, _, path = learned
    changed = check_source(DRIVE.replace("g: real m)", "g: real m, h: real)")
                           .replace("Drive(small, 1)", "Drive(small, 1, 2)")
                           .replace("{model}", "quadratic"), "drive2.hsl")
    with pytest.raises(DataError, match=r"different sketch: skill Drive changed: arguments"):
        Policy.load(path, changed)
    gone = check_source("robot toy\ntask reach = Other()\nskill Other() calls Move ?\n", "o.hsl")
    with pytest.raises(DataError, match="skill Drive is not in the sketch"):
        Policy.load(path, gone)


@pytest.mark.parametrize("text, msg", [
    ("not json", "not a policy file"),
    ("[1, 2]", "not an hsl policy file"),
    ('{"hsl_policy": 99}', "policy format 99 is not supported"),
])
def test_files_that_are_not_policies_are_refused(tmp_path, text, msg):
    p = tmp_path / "x.json"
    p.write_text(text)
    with pytest.raises(DataError, match=msg):
        Policy.load(p, drive_program())
    with pytest.raises(DataError, match="no such policy file"):
        Policy.load(tmp_path / "missing.json", drive_program())


def test_a_learned_bool_is_exactly_0_or_1_where_a_learned_real_is_not():
    # A flag learned as a real (MoveDish's ok once) comes out as -7e-16 for 0, which a coded
    # `while` reads as true; a bool is learned as a choice between its two values.
    from learnsynth import make_demo

    from hsl.demos.format import Step
    from hsl.learn import learn
    src = ("robot toy\ntask reach = Take(1)\nskill Take(n: real) -> (ok: {T})\n"
           "    calls Look\n    model quadratic\n    ?\n")
    values = {}
    for typ in ("real", "bool"):
        prog = check_source(src.replace("{T}", typ), "take.hsl")
        demos = []
        for i, n in enumerate((0.0, 1.0, 2.0, 3.0, 4.0, 5.0)):
            side = "left" if i % 3 == 0 else "right"
            demos.append(make_demo(prog, [
                Step("Take", (n,), 0, None, (), "Look", (), 1),
                Step("Take", (n,), 1, "Look", (side,), None, (float(side == "right"),), 1)],
                f"d{i}.jsonl"))
        body = learn(prog, demos).policy.body("Take")
        values[typ] = {body.start((float(n),)).step(1, "Look", (side,))[1][0]
                       for n in np.linspace(-1, 7, 33) for side in ("left", "right")}
    assert values["bool"] == {0.0, 1.0}
    assert values["real"] - {0.0, 1.0}  # what the bool type is for
