"""The robot's side of `hsl serve` (standard library only): upload demonstrations, read
training status, fetch the learned policy.  Retries safely: uploads are idempotent.

The token goes only to the server's own origin: a redirect elsewhere is refused, never
followed with the token (urllib would keep ``Authorization`` on it).  Answers are read up to
``max_response`` bytes and no further."""

from __future__ import annotations

import http.client
import json
import os
import random
import re
import tempfile
import time
import urllib.error
import urllib.parse
import urllib.request
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..demos.format import MAX_FILE_BYTES, TASK_PATTERN
from ..errors import DataError, HslError, UsageError
from ..files import read_bytes

TOKEN_ENV = "HSL_TOKEN"
SERVER_ENV = "HSL_SERVER"
RETRY_STATUS = (429, 502, 503, 504)
MAX_RESPONSE = 64 * 1024 * 1024  # bytes of one answer (a policy is far smaller)
TASK_NAME = re.compile(f"^{TASK_PATTERN}$")  # as the server names tasks
_TASK_URL = re.compile(r"^(?P<prefix>.*?)(?:/v1)?/tasks/(?P<task>[^/]+)(?:/policy)?/?$")


class ServerError(HslError):
    """The server refused a request (``status`` is the HTTP status, ``code`` its error code)."""

    def __init__(self, message: str, status: int = 0, code: str = "",
                 diagnostics: Iterable[str] = ()):
        super().__init__(message)
        self.status, self.code, self.rendered = status, code, list(diagnostics)

    def render(self, sources=None, color: bool = False) -> str:
        return "\n".join([f"error: {self.message}", *self.rendered])


@dataclass(frozen=True)
class Reply:
    status: int
    headers: dict[str, str]
    body: bytes

    def json(self) -> Any:
        return json.loads(self.body.decode("utf-8"))


def token_from(token: str | None) -> str:
    token = token or os.environ.get(TOKEN_ENV, "")
    if not token:
        raise UsageError(f"no API token: give one or set {TOKEN_ENV} (make one with "
                         "'hsl token create' on the server)", option="token")
    return token.strip()


def _origin(url: str) -> tuple[str, str, int | None]:
    u = urllib.parse.urlsplit(url)
    port = u.port or {"http": 80, "https": 443}.get(u.scheme)
    return u.scheme.lower(), (u.hostname or "").lower(), port


class _SameOrigin(urllib.request.HTTPRedirectHandler):
    """Follow redirects within the server's origin only; anywhere else the token would go."""

    def redirect_request(self, req, fp, code, msg, headers, newurl):
        if _origin(newurl) != _origin(req.full_url):
            raise ServerError(f"{req.get_method()} {req.full_url}: the server redirected to "
                              f"another origin ({_origin_text(newurl)}); not followed, the "
                              "token is only sent to the server named (use the URL it "
                              "redirects to if you trust it)", code, "redirect")
        return super().redirect_request(req, fp, code, msg, headers, newurl)


def _origin_text(url: str) -> str:
    scheme, host, port = _origin(url)
    return f"{scheme}://{host}:{port}"


_OPENER = urllib.request.build_opener(_SameOrigin)


def _read(r, limit: int, url: str) -> bytes:
    """The body of an answer, refused past ``limit`` bytes (declared or streamed)."""
    declared = r.headers.get("content-length")
    if declared and declared.isdigit() and int(declared) > limit:
        raise ServerError(f"{url}: the answer is {int(declared)} bytes, more than the "
                          f"{limit} this client reads", r.status, "too_large")
    data = r.read(limit + 1)
    if len(data) > limit:
        raise ServerError(f"{url}: the answer is larger than the {limit} bytes this client "
                          "reads", r.status, "too_large")
    return data


def _base(url: str) -> str:
    u = urllib.parse.urlsplit(url)
    if u.scheme not in ("http", "https") or not u.netloc:
        raise UsageError(f"'{url}' is not a server URL (like http://127.0.0.1:8765)")
    return f"{u.scheme}://{u.netloc}{u.path.rstrip('/')}"


@dataclass(frozen=True)
class Client:
    """A connection to one server with one token.  Transient failures (refused or dropped
    connections, timeouts, 429/502/503/504) are retried with exponential backoff."""

    server: str
    token: str
    timeout: float = 60.0
    retries: int = 6
    backoff: float = 0.25
    max_delay: float = 8.0
    max_response: int = MAX_RESPONSE
    rng: random.Random = field(default_factory=random.Random, compare=False, repr=False)
    sleep: Callable[[float], None] = field(default=time.sleep, compare=False, repr=False)

    @staticmethod
    def connect(server: str | None, token: str | None = None, **kw) -> Client:
        server = server or os.environ.get(SERVER_ENV, "")
        if not server:
            raise UsageError(f"no server: give its URL or set {SERVER_ENV}", option="server")
        return Client(_base(server), token_from(token), **kw)

    # ------------------------------------------------------------------ transport

    def request(self, method: str, path: str, body: Any = None,
                headers: dict[str, str] | None = None, ok: tuple[int, ...] = ()) -> Reply:
        data = None if body is None else json.dumps(body, allow_nan=False).encode("utf-8")
        hdrs = {"Authorization": f"Bearer {self.token}", "Accept": "application/json",
                **(headers or {})}
        if data is not None:
            hdrs["Content-Type"] = "application/json"
        url = self.server + path
        for attempt in range(self.retries + 1):
            retry_after = None
            try:
                req = urllib.request.Request(url, data=data, method=method, headers=hdrs)
                with _OPENER.open(req, timeout=self.timeout) as r:
                    return Reply(r.status, {k.lower(): v for k, v in r.headers.items()},
                                 _read(r, self.max_response, url))
            except urllib.error.HTTPError as e:
                body = _read(e, min(self.max_response, 1024 * 1024), url)
                reply = Reply(e.code, {k.lower(): v for k, v in e.headers.items()}, body)
                if e.code in ok:
                    return reply
                if e.code not in RETRY_STATUS or attempt == self.retries:
                    raise self._refusal(method, path, reply) from None
                retry_after = reply.headers.get("retry-after")
                failure = f"HTTP {e.code}"
            except (urllib.error.URLError, http.client.HTTPException, ConnectionError, TimeoutError) as e:
                failure = str(getattr(e, "reason", e)) or type(e).__name__
                if attempt == self.retries:
                    raise ServerError(f"{method} {url}: {failure} (gave up after "
                                      f"{attempt + 1} attempts)") from None
            self.sleep(self._delay(attempt, retry_after))
        raise AssertionError("unreachable")

    def _delay(self, attempt: int, retry_after: str | None) -> float:
        d = min(self.max_delay, self.backoff * 2 ** attempt)
        if retry_after and retry_after.isdigit():
            d = max(d, min(float(retry_after), self.max_delay))
        return d * (0.5 + self.rng.random() / 2)  # jitter: many robots do not retry in step

    def _refusal(self, method: str, path: str, reply: Reply) -> ServerError:
        try:
            doc = reply.json()
            msg, code, diags = doc["message"], doc.get("error", ""), doc.get("diagnostics", [])
        except (ValueError, KeyError, TypeError, UnicodeDecodeError):
            msg, code, diags = reply.body[:200].decode("utf-8", "replace"), "", []
        return ServerError(f"server refused {method} {path} ({reply.status}): {msg}",
                           reply.status, code, diags)

    # ------------------------------------------------------------------ API

    def whoami(self) -> dict:
        return self.request("GET", "/v1/whoami").json()

    def register(self, task: str, sketch: str, sketch_name: str | None = None,
                 program_task: str | None = None, related: list[str] | None = None,
                 modules: dict[str, str] | None = None) -> dict:
        """Register (or confirm) the task; ``modules``: the text of every module the sketch
        imports, by dotted name (the server reads no module from its own disk)."""
        body: dict[str, Any] = {"sketch": sketch}
        if modules:
            body["modules"] = modules
        if sketch_name:
            body["sketch_name"] = sketch_name
        if program_task:
            body["program_task"] = program_task
        if related is not None:
            body["related"] = related
        return self.request("PUT", f"/v1/tasks/{_q(task)}", body).json()

    def link(self, task: str, other: str) -> dict:
        return self.request("PUT", f"/v1/tasks/{_q(task)}/related/{_q(other)}").json()

    def upload(self, task: str, content: str) -> dict:
        """Store one demonstration; ``duplicate`` is true when it was already there."""
        return self.request("POST", f"/v1/tasks/{_q(task)}/demos", {"content": content}).json()

    def remove(self, task: str, number: int) -> None:
        """Delete demonstration ``number`` of the task from the server (write scope)."""
        self.request("DELETE", f"/v1/tasks/{_q(task)}/demos/{int(number)}")

    def status(self, task: str) -> dict:
        return self.request("GET", f"/v1/tasks/{_q(task)}/status").json()

    def train(self, task: str) -> dict:
        return self.request("POST", f"/v1/tasks/{_q(task)}/train").json()

    def policy_bytes(self, task: str, etag: str | None = None) -> Reply:
        hdrs = {"If-None-Match": etag} if etag else None
        return self.request("GET", f"/v1/tasks/{_q(task)}/policy", headers=hdrs, ok=(304,))

    def wait(self, task: str, timeout: float = 600.0, poll: float = 0.5) -> dict:
        """Status once no training is queued or running and the last covers every upload."""
        end = time.monotonic() + timeout
        while True:
            st = self.status(task)
            if st["state"] == "idle" and (st["trained_on"] or 0) >= st["demos"]:
                return st
            if st["state"] == "idle" and st["last_run"] and st["last_run"]["state"] == "failed":
                return st
            if time.monotonic() > end:
                raise ServerError(f"task '{task}': training still {st['state']} after "
                                  f"{timeout:.0f} s")
            time.sleep(poll)

    def policy_url(self, task: str) -> str:
        return f"{self.server}/v1/tasks/{_q(task)}/policy"


def _q(name: str) -> str:
    return urllib.parse.quote(name, safe="")


def push(client: Client, task: str, paths: Iterable[str | Path]) -> list[tuple[Path, dict]]:
    """Upload every demonstration file under ``paths`` (files or folders)."""
    from ..demos.format import iter_files
    out = []
    for p in paths:
        for f in iter_files(p):
            try:
                text = read_bytes(f, MAX_FILE_BYTES, "demonstration").decode("utf-8")
            except UnicodeDecodeError:
                raise DataError(f"{f}: not a text file") from None
            try:
                out.append((f, client.upload(task, text)))
            except ServerError as e:
                e.message = f"{f}: {e.message}"
                raise
    return out


def split_task_url(url: str) -> tuple[str, str]:
    """``http://host:port/v1/tasks/NAME[/policy]`` -> (server URL, task name)."""
    base = _base(url)
    u = urllib.parse.urlsplit(base)
    m = _TASK_URL.match(u.path)
    if not m:
        raise UsageError(f"'{url}' names no task: use SERVER/v1/tasks/NAME/policy, e.g. "
                         "http://127.0.0.1:8765/v1/tasks/reach/policy")
    task = urllib.parse.unquote(m["task"])
    if not TASK_NAME.match(task):
        raise UsageError(f"'{url}': '{task}' is not a task name (letters, digits, '_', '.', "
                         "'-'; at most 64, starting with a letter or '_')")
    return f"{u.scheme}://{u.netloc}{m['prefix']}", task


def fetch_policy(url: str, program, token: str | None = None, client: Client | None = None,
                 warn: Callable[[str], None] | None = None):
    """The policy a server serves for a task, loaded (and checked) like a policy file.

    ``url`` is ``SERVER/v1/tasks/NAME/policy``; the token comes from ``HSL_TOKEN`` unless given.
    ``warn`` is told when the policy still has holes that did not validate (the caller
    decides how a person hears of it; a library does not print).
    """
    from ..learn import Policy
    server, task = split_task_url(url)
    client = client or Client(server, token_from(token))
    reply = client.policy_bytes(task)
    if reply.headers.get("x-hsl-all-learned") == "false" and warn is not None:
        warn(f"the policy of task '{task}' (version "
             f"{reply.headers.get('x-hsl-policy-version', '?')}) has holes that did not "
             "validate yet")
    with tempfile.TemporaryDirectory(prefix="hsl-fetch-") as tmp:
        path = Path(tmp) / "policy.json"  # a fixed name: nothing the server says picks a path
        path.write_bytes(reply.body)
        try:
            return Policy.load(path, program)
        except DataError as e:
            raise DataError(e.message.replace(str(path), f"policy from {url}")) from None
