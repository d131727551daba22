"""What the API does to the store: tasks, links, demonstrations, policies (one transaction each)."""

from __future__ import annotations

import json
import sqlite3
from dataclasses import dataclass
from typing import Any

from ..check import check_source
from ..check.program import Program
from ..errors import HslCheckError, HslError, HslSyntaxError
from ..signature import SkillSig, diff_signatures, program_hash
from . import db, demos
from .auth import Principal


class Refused(HslError):
    """A request the server turns down; ``status`` is the HTTP status it answers with."""

    def __init__(self, status: int, code: str, message: str, diagnostics=()):
        super().__init__(message)
        self.status, self.code, self.rendered = status, code, list(diagnostics)


@dataclass(frozen=True)
class Limits:
    """Bounds that keep one client from exhausting the server."""

    max_body: int = 16 * 1024 * 1024  # bytes of one request body (a demonstration)
    max_tasks: int = 1000  # per project
    max_demos: int = 100_000  # per task
    max_links: int = 64  # per task
    max_page: int = 1000  # demonstrations listed per request
    header_timeout: float = 10.0  # seconds for a request's headers
    body_timeout: float = 30.0  # seconds without a byte of a request body
    max_pending: int = 32  # connections of one client address still sending headers


def not_found(what: str) -> Refused:
    return Refused(404, "not_found", what)


# ------------------------------------------------------------------------------- tasks


def check_sketch(text: str, sketch_name: str, modules: dict[str, str]) -> Program:
    """The checked program of a sketch sent to the server with its modules (by name): its
    imports are those modules and nothing on the server's disk; each diagnostic is shown
    under the line of its own file."""
    try:
        return check_source(text, sketch_name, sent=modules)
    except HslCheckError as e:
        sources = {**e.sources, sketch_name: text}
        raise Refused(422, "invalid_sketch", _scrub(e.message),
                      [_scrub(d.render(sources.get(d.path))) for d in e.diagnostics]) from None
    except HslSyntaxError as e:
        raise Refused(422, "invalid_sketch", e.message,
                      [d.render(text) for d in e.diagnostics]) from None
    except RecursionError:
        raise Refused(422, "invalid_sketch", f"{sketch_name}: nested too deeply") from None
    except HslError as e:
        raise Refused(422, "invalid_sketch", _scrub(e.message)) from None


def _scrub(text: str) -> str:
    """A message without the server's own folders (its robots' and its working folder), which
    a robot's manifest error would otherwise name."""
    from pathlib import Path

    from ..robot import search_path
    for folder, shown in [*((str(p), "<robot folder>") for p in search_path()),
                          (str(Path.cwd()), "<server folder>")]:
        if len(folder) > 1:
            text = text.replace(folder, shown)
    return text


def task_row(con: sqlite3.Connection, p: Principal, name: str) -> sqlite3.Row:
    """The task ``name`` of the caller's project; 404 whether it is missing or someone else's."""
    row = con.execute("SELECT * FROM tasks WHERE project_id=? AND name=?",
                      (p.project_id, name)).fetchone()
    if row is None:
        raise not_found(f"no task '{name}'")
    return row


def signatures(row: sqlite3.Row) -> dict[str, SkillSig]:
    return {k: SkillSig.from_json(v) for k, v in json.loads(row["signatures"]).items()}


def register(con: sqlite3.Connection, p: Principal, name: str, body, limits: Limits
             ) -> tuple[sqlite3.Row, bool]:
    """Create the task, or update it when nothing already stored would be invalidated."""
    sketch_name = body.sketch_name or f"{body.program_task or name}.hsl"
    program = check_sketch(body.sketch, sketch_name, body.modules)
    modules = json.dumps(body.modules, sort_keys=True)
    program_task = body.program_task or name
    if program_task not in program.tasks:
        raise Refused(422, "invalid_sketch", f"{sketch_name} has no task '{program_task}' "
                      f"(tasks: {', '.join(program.tasks) or 'none'}); pass program_task")
    sigs = program.signatures
    sig_json = json.dumps({k: v.to_json() for k, v in sorted(sigs.items())}, sort_keys=True)
    skills = json.dumps(skill_summary(program))
    t = db.now()
    with db.write(con):
        old = con.execute("SELECT * FROM tasks WHERE project_id=? AND name=?",
                          (p.project_id, name)).fetchone()
        if old is None:
            n = con.execute("SELECT COUNT(*) FROM tasks WHERE project_id=?",
                            (p.project_id,)).fetchone()[0]
            if n >= limits.max_tasks:
                raise Refused(409, "limit", f"the project has {n} tasks, the most allowed")
            cur = con.execute(
                "INSERT INTO tasks (project_id, name, program_task, sketch, sketch_name, "
                "program, robot, signatures, signature_hash, skills, folds, seed, created, updated, "
                "modules) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)",
                (p.project_id, name, program_task, body.sketch, sketch_name, program.name,
                 program.robot, sig_json, program_hash(sigs), skills, body.folds, body.seed,
                 t, t, modules))
            task_id, created = db.inserted_id(cur), True
        else:
            task_id, created = old["id"], False
            _check_update(con, old, program_task, sigs)
            changed = (old["sketch"], old["sketch_name"], old["folds"], old["seed"],
                       old["modules"]) != (body.sketch, sketch_name, body.folds, body.seed,
                                           modules)
            if changed:
                con.execute("UPDATE tasks SET sketch=?, sketch_name=?, program=?, robot=?, "
                            "signatures=?, signature_hash=?, skills=?, folds=?, seed=?, updated=?, "
                            "modules=? WHERE id=?",
                            (body.sketch, sketch_name, program.name, program.robot, sig_json,
                             program_hash(sigs), skills, body.folds, body.seed, t, modules,
                             task_id))
                queue_training(con, task_id, "sketch updated", only_if_demos=True)
        if body.related is not None:
            _set_links(con, p, task_id, name, body.related, limits)
    return con.execute("SELECT * FROM tasks WHERE id=?", (task_id,)).fetchone(), created


def _check_update(con, old: sqlite3.Row, program_task: str, sigs: dict[str, SkillSig]) -> None:
    has_demos = con.execute("SELECT 1 FROM demos WHERE task_id=? LIMIT 1",
                            (old["id"],)).fetchone()
    if not has_demos:
        return
    if program_task != old["program_task"]:
        raise Refused(409, "conflict", f"task '{old['name']}' learns sketch task "
                      f"'{old['program_task']}' and has demonstrations; register a new task")
    problems = diff_signatures(signatures(old), sigs)
    if problems:
        raise Refused(409, "conflict", f"task '{old['name']}' has demonstrations recorded "
                      "with its sketch, and the new sketch differs: " + "; ".join(problems)
                      + "; register it as a new task (and link this one as related)")


def _set_links(con, p: Principal, task_id: int, name: str, related: list[str],
               limits: Limits) -> None:
    if len(set(related)) > limits.max_links:
        raise Refused(422, "invalid", f"at most {limits.max_links} related tasks")
    wanted = set()
    for r in related:
        wanted.add(_link_target(con, p, task_id, name, r))
    have = {row[0] for row in con.execute("SELECT related_id FROM links WHERE task_id=?",
                                          (task_id,))}
    for rid in have - wanted:
        con.execute("DELETE FROM links WHERE task_id=? AND related_id=?", (task_id, rid))
    for rid in wanted - have:
        con.execute("INSERT INTO links VALUES (?,?,?)", (task_id, rid, db.now()))
    if have != wanted:
        queue_training(con, task_id, "related tasks changed", only_if_demos=True)


def _link_target(con, p: Principal, task_id: int, name: str, other: str) -> int:
    if other == name:
        raise Refused(422, "invalid", f"task '{name}' cannot be related to itself")
    row = con.execute("SELECT id FROM tasks WHERE project_id=? AND name=?",
                      (p.project_id, other)).fetchone()
    if row is None:
        raise Refused(422, "invalid", f"no task '{other}' to relate '{name}' to")
    return row[0]


def link(con, p: Principal, name: str, other: str, limits: Limits) -> bool:
    """Let ``name`` reuse the demonstrations of ``other``; True when the link is new."""
    with db.write(con):
        task = task_row(con, p, name)
        rid = _link_target(con, p, task["id"], name, other)
        if con.execute("SELECT 1 FROM links WHERE task_id=? AND related_id=?",
                       (task["id"], rid)).fetchone():
            return False
        n = con.execute("SELECT COUNT(*) FROM links WHERE task_id=?", (task["id"],)).fetchone()[0]
        if n >= limits.max_links:
            raise Refused(409, "limit", f"task '{name}' has {n} related tasks, the most allowed")
        con.execute("INSERT INTO links VALUES (?,?,?)", (task["id"], rid, db.now()))
        queue_training(con, task["id"], f"related task '{other}' linked", only_if_demos=True)
    return True


def unlink(con, p: Principal, name: str, other: str) -> None:
    with db.write(con):
        task = task_row(con, p, name)
        row = con.execute("SELECT l.related_id FROM links l JOIN tasks t ON t.id = l.related_id "
                          "WHERE l.task_id=? AND t.name=?", (task["id"], other)).fetchone()
        if row is None:
            raise not_found(f"task '{name}' is not related to '{other}'")
        con.execute("DELETE FROM links WHERE task_id=? AND related_id=?", (task["id"], row[0]))
        queue_training(con, task["id"], f"related task '{other}' unlinked", only_if_demos=True)


def links(con, task: sqlite3.Row) -> list[dict[str, Any]]:
    mine = signatures(task)
    out = []
    for r in con.execute("SELECT t.* FROM links l JOIN tasks t ON t.id = l.related_id "
                         "WHERE l.task_id=? ORDER BY t.name", (task["id"],)).fetchall():
        theirs = signatures(r)
        both = sorted(set(mine) & set(theirs))
        out.append({"task": task["name"], "related": r["name"],
                    "shared_skills": [s for s in both if mine[s].hash == theirs[s].hash],
                    "differing_skills": [s for s in both if mine[s].hash != theirs[s].hash]})
    return out


def skill_summary(program: Program) -> list[dict[str, Any]]:
    return [{"name": n, "hole": s.is_hole, "model": _model_text(s),
             "signature_hash": s.sig.hash} for n, s in program.skills.items()]


def task_json(con, task: sqlite3.Row) -> dict[str, Any]:
    skills = json.loads(task["skills"])
    related = [r[0] for r in con.execute(
        "SELECT t.name FROM links l JOIN tasks t ON t.id = l.related_id WHERE l.task_id=? "
        "ORDER BY t.name", (task["id"],))]
    n = con.execute("SELECT COUNT(*) FROM demos WHERE task_id=?", (task["id"],)).fetchone()[0]
    pv = con.execute("SELECT MAX(version) FROM policies WHERE task_id=?",
                     (task["id"],)).fetchone()[0]
    return {"name": task["name"], "program": task["program"],
            "program_task": task["program_task"], "sketch_name": task["sketch_name"],
            "robot": task["robot"], "signature_hash": task["signature_hash"], "skills": skills,
            "related": related, "demos": n, "policy_version": pv, "folds": task["folds"],
            "seed": task["seed"], "created": task["created"], "updated": task["updated"]}


def _model_text(s) -> str:
    return s.spec.text  # resolved by the checker (hsl.modelspec needs no scikit-learn)


# ------------------------------------------------------------------------- demonstrations


def upload(con, p: Principal, name: str, text: str, limits: Limits) -> tuple[dict, bool]:
    """Store one demonstration whole, or refuse it; a repeated upload returns the first."""
    task = task_row(con, p, name)
    try:
        up = demos.check(text, signatures(task), task["program_task"], task["robot"])
    except HslError as e:
        raise Refused(422, "invalid_demonstration", e.message) from None
    outcome = up.header.outcome or {}
    success = outcome.get("success")
    success = int(bool(success)) if isinstance(success, bool) else None
    with db.write(con):
        old = con.execute("SELECT * FROM demos WHERE task_id=? AND digest=?",
                          (task["id"], up.digest)).fetchone()
        if old is not None:
            return demo_json(old, duplicate=True), False
        # Numbers are never reused, also after a removal: runs name demonstrations by them.
        last = con.execute("SELECT MAX(COALESCE((SELECT MAX(number) FROM demos WHERE "
                           "task_id=?1), 0), COALESCE((SELECT MAX(number) FROM removed WHERE "
                           "task_id=?1), 0))", (task["id"],)).fetchone()[0]
        if last >= limits.max_demos:
            raise Refused(409, "limit", f"task '{name}' has {last} demonstrations, the most "
                          "allowed")
        con.execute("INSERT INTO demos (task_id, number, digest, content, size, steps, seed, "
                    "success, teacher, created) VALUES (?,?,?,?,?,?,?,?,?,?)",
                    (task["id"], last + 1, up.digest, text.encode("utf-8"), up.size,
                     len(up.steps), up.header.seed, success,
                     None if up.header.teacher is None else str(up.header.teacher), db.now()))
        queue_training(con, task["id"], f"demonstration {last + 1} uploaded")
        row = con.execute("SELECT * FROM demos WHERE task_id=? AND number=?",
                          (task["id"], last + 1)).fetchone()
    return demo_json(row), True


def remove_demo(con, p: Principal, name: str, number: int) -> None:
    """Delete one demonstration for good (its number is not given out again) and retrain."""
    with db.write(con):
        task = task_row(con, p, name)
        row = con.execute("SELECT digest FROM demos WHERE task_id=? AND number=?",
                          (task["id"], number)).fetchone()
        if row is None:
            raise not_found(f"task '{name}' has no demonstration {number}")
        con.execute("DELETE FROM demos WHERE task_id=? AND number=?", (task["id"], number))
        con.execute("INSERT INTO removed VALUES (?,?,?,?)", (task["id"], number, row[0], db.now()))
        queue_training(con, task["id"], f"demonstration {number} removed", only_if_demos=True)


def demo_json(row: sqlite3.Row, duplicate: bool = False) -> dict[str, Any]:
    return {"number": row["number"], "digest": row["digest"], "duplicate": duplicate,
            "steps": row["steps"], "size": row["size"], "seed": row["seed"],
            "success": None if row["success"] is None else bool(row["success"]),
            "teacher": row["teacher"], "created": row["created"]}


def demo_list(con, task: sqlite3.Row, offset: int, limit: int) -> dict[str, Any]:
    total = con.execute("SELECT COUNT(*) FROM demos WHERE task_id=?", (task["id"],)).fetchone()[0]
    rows = con.execute("SELECT id, task_id, number, digest, size, steps, seed, success, "
                       "teacher, created FROM demos WHERE task_id=? ORDER BY number "
                       "LIMIT ? OFFSET ?", (task["id"], limit, offset)).fetchall()
    return {"demos": [demo_json(r) for r in rows], "total": total, "offset": offset,
            "limit": limit}


def demo_content(con, task: sqlite3.Row, number: int) -> bytes:
    row = con.execute("SELECT content FROM demos WHERE task_id=? AND number=?",
                      (task["id"], number)).fetchone()
    if row is None:
        raise not_found(f"task '{task['name']}' has no demonstration {number}")
    return bytes(row[0])


# ------------------------------------------------------------------------------- training


def queue_training(con, task_id: int, reason: str, only_if_demos: bool = False) -> None:
    """Ask for a (re)training; requests made while one is queued join it.  Call in a write."""
    if only_if_demos and not con.execute("SELECT 1 FROM demos WHERE task_id=? LIMIT 1",
                                         (task_id,)).fetchone():
        return
    if con.execute("SELECT 1 FROM runs WHERE task_id=? AND state='queued'",
                   (task_id,)).fetchone():
        return
    con.execute("INSERT INTO runs (task_id, state, reason, requested) VALUES (?, 'queued', ?, ?)",
                (task_id, reason, db.now()))


def request_training(con, p: Principal, name: str) -> sqlite3.Row:
    with db.write(con):
        task = task_row(con, p, name)
        if not con.execute("SELECT 1 FROM demos WHERE task_id=? LIMIT 1",
                           (task["id"],)).fetchone():
            raise Refused(409, "no_demonstrations", f"task '{name}' has no demonstrations yet")
        queue_training(con, task["id"], "requested")
        return con.execute("SELECT * FROM runs WHERE task_id=? AND state='queued'",
                           (task["id"],)).fetchone()


def run_json(row: sqlite3.Row) -> dict[str, Any]:
    return {"id": row["id"], "state": row["state"], "reason": row["reason"],
            "requested": row["requested"], "started": row["started"],
            "finished": row["finished"], "demos": row["demos"],
            "past_demos": row["past_demos"], "error": row["error"],
            "all_learned": None if row["all_learned"] is None else bool(row["all_learned"]),
            "policy_version": row["policy_version"]}


def runs(con, task: sqlite3.Row, limit: int = 20) -> list[dict[str, Any]]:
    rows = con.execute("SELECT * FROM runs WHERE task_id=? ORDER BY id DESC LIMIT ?",
                       (task["id"], limit)).fetchall()
    return [run_json(r) for r in rows]


def status(con, task: sqlite3.Row) -> dict[str, Any]:
    tid = task["id"]
    n = con.execute("SELECT COUNT(*) FROM demos WHERE task_id=?", (tid,)).fetchone()[0]
    states = {r[0] for r in con.execute("SELECT state FROM runs WHERE task_id=? AND state IN "
                                        "('queued', 'running')", (tid,))}
    state = "running" if "running" in states else "queued" if "queued" in states else "idle"
    last = con.execute("SELECT * FROM runs WHERE task_id=? AND state IN ('done', 'failed') "
                       "ORDER BY id DESC LIMIT 1", (tid,)).fetchone()
    done = con.execute("SELECT * FROM runs WHERE task_id=? AND state='done' ORDER BY id DESC "
                       "LIMIT 1", (tid,)).fetchone()
    skills = [_skill_status(r) for r in json.loads(done["reports"] or "[]")] if done else []
    pol = policy_meta(con, tid)
    failed = last is not None and last["state"] == "failed"
    return {"task": task["name"], "demos": n, "state": state,
            # A failed latest run learned nothing: what the run before it learned is no
            # longer the task's state (its data changed since), whatever the policy says.
            "all_learned": bool(done and done["all_learned"]) and not failed,
            "all_skills_learned": bool(skills) and all(s["learned"] for s in skills)
            and not failed,
            "trained_on": done["demos"] if done else None,
            # the policy rolled out on held-out seeds after training (None: not every hole
            # validated, or trained before the server verified)
            "verified": json.loads(done["verified"]) if done and done["verified"] else None,
            "last_run": run_json(last) if last else None, "policy": pol, "skills": skills}


def _skill_status(r: dict) -> dict[str, Any]:
    cols = [{"name": c["name"], "rmse": c["rmse"], "tolerance": c["tolerance"],
             "unit": c.get("unit", ""), "within": c["rmse"] <= c["tolerance"]}
            for c in r.get("columns", ())]
    return {"skill": r["skill"], "hole": bool(r.get("hole")), "learned": bool(r["validated"]),
            "family": r.get("family"), "mode": r.get("mode"),
            "new_demos": int(r.get("new_demos") or 0),
            "past_demos": int(r.get("past_demos") or 0), "op_accuracy": r.get("op_accuracy"),
            "columns": cols, "reason": r.get("reason", "")}


def policy_meta(con, task_id: int) -> dict[str, Any] | None:
    row = con.execute("SELECT version, etag, length(content) AS size, demos, all_learned, "
                      "run_id, created FROM policies WHERE task_id=? ORDER BY version DESC "
                      "LIMIT 1", (task_id,)).fetchone()
    if row is None:
        return None
    return {"version": row["version"], "etag": row["etag"], "size": row["size"],
            "demos": row["demos"], "all_learned": bool(row["all_learned"]),
            "run": row["run_id"], "created": row["created"]}


def policy(con, task: sqlite3.Row) -> tuple[dict[str, Any], bytes]:
    meta = policy_meta(con, task["id"])
    if meta is None:
        raise not_found(f"task '{task['name']}' has no learned policy yet")
    content = con.execute("SELECT content FROM policies WHERE task_id=? AND version=?",
                          (task["id"], meta["version"])).fetchone()[0]
    return meta, bytes(content)
