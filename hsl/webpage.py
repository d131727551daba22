"""What the viewer's page (hsl.view) and the teaching page (hsl.teach) share: one HTML
document each, self-contained, whose inline script and style are the only ones its
Content-Security-Policy allows (by their hashes), and the script part both inline
(static/common.js: DOM building, value formatting).
"""

from __future__ import annotations

import base64
import hashlib
import html
import json
from importlib import resources
from typing import Any


def asset(package: str, name: str) -> str:
    """The text of ``static/NAME`` of ``package``."""
    return resources.files(package).joinpath("static", name).read_text(encoding="utf-8")


COMMON = asset("hsl", "common.js")


def script(preamble: str, *parts: str) -> str:
    """A page's script: its preamble (what it is, as comments), then the common part and
    ``parts`` in one strict scope, so each part sees the ones before it."""
    return preamble + '"use strict";\n(function () {\n' + COMMON + "".join(parts) + "})();\n"


def embed_json(data: Any) -> str:
    """JSON safe inside a <script> element: no '<', '>' or '&' that could end it."""
    text = json.dumps(data, separators=(",", ":"), allow_nan=False, ensure_ascii=False)
    return text.replace("&", "\\u0026").replace("<", "\\u003c").replace(">", "\\u003e")


def csp_hash(text: str) -> str:
    """The CSP source that allows exactly this inline script or style."""
    digest = hashlib.sha256(text.encode("utf-8")).digest()
    return "'sha256-" + base64.b64encode(digest).decode("ascii") + "'"


def policy(script: str, style: str, img: str = "data:", connect: str | None = None) -> str:
    """A Content-Security-Policy allowing only the page's own script and style, pictures
    from ``img`` and, if given, connections to ``connect``: no other origin, no plug-ins."""
    parts = ["default-src 'none'", f"script-src {csp_hash(script)}",
             f"style-src {csp_hash(style)}", f"img-src {img}"]
    if connect:
        parts.append(f"connect-src {connect}")
    return "; ".join([*parts, "base-uri 'none'", "form-action 'none'"])


def document(title: str, csp: str, style: str, body: str, script: str, meta: str = "") -> str:
    """The HTML text of a page: ``body`` (markup and data, escaped by the caller), then its
    script; ``meta``, more <meta> lines for its head."""
    return f"""<!doctype html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta http-equiv="Content-Security-Policy" content="{html.escape(csp, quote=False)}">
<meta name="viewport" content="width=device-width, initial-scale=1">
{meta}<title>{html.escape(title)}</title>
<link rel="icon" href="data:,">
<style>{style}</style>
</head>
<body>
{body}<script>{script}</script>
</body>
</html>
"""
