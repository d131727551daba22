"""hsl train's training settings default to HacConfig's, and its options override them."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
TOY = str(ROOT / "programs" / "rl" / "toy_reach.hsl")


@pytest.fixture
def configs(monkeypatch):
    pytest.importorskip("jax")
    import hsl.rl.trainer as T
    seen = []

    class Fake:
        def __init__(self, program, task, robot, cfg, **kw):
            seen.append(cfg)

        def train(self, *args, **kw):
            return T.TrainResult(0)
    monkeypatch.setattr(T, "Trainer", Fake)
    return seen


def test_hsl_train_uses_hacconfig_defaults_unless_told(configs, tmp_path):
    from hsl.cli.main import main
    from hsl.rl.agent import HacConfig
    for extra in ([], ["--batch", "64", "--lr", "0.01"], ["--warmup", "7"]):
        assert main(["train", TOY, "reach", "-o", str(tmp_path / "p.json"), "-q", *extra]) == 0
    assert configs[0] == HacConfig()
    assert configs[1] == HacConfig(batch=64, lr=0.01)
    # an option sets its field at every level, the one that drives the robot too (whose
    # default warm-up differs: action_level)
    assert dict(HacConfig().action_level)["warmup"] != 7
    assert configs[2].warmup == 7 and "warmup" not in dict(configs[2].action_level)
    assert configs[2] == HacConfig().everywhere(warmup=7)
