"""Nothing acknowledged is lost: SIGKILL the real server during concurrent uploads, restart."""

from __future__ import annotations

import queue
import threading
import time
from pathlib import Path

import pytest
from live_server import Server, free_port, raw, start_server

from hsl.server.client import ServerError
from hsl.server import db
from hsl.server.demos import digest, parse

CLIENTS = 8
DEMOS = 96


def _children(pid: int) -> list[int]:
    out = []
    for d in Path("/proc").glob("[0-9]*"):
        try:
            if int((d / "stat").read_text().rsplit(")", 1)[1].split()[1]) == pid:
                out.append(int(d.name))
        except (OSError, ValueError, IndexError):
            pass
    return out


def test_sigkill_during_concurrent_uploads_loses_nothing_acknowledged(tmp_path, reach_text,
                                                                      toy_demos):
    server = start_server(tmp_path, "--train-workers", "1")
    token = server.token("lab", "write")
    assert raw(server, "PUT", "/v1/tasks/reach", token, {"sketch": reach_text})[0] == 201
    texts = [toy_demos(1000 + i) for i in range(DEMOS)]
    by_digest = {digest(*parse(t, "t")): t for t in texts}
    assert len(by_digest) == DEMOS
    acked, learners = _upload_until_killed(server, token, texts)
    # answers already on their way when it died are the only ones after the kill
    assert DEMOS // 3 <= len(acked) < DEMOS // 3 + CLIENTS
    # The learner child notices its parent is gone and exits by itself.
    assert not _still_running(learners)

    again = Server(server.db, free_port()).start("--train-workers", "0")
    # A second server on the same database is refused (the kill released the first's lock).
    with pytest.raises(RuntimeError, match="another 'hsl serve' is using this database"):
        Server(server.db, free_port()).start()
    try:
        stored = _stored_demos(again.db)
        for r in acked:
            assert stored[r["digest"]] == (r["number"], by_digest[r["digest"]])
        for d, (_, content) in stored.items():
            assert by_digest[d] == content  # stored whole, never a torn write
        # Robots retry what was not acknowledged: nothing is stored twice.
        results = _upload_all(again, token, texts)
        assert sorted(r["number"] for r in results) == list(range(1, DEMOS + 1))
        assert all(r["duplicate"] for r in results if r["digest"] in stored)
    finally:
        again.stop()


def _upload_until_killed(server, token: str, texts: list[str]) -> tuple[list[dict], list[int]]:
    """CLIENTS threads upload ``texts``; the server is killed (SIGKILL) when a third are
    acknowledged.  The acknowledgements, and the server's children when it was killed."""
    work: queue.Queue = queue.Queue()
    for t in texts:
        work.put(t)
    acked: list[dict] = []
    lock = threading.Lock()
    learners: list[int] = []

    def kill():
        # At an event, not after a time: the upload that brings the acknowledgements to a
        # third kills the server while the other clients are mid-upload, on a busy machine too.
        learners.extend(_children(server.proc.pid) if Path("/proc").is_dir() else [])
        server.kill()  # SIGKILL, mid-upload and (most likely) mid-training

    def upload():
        c = server.client(token, retries=0, timeout=10)
        while True:
            try:
                t = work.get_nowait()
            except queue.Empty:
                return
            try:
                r = c.upload("reach", t)
            except ServerError:
                return  # the server is gone; whatever was not acknowledged may be lost
            with lock:
                acked.append(r)
                if len(acked) == DEMOS // 3:
                    kill()

    threads = [threading.Thread(target=upload) for _ in range(CLIENTS)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    return acked, learners


def _still_running(pids: list[int]) -> list[int]:
    """Those of ``pids`` still running (not zombies), after waiting for them to exit."""
    def running():
        return [p for p in pids if Path(f"/proc/{p}").exists() and "zombie" not in _state(p)]
    end = time.monotonic() + 120  # a guard against a hang, not a measure
    while running() and time.monotonic() < end:
        time.sleep(0.05)
    return running()


def _stored_demos(path) -> dict[str, tuple[int, str]]:
    """digest -> (number, content) of the database's demonstrations, after checking it is
    whole, numbered without gaps and holds no run left running."""
    con = db.connect(path)
    try:
        assert db.integrity(con) == "ok"
        rows = con.execute("SELECT number, digest, content FROM demos ORDER BY number"
                           ).fetchall()
        assert [r[0] for r in rows] == list(range(1, len(rows) + 1))  # no gaps
        assert con.execute("SELECT COUNT(*) FROM runs WHERE state='running'"
                           ).fetchone()[0] == 0  # the killed run was requeued
        return {r[1]: (r[0], bytes(r[2]).decode()) for r in rows}
    finally:
        con.close()


def _upload_all(server, token: str, texts: list[str]) -> list[dict]:
    chunks = [texts[i::CLIENTS] for i in range(CLIENTS)]
    outs: list[list[dict]] = [[] for _ in chunks]

    def up(chunk, out):
        c = server.client(token)
        out.extend([c.upload("reach", t) for t in chunk])
    threads = [threading.Thread(target=up, args=(ch, o)) for ch, o in zip(chunks, outs)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    return [r for o in outs for r in o]


def _state(pid: int) -> str:
    try:
        return "zombie" if " Z " in Path(f"/proc/{pid}/stat").read_text() else "alive"
    except OSError:
        return "zombie"
