"""One `hsl lsp` subprocess per test module that talks to the server."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="module")
def client():
    pytest.importorskip("pygls", reason="the lsp extra is not installed: pip install 'hsl[lsp]'")
    from lspclient import LspClient
    c = LspClient()
    c.initialize()
    yield c
    c.close()
