"""The HIL-MT importer: a restricted unpickler that runs nothing, and a faithful conversion."""

from __future__ import annotations

import copyreg
import hashlib
import json
import math
import os
import pickle
import struct
import sys
import types
from pathlib import Path

import numpy as np
import pytest

from hsl.check import check_file
from hsl.cli.main import main
from hsl.demos import format as fmt
from hsl.demos.hilmt import convert, import_traces, read_trace
from hsl.demos.safepickle import unpickle
from hsl.errors import DataError, UsageError
from hsl.robot import open_robot

ROOT = Path(__file__).resolve().parents[2]
DISHES = ROOT / "programs" / "hilmt" / "dishes.hsl"
DISHES_NUMERIC = ROOT / "programs" / "hilmt" / "dishes_numeric.hsl"
PYRAMID = ROOT / "programs" / "hilmt" / "pyramid.hsl"
ACTIONS = {"MoveArm", "MoveBaseAbs", "MoveBaseRel", "MoveGripper", "MoveHead", "LocateObject",
           "LocateMarkers"}


# ------------------------------------------------ writing pickles the way Python 2 wrote them

class Raw(bytes):
    """Opcodes spliced into a pickle as they are (for payloads)."""


def _py2(v) -> bytes:
    """Protocol-2 opcodes as Python 2 wrote the authors' files (str = SHORT_BINSTRING)."""
    if isinstance(v, Raw):
        return bytes(v)
    if v is None:
        return b"N"
    if v is True or v is False:
        return b"\x88" if v else b"\x89"
    if isinstance(v, np.float64):
        return (b"cnumpy.core.multiarray\nscalar\ncnumpy\ndtype\nU\x02f8K\x00K\x01\x87R"
                b"(K\x03U\x01<NNNJ\xff\xff\xff\xffJ\xff\xff\xff\xffK\x00tb"
                b"U\x08" + struct.pack("<d", float(v)) + b"\x86R")
    if isinstance(v, int):
        return b"K" + bytes([v]) if 0 <= v < 256 else b"J" + struct.pack("<i", v)
    if isinstance(v, float):
        return b"G" + struct.pack(">d", v)
    if isinstance(v, str):
        data = v.encode("latin1")
        return b"U" + bytes([len(data)]) + data
    if isinstance(v, (list, tuple)):
        return b"](" + b"".join(_py2(x) for x in v) + b"e"
    if isinstance(v, dict):  # every mapping of the authors' traces is a DictTree
        items = b"".join(_py2(k) + _py2(x) for k, x in v.items())
        return b"cutils.dicttree\nDictTree\n)\x81}(" + items + b"ub"
    raise TypeError(v)


def py2_pickle(obj) -> bytes:
    return b"\x80\x02" + _py2(obj) + b"."


def reduce_call(module: str, name: str, *args) -> Raw:
    """GLOBAL module.name called with args (what a pickled __reduce__ does)."""
    return Raw(f"c{module}\n{name}\n".encode() + b"(" + b"".join(_py2(a) for a in args)
               + b"tR")


# ------------------------------------------------ traces made the way the authors' agent made them

def record(skills, root: str, arg, observe, *, pyramid: bool = False) -> list:
    """The time steps of the authors' HierarchicalAgent.step loop for the given skill steps."""
    stack = [{"name": root, "arg": arg, "cnt": 0}]
    ret_name = ret_val = None
    out, steps = [], []
    t = 1536820000.0

    def emit(act, act_arg):
        nonlocal steps, t
        ts = {"act_name": act, "act_arg": act_arg,
              "info": {"steps": steps} if pyramid else steps}
        if pyramid:
            ts["timestamp"] = t
            t += 2.5
        out.append(ts)
        steps = []

    while stack:
        top = stack[-1]
        sub, sub_arg = skills[top["name"]](top["arg"], top["cnt"], ret_name, ret_val)
        steps.append({"name": top["name"], "arg": top["arg"], "cnt": top["cnt"],
                      "ret_name": ret_name, "ret_val": ret_val, "sub_name": sub,
                      "sub_arg": sub_arg})
        if sub is None:
            stack.pop()
            ret_name, ret_val = top["name"], sub_arg
        elif sub in ACTIONS:
            top["cnt"] += 1
            emit(sub, sub_arg)
            ret_name, ret_val = sub, observe(sub, sub_arg)
        else:
            top["cnt"] += 1
            stack.append({"name": sub, "arg": sub_arg, "cnt": 0})
            ret_name = ret_val = None
    emit(None, None)
    return out


def seq(*ops):
    return lambda arg, cnt, rn, rv: ops[cnt]


HOME_ARM = [0.45, 0, 0, -math.pi / 2, -math.pi / 2]


def dishes_trace(task: int, found: list) -> list:
    """Clear (0) or Set (1) Table: found = [(class, colour, px, py), ...] seen in turn."""
    queue = list(found)

    def move_objects(arg, cnt, rn, rv):
        if rn is None:
            return "MoveHome", None
        if rn == "MoveHome" or rv[0]:
            return "MoveObject", [arg[0], cnt - 1]
        return None, None

    def move_object(arg, cnt, rn, rv):
        want = [0, 0] if arg[0] == 0 else [1 + arg[1] % 2, 1 + arg[1] // 2]
        if cnt == 0:
            return "PickObject", want
        if cnt == 1:
            return (None, [False]) if rv[0] == 0 else ("PlaceObject", [arg[0]] + rv)
        return None, [True]

    def pick_object(arg, cnt, rn, rv):
        if cnt == 0:
            return "MoveToObject", arg + [0]
        if cnt == 1:
            return (None, rv) if rv[0] == 0 else ("GraspObject", rv)
        return None, rv

    def move_to_object(arg, cnt, rn, rv):
        if cnt == 0:
            return "MoveHead", [-math.pi / 4, 0.0]
        if cnt == 1:
            return "LocateObject", [arg[2], arg[0], arg[1]]
        if cnt == 2:
            return (None, rv[:2]) if rv[0] == 0 else ("MoveToLocation", rv)
        return None, rv

    def move_to_location(arg, cnt, rn, rv):
        if cnt == 0:
            return "MoveBaseRel", [1e-3 * arg[2], 1e-3 * arg[3], 0.01, 0.07, math.pi / 10]
        return None, arg[:2]

    def grasp(arg, cnt, rn, rv):
        return [("MoveArm", [0.35] + HOME_ARM[1:]), ("MoveGripper", [1]),
                ("MoveArm", [0.65] + HOME_ARM[1:]), (None, arg)][cnt]

    def observe(act, arg):
        if act != "LocateObject":
            return None
        return list(queue.pop(0)) if queue else [0, 0, 0, 0]

    skills = {
        "MoveObjects": move_objects, "MoveObject": move_object, "PickObject": pick_object,
        "MoveToObject": move_to_object, "MoveToLocation": move_to_location,
        "GraspObject": grasp,
        "MoveHome": seq(("MoveGripper", [0]), ("MoveArm", HOME_ARM),
                        ("MoveBaseAbs", [0.0, 0.0, 0.0, 0.07, math.pi / 5]), (None, None)),
        "PlaceObject": seq(("MoveBaseAbs", [0.2, 0.0, math.pi / 2, 0.07, math.pi / 5]),
                           ("MoveArm", [0.55] + HOME_ARM[1:]), ("MoveHome", None),
                           (None, None)),
    }
    return record(skills, "MoveObjects", [task], observe)


def pyramid_trace(height: int) -> list:
    """A pyramid trace after the authors' fix.py: Pyramid's own last step is missing."""
    def build_pyramid(arg, cnt, rn, rv):
        return ("BuildLevel", [cnt, arg[1], arg[0] - cnt]) if cnt < arg[0] else (None, None)

    def build_level(arg, cnt, rn, rv):
        return ("MoveCup", [arg[1] + cnt, arg[0]]) if cnt < arg[2] else (None, None)

    def place_cup(arg, cnt, rn, rv):
        if cnt < 2:
            return "MoveToPosition", [arg[0], arg[1], cnt, 0]
        return [("PutCup", [arg[1]]), ("MoveToPosition", [0, 0, 0, 1]), (None, None)][cnt - 2]

    def move_to_position(arg, cnt, rn, rv):
        return [("LocateMarkers", None), ("MoveBaseRel", [0.01 * (1 + arg[0]), 0.0, 0.0, 0.07,
                                                          math.pi / 5]), (None, None)][cnt]

    skills = {
        "Pyramid": seq(("MoveHome", None), ("BuildPyramid", None), ("EndTask", None),
                       (None, None)),
        "MoveHome": seq(("MoveGripper", [0]), ("MoveArm", HOME_ARM),
                        ("MoveHead", [-math.pi / 8, 0.0]), (None, None)),
        "BuildPyramid": build_pyramid, "BuildLevel": build_level, "PlaceCup": place_cup,
        "MoveCup": lambda arg, cnt, rn, rv: [("PickCup", None), ("PlaceCup", arg),
                                             (None, None)][cnt],
        "PickCup": seq(("MoveBaseRel", [0.0, 0.0, -math.pi / 2, 0.07, math.pi / 5]),
                       ("MoveArm", [0.37] + HOME_ARM[1:]), ("MoveGripper", [1]),
                       ("MoveArm", HOME_ARM), (None, None)),
        "MoveToPosition": move_to_position,
        "PutCup": lambda arg, cnt, rn, rv: [("MoveArm", [0.375 + 0.06 * arg[0]] + HOME_ARM[1:]),
                                            ("MoveGripper", [0]), ("MoveArm", HOME_ARM),
                                            (None, None)][cnt],
        "EndTask": seq(("MoveArm", [0.0, 0.0, 0.0, -math.pi / 2, 0.0]), (None, None)),
    }
    skills["Pyramid"] = lambda arg, cnt, rn, rv: [("MoveHome", None), ("BuildPyramid", arg),
                                                  ("EndTask", None), (None, None)][cnt]
    markers = [float(300 + 10 * i) for i in range(16)]
    trace = record(skills, "Pyramid", [float(height), 0], lambda a, x: (
        markers if a == "LocateMarkers" else None), pyramid=True)
    # fix.py replaced teleoperated motions in the skill step, not in the executed action
    for ts in trace:
        if ts["act_name"] == "MoveBaseRel" and ts["info"]["steps"][-1]["name"] == \
                "MoveToPosition":
            ts["act_arg"] = [0.0, 0.0, 0.0, 0.07, math.pi / 5]
    last = trace[-1]["info"]["steps"]
    assert last[-1]["name"] == "Pyramid"
    last.pop()  # the root's return step, which the authors' recordings lack
    return trace


def write(path: Path, data: bytes) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(data)
    return path


@pytest.fixture(scope="module")
def dishes():
    return check_file(DISHES)


@pytest.fixture(scope="module")
def pyramid():
    return check_file(PYRAMID)


CLEAR = [(1, 2, np.float64(514.5), np.float64(350.0)), (2, 3, np.float64(328.5), 436.5)]


# ------------------------------------------------ the restricted unpickler

def test_reads_python2_dicttree_pickles_without_the_authors_code(tmp_path):
    path = write(tmp_path / "ClearTable" / "t.pkl", py2_pickle(dishes_trace(0, CLEAR)))
    assert b"cutils.dicttree\nDictTree\n" in path.read_bytes()
    trace = read_trace(path)
    assert "utils" not in sys.modules and "utils.dicttree" not in sys.modules
    assert trace.steps[0].name == "MoveObjects" and trace.steps[0].arg == (0.0,)
    located = [s for s in trace.steps if s.ret_name == "LocateObject"]
    assert located[0].ret_val == (1.0, 2.0, 514.5, 350.0)  # numpy float64 scalars -> floats
    assert all(type(x) is float for s in trace.steps for x in s.arg + s.ret_val + s.sub_arg)
    assert trace.sha256 == hashlib.sha256(path.read_bytes()).hexdigest()


def test_numpy_scalars_are_rebuilt_as_plain_numbers():
    assert unpickle(py2_pickle([np.float64(-2.25)])) == [-2.25]
    assert type(unpickle(py2_pickle([np.float64(1.5)]))[0]) is float


def _payloads(target: Path) -> dict[str, bytes]:
    touch = f"touch '{target}'"
    create = f"open({str(target)!r}, 'w').close()"

    class Evil:
        def __reduce__(self):
            return os.system, (touch,)

    return {
        "os.system": py2_pickle(reduce_call("os", "system", touch)),
        "posix.system": py2_pickle(reduce_call("posix", "system", touch)),
        "builtins.eval": py2_pickle(reduce_call("builtins", "eval", create)),
        "__builtin__.eval": py2_pickle(reduce_call("__builtin__", "eval", create)),
        "builtins.exec": py2_pickle(reduce_call("builtins", "exec", create)),
        "subprocess.call": py2_pickle(reduce_call("subprocess", "call", ["touch", str(target)])),
        "__reduce__ protocol 2": pickle.dumps(Evil(), protocol=2),
        "__reduce__ protocol 5": pickle.dumps(Evil(), protocol=5),
        "INST opcode": f"(S'{touch}'\nios\nsystem\n.".encode(),
        "inside a DictTree": py2_pickle([{"act_name": "MoveArm", "act_arg": None, "info": [
            {"name": "MoveHome", "arg": reduce_call("os", "system", touch), "cnt": 0}]}]),
        "numpy _reconstruct": py2_pickle(reduce_call("numpy.core.multiarray", "_reconstruct",
                                                     1)),
    }


@pytest.mark.parametrize("kind", list(_payloads(Path("x"))))
def test_malicious_pickles_are_refused_and_nothing_runs(tmp_path, kind, monkeypatch):
    target = tmp_path / "pwned"
    data = _payloads(target)[kind]
    path = write(tmp_path / "ClearTable" / "evil.pkl", data)
    with pytest.raises(DataError) as e:
        read_trace(path)
    assert str(path) in e.value.message and "refused global" in e.value.message
    assert not target.exists()
    if kind != "numpy _reconstruct":
        # The control: an ordinary unpickler does run the payload (given a stand-in for the
        # authors' DictTree, which the safe reader above did not need).
        fake = types.ModuleType("utils.dicttree")
        fake.DictTree = type("DictTree", (dict,), {"__setstate__": dict.update})
        monkeypatch.setitem(sys.modules, "utils", types.ModuleType("utils"))
        monkeypatch.setitem(sys.modules, "utils.dicttree", fake)
        try:
            pickle.loads(data)
        except Exception:
            pass  # the INST payload's return value breaks nothing we care about
        assert target.exists()


def test_copyreg_extension_codes_go_through_the_same_gate(tmp_path):
    target = tmp_path / "pwned"
    copyreg.add_extension("os", "system", 0xF1)
    try:
        path = write(tmp_path / "evil.pkl", b"\x80\x02\x82\xf1" + _py2(f"touch '{target}'")
                     + b"\x85R.")
        with pytest.raises(DataError, match="refused global 'os.system'"):
            read_trace(path)
    finally:
        copyreg.remove_extension("os", "system", 0xF1)
    assert not target.exists()


@pytest.mark.parametrize("data, why", [
    (b"\x80\x02U\x02O8K\x00", "truncated"),
    (b"\x80\x02cnumpy\ndtype\nU\x02O8K\x00K\x01\x87R.", "refused numpy dtype 'O8'"),
    (b"\x80\x02cnumpy.core.multiarray\nscalar\ncnumpy\ndtype\nU\x02f8K\x00K\x01\x87RU\x03abc"
     b"\x86R.", "malformed data"),
    (b"\x80\x02U\x03abcQ.", "persistent"),
    (b"", "empty file"),
    (b"not a pickle at all", "not a readable HIL-MT trace pickle"),
])
def test_bad_pickles_get_a_clear_error_naming_the_file(tmp_path, data, why):
    path = write(tmp_path / "bad.pkl", data)
    with pytest.raises(DataError) as e:
        read_trace(path)
    assert e.value.message.startswith(f"{path}: ") and why in e.value.message


def test_truncated_trace_is_refused(tmp_path):
    data = py2_pickle(dishes_trace(0, CLEAR))
    path = write(tmp_path / "t.pkl", data[: len(data) // 2])
    with pytest.raises(DataError, match="truncated"):
        read_trace(path)


@pytest.mark.parametrize("obj, why", [
    ({"act_name": None}, "expected a non-empty list of time steps"),
    ([{"act_name": None, "act_arg": None}], "act_name, act_arg and info"),
    ([{"act_name": None, "act_arg": None, "info": [{"name": "MoveHome"}]}], "lacks arg"),
    ([{"act_name": None, "act_arg": None, "info": [
        {"name": "X", "arg": ["a"], "cnt": 0, "ret_name": None, "ret_val": None,
         "sub_name": None, "sub_arg": None}]}], "'a' is not a number"),
    ([{"act_name": None, "act_arg": None, "info": [
        {"name": "X", "arg": None, "cnt": "0", "ret_name": None, "ret_val": None,
         "sub_name": None, "sub_arg": None}]}], "counter '0'"),
])
def test_malformed_traces_get_a_clear_error(tmp_path, obj, why):
    path = write(tmp_path / "bad.pkl", py2_pickle(obj))
    with pytest.raises(DataError, match=why):
        read_trace(path)


# ------------------------------------------------ conversion

def test_clear_table_converts_one_step_per_skill_step(tmp_path, dishes):
    raw = dishes_trace(0, CLEAR)
    path = write(tmp_path / "ClearTable" / "trace0.pkl", py2_pickle(raw))
    trace = read_trace(path)
    c = convert(trace, dishes)
    assert c.header.task == "clear_table" and c.header.robot == "hilmt"
    assert len(c.steps) == len(trace.steps) == sum(len(ts["info"]) for ts in raw)
    assert c.header.outcome["actions"] == sum(ts["act_name"] is not None for ts in raw)
    by: dict = {}
    for s in c.steps:  # the first occurrence of each
        by.setdefault((s.skill, s.cnt, s.op), s)
    assert c.steps[0] == fmt.Step("MoveObjects", ("clear",), 0, None, (), "MoveHome", (), 0)
    assert by[("MoveObject", 0, "PickObject")].op_args == ("none", "none")
    loc = by[("MoveToObject", 2, "MoveToLocation")]
    # numeric codes become the members of the enums the sketch and the robot declare
    assert loc.ret == loc.op_args == ("plate", "green", 514.5, 350.0)
    assert loc.depth == 3
    assert by[("MoveToObject", 1, "LocateObject")].op_args == (0.0, "none", "none")
    assert [s.op_args for s in c.steps if s.skill == "MoveObject" and s.op is None] == \
        [(1.0,), (1.0,), (0.0,)]  # success True, True, False
    assert by[("MoveToLocation", 0, "MoveBaseRel")].depth == 4
    src = c.header.source
    assert src["sha256"] == hashlib.sha256(path.read_bytes()).hexdigest()
    assert src["file"] == "trace0.pkl" and src["repository"] == "BerkeleyAutomation/HIL-MT"
    assert len(src["commit"]) == 40 and src["path"] == "data/dishes/ClearTable/trace0.pkl"
    assert "notes" not in src


def test_saved_demo_loads_against_the_sketch(tmp_path, dishes):
    path = write(tmp_path / "SetTable" / "t.pkl", py2_pickle(dishes_trace(1, [
        (1, 1, 300.0, 312.0), (2, 1, 310.0, 300.0), (0, 0, 0, 0)])))
    c = convert(read_trace(path), dishes)
    saved = fmt.save(tmp_path / "out", c.header, c.steps)
    demo = fmt.load(saved, expect=dishes.signatures)
    assert demo.header.task == "set_table" and demo.steps == c.steps
    assert saved.name.startswith("set_table-x-")
    assert demo.steps[0].args == ("set",)


def test_numeric_sketch_keeps_the_authors_numbers(tmp_path):
    path = write(tmp_path / "ClearTable" / "t.pkl", py2_pickle(dishes_trace(0, CLEAR)))
    c = convert(read_trace(path), check_file(DISHES_NUMERIC))
    loc = next(s for s in c.steps if s.op == "MoveToLocation")
    assert loc.op_args == loc.ret == (1.0, 2.0, 514.5, 350.0) and c.steps[0].args == (0.0,)
    assert c.header.robot == "hilmt_numeric"


def test_task_comes_from_the_folder_or_else_the_root_argument(tmp_path, dishes):
    data = py2_pickle(dishes_trace(1, CLEAR))
    assert convert(read_trace(write(tmp_path / "misc" / "t.pkl", data)), dishes) \
        .header.task == "set_table"
    with pytest.raises(DataError, match="folder says task clear_table"):
        convert(read_trace(write(tmp_path / "ClearTable" / "t.pkl", data)), dishes)


def test_enum_code_out_of_range_is_refused(tmp_path, dishes):
    path = write(tmp_path / "ClearTable" / "t.pkl",
                 py2_pickle(dishes_trace(0, [(1, 7, 300.0, 300.0)])))
    with pytest.raises(DataError, match=r"'colour' is Colour, but 7 is not one of its codes "
                       r"0\.\.4") as e:
        convert(read_trace(path), dishes)
    assert str(path) in e.value.message


def test_steps_that_do_not_fit_the_sketch_are_refused(tmp_path, dishes, pyramid):
    path = write(tmp_path / "ClearTable" / "t.pkl", py2_pickle(dishes_trace(0, CLEAR)))
    with pytest.raises(DataError, match="skill MoveObjects is not in sketch pyramid"):
        convert(read_trace(path), pyramid)
    raw = dishes_trace(0, CLEAR)
    raw[0]["info"][1]["sub_arg"] = [0, 1]  # MoveGripper takes one value
    path = write(tmp_path / "ClearTable" / "u.pkl", py2_pickle(raw))
    with pytest.raises(DataError, match="arguments of MoveGripper: 2 values where the sketch "
                       "has 1"):
        convert(read_trace(path), dishes)


def test_recorded_quirks_are_kept_and_noted(tmp_path, dishes):
    raw = dishes_trace(0, CLEAR)
    last = raw[-1]["info"][-1]
    assert last["name"] == "MoveObjects"
    last["cnt"] = 2  # as in the authors' five-dish Set Table traces
    path = write(tmp_path / "ClearTable" / "t.pkl", py2_pickle(raw))
    c = convert(read_trace(path), dishes)
    assert c.steps[-1].cnt == 2
    assert c.notes == {"the counter of MoveObjects was recorded as 2 where 4 was due": "1 step"}
    assert c.header.source["notes"] == [
        "the counter of MoveObjects was recorded as 2 where 4 was due (1 step)"]


def test_pyramid_trace_converts_with_its_quirks(tmp_path, pyramid):
    path = write(tmp_path / "Pyramid" / "p.pkl", py2_pickle(pyramid_trace(2)))
    c = convert(read_trace(path), pyramid)
    assert c.header.task == "pyramid2"  # the mixed folder: from the root's [height, 0]
    assert c.steps[0].args == (2.0, 0.0)
    assert sum(s.op == "PickCup" for s in c.steps) == 3
    assert c.notes["the trace ends before Pyramid returned"] == ""
    assert c.notes["the robot executed other arguments than the skill step records (the "
                   "steps are kept)"] == "9 actions"  # 3 cups x 3 motions
    assert c.header.outcome["wall_time"] > 0


# ------------------------------------------------ the command

def test_command_imports_the_good_files_and_fails_on_the_bad(tmp_path, capsys):
    data = tmp_path / "data"
    good = write(data / "ClearTable" / "a.pkl", py2_pickle(dishes_trace(0, CLEAR)))
    write(data / "SetTable" / "b.pkl", py2_pickle(dishes_trace(1, CLEAR[:1])))
    whole = py2_pickle(dishes_trace(0, CLEAR[:1]))
    write(data / "ClearTable" / "cut.pkl", whole[:-40])
    target = tmp_path / "pwned"
    write(data / "ClearTable" / "evil.pkl", _payloads(target)["os.system"])
    out = tmp_path / "demos"
    assert main(["import", "hilmt", str(data), "-o", str(out)]) == 1
    err = capsys.readouterr()
    assert "cut.pkl: truncated pickle" in err.err and "evil.pkl: refused global 'os.system'" \
        in err.err
    assert "imported 2 traces" in err.out and "2 could not be imported" in err.out
    files = sorted(p.name for p in out.iterdir())
    assert len(files) == 2 and all(f.endswith(".jsonl") and not f.startswith(".")
                                   for f in files)
    assert not target.exists()
    # again, with the same file under another name: nothing new is written
    write(data / "copy" / "a-again.pkl", good.read_bytes())
    os.unlink(data / "ClearTable" / "cut.pkl")
    os.unlink(data / "ClearTable" / "evil.pkl")
    assert main(["import", "hilmt", str(data), "-o", str(out)]) == 0
    assert "3 already there" in capsys.readouterr().out
    assert len(list(out.iterdir())) == 2
    demos = fmt.load_set(out, expect=check_file(DISHES).signatures)
    assert sorted(d.header.task for d in demos) == ["clear_table", "set_table"]
    assert all(json.loads(p.read_text().splitlines()[0])["source"]["kind"] == "hilmt import"
               for p in out.iterdir())


def test_command_refuses_mixing_sketches_in_one_folder(tmp_path, capsys):
    data = tmp_path / "data"
    write(data / "ClearTable" / "a.pkl", py2_pickle(dishes_trace(0, CLEAR)))
    write(data / "Pyramid1" / "p.pkl", py2_pickle(pyramid_trace(1)))
    assert main(["import", "hilmt", str(data), "-o", str(tmp_path / "o")]) == 2
    assert "import each into a folder of its own" in capsys.readouterr().err
    assert main(["import", "hilmt", str(data / "Pyramid1"), "-o", str(tmp_path / "o")]) == 0
    assert main(["import", "hilmt", str(data / "ClearTable"), "-o", str(tmp_path / "o")]) == 2
    assert "already holds demonstrations of another sketch" in capsys.readouterr().err


def test_import_library_call_reports_per_file(tmp_path, dishes):
    data = tmp_path / "data"
    write(data / "ClearTable" / "a.pkl", py2_pickle(dishes_trace(0, CLEAR)))
    write(data / "ClearTable" / "b.pkl", b"\x80\x02")
    results = import_traces([data], tmp_path / "out", dishes)
    assert [(r.path.name, r.status) for r in results] == [("a.pkl", "imported"),
                                                          ("b.pkl", "failed")]
    with pytest.raises(UsageError, match="no such file or folder"):
        import_traces([tmp_path / "nowhere"], tmp_path / "out", dishes)


def test_manifest_only_robot_checks_but_cannot_run():
    with pytest.raises(UsageError, match="has no adapter"):
        open_robot("hilmt")


def test_output_that_is_not_a_folder_is_a_usage_error(tmp_path, dishes):
    write(tmp_path / "ClearTable" / "a.pkl", py2_pickle(dishes_trace(0, CLEAR)))
    (tmp_path / "file").write_text("x")
    with pytest.raises(UsageError, match="not a folder"):
        import_traces([tmp_path / "ClearTable"], tmp_path / "file", dishes)
