"""hsl -> Minari -> hsl and hsl -> LeRobot -> hsl give back the same demonstrations, whole."""

import json
from pathlib import Path

import numpy as np
import pytest

from hsl.check import check_file
from hsl.cli.main import main
from hsl.datasets.episodes import flatten, vocabulary
from hsl.demos.format import load_set

ROOT = Path(__file__).resolve().parents[2]
REACH = ROOT / "programs" / "examples" / "reach.hsl"


@pytest.fixture(scope="module")
def demos(tmp_path_factory, record_reach):
    return record_reach(tmp_path_factory.mktemp("demos"), range(4))


def _actions(demos):
    """Every action call in order: (skill, action, arguments)."""
    out = []
    for d in demos:
        sig = d.header.signatures
        out.append([(s.skill, s.op, s.op_args) for s in d.steps
                    if s.op and sig[s.skill].callee(s.op).kind == "action"])
    return out


def _same_demonstrations(back: Path, orig: Path) -> None:
    """The imported folder holds the recorded demonstrations: same files (their names digest
    the steps), same steps, same header but for the import's own source."""
    a, b = load_set(orig), load_set(back)
    assert [d.path.name for d in b] == [d.path.name for d in a]
    for x, y in zip(a, b):
        assert y.steps == x.steps
        assert y.path.read_text().splitlines()[1:] == x.path.read_text().splitlines()[1:]
        hx, hy = x.header.to_json(), y.header.to_json()
        assert hy.pop("source")["recorded"] == hx.pop("source")
        assert hy == hx


def _digest(demos: Path, out: Path) -> str:
    assert main(["learn", str(REACH), "--demos", str(demos), "-o", str(out), "-q"]) == 0
    return json.loads(out.read_text())["digest"]


def test_flatten_keeps_every_action_and_the_hierarchy(demos):
    ds = load_set(demos)
    voc = vocabulary(ds)
    ep = flatten(ds[0], voc)
    acts = _actions(ds)[0]
    assert ep.n == len(acts)
    assert [voc.actions[i] for i in ep.columns["action_id"]] == [a for _, a, _ in acts]
    assert np.allclose(ep.columns["action"][:, 0], [a[0] if a else 0 for _, _, a in acts])
    # the stack's top is the skill that chose the action; root first
    tops = [voc.skills[[k for k in row if k >= 0][-1]] for row in ep.columns["stack"]]
    assert tops == [s for s, _, _ in acts]
    assert voc.skills[ep.columns["stack"][0][0]] == "Reach"
    assert ep.columns["reward"][-1] == 1.0 and ep.columns["terminated"][-1]


def test_minari_round_trip(demos, tmp_path, monkeypatch):
    minari = pytest.importorskip("minari")
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    assert main(["export", "minari", str(demos), "-o", "hsl/reach-v0"]) == 0
    ds = minari.load_dataset("hsl/reach-v0")
    assert ds.total_episodes == 4
    assert ds.total_steps == sum(len(a) for a in _actions(load_set(demos)))
    # every skill step is in the infos: the ones leading to each action, then the returns
    ep = next(ds.iterate_episodes())
    assert ep.infos["steps"].shape[0] == ep.actions["id"].shape[0] + 1
    assert main(["import", "minari", "hsl/reach-v0", "--program", str(REACH),
                 "-o", str(tmp_path / "back")]) == 0
    _same_demonstrations(tmp_path / "back", demos)
    # learning from the imported set is learning from the recorded one
    assert _digest(tmp_path / "back", tmp_path / "b.json") == _digest(demos, tmp_path / "a.json")


def test_minari_records_the_gymnasium_environment(demos, tmp_path, monkeypatch):
    minari = pytest.importorskip("minari")
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    assert main(["export", "minari", str(demos), "-o", "hsl/reach-gym-v0",
                 "--env", "CartPole-v1"]) == 0
    env = minari.load_dataset("hsl/reach-gym-v0").recover_environment()
    assert env.spec.id == "CartPole-v1"
    env.close()


def test_lerobot_round_trip_and_schema(demos, tmp_path):
    pa = pytest.importorskip("pyarrow")
    pq = pytest.importorskip("pyarrow.parquet")
    out = tmp_path / "le"
    assert main(["export", "lerobot", str(demos), "-o", str(out)]) == 0
    info = json.loads((out / "meta" / "info.json").read_text())
    n = sum(len(a) for a in _actions(load_set(demos)))
    assert info["codebase_version"] == "v3.0" and info["total_episodes"] == 4
    assert info["total_frames"] == n and info["splits"] == {"train": "0:4"}
    data = pq.read_table(out / info["data_path"].format(chunk_index=0, file_index=0))
    assert info["video_path"] is None  # these demonstrations have no frames
    _check_columns(pa, data, info["features"])
    assert {"observation.state", "action", "timestamp", "frame_index", "episode_index",
            "index", "task_index", "next.reward", "next.done"} <= set(data.column_names)
    assert data.column("index").to_pylist() == list(range(n))
    eps = pq.read_table(out / "meta" / "episodes" / "chunk-000" / "file-000.parquet")
    assert sum(eps.column("length").to_pylist()) == n
    assert eps.column("dataset_to_index").to_pylist()[-1] == n
    tasks = pq.read_table(out / "meta" / "tasks.parquet")
    assert tasks.column("task").to_pylist() == ["reach"]
    # LeRobot reads the tasks with pandas, the task strings being the index
    assert json.loads(tasks.schema.metadata[b"pandas"])["index_columns"] == ["task"]
    assert "hsl" not in info  # LeRobot drops keys it does not know: the vocabulary is apart
    assert json.loads((out / "meta" / "hsl.json").read_text())["actions"] == ["Move", "Sense"]
    stats = json.loads((out / "meta" / "stats.json").read_text())
    assert set(stats) == set(info["features"])
    assert main(["import", "lerobot", str(out), "--program", str(REACH),
                 "-o", str(tmp_path / "back")]) == 0
    _same_demonstrations(tmp_path / "back", demos)
    assert _digest(tmp_path / "back", tmp_path / "b.json") == _digest(demos, tmp_path / "a.json")


def _check_columns(pa, data, features: dict) -> None:
    """Every feature is a column of its dtype and shape."""
    for name, f in features.items():
        col = data.schema.field(name).type
        # LeRobot reads shape [1] as one value per row, [k] as a list of k
        assert getattr(col, "list_size", 1) == f["shape"][0], name
        assert (f["shape"] == [1]) == (getattr(col, "list_size", None) is None), name
        value = getattr(col, "value_type", col)
        assert value == pa.from_numpy_dtype(np.dtype(f["dtype"])), name


def test_importing_a_missing_dataset_is_a_clear_error(tmp_path, capsys):
    assert main(["import", "lerobot", str(tmp_path / "nothing"), "--program", str(REACH),
                 "-o", str(tmp_path / "back")]) == 1
    err = capsys.readouterr().err
    assert "not a LeRobot dataset" in err and "Traceback" not in err


GO = """robot toy
task reach = Go()

skill Go()
    calls Move
    model linear
    ?
"""


def test_a_minari_dataset_recorded_elsewhere_fills_a_leaf_skill(tmp_path, monkeypatch):
    minari = pytest.importorskip("minari")
    from gymnasium import spaces
    from minari.data_collector.episode_buffer import EpisodeBuffer
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    sketch = tmp_path / "go.hsl"
    sketch.write_text(GO)
    obs = np.array([[0.0], [0.5], [0.75]])
    act = np.array([[0.5], [0.25]])
    minari.create_dataset_from_buffers(
        "other/go-v0", [EpisodeBuffer(id=0, observations=obs, actions=act, rewards=[0, 1],
                                      terminations=[False, True], truncations=[False, False])],
        observation_space=spaces.Box(-10, 10, (1,), np.float64),
        action_space=spaces.Box(-10, 10, (1,), np.float64),
        data_format="arrow")
    assert main(["import", "minari", "other/go-v0", "--program", str(sketch), "--skill", "Go",
                 "--action", "Move", "-o", str(tmp_path / "back")]) == 0
    program = check_file(sketch)
    (demo,) = load_set(tmp_path / "back", expect=program.signatures)
    assert [(s.cnt, s.prev, s.ret, s.op, s.op_args) for s in demo.steps] == [
        (0, None, (), "Move", (0.5,)), (1, "Move", (0.5,), "Move", (0.25,)),
        (2, "Move", (0.75,), None, ())]


def test_the_robot_manifest_names_the_gymnasium_environment(demos, tmp_path, monkeypatch):
    minari = pytest.importorskip("minari")
    import shutil
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    robot = tmp_path / "toy"
    shutil.copytree(ROOT / "robots" / "toy", robot)
    with open(robot / "robot.yaml", "a") as f:
        f.write("gymnasium: {id: HslCartPole-v0, entry_point: "
                "'gymnasium.envs.classic_control.cartpole:CartPoleEnv'}\n")
    assert main(["export", "minari", str(demos), "-o", "hsl/reach-gym-v1",
                 "--robot", str(robot)]) == 0
    env = minari.load_dataset("hsl/reach-gym-v1").recover_environment()
    assert env.spec.id == "HslCartPole-v0"
    env.close()


def test_a_fetch_variant_environment_is_recovered(demos, tmp_path, monkeypatch):
    minari = pytest.importorskip("minari")
    pytest.importorskip("gymnasium_robotics")
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    # module:id, as gymnasium.make takes it: the module registers the environment (by the
    # name the fetch tests import it under: a second copy would patch gymnasium-robotics again)
    assert main(["export", "minari", str(demos), "-o", "hsl/gate-v0",
                 "--env", "hsl.robots.fetch.envs:hsl/FetchPushGate-v0"]) == 0
    env = minari.load_dataset("hsl/gate-v0").recover_environment()
    obs, _ = env.reset(seed=0)
    assert env.spec.id == "hsl/FetchPushGate-v0" and obs["observation"].shape == (25,)
    env.close()


NEST = """robot toy
task reach = Outer()

skill Outer()
    calls Idle, Go
{
    Idle()
    Go(1.5)
    Idle()
    Go(0.5)
    Idle()
}

# returns at once: its activations choose no action, before, between and after the actions
skill Idle()
    calls Sense
    model linear
{
}

skill Go(dx: real m) -> (x: real m)
    calls Move
{
    let x = Move(dx)
    return x
}
"""


def test_skills_that_choose_no_action_come_back_too(tmp_path, monkeypatch):
    pytest.importorskip("minari")
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    sketch = tmp_path / "nest.hsl"
    sketch.write_text(NEST)
    # exit 1: the goal is not reached, a failed demonstration (saved, exported as truncated)
    assert main(["run", str(sketch), "reach", "--trace", str(tmp_path / "d"), "-q"]) == 1
    (demo,) = load_set(tmp_path / "d")
    assert [s.skill for s in demo.steps].count("Idle") == 3
    for fmt, out in (("minari", "hsl/nest-v0"), ("lerobot", str(tmp_path / "le"))):
        assert main(["export", fmt, str(tmp_path / "d"), "-o", out]) == 0
        assert main(["import", fmt, out, "--program", str(sketch),
                     "-o", str(tmp_path / f"back-{fmt}")]) == 0
        _same_demonstrations(tmp_path / f"back-{fmt}", tmp_path / "d")


def test_a_dataset_of_another_sketch_is_refused_clearly(demos, tmp_path, capsys):
    pytest.importorskip("pyarrow")
    assert main(["export", "lerobot", str(demos), "-o", str(tmp_path / "le")]) == 0
    other = tmp_path / "other.hsl"
    other.write_text(REACH.read_text().replace("calls Move, Sense", "calls Move"))
    capsys.readouterr()
    assert main(["import", "lerobot", str(tmp_path / "le"), "--program", str(other),
                 "-o", str(tmp_path / "back")]) == 1
    err = capsys.readouterr().err
    assert "recorded with a different sketch" in err and "skill Step changed" in err
    assert "Traceback" not in err and not (tmp_path / "back").exists()


def _export_and_edit(demos, out, column: str, edit) -> None:
    """Export ``demos`` to LeRobot at ``out``, then rewrite one data column's rows by ``edit``."""
    pa = pytest.importorskip("pyarrow")
    pq = pytest.importorskip("pyarrow.parquet")
    assert main(["export", "lerobot", str(demos), "-o", str(out)]) == 0
    data = out / "data" / "chunk-000" / "file-000.parquet"
    t = pq.read_table(data)
    col = t.column(column)
    rows = col.to_pylist()
    edit(rows)
    pq.write_table(t.set_column(t.schema.get_field_index(column), column,
                                pa.array(rows, col.type)), data)


def test_an_edited_action_column_is_caught(demos, tmp_path, capsys):
    out = tmp_path / "le"

    def relabel(ids):  # the first action relabelled: Move <-> Sense
        ids[0] = 1 - ids[0]
    _export_and_edit(demos, out, "action.id", relabel)
    capsys.readouterr()
    assert main(["import", "lerobot", str(out), "--program", str(REACH),
                 "-o", str(tmp_path / "back")]) == 1
    err = capsys.readouterr().err
    assert "episode 0: action 1: the action column" in err and "Traceback" not in err
    assert len(load_set(tmp_path / "back")) == 3  # the other episodes are imported


def test_a_foreign_dataset_gets_a_diagnostic_naming_what_it_can_fill(tmp_path, monkeypatch,
                                                                     capsys):
    pq = pytest.importorskip("pyarrow.parquet")
    pa = pytest.importorskip("pyarrow")
    sketch = tmp_path / "go.hsl"
    sketch.write_text(GO)
    root = tmp_path / "le"
    (root / "meta" / "episodes" / "chunk-000").mkdir(parents=True)
    (root / "data" / "chunk-000").mkdir(parents=True)
    feats = {"observation.state": {"dtype": "float32", "shape": [1]},
             "action": {"dtype": "float32", "shape": [1]}}
    (root / "meta" / "info.json").write_text(json.dumps(
        {"codebase_version": "v3.0", "fps": 10, "features": feats}))
    vec = pa.list_(pa.float32(), 1)
    pq.write_table(pa.table({"observation.state": pa.array([[0.0], [0.5]], vec),
                             "action": pa.array([[0.5], [0.25]], vec),
                             "episode_index": [0, 0], "task_index": [0, 0]}),
                   root / "data" / "chunk-000" / "file-000.parquet")
    pq.write_table(pa.table({"episode_index": [0], "length": [2]}),
                   root / "meta" / "episodes" / "chunk-000" / "file-000.parquet")
    pq.write_table(pa.table({"task_index": [0], "task": ["go"]}), root / "meta" / "tasks.parquet")
    capsys.readouterr()
    argv = ["import", "lerobot", str(root), "--program", str(sketch), "-o", str(tmp_path / "b")]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "was not exported by hsl: it holds no skill steps" in err
    assert "Go (calls Move)" in err and "Traceback" not in err
    assert "(--skill NAME and --action NAME)" in err
    assert main(argv + ["--skill", "Go", "--action", "Sense"]) == 2
    assert "Go does not call Sense" in capsys.readouterr().err
    assert main(argv + ["--skill", "Go", "--action", "Move"]) == 0
    (demo,) = load_set(tmp_path / "b")
    assert [s.op for s in demo.steps] == ["Move", "Move", None]


@pytest.mark.parametrize("where, value, message", [
    (0, 99.0, "99.0 is no skill index"),  # the first step's skill
    (2, 1e9, "counter 1000000000.0 is not a count"),
    (5, float("nan"), "a value is not finite"),  # the first step's argument
])
def test_damaged_skill_steps_are_reported_not_imported(demos, tmp_path, capsys, where, value,
                                                       message):
    out = tmp_path / "le"

    def damage(rows):
        rows[0][where] = value
    _export_and_edit(demos, out, "hsl.steps", damage)
    capsys.readouterr()
    assert main(["import", "lerobot", str(out), "--program", str(REACH),
                 "-o", str(tmp_path / "back")]) == 1
    err = capsys.readouterr().err
    assert "episode 0: action 1, step 1" in err and message in err and "Traceback" not in err


def test_a_gym_robot_records_the_environment_of_its_task(demos, tmp_path, monkeypatch):
    import argparse
    minari = pytest.importorskip("minari")
    pytest.importorskip("gymnasium_robotics")
    from hsl.cli.export import _gym_env
    from hsl.datasets import minari_io
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    # the bundled fetch robot names each task's environment in its gym section; the module
    # that registers the variants (and patches gymnasium-robotics for this mujoco) comes along
    env = _gym_env(argparse.Namespace(env=None, robot=None), "fetch", "push")
    assert env == {"id": "hsl.robots.fetch.envs:FetchPush-v4", "kwargs": {}}
    assert _gym_env(argparse.Namespace(env=None, robot=None), "fetch", "push_gap")["id"] \
        .endswith(":hsl/FetchPushGap-v0")
    ds = load_set(demos)
    voc = vocabulary(ds)
    minari_io.write("hsl/reach-push-v0", [flatten(d, voc) for d in ds], voc, gym_env=env)
    recovered = minari.load_dataset("hsl/reach-push-v0").recover_environment()
    obs, _ = recovered.reset(seed=0)
    assert recovered.spec.id == "FetchPush-v4" and obs["observation"].shape == (25,)
    recovered.close()
