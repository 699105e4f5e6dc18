"""ivpc's spans and diagnostics as LSP values, and file paths as URIs.

Spans are 1-based with an exclusive end column, counted in characters; LSP ranges are 0-based in
UTF-16 units. A span without an end covers the rest of its line from its column (the whole line,
indentation left out, when it starts at column 1). The LSP diagnostic keeps what a code action
needs in `data`: the hint, ivpc's own facts (`data`) and the related spans.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable

from lsprotocol import types
from pygls import uris

from ivpc.diagnostics import Diagnostic, Severity
from ivpc.ir.span import Span
from ivpc.lsp.text import utf16_col

LineText = Callable[[str, int], str]  # (absolute path, 0-based line) -> the line's text ("" if none)

_SEVERITY = {
    Severity.ERROR: types.DiagnosticSeverity.Error,
    Severity.WARNING: types.DiagnosticSeverity.Warning,
    Severity.INFO: types.DiagnosticSeverity.Information,
}


def to_uri(path: str) -> str:
    uri = uris.from_fs_path(os.path.abspath(path))
    return uri if uri is not None else "file://" + os.path.abspath(path)


def to_path(uri: str) -> str | None:
    """The absolute file path of a `file:` URI; None for other schemes (untitled buffers)."""
    if not uri.startswith("file:"):
        return None
    path = uris.to_fs_path(uri)
    return os.path.abspath(path) if path else None


def span_range(span: Span, line_text: LineText) -> types.Range:
    path = os.path.abspath(span.file)
    line = max(span.line - 1, 0)
    text = line_text(path, line)
    start = max(span.col - 1, 0)
    if span.end_col is None or span.end_line is None:
        if start == 0:
            start = len(text) - len(text.lstrip())
        end_line, end = line, max(len(text.rstrip()), start)
    else:
        end_line = max(span.end_line - 1, line)
        end = max(span.end_col - 1, 0)
        if end_line == line:
            end = max(end, start)
    end_text = text if end_line == line else line_text(path, end_line)
    return types.Range(
        start=types.Position(line=line, character=utf16_col(text, start)),
        end=types.Position(line=end_line, character=utf16_col(end_text, end)),
    )


def location(span: Span, line_text: LineText) -> types.Location:
    return types.Location(uri=to_uri(span.file), range=span_range(span, line_text))


def _span_json(span: Span) -> dict[str, object]:
    return {"file": os.path.abspath(span.file), "line": span.line, "col": span.col,
            "end_line": span.end_line, "end_col": span.end_col}


def span_from_json(data: object) -> Span | None:
    if not isinstance(data, dict):
        return None
    try:
        return Span(file=str(data["file"]), line=int(data["line"]), col=int(data.get("col") or 1),
                    end_line=data.get("end_line"), end_col=data.get("end_col"))
    except (KeyError, TypeError, ValueError):
        return None


def _jsonable(value: object) -> object:
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, set, frozenset)):
        return [_jsonable(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)  # JSON has no inf/nan: a client's parser would reject the whole message
    if value is None or isinstance(value, (str, int, float, bool)):
        return value
    return str(value)


def to_lsp(d: Diagnostic, fallback_file: str, line_text: LineText) -> types.Diagnostic:
    span = d.span or Span(file=fallback_file, line=1)
    message = d.message
    if d.hint:
        message += f"\nhelp: {d.hint}"
    related = [
        types.DiagnosticRelatedInformation(location=location(r.span, line_text), message=r.message)
        for r in d.related
    ]
    # The include chain, innermost first, as "included from" notes (mypy's import context).
    for site in reversed(span.chain):
        site_span = Span(file=site.file, line=site.line)
        related.append(types.DiagnosticRelatedInformation(location=location(site_span, line_text),
                                                          message="included from here"))
    return types.Diagnostic(
        range=span_range(span, line_text),
        message=message,
        severity=_SEVERITY[d.severity],
        code=d.code,
        source="ivpc",
        related_information=related or None,
        data={
            "hint": d.hint,
            "facts": _jsonable(d.data),
            "related": [_span_json(r.span) for r in d.related],
        },
    )
