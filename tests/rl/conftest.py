from __future__ import annotations

import pytest
from rlcommon import FAST, TOY


@pytest.fixture(scope="session")
def toy_policy(tmp_path_factory):
    """The toy cart's Reach trained by hsl train until 90% of held-out tests succeed."""
    pytest.importorskip("jax")
    from hsl.cli.main import main
    out = tmp_path_factory.mktemp("toy") / "toy.policy.json"
    rc = main(["train", str(TOY), "reach", "-o", str(out), "--episodes", "1500",
               "--test-every", "50", "--until", "0.9", *FAST])
    assert rc == 0
    return out

