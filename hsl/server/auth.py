"""API tokens: 256 random bits shown once, stored as their SHA-256, bound to a project and a scope."""

from __future__ import annotations

import hashlib
import re
import secrets
import sqlite3
from dataclasses import dataclass

from ..errors import UsageError
from . import db

PREFIX = "hsl_"
SCOPES = ("read", "write")
PROJECT_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$")
# A token is the prefix plus 43 url-safe base64 characters; anything else is not looked up.
TOKEN_SHAPE = re.compile(r"^hsl_[A-Za-z0-9_-]{43}$")


@dataclass(frozen=True)
class Principal:
    """Who is calling: the project a token is bound to and what it may do there."""

    project_id: int
    project: str
    scope: str
    token_id: int

    def may(self, scope: str) -> bool:
        return scope == "read" or self.scope == "write"


@dataclass(frozen=True)
class TokenInfo:
    id: int
    project: str
    scope: str
    label: str
    created: float
    revoked: float | None


def digest(token: str) -> str:
    # A 256-bit random secret needs no salt or stretching: guessing it is the hard part.
    return hashlib.sha256(token.encode("utf-8")).hexdigest()


def new_token() -> str:
    return PREFIX + secrets.token_urlsafe(32)


def create(con: sqlite3.Connection, project: str, scope: str, label: str = "") -> tuple[str, int]:
    """A new token for ``project`` (created when missing); returns (token, token id)."""
    if not PROJECT_NAME.match(project):
        raise UsageError(f"project name '{project}' is not allowed (letters, digits, '_', "
                         "'.', '-'; at most 64, starting with a letter or digit)")
    if scope not in SCOPES:
        raise UsageError(f"scope must be read or write, got '{scope}'")
    token = new_token()
    with db.write(con):
        con.execute("INSERT OR IGNORE INTO projects (name, created) VALUES (?, ?)",
                    (project, db.now()))
        pid = con.execute("SELECT id FROM projects WHERE name=?", (project,)).fetchone()[0]
        cur = con.execute("INSERT INTO tokens (project_id, digest, scope, label, created) "
                          "VALUES (?, ?, ?, ?, ?)", (pid, digest(token), scope, label, db.now()))
    return token, db.inserted_id(cur)


def revoke(con: sqlite3.Connection, token_id: int) -> None:
    with db.write(con):
        cur = con.execute("UPDATE tokens SET revoked=? WHERE id=? AND revoked IS NULL",
                          (db.now(), token_id))
        if cur.rowcount == 0:
            exists = con.execute("SELECT 1 FROM tokens WHERE id=?", (token_id,)).fetchone()
            raise UsageError(f"token {token_id} is already revoked" if exists
                             else f"no token {token_id}")


def listing(con: sqlite3.Connection) -> list[TokenInfo]:
    rows = con.execute("SELECT t.id, p.name, t.scope, t.label, t.created, t.revoked "
                       "FROM tokens t JOIN projects p ON p.id = t.project_id ORDER BY t.id")
    return [TokenInfo(*r) for r in rows]


def authenticate(con: sqlite3.Connection, token: str) -> Principal | None:
    """The principal of a valid, unrevoked token; None for anything else."""
    if not TOKEN_SHAPE.match(token):
        return None
    row = con.execute("SELECT t.id, t.scope, p.id, p.name FROM tokens t "
                      "JOIN projects p ON p.id = t.project_id "
                      "WHERE t.digest=? AND t.revoked IS NULL", (digest(token),)).fetchone()
    if row is None:
        return None
    return Principal(project_id=row[2], project=row[3], scope=row[1], token_id=row[0])
