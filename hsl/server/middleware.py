"""ASGI layers in front of the API: token authentication and request body size limits."""

from __future__ import annotations

import json

import anyio

from . import auth, db

PUBLIC = ("/v1/health", "/openapi.json", "/docs", "/docs/oauth2-redirect", "/redoc")


async def _refuse(send, status: int, code: str, message: str, headers=()) -> None:
    # Closing: the client may still be sending a body nobody will read (uvicorn would keep
    # the connection open, taking whatever arrives, for as long as it keeps coming).
    body = json.dumps({"error": code, "message": message, "diagnostics": []}).encode()
    await send({"type": "http.response.start", "status": status,
                "headers": [(b"content-type", b"application/json"),
                            (b"content-length", str(len(body)).encode()),
                            (b"connection", b"close"), *headers]})
    await send({"type": "http.response.body", "body": body})


class Authenticate:
    """Every request but the public ones needs a valid token; 401 before anything else, so
    that nothing about the API's data (not even which names exist) reaches a stranger."""

    def __init__(self, app, db_path: str):
        self.app, self.db_path = app, db_path

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http" or scope["path"] in PUBLIC:
            return await self.app(scope, receive, send)
        token = None
        for k, v in scope["headers"]:
            if k == b"authorization":
                scheme, _, cred = v.decode("latin-1").partition(" ")
                if scheme.lower() == "bearer":
                    token = cred.strip()
        principal = None
        if token:
            principal = await anyio.to_thread.run_sync(self._lookup, token)
        if principal is None:
            return await _refuse(send, 401, "unauthorized",
                                 "a valid API token is needed (Authorization: Bearer TOKEN)",
                                 [(b"www-authenticate", b'Bearer realm="hsl"')])
        scope.setdefault("state", {})["principal"] = principal
        return await self.app(scope, receive, send)

    def _lookup(self, token: str):
        con = db.connect(self.db_path)
        try:
            return auth.authenticate(con, token)
        finally:
            con.close()


class LimitBody:
    """Refuse bodies over ``limit`` bytes with 413, whether announced or streamed, and bodies
    that stall (no byte for ``idle`` seconds) with 408.

    A body up to ``drain`` bytes is read to its end (and dropped) before the refusal, so that
    a simple client, which sends all of it before reading the answer, sees the 413 and not a
    reset connection (which it would take for a network failure and retry).
    """

    def __init__(self, app, limit: int, drain: int = 64 * 1024 * 1024, idle: float = 30.0):
        self.app, self.limit, self.drain, self.idle = app, limit, max(drain, limit), idle

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        for k, v in scope["headers"]:
            if k == b"content-length":
                try:
                    n = int(v)
                except ValueError:
                    return await _refuse(send, 422, "invalid", "malformed Content-Length")
                if n > self.drain:
                    return await _refuse(send, 413, "too_large", self._message())
        chunks, size, more = [], 0, True
        while more:
            msg = await self._next(receive)
            if msg is None and size > self.limit:  # stalled while draining: say why
                return await _refuse(send, 413, "too_large", self._message())
            if msg is None:
                return await _refuse(send, 408, "timeout", f"no byte of the request body "
                                     f"came for {self.idle:g} s")
            if msg["type"] == "http.disconnect":
                return
            chunk = msg.get("body", b"")
            size += len(chunk)
            more = msg.get("more_body", False)
            if size > self.limit:
                chunks = []
                if size > self.drain or not more:
                    return await _refuse(send, 413, "too_large", self._message())
                continue
            chunks.append(chunk)
        body = b"".join(chunks)
        sent = False

        async def replay():
            nonlocal sent
            if not sent:
                sent = True
                return {"type": "http.request", "body": body, "more_body": False}
            return await receive()

        return await self.app(scope, replay, send)

    async def _next(self, receive):
        """The next message of the request, or None when none came for ``idle`` seconds."""
        with anyio.move_on_after(self.idle):
            return await receive()
        return None

    def _message(self) -> str:
        return f"the request body is larger than the server's limit of {self.limit} bytes"
