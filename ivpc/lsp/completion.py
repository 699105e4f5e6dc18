"""Completion from what the cursor is typing, read from the buffer's current line and block:

* after `Behavior =`: the behavior kinds (modelled ones first); after `ProcessConfig =` and in
  the ANTLER block's `Run =` lines: the app names;
* a parameter name in a block: the block's parameters not yet set (repeatable ones always);
* in a condition (`condition =`, the lines of a `set` block), a flag's variable, `updates`,
  `initialize`: the variables the mission knows; after `VAR ==` (or `=`, `!=`): the values of
  VAR, its mode values when it is a mode variable, else the constants the mission posts to it;
* inside `$(`: the macros of the check (fleet, ivpc.toml, `#define` lines of the file);
* a boolean or one-of value: its words.
"""

from __future__ import annotations

import re

from lsprotocol import types

from ivpc.ir.models import normalize_behavior_key
from ivpc.ir.values import Invalid
from ivpc.lsp import text as tx
from ivpc.lsp.hover import describe_param, schema_of
from ivpc.lsp.index import MissionIndex
from ivpc.schemas import Schema
from ivpc.schemas.kinds import Kind

_COMPARED = re.compile(r"([A-Za-z_][A-Za-z0-9_\-]*)\s*(==|!=|<=|>=|=|<|>)\s*\"?([A-Za-z0-9_:\-]*)$")
_VAR_SLOT = re.compile(r"(?:^|[\s(!&|,])([A-Za-z_][A-Za-z0-9_\-]*)?$")
_VAR_KEYS = ("updates", "duration_status")

Items = list[types.CompletionItem]


def completion(indexes: list[MissionIndex], path: str, lines: list[str], line: int, col: int) -> Items:
    if not 0 <= line < len(lines):
        return []
    text = lines[line]
    col = min(col, len(text))
    before = text[:col]
    if "//" in before:
        return []
    partial = tx.open_macro(text, col)
    if partial is not None:
        return _macros(indexes, lines, line, col, partial)
    header = tx.header_value_at(text, col)
    if header is not None:
        return _behavior_kinds() if header[0] == "behavior" else _apps(indexes)
    block = tx.enclosing_block(lines, line)
    if block is not None and block.kind == "processconfig" and block.name.lower() in ("antler", "pantler") \
            and re.match(r"^\s*run\s*=\s*[^@]*$", before, re.IGNORECASE):
        return _apps(indexes)
    if re.match(r"^\s*initialize_?\s+[A-Za-z0-9_\-]*$", before, re.IGNORECASE):
        return _variables(indexes)
    if block is not None and block.kind == "set":
        return _condition(indexes, lines, line, col, before)
    eq = before.find("=")
    if eq < 0:
        if re.fullmatch(r"\s*[A-Za-z0-9_\-]*", before) is None:
            return []
        return _parameters(block, path)
    key = before[:eq].strip()
    rest = before[eq + 1:]
    if block is not None and block.kind == "behavior":
        name = normalize_behavior_key(key)
        if name == "condition":
            return _condition(indexes, lines, line, col, rest)
        if name.endswith("flag"):
            return _variables(indexes) if "=" not in rest else _posted(indexes, lines, line, col, rest)
        if name in _VAR_KEYS:
            return _variables(indexes)
    schema, _ = schema_of(block, path)
    return _value_words(schema, key)


def _item(label: str, kind: types.CompletionItemKind, detail: str = "", doc: str = "",
          insert: str | None = None, edit: types.TextEdit | None = None, sort: str | None = None) -> types.CompletionItem:
    return types.CompletionItem(
        label=label,
        kind=kind,
        detail=detail or None,
        documentation=types.MarkupContent(kind=types.MarkupKind.Markdown, value=doc) if doc else None,
        insert_text=insert,
        text_edit=edit,
        sort_text=sort,
    )


def _replace(lines: list[str], line: int, start: int, end: int, new: str) -> types.TextEdit:
    text = lines[line]
    return types.TextEdit(
        range=types.Range(start=types.Position(line=line, character=tx.utf16_col(text, start)),
                          end=types.Position(line=line, character=tx.utf16_col(text, end))),
        new_text=new,
    )


def _behavior_kinds() -> Items:
    from ivpc.schemas.behaviors import BEHAVIOR_SCHEMAS, KNOWN_UNMODELLED

    items = [_item(name, types.CompletionItemKind.Class, "behavior", schema.doc, sort=f"0{name}")
             for name, schema in BEHAVIOR_SCHEMAS.items()]
    items += [_item(name, types.CompletionItemKind.Class, "behavior (parameters not modelled)", sort=f"1{name}")
              for name in sorted(KNOWN_UNMODELLED)]
    return items


def _apps(indexes: list[MissionIndex]) -> Items:
    from ivpc.schemas.apps import APPS

    items = [_item(s.name, types.CompletionItemKind.Module, "MOOS app", s.doc, sort=f"0{s.name}") for s in APPS]
    known = {s.name.lower() for s in APPS}
    # Apps the mission already configures or launches (its own processes included).
    for index in indexes:
        for view in index.views:
            if view.moos is None:
                continue
            names = [b.app for b in view.moos.blocks]
            names += [r.program for r in view.moos.antler.runs] if view.moos.antler else []
            for name in names:
                if name.lower() not in known and name.lower() != "antler":
                    known.add(name.lower())
                    items.append(_item(name, types.CompletionItemKind.Module, "MOOS app of this mission", sort=f"1{name}"))
    return items


def _parameters(block: tx.Block | None, path: str) -> Items:
    schema, where = schema_of(block, path)
    if schema is None:
        return []
    taken = {normalize_behavior_key(n) for n in block.set_names} if block else set()
    items = []
    for spec in schema.params:
        if not spec.repeatable and any(normalize_behavior_key(n) in taken for n in spec.all_names):
            continue
        items.append(_item(spec.name, types.CompletionItemKind.Property, spec.kind.describe(),
                           describe_param(spec, where), insert=f"{spec.name} = ",
                           sort=f"{0 if spec.mandatory else 1}{spec.name.lower()}"))
    return items


def _variables(indexes: list[MissionIndex]) -> Items:
    names: dict[str, str] = {}
    for index in indexes:
        for var in index.variables():
            accesses = index.accesses(var)
            writers = sum(1 for _, a in accesses if a.kind == "write")
            readers = len(accesses) - writers
            names.setdefault(var, f"{writers} writer{'s' * (writers != 1)}, {readers} reader{'s' * (readers != 1)}")
    return [_item(var, types.CompletionItemKind.Variable, detail) for var, detail in sorted(names.items())]


def _condition(indexes: list[MissionIndex], lines: list[str], line: int, col: int, prefix: str) -> Items:
    """Completion inside a logic condition: a value after `VAR op`, else a variable."""
    m = _COMPARED.search(prefix)
    if m is not None:
        return _values_of(indexes, m.group(1), lines, line, col)
    if _VAR_SLOT.search(prefix):
        return _variables(indexes)
    return []


def _posted(indexes: list[MissionIndex], lines: list[str], line: int, col: int, rest: str) -> Items:
    """`endflag = VAR = |`: the values VAR takes elsewhere in the mission."""
    m = re.search(r"([A-Za-z_][A-Za-z0-9_\-]*)\s*=\s*\"?([A-Za-z0-9_:\-]*)$", rest)
    if m is None:
        return []
    return _values_of(indexes, m.group(1), lines, line, col)


def _values_of(indexes: list[MissionIndex], var: str, lines: list[str], line: int, col: int) -> Items:
    modes = {v.lower() for i in indexes for v in i.mode_variables()}
    typed = re.search(r"[A-Za-z0-9_:\-]*$", lines[line][:col])
    start = col - len(typed.group()) if typed else col
    items: dict[str, types.CompletionItem] = {}
    for index in indexes:
        if var.lower() in modes:
            entries = [e for e in index.mode_entries() if e.var.lower() == var.lower()]
            values = [e.full_value for e in entries] + [e.full_else_value for e in entries if e.full_else_value]
            detail = f"mode value of {var}"
            kind = types.CompletionItemKind.EnumMember
        else:
            values = index.posted_values(var)
            detail = f"posted to {var} in this mission"
            kind = types.CompletionItemKind.Value
        for value in values:
            if value and value not in items:
                # Mode values have `:` in them, which editors do not count as part of a word.
                items[value] = _item(value, kind, detail, edit=_replace(lines, line, start, col, value))
    return list(items.values())


def _macros(indexes: list[MissionIndex], lines: list[str], line: int, col: int, partial: str) -> Items:
    values: dict[str, list[str]] = {}
    for index in indexes:
        for name in index.macro_names():
            for vehicle, value in index.macro_values(name).items():
                values.setdefault(name, []).append(f"{vehicle or 'all'}: {value}")
    for name in tx.defines(lines):
        values.setdefault(name, []).append("#define in this file")
    text = lines[line]
    closes = text[col:col + 1] == ")"
    start = col - len(partial)
    items = []
    for name, shown in sorted(values.items()):
        edit = _replace(lines, line, start, col, name if closes else name + ")")
        items.append(_item(name, types.CompletionItemKind.Constant, "; ".join(shown[:4]), edit=edit))
    return items


def _value_words(schema: Schema | None, key: str) -> Items:
    if schema is None:
        return []
    spec = schema.lookup(key.removeprefix("_"))
    if spec is None:
        return []
    return [_item(w, types.CompletionItemKind.Value, f"{spec.name} value") for w in value_words(spec.kind)]


def value_words(kind: Kind) -> list[str]:
    """The words a value kind takes: its choices (or the words a number may be replaced by, such
    as `forever`), or `true`/`false` for a boolean (a kind that takes both and refuses an arbitrary
    word), as the schema's own parser says."""
    for attribute in ("choices", "tokens", "words"):
        words = getattr(kind, attribute, None)
        if isinstance(words, tuple) and words and all(isinstance(w, str) for w in words):
            return list(words)

    def takes(word: str) -> bool:
        return not isinstance(kind.parse(word), Invalid)

    return ["true", "false"] if takes("true") and takes("false") and not takes("ivpc_word") else []
