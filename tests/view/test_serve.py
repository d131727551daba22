"""`hsl view --serve`: the page on loopback, nothing else."""

from __future__ import annotations

import threading
import urllib.error
import urllib.request

import pytest

from hsl.view.serve import HOST, make_server


def test_serves_the_page_on_loopback_only():
    server = make_server("<!doctype html><p>page</p>")
    threading.Thread(target=server.serve_forever, daemon=True).start()
    try:
        host, port = server.server_address
        assert host == HOST == "127.0.0.1"
        with urllib.request.urlopen(f"http://{host}:{port}/", timeout=10) as r:
            assert r.headers["Content-Type"].startswith("text/html")
            assert r.read() == b"<!doctype html><p>page</p>"
        with pytest.raises(urllib.error.HTTPError) as e:
            urllib.request.urlopen(f"http://{host}:{port}/../etc/passwd", timeout=10)
        assert e.value.code == 404
    finally:
        server.shutdown()
        server.server_close()
