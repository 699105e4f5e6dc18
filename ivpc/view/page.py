"""The self-contained `view.html`: the page's own script and style, the vendored uPlot, and the
data blobs, in one file that opens from disk with no network and no server.

Assets live in `ivpc/view/assets/` as package data: `view.js`, `view.css`, `view.html` (the
template) and uPlot 1.6.32 (`uPlot.iife.min.js`, `uPlot.min.css`, MIT, `uPlot.LICENSE`), copied
from the npm package `uplot@1.6.32` at development time; the page never fetches anything.

The blobs the map's first paint needs come before the page's script, the others after it: the
browser runs the script and draws the map while it still parses the rest. The data is a JSON
document (the index blob) with one entry per run (`runs`; several for a side-by-side
comparison) whose numbers sit in further blobs (ivpc.view.encode).
"""

from __future__ import annotations

import base64
import json
from importlib import resources
from typing import Any

from ivpc import __version__
from ivpc.view.encode import Blobs

UPLOT_VERSION = "1.6.32"


def asset(name: str) -> str:
    return resources.files("ivpc.view").joinpath("assets", name).read_text(encoding="utf-8")


def _script_safe(text: str) -> str:
    return text.replace("</script", "<\\/script").replace("<!--", "<\\!--")


def render_page(title: str, runs: list[dict[str, Any]], blobs: Blobs, *, compare: bool = False) -> str:
    """The whole page. `runs` are run_data() results whose blobs are in `blobs`; blob 0 is
    appended here (the index of runs)."""
    index = {"format": 1, "generator": f"ivpc {__version__}", "title": title, "compare": compare, "runs": runs}
    head = blobs.first_paint(blobs.add_json(index))

    def tag(i: int) -> str:
        return f'<script type="application/octet-stream" id="ivpc-blob-{i}">{base64.b64encode(blobs.items[i]).decode("ascii")}</script>'

    early = [tag(i) for i in range(len(blobs.items)) if i in blobs.early]
    late = [tag(i) for i in range(len(blobs.items)) if i not in blobs.early]
    template = asset("view.html")
    license_text = asset("uPlot.LICENSE")
    parts = {
        "__TITLE__": _html_escape(title),
        "__INDEX_BLOB__": str(head["b"]),
        "/*__CSS__*/": asset("uPlot.min.css") + "\n" + asset("view.css"),
        "/*__UPLOT__*/": f"/* uPlot {UPLOT_VERSION}, https://github.com/leeoniya/uPlot\n{license_text}*/\n"
                         + _script_safe(asset("uPlot.iife.min.js")),
        "/*__VIEW__*/": _script_safe(asset("view.js")),
        "<!--__EARLY_BLOBS__-->": "\n".join(early),
        "<!--__LATE_BLOBS__-->": "\n".join(late),
    }
    out = template.replace("__TITLE__", parts.pop("__TITLE__"))
    for key, value in parts.items():
        out = out.replace(key, value, 1)
    return out


def _html_escape(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def dumps(value: object) -> str:
    return json.dumps(value, separators=(",", ":"))
