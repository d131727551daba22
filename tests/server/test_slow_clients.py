"""Slow and malformed connections on loopback: half-sent headers, stalled bodies, a garbage
Content-Length.  None of them keeps other clients out or gets a plain-text answer."""

from __future__ import annotations

import json
import socket
import time

import pytest
from live_server import raw, server_fixture

HALF_OPEN = 520  # more than uvicorn's concurrency limit (512)


# Long timeouts: what keeps others served there is the per-client bound alone.
patient = server_fixture("--train-workers", "0", "--header-timeout", "120",
                         "--body-timeout", "120")
strict = server_fixture("--train-workers", "0", "--header-timeout", "1", "--body-timeout", "1")


def _connect(server, source: str = "127.0.0.1") -> socket.socket:
    s = socket.socket()
    s.settimeout(10)
    s.bind((source, 0))
    s.connect(("127.0.0.1", server.port))
    return s


def _answer(s: socket.socket, wait: float = 10.0) -> bytes:
    """What the server sends until it closes the connection (b'' if it just closes)."""
    s.settimeout(wait)
    out = b""
    try:
        while chunk := s.recv(65536):
            out += chunk
    except (ConnectionResetError, TimeoutError):
        pass
    return out


def _body(answer: bytes) -> dict:
    head, _, body = answer.partition(b"\r\n\r\n")
    assert b"content-type: application/json" in head.lower(), answer[:300]
    doc = json.loads(body)
    assert set(doc) == {"error", "message", "diagnostics"}
    return doc


def test_half_sent_requests_from_one_client_do_not_keep_others_out(patient):
    token = patient.token()
    socks = []
    try:
        for _ in range(HALF_OPEN):
            s = _connect(patient)
            s.sendall(b"GET /v1/tasks HTTP/1.1\r\nHost: x\r\n")  # never finished
            socks.append(s)
        time.sleep(0.5)
        # Another client (another loopback address) is served at once.
        other = _connect(patient, "127.0.0.2")
        other.sendall(f"GET /v1/whoami HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer {token}"
                      "\r\nConnection: close\r\n\r\n".encode())
        answer = _answer(other)
        assert answer.startswith(b"HTTP/1.1 200"), answer[:200]
        refused = 0
        for s in socks:
            s.settimeout(0.05)
            try:
                data = s.recv(4096)
            except TimeoutError:
                continue
            refused += data.startswith(b"HTTP/1.1 503")
        assert refused >= HALF_OPEN - 32, refused
    finally:
        for s in socks:
            s.close()


def test_headers_that_never_end_are_cut_off(strict):
    s = _connect(strict)
    s.sendall(b"GET /v1/tasks HTTP/1.1\r\nHost: x\r\n")
    t = time.monotonic()
    answer = _answer(s)
    assert time.monotonic() - t < 8
    assert answer.startswith(b"HTTP/1.1 408") and _body(answer)["error"] == "timeout"


@pytest.mark.parametrize("with_token", [True, False])
def test_a_stalled_body_is_cut_off(strict, with_token):
    auth = f"Authorization: Bearer {strict.token()}\r\n" if with_token else ""
    s = _connect(strict)
    s.sendall(f"POST /v1/tasks/reach/demos HTTP/1.1\r\nHost: x\r\n{auth}Content-Type: "
              "application/json\r\nContent-Length: 100000\r\n\r\n{\"content\": ".encode())
    t = time.monotonic()
    answer = _answer(s, wait=20)
    assert time.monotonic() - t < 15
    status = b"408" if with_token else b"401"
    assert answer.startswith(b"HTTP/1.1 " + status), answer[:200]
    _body(answer)


def test_a_body_that_keeps_trickling_without_a_token_is_not_kept(strict):
    s = _connect(strict)
    s.sendall(b"POST /v1/tasks/reach/demos HTTP/1.1\r\nHost: x\r\nContent-Length: 100000"
              b"\r\n\r\n")
    t = time.monotonic()
    answer = _answer(s, wait=6)
    assert answer.startswith(b"HTTP/1.1 401")
    assert time.monotonic() - t < 4  # closed after the answer, not kept for more bytes


@pytest.mark.parametrize("length", [b"abc", b"-1", b"1, 2", b"99999999999999999999999"])
def test_a_garbage_content_length_gets_the_documented_body(strict, length):
    s = _connect(strict)
    s.sendall(b"POST /v1/tasks/reach/demos HTTP/1.1\r\nHost: x\r\nContent-Length: " + length
              + b"\r\n\r\n{}")
    answer = _answer(s)
    assert answer[:12] in (b"HTTP/1.1 400", b"HTTP/1.1 401", b"HTTP/1.1 413"), answer[:200]
    _body(answer)


def test_ordinary_requests_still_work_with_the_guards(strict):
    token = strict.token()
    assert raw(strict, "GET", "/v1/whoami", token)[0] == 200
    c = strict.client(token)
    assert c.whoami()["scope"] == "write"
