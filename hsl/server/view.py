"""GET /v1/view: the `hsl view` page of the calling token's project.

Its tasks, each with its latest demonstrations (timeline and comparison) and the per-skill
status of its last training (learning view), in the same self-contained page `hsl view`
writes from files.  Behind the same tokens as the rest of the API (read scope); `hsl view
--server URL` fetches it with the token and opens it locally, so no token is ever put in a
URL or a browser's history.

Its cost is bounded: a demonstration is parsed once and its run kept (:class:`RunCache`, by
its number and digest, within a byte budget), the page shows at most ``MAX_DEMO_BYTES`` of
stored demonstrations, and a token may have ``PER_TOKEN`` pages in the making at once (the
server ``MAX_PAGES``): another request meanwhile is answered 429, to retry.  The page's
Content-Security-Policy is also sent as a header.
"""

from __future__ import annotations

import sqlite3
import threading
from collections import OrderedDict
from contextlib import contextmanager
from typing import Annotated, Callable, Iterator

from fastapi import APIRouter, Depends, Query, Request
from fastapi.responses import HTMLResponse
from fastapi.security import HTTPAuthorizationCredentials, HTTPBearer

from ..errors import DataError
from ..view.learning import skill_row
from ..view.page import policy, render
from ..view.runs import run_json
from . import db, demos, store
from . import models as M
from .auth import Principal
from .store import Refused

MAX_DEMO_BYTES = 32 * 1024 * 1024  # all demonstrations on one page, together
CACHE_BYTES = 64 * 1024 * 1024  # stored bytes of the demonstrations whose runs are kept
PER_TOKEN = 1  # pages one token may have in the making at once
MAX_PAGES = 2  # pages the server makes at once, for every token together


class RunCache:
    """The page's run of each stored demonstration, made once: (task id, number, digest) ->
    run, least recently used dropped past ``max_bytes`` of the demonstrations' text."""

    def __init__(self, max_bytes: int = CACHE_BYTES):
        self.max_bytes, self.bytes, self.made = max_bytes, 0, 0
        self._runs: OrderedDict[tuple, tuple[int, dict | None]] = OrderedDict()
        self._lock = threading.Lock()

    def get(self, key: tuple, size: int, make: Callable[[], dict | None]) -> dict | None:
        with self._lock:
            if key in self._runs:
                self._runs.move_to_end(key)
                return self._runs[key][1]
        run = make()  # outside the lock: two pages may make one run twice, never wait
        with self._lock:
            self.made += 1
            if key not in self._runs and size <= self.max_bytes:
                self._runs[key] = (size, run)
                self.bytes += size
                while self.bytes > self.max_bytes:
                    self.bytes -= self._runs.popitem(last=False)[1][0]
        return run


class PageLimit:
    """How many pages are in the making, per token and in all; past a bound: 429."""

    def __init__(self, per_token: int = PER_TOKEN, total: int = MAX_PAGES):
        self.per_token, self.total = per_token, total
        self._busy: dict[int, int] = {}
        self._lock = threading.Lock()

    @contextmanager
    def hold(self, token_id: int) -> Iterator[None]:
        with self._lock:
            mine = self._busy.get(token_id, 0)
            if mine >= self.per_token or sum(self._busy.values()) >= self.total:
                raise Refused(429, "busy", f"{'this token' if mine else 'the server'} is "
                              "already making a page: retry when it is done")
            self._busy[token_id] = mine + 1
        try:
            yield
        finally:
            with self._lock:
                self._busy[token_id] -= 1
                if not self._busy[token_id]:
                    del self._busy[token_id]

router = APIRouter()
_bearer = HTTPBearer(auto_error=False, description="an API token from `hsl token create`")
_REFUSALS = {401: "no valid API token", 404: "no such task (or not in the token's project)",
             422: "malformed request", 429: "the token (or the server) is already making a "
             "page; retry", 503: "the database is busy; retry"}


def _principal(request: Request,
               _: Annotated[HTTPAuthorizationCredentials | None, Depends(_bearer)]) -> Principal:
    return request.state.principal  # set by the Authenticate middleware


def _run(content: bytes, where: str, what: str) -> dict | None:
    try:
        header, steps = demos.parse(bytes(content).decode("utf-8"), where)
    except (DataError, UnicodeDecodeError):
        return None  # checked when uploaded; a row that no longer parses is not shown
    return run_json(where, header, steps, None, what)


def _task_part(con: sqlite3.Connection, row: sqlite3.Row, n_demos: int, budget: list[int],
               cache: RunCache):
    """One task's runs, report and summary line for the page."""
    status = store.status(con, row)
    runs = []
    found = con.execute("SELECT number, digest, size FROM demos WHERE task_id=? ORDER BY "
                        "number DESC LIMIT ?", (row["id"], n_demos)).fetchall()
    for number, digest, size in reversed(found):
        if size > budget[0]:
            break
        budget[0] -= size
        where, what = f"{row['name']} #{number}", f"demonstration {number} of task {row['name']}"

        def make(number=number, where=where, what=what):
            content = con.execute("SELECT content FROM demos WHERE task_id=? AND number=?",
                                  (row["id"], number)).fetchone()
            return _run(content[0], where, what) if content else None
        run = cache.get((row["id"], number, digest), size, make)
        if run is not None:
            runs.append(run)
    skills = [skill_row(s) for s in status["skills"]]
    trained = status["trained_on"]
    report = {"name": f"{row['name']}: "
              + (f"trained on {trained} demonstrations" if trained is not None else
                 "not trained yet"), "skills": skills}
    task = {**store.task_json(con, row), "state": status["state"], "trained_on": trained,
            "all_learned": status["all_learned"], "skills": len(skills),
            "learned": sum(s["validated"] for s in skills), "shown": len(runs)}
    return runs, report, task


@router.get("/v1/view", response_class=HTMLResponse, tags=["view"],
            responses={200: {"content": {"text/html": {"schema": {"type": "string"}}},
                             "description": "the page, self-contained and offline"},
                       # Refusals are JSON like every other endpoint's (not the page's type).
                       **{c: {"description": d, "content": {"application/json": {
                           "schema": {"$ref": "#/components/schemas/ErrorBody"}}}}
                          for c, d in _REFUSALS.items()}})
def view_page(request: Request, p: Annotated[Principal, Depends(_principal)],
              task: Annotated[str | None, Query(pattern=M.NAME,
                                                description="only this task")] = None,
              demos_: Annotated[int, Query(alias="demos", ge=0, le=100, description=(
                  "the latest N demonstrations of each task"))] = 20):
    """The viewer's page of the project: tasks, demonstrations, per-skill training status."""
    state = request.app.state
    with state.view_limit.hold(p.token_id):
        page = _page(state.db_path, state.view_cache, p, task, demos_)
    return HTMLResponse(page, headers={"Cache-Control": "no-store",
                                       "Content-Security-Policy": policy()})


def _page(db_path: str, cache: RunCache, p: Principal, task: str | None, demos_: int) -> str:
    con = db.connect(db_path)
    try:
        rows = [store.task_row(con, p, task)] if task else con.execute(
            "SELECT * FROM tasks WHERE project_id=? ORDER BY name", (p.project_id,)).fetchall()
        data: dict[str, list] = {"runs": [], "reports": [], "curves": [], "tasks": [],
                                 "notes": []}
        budget = [MAX_DEMO_BYTES]
        for row in rows:
            runs, report, summary = _task_part(con, row, demos_, budget, cache)
            data["runs"] += runs
            data["reports"].append(report)
            data["tasks"].append(summary)
    finally:
        con.close()
    title = f"project {p.project}" + (f", task {task}" if task else "")
    return render(data, title)
