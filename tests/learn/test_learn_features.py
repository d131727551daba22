"""Fig. 2 features: one-hot (hsl) and index (the authors') encodings, and bad step records."""

import numpy as np
import pytest
from learnsynth import drive_program, drive_steps

from hsl.errors import DataError
from hsl.learn.features import decode, encode_input, encode_output, encode_steps, make_layout


def test_onehot_layout_has_a_return_block_per_callee():
    sig = drive_program().skills["Drive"].sig
    lay = make_layout(sig, "onehot")
    assert lay.columns == ("k=small", "k=big", "g", "cnt", "prev=none", "prev=Move",
                           "prev=Sense", "Move.x", "Sense.x", "Sense.goal")
    assert lay.ops == (None, "Move", "Sense")
    row = encode_input(lay, ("big", 1.5), 2, "Sense", (0.25, 1.5))
    assert row == [0, 1, 1.5, 2, 0, 0, 1, 0, 0.25, 1.5]
    # the Move block stays zero when Sense came before, and vice versa
    assert encode_input(lay, ("small", 1.5), 1, "Move", (0.7,))[7:] == [0.7, 0, 0]


def test_index_layout_is_the_authors():
    lay = make_layout(drive_program().skills["Drive"].sig, "index")
    assert lay.columns == ("k", "g", "cnt", "prev=none", "prev=Move", "prev=Sense",
                           "ret[0]", "ret[1]")
    assert encode_input(lay, ("big", 1.5), 1, "Move", (0.7,)) == [1, 1.5, 1, 0, 1, 0, 0.7, 0]


def test_outputs_carry_enum_indices_and_decode_to_typed_values():
    lay = make_layout(drive_program().skills["Drive"].sig)
    k, y = encode_output(lay, None, ("big",), "here")
    assert k == 0 and y[0] == 1.0 and np.isnan(y[1])
    callee, vals = decode(lay, 0, np.array([0.9, np.nan]))
    assert callee is None and vals == ("big",)
    callee, vals = decode(lay, 1, np.array([np.nan, 0.25]))
    assert callee == "Move" and vals == (0.25,) and isinstance(vals[0], float)


@pytest.mark.parametrize("args, cnt, prev, ret, msg", [
    (("medium", 1.0), 0, None, (), "not a member of Kind"),
    (("big",), 0, None, (), "expected 2"),
    (("big", "x"), 0, None, (), "should be a real"),
    (("big", 1.0), -1, None, (), "non-negative"),
    (("big", 1.0), 1, "Jump", (), "not one that Drive calls"),
    (("big", 1.0), 1, "Move", (1.0, 2.0), "has 2 values"),
])
def test_bad_inputs_are_data_errors(args, cnt, prev, ret, msg):
    lay = make_layout(drive_program().skills["Drive"].sig)
    with pytest.raises(DataError, match=msg):
        encode_input(lay, args, cnt, prev, ret, "demo.jsonl:3")


def test_bad_operation_names_the_place():
    lay = make_layout(drive_program().skills["Drive"].sig)
    with pytest.raises(DataError, match="demo.jsonl:4: Drive does not call 'Fly'"):
        encode_output(lay, "Fly", (), "demo.jsonl:4")


def test_encode_steps_keeps_groups_and_lines():
    lay = make_layout(drive_program().skills["Drive"].sig)
    steps = drive_steps("big", 1.0) + drive_steps("small", -1.0)
    d = encode_steps(lay, [(i // 3, i + 2, s) for i, s in enumerate(steps)])
    assert d.X.shape == (6, lay.n_features) and list(d.op) == [1, 2, 0, 1, 2, 0]
    assert list(d.group) == [0, 0, 0, 1, 1, 1] and d.line[0] == 2
