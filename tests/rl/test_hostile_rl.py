"""Hostile RL files: hac policies whose indices point past what they may, and training
checkpoints with bad counts, complex weights or a zip bomb inside.  Each is refused when it
is loaded, with a clear error, never mid-run or with an internal error."""

from __future__ import annotations

import io
import json
import shutil
import zipfile

import numpy as np
import pytest

pytest.importorskip("jax")

from hsl.check import check_file  # noqa: E402
from hsl.cli.main import main  # noqa: E402
from hsl.errors import DataError  # noqa: E402
from hsl.learn.policy import Policy, digest  # noqa: E402

from rlcommon import TOY  # noqa: E402

TRAIN = ["train", str(TOY), "reach", "--test-every", "5", "--batch", "8", "--updates", "1",
         "--test-episodes", "2", "-q"]


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    """A policy and its checkpoint after 5 episodes (nothing learned; the files are real)."""
    out = tmp_path_factory.mktemp("rl") / "p.json"
    assert main(TRAIN + ["-o", str(out), "--episodes", "5"]) == 0
    return out


def _spec(doc: dict) -> dict:
    return next(e["model"]["spec"] for e in doc["skills"].values()
                if isinstance(e.get("model"), dict) and e["model"].get("kind") == "hac")


@pytest.mark.parametrize("edit, message", [
    (lambda s: s.update(goal=[["obs", s["n_obs"] + 3]]), "bad goal indices"),
    (lambda s: s.update(state_args=[-1]), "state argument"),
    (lambda s: s.update(state_args=[0, 0]), "repeated"),
])
def test_a_hac_policy_pointing_past_its_values_is_refused_at_load(trained, tmp_path, edit,
                                                                   message):
    doc = json.loads(trained.read_text())
    edit(_spec(doc))
    doc["digest"] = digest(doc)  # as anyone who can write the file can
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(doc))
    with pytest.raises(DataError, match=message):
        Policy.load(bad, check_file(TOY))


def _rewrite(src, dst, meta_edit=None, arrays_edit=None):
    z = np.load(src, allow_pickle=False)
    arrays = {k: z[k] for k in z.files}
    meta = json.loads(str(arrays["meta"]))
    if meta_edit:
        meta_edit(meta)
    if arrays_edit:
        arrays_edit(arrays)
    arrays["meta"] = np.asarray(json.dumps(meta))
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    dst.write_bytes(buf.getvalue())


def _complex(arrays):
    key = next(k for k in arrays if "_state_" in k)
    arrays[key] = arrays[key].astype(np.complex128) + 1j


def _updates(meta):
    next(iter(meta["levels"].values()))["updates"] = "many"


CASES = {
    "episode two": (lambda m: m.update(episode="two"), None, "episode two is not a count"),
    "episode infinity": (lambda m: m.update(episode=float("inf")), None, "is not a count"),
    "no history": (lambda m: m.pop("history"), None, "history"),
    "updates many": (_updates, None, "must be counts"),
    "complex weights": (None, _complex, "complex128 values"),
}


@pytest.mark.parametrize("case", list(CASES))
def test_a_damaged_checkpoint_is_refused_before_resuming(trained, tmp_path, capsys, case):
    meta_edit, arrays_edit, message = CASES[case]
    out = tmp_path / "p.json"
    shutil.copy(trained, out)
    _rewrite(str(trained) + ".train.npz", tmp_path / "p.json.train.npz", meta_edit,
             arrays_edit)
    capsys.readouterr()
    assert main(TRAIN + ["-o", str(out), "--episodes", "10", "--resume"]) == 1
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err and "internal error" not in err


def test_a_checkpoint_zip_bomb_is_refused_unread(trained, tmp_path, capsys):
    """A member of 64 MiB of zeros deflated to a few KB: refused from the zip's directory,
    before it is decompressed."""
    src = str(trained) + ".train.npz"
    out = tmp_path / "p.json"
    shutil.copy(trained, out)
    bomb = io.BytesIO()
    np.save(bomb, np.zeros(8 * 2**20))
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(tmp_path / "p.json.train.npz", "w",
                                                      zipfile.ZIP_STORED) as zout:
        for info in zin.infolist():
            data = zin.read(info)
            if info.filename.startswith("L0_state_0"):
                zout.writestr(info.filename, bomb.getvalue(), zipfile.ZIP_DEFLATED)
            else:
                zout.writestr(info, data)
    with zipfile.ZipFile(tmp_path / "p.json.train.npz") as z:  # the bomb: a few KB packed
        assert max(i.compress_size for i in z.infolist()
                   if i.filename.startswith("L0_state_0")) < 2**20
    capsys.readouterr()
    assert main(TRAIN + ["-o", str(out), "--episodes", "10", "--resume"]) == 1
    err = capsys.readouterr().err
    assert "unpacks to 67,108,992 bytes" in err and "not a checkpoint hsl wrote" in err
