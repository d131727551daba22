"""The background trainer: claims queued runs and hands each to a learner child process."""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import threading
import uuid
from pathlib import Path

from . import db, runs

_ROOT = str(Path(__file__).resolve().parents[2])  # so that the child imports this hsl


class TrainPool:
    """``workers`` threads, each feeding one long-lived learner process one run at a time."""

    def __init__(self, db_path: str | Path, workers: int = 1, poll: float = 1.0,
                 write_lock: threading.Lock | None = None):
        self.db_path = str(db_path)
        self.write_lock = write_lock
        self.workers = workers
        self.poll = poll
        self._wake = threading.Event()
        self._stop = threading.Event()
        self._threads: list[threading.Thread] = []
        self._procs: dict[int, subprocess.Popen] = {}
        self._lock = threading.Lock()

    def start(self) -> None:
        for i in range(self.workers):
            t = threading.Thread(target=self._loop, args=(i,), name=f"hsl-trainer-{i}",
                                 daemon=True)
            t.start()
            self._threads.append(t)

    def wake(self) -> None:
        self._wake.set()

    def stop(self, timeout: float = 10.0) -> None:
        """Stop now: a run in progress is abandoned (the next start requeues it)."""
        self._stop.set()
        self._wake.set()
        with self._lock:
            for proc in self._procs.values():
                proc.kill()
        for t in self._threads:
            t.join(timeout)

    def _loop(self, i: int) -> None:
        con = db.connect(self.db_path, self.write_lock)
        with tempfile.TemporaryFile() as err:  # the learner's stderr, for failure messages
            try:
                self._process(i, err)  # import the learner now, not when an upload waits
                while not self._stop.is_set():
                    worker = uuid.uuid4().hex
                    run = runs.claim(con, worker)
                    if run is None:
                        self._wake.wait(self.poll)
                        self._wake.clear()
                        continue
                    self._train(i, con, err, run["id"], worker)
            finally:
                with self._lock:
                    proc = self._procs.pop(i, None)
                if proc is not None:
                    proc.kill()
                    proc.wait()
                con.close()

    def _process(self, i: int, err) -> subprocess.Popen:
        with self._lock:
            proc = self._procs.get(i)
            if proc is None or proc.poll() is not None:
                env = dict(os.environ)
                env["PYTHONPATH"] = os.pathsep.join(p for p in (_ROOT, env.get("PYTHONPATH"))
                                                    if p)
                proc = subprocess.Popen([sys.executable, "-m", "hsl.server.worker", self.db_path],
                                        stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                        stderr=err, env=env, text=True, bufsize=1)
                self._procs[i] = proc
            return proc

    def _train(self, i: int, con, err, run_id: int, worker: str) -> None:
        proc = self._process(i, err)
        assert proc.stdin is not None and proc.stdout is not None  # opened with PIPE
        try:
            proc.stdin.write(f"{run_id} {worker}\n")
            proc.stdin.flush()
            answer = proc.stdout.readline()  # killed by stop(): returns ''
        except (BrokenPipeError, OSError, ValueError):
            answer = ""
        if answer.strip() == str(run_id) or self._stop.is_set():
            return
        if proc.poll() is None:  # alive but not making sense: start afresh
            proc.kill()
        rc = proc.wait()
        err.seek(0)
        tail = err.read()[-2000:].decode("utf-8", "replace").strip()
        err.seek(0)
        err.truncate()
        runs.fail(con, run_id, worker, f"the learner process exited with code {rc}"
                  + (f": {tail.splitlines()[-1]}" if tail else ""))
