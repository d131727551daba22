"""Runs of `hsl run --teacher web` in a thread of the test, and a page driver over HTTP."""

from __future__ import annotations

import json
import queue
import threading
import urllib.error
import urllib.parse
import urllib.request
from dataclasses import dataclass, field

from hsl.cli.main import build_parser
from hsl.headless import ensure_headless_gl


@dataclass
class WebRun:
    """One `hsl run ... --teacher web` in a daemon thread: its page's address and result."""

    url: str
    done: queue.Queue
    thread: threading.Thread
    client: str = "tab1"
    version: int = 0
    states: list = field(default_factory=list)

    @property
    def base(self) -> str:
        u = urllib.parse.urlsplit(self.url)
        return f"{u.scheme}://{u.netloc}"

    @property
    def token(self) -> str:
        return urllib.parse.parse_qs(urllib.parse.urlsplit(self.url).query)["token"][0]

    def get(self, path: str, client: str | None = None, token: str | None = None, **query):
        q = urllib.parse.urlencode({"token": self.token if token is None else token,
                                    "client": client or self.client, **query})
        with urllib.request.urlopen(f"{self.base}{path}?{q}", timeout=30) as r:
            return r.status, r.read()

    def state(self, client: str | None = None) -> dict:
        """The next state (a long poll for one newer than the last seen)."""
        _, body = self.get("/state", client, after=self.version)
        doc = json.loads(body)
        self.version = doc["state"]["v"]
        self.states.append(doc["state"])
        return doc

    def until(self, *phases: str, client: str | None = None) -> dict:
        for _ in range(10_000):
            st = self.state(client)["state"]
            # an answered question (its ask_v cleared) shows until the next one is asked
            answered = st["phase"] == "ask" and st.get("ask_v") is None
            if (st["phase"] in phases and not answered) or st.get("closed"):
                return st
        raise AssertionError(f"never reached {phases}")

    def send(self, message: dict, client: str | None = None) -> int:
        req = urllib.request.Request(
            f"{self.base}/send?token={self.token}&client={client or self.client}",
            data=json.dumps(message).encode(), method="POST",
            headers={"Content-Type": "application/json"})
        try:
            with urllib.request.urlopen(req, timeout=30) as r:
                return r.status
        except urllib.error.HTTPError as e:
            return e.code

    def follow(self, st: dict) -> int:
        """Answer the question of state ``st`` with the suggestion."""
        sg = st["ask"]["suggest"]
        return self.send({"v": st["ask_v"], "kind": "choose", "op": sg["op"], "args": sg["args"]})

    def result(self, timeout: float = 120.0) -> int:
        return self.done.get(timeout=timeout)


def start_web(argv: list[str]) -> WebRun:
    """Start `hsl run ARGV --teacher web ...` (argv after 'run'); return once it serves."""
    from hsl.cli.run import run_web
    args = build_parser("run").parse_args(["run", *argv])
    return start(lambda on_ready: run_web(args, on_ready=on_ready))


def start(run) -> WebRun:
    """Start ``run(on_ready)``, which serves a teaching page, in a daemon thread; return once
    it serves."""
    ensure_headless_gl()
    ready: queue.Queue = queue.Queue()
    done: queue.Queue = queue.Queue()

    def main():
        try:
            done.put(run(ready.put))
        except BaseException as e:  # noqa: BLE001 - reported to the test
            ready.put(None)
            done.put(e)
    t = threading.Thread(target=main, daemon=True)
    t.start()
    url = ready.get(timeout=120)
    assert url is not None, done.get()
    return WebRun(url, done, t)
