"""Code actions on ivpc's diagnostics:

* apply a did-you-mean: a hint "did you mean `X`?" replaces the word of the diagnostic's line that
  X corrects (the misspelt parameter, kind, value, variable or directive);
* suppress: add the code to the line's `// ivpc: ignore[...]` comment, or write one (above the line
  for nsplug directives and continued lines, where a trailing `//` would change the text);
* mark a domain variable optional: for M105 (a running behavior set that decides no `depth`),
  append `:optional` to that variable's pHelmIvP `domain` line, wherever that line is.
"""

from __future__ import annotations

import difflib
import re
from collections.abc import Callable

from lsprotocol import types

from ivpc.lsp import text as tx
from ivpc.lsp.convert import span_from_json, to_path, to_uri

Lines = Callable[[str], list[str]]

_DID_YOU_MEAN = re.compile(r"did you mean [`'\"]([^`'\"]+)[`'\"]")
_IGNORE = re.compile(r"//\s*ivpc:\s*ignore\[([^\]]*)\]")
_TOKEN = re.compile(r"#?[A-Za-z0-9_.\-]+")
_NOT_SUPPRESSIBLE = ("C002", "C900")
MISSING_DECISION = "M105"


def code_actions(path: str, lines_of: Lines, diagnostics: list[types.Diagnostic]) -> list[types.CodeAction]:
    uri = to_uri(path)
    lines = lines_of(path)
    actions: list[types.CodeAction] = []
    for d in diagnostics:
        if d.source not in (None, "ivpc") or not isinstance(d.code, str):
            continue
        fix = _did_you_mean(uri, lines, d)
        if fix is not None:
            actions.append(fix)
        if d.code == MISSING_DECISION:
            optional = _domain_optional(lines_of, d)
            if optional is not None:
                actions.append(optional)
        if d.code not in _NOT_SUPPRESSIBLE:
            suppress = _suppress(uri, lines, d)
            if suppress is not None:
                actions.append(suppress)
    return actions


def _data(d: types.Diagnostic) -> dict[str, object]:
    return d.data if isinstance(d.data, dict) else {}


def _hint(d: types.Diagnostic) -> str:
    hint = _data(d).get("hint")
    if isinstance(hint, str):
        return hint
    return d.message.split("\nhelp: ", 1)[1] if "\nhelp: " in d.message else ""


def _did_you_mean(uri: str, lines: list[str], d: types.Diagnostic) -> types.CodeAction | None:
    m = _DID_YOU_MEAN.search(_hint(d))
    line = d.range.start.line
    if m is None or not 0 <= line < len(lines):
        return None
    wanted = m.group(1)
    text = lines[line]
    start = tx.char_col(text, d.range.start.character)
    end = tx.char_col(text, d.range.end.character) if d.range.end.line == line else len(text)
    tokens = [t for t in _TOKEN.finditer(tx.strip_comment(text)) if t.end() > start and t.start() < max(end, start + 1)]
    if not tokens:
        tokens = list(_TOKEN.finditer(tx.strip_comment(text)))
    scored = [(difflib.SequenceMatcher(None, t.group().lower(), wanted.lower()).ratio(), t) for t in tokens
              if t.group() != wanted]
    if not scored:
        return None
    ratio, best = max(scored, key=lambda pair: pair[0])
    if ratio < 0.5:
        return None
    old = best.group()
    new = wanted if not (old.startswith("#") and not wanted.startswith("#")) else "#" + wanted
    edit = types.TextEdit(range=_cols(text, line, best.start(), best.end()), new_text=new)
    return types.CodeAction(
        title=f"Replace `{old}` with `{new}`",
        kind=types.CodeActionKind.QuickFix,
        diagnostics=[d],
        is_preferred=True,
        edit=types.WorkspaceEdit(changes={uri: [edit]}),
    )


def _cols(text: str, line: int, start: int, end: int) -> types.Range:
    return types.Range(start=types.Position(line=line, character=tx.utf16_col(text, start)),
                       end=types.Position(line=line, character=tx.utf16_col(text, end)))


def _suppress(uri: str, lines: list[str], d: types.Diagnostic) -> types.CodeAction | None:
    line = d.range.start.line
    if not 0 <= line < len(lines):
        return None
    code = str(d.code)
    text = lines[line]
    existing = _IGNORE.search(text)
    if existing is not None:
        codes = [c.strip() for c in existing.group(1).split(",") if c.strip()]
        if code in codes:
            return None
        inside = ", ".join([*codes, code])
        edit = types.TextEdit(range=_cols(text, line, existing.start(1), existing.end(1)), new_text=inside)
    elif text.lstrip().startswith("#") or text.rstrip().endswith("\\"):
        indent = text[: len(text) - len(text.lstrip())]
        start = types.Position(line=line, character=0)
        edit = types.TextEdit(range=types.Range(start=start, end=start),
                              new_text=f"{indent}// ivpc: ignore[{code}]\n")
    else:
        end = len(text.rstrip())
        edit = types.TextEdit(range=_cols(text, line, end, len(text)), new_text=f"  // ivpc: ignore[{code}]")
    return types.CodeAction(
        title=f"Suppress {code} on this line (// ivpc: ignore[{code}])",
        kind=types.CodeActionKind.QuickFix,
        diagnostics=[d],
        edit=types.WorkspaceEdit(changes={uri: [edit]}),
    )


def _domain_optional(lines_of: Lines, d: types.Diagnostic) -> types.CodeAction | None:
    """M105: `domain = depth:0:100:101` -> `domain = depth:0:100:101:optional` on the domain line."""
    facts = _data(d).get("facts")
    var = facts.get("variable") if isinstance(facts, dict) else None
    related = _data(d).get("related")
    target = span_from_json(related[0]) if isinstance(related, list) and related else None
    if target is None:
        info = d.related_information or []
        path = to_path(info[0].location.uri) if info else None
        if path is None:
            return None
        line = info[0].location.range.start.line
    else:
        path, line = target.file, target.line - 1
    if not isinstance(var, str):
        m = re.search(r"decides '([^']+)'", d.message)
        if m is None:
            return None
        var = m.group(1)
    lines = lines_of(path)
    if not 0 <= line < len(lines):
        return None
    text = lines[line]
    code = tx.strip_comment(text)
    m = re.search(r"(?i)\bdomain\s*=\s*(" + re.escape(var) + r"\b[^/\s]*(?:\s*[:,]\s*[^/\s:,]+)*)", code)
    if m is None or m.group(1).lower().endswith("optional"):
        return None
    end = m.end(1)
    edit = types.TextEdit(range=_cols(text, line, end, end), new_text=":optional")
    return types.CodeAction(
        title=f"Mark the domain variable '{var}' optional",
        kind=types.CodeActionKind.QuickFix,
        diagnostics=[d],
        edit=types.WorkspaceEdit(changes={to_uri(path): [edit]}),
    )
