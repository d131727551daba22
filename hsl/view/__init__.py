"""`hsl view`: demonstrations, runs with frames and learning results as one offline page.

Phases: inputs (read and check every file) -> page (embed the data in the HTML with the
viewer's script and style) -> write or serve it on loopback.
"""

from __future__ import annotations

from .inputs import Bundle, collect
from .page import render

__all__ = ["Bundle", "collect", "page_for", "render"]


def page_for(paths: list[str], title: str | None = None) -> tuple[str, Bundle]:
    """The page for the inputs ``paths`` (files or folders), and what it holds."""
    bundle = collect(paths)
    data = {**bundle.to_json(), "notes": bundle.notes}
    return render(data, title or ", ".join(paths)), bundle
