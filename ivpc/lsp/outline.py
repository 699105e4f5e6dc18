"""Document symbols (behaviors, mode blocks, ProcessConfig blocks) and folding ranges.

Symbols come from the IR of the last check (spans in this very file: a plug file lists its own
blocks, a template its own), or from the block headers of the text when the file has not been
checked yet. Folding is the text's `{ ... }` blocks and `#ifdef ... #endif` branches.
"""

from __future__ import annotations

import re

from lsprotocol import types

from ivpc.ir.span import Span
from ivpc.lsp import text as tx
from ivpc.lsp.index import MissionIndex

_HEADER = re.compile(r"^\s*(ProcessConfig|Behavior)\s*=\s*(\S+)", re.IGNORECASE)
_SET = re.compile(r"^\s*set\s+(\S+)\s*=\s*([^\s{]+)", re.IGNORECASE)


def _range(lines: list[str], first: int, last: int) -> types.Range:
    """Lines `first`..`last` (0-based), whole."""
    last = max(min(last, len(lines) - 1), first)
    end_text = lines[last] if 0 <= last < len(lines) else ""
    return types.Range(start=types.Position(line=first, character=0),
                       end=types.Position(line=last, character=tx.utf16_col(end_text, len(end_text))))


def _block_range(lines: list[str], span: Span, close: Span | None) -> tuple[types.Range, types.Range]:
    first = span.line - 1
    last = close.line - 1 if close is not None and close.file == span.file else _closing_line(lines, first)
    return _range(lines, first, last), _range(lines, first, first)


def _closing_line(lines: list[str], header: int) -> int:
    """The line of the `}` that closes the block opened at or after `header`."""
    depth = 0
    opened = False
    for i in range(header, len(lines)):
        text = tx.strip_comment(lines[i])
        for ch in text:
            if ch == "{":
                depth += 1
                opened = True
            elif ch == "}":
                depth -= 1
                if opened and depth <= 0:
                    return i
        if i > header and not opened and _HEADER.match(text):
            return i - 1
    return len(lines) - 1


def symbols(indexes: list[MissionIndex], path: str, lines: list[str]) -> list[types.DocumentSymbol]:
    found: list[types.DocumentSymbol] = []
    seen: set[int] = set()

    def add(name: str, detail: str, kind: types.SymbolKind, span: Span, close: Span | None) -> None:
        if span.line - 1 in seen or not 0 < span.line <= len(lines):
            return
        seen.add(span.line - 1)
        full, selection = _block_range(lines, span, close)
        found.append(types.DocumentSymbol(name=name or detail, detail=detail, kind=kind, range=full,
                                          selection_range=selection))

    for index in indexes:
        for b in index.behaviors_in(path):
            add(b.name or b.type, b.type, types.SymbolKind.Class, b.span, b.close_span)
        for e in index.modes_in(path):
            if e.span is not None:
                add(f"{e.var} = {e.full_value}", "mode" + (f" (else {e.full_else_value})" if e.else_value else ""),
                    types.SymbolKind.Enum, e.span, e.close_span)
        for block in index.blocks_in(path):
            add(block.app, "ProcessConfig", types.SymbolKind.Module, block.span, block.close_span)
    if not found:
        found = _symbols_from_text(lines)
    return sorted(found, key=lambda s: s.range.start.line)


def _symbols_from_text(lines: list[str]) -> list[types.DocumentSymbol]:
    out = []
    for i, text in enumerate(lines):
        code = tx.strip_comment(text)
        header = _HEADER.match(code)
        mode = _SET.match(code)
        if header is None and mode is None:
            continue
        last = _closing_line(lines, i)
        if header is not None:
            keyword, name = header.group(1).lower(), header.group(2)
            label = _behavior_name(lines, i, last) if keyword == "behavior" else name
            kind = types.SymbolKind.Class if keyword == "behavior" else types.SymbolKind.Module
            detail = name if keyword == "behavior" else "ProcessConfig"
        else:
            assert mode is not None
            label, detail, kind = f"{mode.group(1)} = {mode.group(2)}", "mode", types.SymbolKind.Enum
        out.append(types.DocumentSymbol(name=label or detail, detail=detail, kind=kind,
                                        range=_range(lines, i, last), selection_range=_range(lines, i, i)))
    return out


def _behavior_name(lines: list[str], first: int, last: int) -> str:
    for text in lines[first + 1:last + 1]:
        m = re.match(r"^\s*(name|descriptor)\s*=\s*(\S+)", tx.strip_comment(text), re.IGNORECASE)
        if m:
            return m.group(2)
    return ""


def folding(lines: list[str]) -> list[types.FoldingRange]:
    ranges: list[types.FoldingRange] = []
    stack: list[int] = []
    for i, text in enumerate(lines):
        for ch in tx.strip_comment(text):
            if ch == "{":
                # A `{` alone on its line folds from the header above it.
                start = i - 1 if text.strip() == "{" and i > 0 else i
                stack.append(start)
            elif ch == "}" and stack:
                start = stack.pop()
                if i > start:
                    ranges.append(types.FoldingRange(start_line=start, end_line=i))
    for first, last in tx.directive_regions(lines):
        ranges.append(types.FoldingRange(start_line=first, end_line=last, kind=types.FoldingRangeKind.Region))
    return sorted(ranges, key=lambda r: (r.start_line, r.end_line))
