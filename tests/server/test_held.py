"""What the audit found holding, kept: every endpoint refuses every kind of bad credentials
with 401, and oversized bodies get 413 however they are sent."""

from __future__ import annotations

import socket

import pytest
from live_server import raw, server_fixture

from hsl.server import auth, db


api = server_fixture("--train-workers", "0", "--max-upload", "0.05", "--body-timeout", "2")


def _bad_credentials(api) -> dict[str, dict]:
    good = api.token("lab", "write")
    revoked = api.token("lab", "read")
    con = db.connect(api.db)
    try:
        auth.revoke(con, max(t.id for t in auth.listing(con)))
    finally:
        con.close()
    other = good[:-1] + ("A" if good[-1] != "A" else "B")
    bearer = lambda v: {"Authorization": v}  # noqa: E731
    return {
        "none": {}, "empty": bearer(""), "scheme only": bearer("Bearer"),
        "scheme and spaces": bearer("Bearer    "), "basic": bearer(f"Basic {good}"),
        "no scheme": bearer(good), "unknown": bearer("Bearer hsl_" + "A" * 43),
        "one character changed": bearer(f"Bearer {other}"),
        "truncated": bearer(f"Bearer {good[:-1]}"), "extended": bearer(f"Bearer {good}x"),
        "revoked": bearer(f"Bearer {revoked}"), "no prefix": bearer(f"Bearer {good[4:]}"),
        "huge": bearer("Bearer " + "A" * 20_000), "not latin-1 text": bearer("Bearer \xff\xfe"),
    }


def test_every_endpoint_refuses_every_kind_of_bad_credentials(api):
    spec = raw(api, "GET", "/openapi.json")[1]
    operations = [(m.upper(), p.replace("{task}", "reach").replace("{other}", "other")
                   .replace("{number}", "1"))
                  for p, item in spec["paths"].items() for m in item if p != "/v1/health"]
    assert len(operations) == 17  # all but /v1/health
    kinds = _bad_credentials(api)
    assert len(kinds) == 14
    for method, path in operations:
        for kind, headers in kinds.items():
            data = b"{}" if method in ("POST", "PUT") else None
            status, body, h = raw(api, method, path, data=data,
                                  headers={**headers, "Content-Type": "application/json"})
            assert status == 401, (method, path, kind, status)
            assert body["error"] == "unauthorized" and h["www-authenticate"].startswith("Bearer")


def _post(api, token: str, head: str, body: bytes) -> bytes:
    with socket.create_connection(("127.0.0.1", api.port), timeout=30) as s:
        s.sendall(f"POST /v1/tasks/reach/demos HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer "
                  f"{token}\r\nContent-Type: application/json\r\n{head}\r\n".encode() + body)
        out = b""
        while chunk := s.recv(65536):
            out += chunk
    return out


@pytest.mark.parametrize("how", ["declared", "chunked", "chunked, no end"])
def test_oversized_bodies_get_413_however_they_are_sent(api, how):
    token = api.token("lab", "write")
    big = b'{"content": "' + b"x" * 200_000 + b'"}'
    if how == "declared":
        answer = _post(api, token, f"Content-Length: {len(big)}\r\n", big)
    else:
        chunks = b"".join(b"%x\r\n%s\r\n" % (len(big[i:i + 8192]), big[i:i + 8192])
                          for i in range(0, len(big), 8192))
        end = b"0\r\n\r\n" if how == "chunked" else b""
        answer = _post(api, token, "Transfer-Encoding: chunked\r\n", chunks + end)
    assert answer.startswith(b"HTTP/1.1 413"), answer[:200]
    assert b'"too_large"' in answer
