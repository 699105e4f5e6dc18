"""Machine output formats of `ivpc check`: json, sarif (2.1.0) and github workflow commands.

The terminal format lives in ivpc.report. Every format renders the same Diagnostic values.
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from typing import Any

from ivpc import __version__
from ivpc.diagnostics import CODES, Diagnostic, Severity, sort_key
from ivpc.ir.span import Span

_SARIF_SCHEMA = "https://json.schemastore.org/sarif-2.1.0.json"
_SARIF_LEVEL = {Severity.ERROR: "error", Severity.WARNING: "warning", Severity.INFO: "note"}
_GITHUB_COMMAND = {Severity.ERROR: "error", Severity.WARNING: "warning", Severity.INFO: "notice"}


def _relpath(path: str, base: str) -> str:
    try:
        rel = os.path.relpath(path, base)
    except ValueError:
        return path
    return path if rel.startswith("..") else rel


def _span_json(span: Span | None) -> dict[str, Any] | None:
    if span is None:
        return None
    return {
        "file": span.file,
        "line": span.line,
        "col": span.col,
        "end_line": span.end_line,
        "end_col": span.end_col,
        "include_chain": [{"file": s.file, "line": s.line} for s in span.chain],
        "macros": list(span.macros),
    }


def to_json(diagnostics: Sequence[Diagnostic], files: Sequence[str]) -> str:
    items = []
    for d in sorted(diagnostics, key=sort_key):
        items.append(
            {
                "code": d.code,
                "severity": d.severity.value,
                "message": d.message,
                "hint": d.hint,
                "span": _span_json(d.span),
                "related": [{"message": r.message, "span": _span_json(r.span)} for r in d.related],
                "data": d.data,
            }
        )
    counts = {s.value: sum(1 for d in diagnostics if d.severity is s) for s in Severity}
    doc = {"tool": "ivpc", "version": __version__, "files": list(files), "diagnostics": items, "summary": counts}
    return json.dumps(doc, indent=2, default=str)


def _sarif_location(span: Span, base: str, message: str | None = None) -> dict[str, Any]:
    region: dict[str, Any] = {"startLine": span.line, "startColumn": max(span.col, 1)}
    if span.end_line is not None and span.end_line >= span.line:
        region["endLine"] = span.end_line
        if span.end_col is not None and (span.end_line > span.line or span.end_col > region["startColumn"]):
            region["endColumn"] = span.end_col
    loc: dict[str, Any] = {
        "physicalLocation": {
            "artifactLocation": {"uri": _relpath(span.file, base).replace(os.sep, "/")},
            "region": region,
        }
    }
    if message:
        loc["message"] = {"text": message}
    return loc


def to_sarif(diagnostics: Sequence[Diagnostic], base: str | None = None) -> str:
    base = base or os.getcwd()
    used = sorted({d.code for d in diagnostics})
    rules = []
    for code in used:
        c = CODES.get(code)
        rule: dict[str, Any] = {"id": code}
        if c is not None:
            rule["name"] = "".join(w.capitalize() for w in c.title.replace("-", " ").split() if w.isalnum()) or code
            rule["shortDescription"] = {"text": c.title}
            if c.doc:
                rule["fullDescription"] = {"text": c.doc.strip().split("\n\n")[0][:1000]}
                rule["help"] = {"text": c.doc.strip(), "markdown": c.doc.strip()}
            rule["defaultConfiguration"] = {"level": _SARIF_LEVEL[c.severity]}
        rules.append(rule)
    index = {code: i for i, code in enumerate(used)}
    results = []
    for d in sorted(diagnostics, key=sort_key):
        text = d.message + (f"\nhelp: {d.hint}" if d.hint else "")
        result: dict[str, Any] = {
            "ruleId": d.code,
            "ruleIndex": index[d.code],
            "level": _SARIF_LEVEL[d.severity],
            "message": {"text": text},
        }
        if d.span is not None:
            result["locations"] = [_sarif_location(d.span, base)]
            related = [_sarif_location(r.span, base, r.message) for r in d.related]
            related += [
                _sarif_location(Span(file=s.file, line=s.line), base, "included from here") for s in d.span.chain
            ]
            if related:
                for i, item in enumerate(related):
                    item["id"] = i
                result["relatedLocations"] = related
        results.append(result)
    log = {
        "$schema": _SARIF_SCHEMA,
        "version": "2.1.0",
        "runs": [
            {
                "tool": {
                    "driver": {
                        "name": "ivpc",
                        "version": __version__,
                        "informationUri": "https://github.com/ivpc/ivpc",
                        "rules": rules,
                    }
                },
                "results": results,
            }
        ],
    }
    return json.dumps(log, indent=2)


def _escape_data(text: str) -> str:
    return text.replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")


def _escape_property(text: str) -> str:
    return _escape_data(text).replace(":", "%3A").replace(",", "%2C")


def to_github(diagnostics: Sequence[Diagnostic], base: str | None = None) -> str:
    """GitHub Actions workflow commands: `::error file=F,line=L,col=C,title=CODE::message`."""
    base = base or os.getcwd()
    lines = []
    for d in sorted(diagnostics, key=sort_key):
        props = [f"title={_escape_property(d.code)}"]
        if d.span is not None:
            props = [
                f"file={_escape_property(_relpath(d.span.file, base))}",
                f"line={d.span.line}",
                f"col={d.span.col}",
            ] + props
            if d.span.end_line is not None:
                props.insert(3, f"endLine={d.span.end_line}")
        text = d.message + (f" (help: {d.hint})" if d.hint else "")
        lines.append(f"::{_GITHUB_COMMAND[d.severity]} {','.join(props)}::{_escape_data(text)}")
    return "\n".join(lines) + ("\n" if lines else "")
