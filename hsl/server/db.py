"""The server's SQLite store: schema, connections (WAL, synchronous=FULL) and transactions."""

from __future__ import annotations

import sqlite3
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from ..errors import UsageError

SCHEMA_VERSION = 1

SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS projects (
    id INTEGER PRIMARY KEY, name TEXT NOT NULL UNIQUE, created REAL NOT NULL);
CREATE TABLE IF NOT EXISTS tokens (
    id INTEGER PRIMARY KEY,
    project_id INTEGER NOT NULL REFERENCES projects(id),
    digest TEXT NOT NULL UNIQUE,
    scope TEXT NOT NULL CHECK (scope IN ('read', 'write')),
    label TEXT NOT NULL DEFAULT '',
    created REAL NOT NULL,
    revoked REAL);
CREATE TABLE IF NOT EXISTS tasks (
    id INTEGER PRIMARY KEY,
    project_id INTEGER NOT NULL REFERENCES projects(id),
    name TEXT NOT NULL,
    program_task TEXT NOT NULL,
    sketch TEXT NOT NULL,
    sketch_name TEXT NOT NULL,
    program TEXT NOT NULL,
    robot TEXT,
    signatures TEXT NOT NULL,
    signature_hash TEXT NOT NULL,
    skills TEXT NOT NULL,
    folds INTEGER NOT NULL,
    seed INTEGER NOT NULL,
    created REAL NOT NULL,
    updated REAL NOT NULL,
    modules TEXT NOT NULL DEFAULT '{}',
    UNIQUE (project_id, name));
CREATE TABLE IF NOT EXISTS links (
    task_id INTEGER NOT NULL REFERENCES tasks(id),
    related_id INTEGER NOT NULL REFERENCES tasks(id),
    created REAL NOT NULL,
    PRIMARY KEY (task_id, related_id),
    CHECK (task_id != related_id));
CREATE TABLE IF NOT EXISTS demos (
    id INTEGER PRIMARY KEY,
    task_id INTEGER NOT NULL REFERENCES tasks(id),
    number INTEGER NOT NULL,
    digest TEXT NOT NULL,
    content BLOB NOT NULL,
    size INTEGER NOT NULL,
    steps INTEGER NOT NULL,
    seed INTEGER,
    success INTEGER,
    teacher TEXT,
    created REAL NOT NULL,
    UNIQUE (task_id, digest),
    UNIQUE (task_id, number));
CREATE TABLE IF NOT EXISTS runs (
    id INTEGER PRIMARY KEY,
    task_id INTEGER NOT NULL REFERENCES tasks(id),
    state TEXT NOT NULL CHECK (state IN ('queued', 'running', 'done', 'failed')),
    reason TEXT NOT NULL DEFAULT '',
    requested REAL NOT NULL,
    started REAL,
    finished REAL,
    demos INTEGER,
    past_demos INTEGER,
    worker TEXT,
    error TEXT,
    reports TEXT,
    all_learned INTEGER,
    policy_version INTEGER);
CREATE INDEX IF NOT EXISTS runs_by_task ON runs (task_id, id);
CREATE INDEX IF NOT EXISTS runs_by_state ON runs (state, id);
CREATE TABLE IF NOT EXISTS removed (
    task_id INTEGER NOT NULL REFERENCES tasks(id),
    number INTEGER NOT NULL,
    digest TEXT NOT NULL,
    removed REAL NOT NULL,
    PRIMARY KEY (task_id, number));
CREATE TABLE IF NOT EXISTS policies (
    id INTEGER PRIMARY KEY,
    task_id INTEGER NOT NULL REFERENCES tasks(id),
    version INTEGER NOT NULL,
    etag TEXT NOT NULL,
    content BLOB NOT NULL,
    run_id INTEGER NOT NULL REFERENCES runs(id),
    demos INTEGER NOT NULL,
    all_learned INTEGER NOT NULL,
    created REAL NOT NULL,
    UNIQUE (task_id, version));
"""


class Connection(sqlite3.Connection):
    """A connection that may share a lock with the others of its process (see :func:`write`)."""

    write_lock: threading.Lock | None = None


def connect(path: str | Path, write_lock: threading.Lock | None = None) -> Connection:
    """A connection in autocommit mode; callers group writes with :func:`write`.

    Connections given the same ``write_lock`` queue for it before writing: SQLite's own wait
    for a busy database sleeps in growing steps and gives many concurrent writers a long tail
    of latency; a lock hands the database over as soon as it is free.
    """
    try:
        con = sqlite3.connect(str(path), timeout=30.0, isolation_level=None,
                              check_same_thread=False, factory=Connection)
    except sqlite3.OperationalError as e:
        raise UsageError(f"{path}: cannot open the database ({e})") from None
    con.write_lock = write_lock
    con.row_factory = sqlite3.Row
    try:
        # FULL: a commit is on disk before the client hears "stored" (WAL alone is not enough).
        con.execute("PRAGMA synchronous=FULL")
        con.execute("PRAGMA foreign_keys=ON")
        con.execute("PRAGMA busy_timeout=30000")
    except sqlite3.DatabaseError as e:
        con.close()
        raise UsageError(f"{path}: not an hsl server database ({e})") from None
    return con


def init(path: str | Path) -> None:
    """Create (or check) the database at ``path``; safe to call on every start."""
    p = Path(path)
    if p.parent and not p.parent.exists():
        raise UsageError(f"{path}: the folder {p.parent} does not exist")
    con = connect(p)
    try:
        try:
            mode = con.execute("PRAGMA journal_mode=WAL").fetchone()[0]
        except sqlite3.DatabaseError as e:
            raise UsageError(f"{path}: not an hsl server database ({e})") from None
        if mode.lower() != "wal":
            raise UsageError(f"{path}: the file system does not support SQLite's WAL mode")
        with write(con):
            # Statement by statement: executescript() would commit in the middle.
            for stmt in SCHEMA.split(";"):
                if stmt.strip():
                    con.execute(stmt)
            _add_columns(con)
            row = con.execute("SELECT value FROM meta WHERE key='schema'").fetchone()
            if row is None:
                con.execute("INSERT INTO meta VALUES ('schema', ?)", (str(SCHEMA_VERSION),))
            elif row[0] != str(SCHEMA_VERSION):
                raise UsageError(f"{path}: database schema {row[0]} is not supported (this "
                                 f"hsl uses schema {SCHEMA_VERSION})")
    except sqlite3.DatabaseError as e:
        raise UsageError(f"{path}: not an hsl server database ({e})") from None
    finally:
        con.close()


# Columns added to schema 1 since its first release: (table, column, declaration)
ADDED = (("tasks", "modules", "TEXT NOT NULL DEFAULT '{}'"),
         # the policy's rollout on held-out seeds (JSON), hsl.server.worker.verify
         ("runs", "verified", "TEXT"))


def _add_columns(con: sqlite3.Connection) -> None:
    """Give a database made by an earlier hsl the columns added since (with their defaults)."""
    for table, column, decl in ADDED:
        have = {r[1] for r in con.execute(f"PRAGMA table_info({table})")}
        if column not in have:
            con.execute(f"ALTER TABLE {table} ADD COLUMN {column} {decl}")


@contextmanager
def write(con: sqlite3.Connection) -> Iterator[sqlite3.Connection]:
    """One write transaction, taken eagerly so that two writers never deadlock on upgrade."""
    lock = getattr(con, "write_lock", None)
    if lock is not None:
        lock.acquire()
    try:
        con.execute("BEGIN IMMEDIATE")
        try:
            yield con
        except BaseException:
            con.execute("ROLLBACK")
            raise
        con.execute("COMMIT")
    finally:
        if lock is not None:
            lock.release()


def inserted_id(cur: sqlite3.Cursor) -> int:
    """The id of the row an INSERT on ``cur`` made (sqlite sets it for every INSERT)."""
    row_id = cur.lastrowid
    if row_id is None:
        raise RuntimeError("the statement inserted no row")
    return row_id


def now() -> float:
    return time.time()


def integrity(con: sqlite3.Connection) -> str:
    return con.execute("PRAGMA integrity_check").fetchone()[0]
