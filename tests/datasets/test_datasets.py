"""hsl -> Minari -> hsl and hsl -> LeRobot -> hsl give back the same actions and leaf steps."""

import json
from pathlib import Path

import numpy as np
import pytest

from hsl.check import check_file
from hsl.cli.main import main
from hsl.datasets.episodes import flatten, leaf_skills, vocabulary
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


def _leaf_steps(demos, signatures):
    leaves = leaf_skills(signatures, ["Move", "Sense"])
    return sorted(tuple(s for s in d.steps if s.skill in leaves) for d in demos)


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
    assert main(["import", "minari", "hsl/reach-v0", "--program", str(REACH),
                 "-o", str(tmp_path / "back")]) == 0
    program = check_file(REACH)
    back = load_set(tmp_path / "back", expect=program.signatures)
    orig = load_set(demos)
    assert _leaf_steps(back, program.signatures) == _leaf_steps(orig, program.signatures)


def test_minari_records_the_gymnasium_environment(demos, tmp_path, monkeypatch):
    minari = pytest.importorskip("minari")
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    assert main(["export", "minari", str(demos), "-o", "hsl/reach-gym-v0",
                 "--env", "CartPole-v1"]) == 0
    env = minari.load_dataset("hsl/reach-gym-v0").recover_environment()
    assert env.spec.id == "CartPole-v1"
    env.close()


def test_lerobot_round_trip_and_schema(demos, tmp_path):
    pq = pytest.importorskip("pyarrow.parquet")
    out = tmp_path / "le"
    assert main(["export", "lerobot", str(demos), "-o", str(out)]) == 0
    info = json.loads((out / "meta" / "info.json").read_text())
    n = sum(len(a) for a in _actions(load_set(demos)))
    assert info["codebase_version"] == "v3.0" and info["total_episodes"] == 4
    assert info["total_frames"] == n and info["splits"] == {"train": "0:4"}
    data = pq.read_table(out / info["data_path"].format(chunk_index=0, file_index=0))
    # every feature is a column of that dtype and shape; the standard ones are there
    for name, f in info["features"].items():
        col = data.schema.field(name).type
        width = getattr(col, "list_size", 1)
        assert width == f["shape"][0], name
    assert {"observation.state", "action", "timestamp", "frame_index", "episode_index",
            "index", "task_index", "next.reward", "next.done"} <= set(data.column_names)
    assert data.column("index").to_pylist() == list(range(n))
    eps = pq.read_table(out / "meta" / "episodes" / "chunk-000" / "file-000.parquet")
    assert sum(eps.column("length").to_pylist()) == n
    assert eps.column("dataset_to_index").to_pylist()[-1] == n
    tasks = pq.read_table(out / "meta" / "tasks.parquet")
    assert tasks.column("task").to_pylist() == ["reach"]
    stats = json.loads((out / "meta" / "stats.json").read_text())
    assert set(stats) == set(info["features"])
    assert main(["import", "lerobot", str(out), "--program", str(REACH),
                 "-o", str(tmp_path / "back")]) == 0
    program = check_file(REACH)
    back = load_set(tmp_path / "back", expect=program.signatures)
    assert _leaf_steps(back, program.signatures) == _leaf_steps(load_set(demos),
                                                                program.signatures)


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
