"""The HTTP connection layer: uvicorn's h11 protocol with a deadline for request headers, a
per-client bound on connections still sending them, and the documented JSON error body for
requests h11 cannot parse (uvicorn answers those in plain text).

Why: uvicorn counts every open connection against its concurrency limit, also one that never
finishes its headers, so a few hundred half-sent requests from one client (no token needed:
nothing is authenticated before the headers are complete) turned every other request away
with 503 for as long as they stayed open.
"""

from __future__ import annotations

import asyncio
import json

import h11
from uvicorn.protocols.http.h11_impl import H11Protocol


def raw_error(status: int, reason: str, code: str, message: str) -> bytes:
    """A whole HTTP/1.1 response with the API's error body, closing the connection."""
    body = json.dumps({"error": code, "message": message, "diagnostics": []}).encode()
    return (f"HTTP/1.1 {status} {reason}\r\ncontent-type: application/json\r\n"
            f"content-length: {len(body)}\r\nconnection: close\r\n\r\n").encode() + body


class GuardedH11(H11Protocol):
    """``header_timeout`` seconds for a request's headers (counted from the connection or
    from its first byte on a kept-alive one); at most ``max_pending`` connections of one
    client address still sending headers.  :func:`protocol` makes one with values set."""

    header_timeout = 10.0
    max_pending = 32
    _header_timer: asyncio.TimerHandle | None

    def connection_made(self, transport) -> None:
        super().connection_made(transport)
        self._header_timer = None
        host = self.client[0] if self.client else None
        pending = sum(1 for c in self.connections if c is not self
                      and getattr(c, "_header_timer", None) is not None
                      and (client := getattr(c, "client", None)) and client[0] == host)
        if pending >= self.max_pending:
            transport.write(raw_error(503, "Service Unavailable", "busy",
                                      f"{pending} connections from this address are still "
                                      "sending their request headers"))
            transport.close()
            return
        self._arm()

    def data_received(self, data: bytes) -> None:
        super().data_received(data)
        if self.transport.is_closing():
            self._disarm()
        elif self.conn.their_state is h11.IDLE:  # part of a request head so far
            if self._header_timer is None:
                self._arm()
        else:  # the head is complete: the request is the app's now
            self._disarm()

    def connection_lost(self, exc) -> None:
        self._disarm()
        super().connection_lost(exc)

    def send_400_response(self, msg: str) -> None:
        self.transport.write(raw_error(400, "Bad Request", "bad_request",
                                       "malformed HTTP request (h11 could not parse it)"))
        self.transport.close()

    def _arm(self) -> None:
        self._header_timer = self.loop.call_later(self.header_timeout, self._headers_late)

    def _disarm(self) -> None:
        timer, self._header_timer = getattr(self, "_header_timer", None), None
        if timer is not None:
            timer.cancel()

    def _headers_late(self) -> None:
        self._header_timer = None
        if not self.transport.is_closing():
            self.transport.write(raw_error(408, "Request Timeout", "timeout",
                                           f"the request headers took more than "
                                           f"{self.header_timeout:g} s"))
            self.transport.close()


def protocol(header_timeout: float, max_pending: int) -> type[GuardedH11]:
    """The protocol class uvicorn should use, with these bounds."""
    return type("GuardedH11", (GuardedH11,), {"header_timeout": header_timeout,
                                             "max_pending": max_pending})
