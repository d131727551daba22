"""The page: one self-contained HTML file, its script and style inline, its data embedded.

A Content-Security-Policy inside the page allows only its own inline script and style (by
hash) and pictures embedded as data: URIs, so the page cannot reach any network, whatever
the data it shows contains.
"""

from __future__ import annotations

import html
import json
from typing import Any

from .. import __version__
from ..units import DISPLAY, ZERO
from ..webpage import asset, document, embed_json, policy as page_policy, script as page_script

FORMAT_VERSION = 1


# The viewer's script, in order: one scope, so each part sees the ones before it.
SCRIPTS = ("base.js", "flame.js", "table.js", "timeline.js", "compare.js", "learning.js",
           "main.js")
_PREAMBLE = """// hsl view: timeline, comparison and learning views of the data in this page.
// Plain DOM, canvas and SVG; no network, no libraries.  Data is shown with textContent
// only, never parsed as HTML, so a skill name in a file cannot inject markup.
"""


def _asset(name: str) -> str:
    return asset("hsl.view", name)


def script() -> str:
    return page_script(_PREAMBLE, *(_asset(n) for n in SCRIPTS))


def policy() -> str:
    """The page's Content-Security-Policy: its own script and style, data: pictures."""
    return page_policy(script(), _asset("viewer.css"))


DATA_OPEN = '<script id="hsl-data" type="application/json">'
# What a page's data may hold: the parts render() shows (anything else is dropped).
PARTS = ("runs", "reports", "curves", "tasks", "notes")


def data_of(page: str, where: str) -> tuple[dict[str, Any], str]:
    """The data and title embedded in a page render() made (say, a server's), to make the
    page again here, with this hsl's own script: nothing of the page but its JSON is kept.
    ValueError when the text holds no such data."""
    start = page.find(DATA_OPEN)
    end = page.find("</script>", start)
    if start < 0 or end < 0:
        raise ValueError(f"{where}: not an hsl view page (no embedded data)")
    doc = json.loads(page[start + len(DATA_OPEN):end])
    if not isinstance(doc, dict) or doc.get("hsl_view") != FORMAT_VERSION:
        raise ValueError(f"{where}: not an hsl view page of format {FORMAT_VERSION}")
    parts = {k: doc.get(k) or [] for k in PARTS}
    if not all(isinstance(v, list) for v in parts.values()):
        raise ValueError(f"{where}: the page's data is malformed")
    return parts, str(doc.get("title") or where)


def render(data: dict[str, Any], title: str) -> str:
    """The HTML text of the page showing ``data`` (a Bundle's JSON plus notes)."""
    code, style = script(), _asset("viewer.css")
    payload = {"hsl_view": FORMAT_VERSION, "hsl_version": __version__, "title": title,
               "units": {k: list(v) for k, v in DISPLAY.items()}, "zero": ZERO, **data}
    body = f"""<header><h1>hsl view</h1><span class="title" id="page-title"></span>
<nav class="tabs" id="tabs"></nav></header>
<main id="main"><noscript>This page needs JavaScript to draw its views.</noscript></main>
<div class="tip" id="tip" hidden></div>
{DATA_OPEN}{embed_json(payload)}</script>
"""
    return document(f"hsl view: {title}", page_policy(code, style), style, body, code,
                    meta=f'<meta name="generator" content="hsl {html.escape(__version__)}">\n')
