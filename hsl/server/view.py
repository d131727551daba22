"""GET /v1/view: the `hsl view` page of the calling token's project.

Its tasks, each with its latest demonstrations (timeline and comparison) and the per-skill
status of its last training (learning view), in the same self-contained page `hsl view`
writes from files.  Behind the same tokens as the rest of the API (read scope); `hsl view
--server URL` fetches it with the token and opens it locally, so no token is ever put in a
URL or a browser's history.
"""

from __future__ import annotations

import sqlite3
from typing import Annotated

from fastapi import APIRouter, Depends, Query, Request
from fastapi.responses import HTMLResponse
from fastapi.security import HTTPAuthorizationCredentials, HTTPBearer

from ..errors import DataError
from ..view.learning import skill_row
from ..view.page import render
from ..view.runs import run_json
from . import db, demos, store
from . import models as M
from .auth import Principal

MAX_DEMO_BYTES = 64 * 1024 * 1024  # all demonstrations on one page, together

router = APIRouter()
_bearer = HTTPBearer(auto_error=False, description="an API token from `hsl token create`")
_REFUSALS = {401: "no valid API token", 404: "no such task (or not in the token's project)",
             422: "malformed request", 503: "the database is busy; retry"}


def _principal(request: Request,
               _: Annotated[HTTPAuthorizationCredentials | None, Depends(_bearer)]) -> Principal:
    return request.state.principal  # set by the Authenticate middleware


def _task_part(con: sqlite3.Connection, row: sqlite3.Row, n_demos: int, budget: list[int]):
    """One task's runs, report and summary line for the page."""
    status = store.status(con, row)
    runs = []
    found = con.execute("SELECT number, content FROM demos WHERE task_id=? ORDER BY number "
                        "DESC LIMIT ?", (row["id"], n_demos)).fetchall()
    for number, content in reversed(found):
        if len(content) > budget[0]:
            break
        budget[0] -= len(content)
        where = f"{row['name']} #{number}"
        try:
            header, steps = demos.parse(bytes(content).decode("utf-8"), where)
        except (DataError, UnicodeDecodeError):
            continue  # checked when uploaded; a row that no longer parses is not shown
        runs.append(run_json(where, header, steps, None, f"demonstration {number} of "
                             f"task {row['name']}"))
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
    con = db.connect(request.app.state.db_path)
    try:
        rows = [store.task_row(con, p, task)] if task else con.execute(
            "SELECT * FROM tasks WHERE project_id=? ORDER BY name", (p.project_id,)).fetchall()
        data = {"runs": [], "reports": [], "curves": [], "tasks": [], "notes": []}
        budget = [MAX_DEMO_BYTES]
        for row in rows:
            runs, report, summary = _task_part(con, row, demos_, budget)
            data["runs"] += runs
            data["reports"].append(report)
            data["tasks"].append(summary)
    finally:
        con.close()
    title = f"project {p.project}" + (f", task {task}" if task else "")
    return HTMLResponse(render(data, title), headers={"Cache-Control": "no-store"})
