"""The teaching page: one HTML document, its script and style inline and allowed by hash.

Its Content-Security-Policy (sent as a header too) lets it reach only its own server: no
other origin, no plug-ins, no framing.  Data is shown with textContent only.
"""

from __future__ import annotations

import html

from ..units import DISPLAY, ZERO
from ..webpage import asset, document, embed_json, policy, script

SCRIPT = script("// hsl teach: the live page of `hsl run --teacher web`.  Plain DOM, no libraries, "
                "no other\n// origin; every value is shown with textContent, never parsed as "
                "HTML.\n", asset("hsl.teach", "teach.js"))
STYLE = asset("hsl.teach", "teach.css")
# In the page (a <meta> element cannot say frame-ancestors) and, framing refused, as a header.
META_CSP = policy(SCRIPT, STYLE, img="'self' data:", connect="'self'")
CSP = META_CSP + "; frame-ancestors 'none'"


def page(title: str) -> str:
    units = embed_json({"units": {k: list(v) for k, v in DISPLAY.items()}, "zero": ZERO})
    body = f"""<header><h1>hsl teach</h1><span id="title">{html.escape(title)}</span>
<span id="episode"></span><span id="role" class="role"></span></header>
<main>
<section id="view">
<nav id="cameras"></nav>
<div id="picture"><img id="frame" alt="the robot's camera"><svg id="marks"></svg></div>
<p id="status" class="status">Connecting...</p>
<h2>Call stack</h2><ol id="stack"></ol>
<div id="last"></div>
</section>
<section id="teach">
<div id="end" hidden></div>
<div id="question"></div>
</section>
</main>
<footer id="help">Choose what the active skill does next: call one of its operations (the
buttons, arguments pre-filled) or return. Keys: arrows / w a s d q e jog (shift: 5 times),
Enter records the jog, Backspace undoes the last jog, l looks again.</footer>
<script id="units" type="application/json">{units}</script>
"""
    return document(f"hsl teach: {title}", META_CSP, STYLE, body, SCRIPT)
