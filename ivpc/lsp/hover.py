"""Hover: what the thing under the cursor is, in Markdown.

* a behavior's or an app's parameter: meaning, value kind (type and range, as today's tools
  accept it), default, whether it is required and what a bad value does, other accepted names,
  the manual lines (from the parameter schemas, the one source of that knowledge);
* a behavior kind or an app name on its header line;
* a rule code (in a suppression comment, anywhere): its `ivpc explain` page;
* a macro `$(NAME)`: its value for each vehicle of the check;
* a MOOS variable: who writes it and who reads it, per the mission's cross-reference;
* a mode value (after `MODE ==`, or on a `set` block): a witness, the inputs that reach it.
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable

from lsprotocol import types

from ivpc.ir.xref import Access
from ivpc.lsp import text as tx
from ivpc.lsp.index import MissionIndex
from ivpc.schemas import ParamSpec, Schema

_CODE = re.compile(r"[A-Z][0-9]{3}")
_MAX_LISTED = 12


def hover(indexes: list[MissionIndex], path: str, lines: list[str], line: int, col: int) -> types.Hover | None:
    if not 0 <= line < len(lines):
        return None
    text = lines[line]
    answers: tuple[Callable[[], Answer], ...] = (
        lambda: _macro(indexes, text, col),
        lambda: _rule_code(text, col),
        lambda: _header(text, col),
        lambda: _mode_value(indexes, path, lines, line, col),
        lambda: _parameter(lines, line, col, path),
        lambda: _variable(indexes, text, col),
    )
    for answer in answers:
        found = answer()
        if found is not None:
            markdown, word = found
            return types.Hover(
                contents=types.MarkupContent(kind=types.MarkupKind.Markdown, value=markdown),
                range=types.Range(start=types.Position(line=line, character=tx.utf16_col(text, word.start)),
                                  end=types.Position(line=line, character=tx.utf16_col(text, word.end))),
            )
    return None


Answer = tuple[str, tx.Word] | None


# ---- macros ----------------------------------------------------------------------------------
def _macro(indexes: list[MissionIndex], text: str, col: int) -> Answer:
    word = tx.macro_at(text, col)
    if word is None or not word.text:
        return None
    rows: list[tuple[str, str]] = []
    for index in indexes:
        for vehicle, value in index.macro_values(word.text).items():
            row = (vehicle or os.path.basename(index.root), value)
            if row not in rows:
                rows.append(row)
    out = [f"**$({word.text})** · nsplug macro", ""]
    if rows:
        out += ["| vehicle | value |", "|---|---|"]
        out += [f"| {v} | `{_cell(value)}` |" for v, value in rows]
    else:
        out.append("Not defined for this check: every value that depends on it is *unknown* (never a type "
                   "error), and conditions on it are not judged. Define it in the fleet file, in `ivpc.toml` "
                   "`[vehicles.NAME]` / `[defines]`, or with `#define`.")
    return "\n".join(out), word


def _cell(value: str) -> str:
    return value.replace("|", "\\|").replace("`", "'") or " "


# ---- rule codes --------------------------------------------------------------------------------
def _rule_code(text: str, col: int) -> Answer:
    word = tx.word_at(text, col, _CODE)
    if word is None or not re.fullmatch(r"[A-Z][0-9]{3}", word.text):
        return None
    from ivpc.checker.registry import lookup
    from ivpc.checker.rule_docs import rule_page

    code = lookup(word.text)
    if code is None:
        return None
    return rule_page(code), word


# ---- headers: behavior kinds and apps ----------------------------------------------------------
def _header(text: str, col: int) -> Answer:
    found = tx.header_value_at(text, col)
    if found is None:
        return None
    keyword, word = found
    if not word.text or not word.start <= col <= word.end:
        return None
    if keyword == "behavior":
        from ivpc.schemas.behaviors import BEHAVIOR_SCHEMAS, KNOWN_UNMODELLED

        schema = BEHAVIOR_SCHEMAS.get(word.text)
        if schema is not None:
            return _schema_summary(schema, "behavior"), word
        if word.text in KNOWN_UNMODELLED:
            return (f"**{word.text}** · behavior of today's MOOS-IvP\n\nivpc knows this kind but does not model "
                    "its parameters (info S002): they are not checked."), word
        return f"**{word.text}**: not a behavior kind ivpc knows (S004)", word
    schema = _app_schema(word.text)
    if schema is None:
        return f"**{word.text}** · MOOS app\n\nivpc does not model this app's parameters.", word
    return _schema_summary(schema, "MOOS app"), word


def _schema_summary(schema: Schema, what: str) -> str:
    out = [f"**{schema.name}** · {what}", ""]
    if schema.doc:
        out += [schema.doc, ""]
    required = [p.name for p in schema.params if p.mandatory]
    if required:
        out.append("Required: " + ", ".join(f"`{n}`" for n in required))
    out.append(f"{len(schema.params)} parameters (see docs/behaviors.md)" + (f"; manual {schema.seed}" if schema.seed else ""))
    return "\n".join(out)


def _app_schema(name: str) -> Schema | None:
    from ivpc.schemas.apps import APP_SCHEMAS

    return APP_SCHEMAS.get(name.lower())


# ---- parameters ----------------------------------------------------------------------------------
def _parameter(lines: list[str], line: int, col: int, path: str) -> Answer:
    found = tx.param_at(lines[line])
    if found is None:
        return None
    name, start, end = found
    if not start <= col <= end:
        return None
    word = tx.Word(name, start, end)
    block = tx.enclosing_block(lines, line)
    schema, where = schema_of(block, path)
    if schema is None:
        return None
    spec = schema.lookup(name.removeprefix("_"))
    if spec is None:
        from ivpc.ir.values import closest

        near = closest(name.lower(), schema.known_names())
        guess = f" Did you mean `{schema.spelled(near)}`?" if near else ""
        return f"`{name}` is not a parameter of {where}.{guess}", word
    return describe_param(spec, where), word


def schema_of(block: tx.Block | None, path: str) -> tuple[Schema | None, str]:
    """The schema of a block (or of the globals of a .moos file) and how to name it."""
    if block is None:
        if path.endswith(".moos"):
            from ivpc.schemas.apps import GLOBALS

            return GLOBALS, "the mission globals"
        return None, ""
    if block.kind == "behavior":
        from ivpc.schemas.behaviors import BEHAVIOR_SCHEMAS

        return BEHAVIOR_SCHEMAS.get(block.name), block.name
    if block.kind == "processconfig":
        return _app_schema(block.name), block.name
    return None, ""


def describe_param(spec: ParamSpec, where: str) -> str:
    out = [f"**{spec.name}** · {where}", "", spec.doc, ""]
    kind = spec.kind.describe()
    clipped = " (out-of-range values are clipped)" if getattr(spec.kind, "clipped", False) else ""
    out.append(f"- value: {kind}{clipped}")
    if spec.default is not None:
        out.append(f"- default: `{spec.default}`")
    if spec.mandatory:
        why = f": {spec.missing_why}" if spec.missing_why else ""
        effect = "refuses to run without it" if spec.mandatory == "error" else "runs but does nothing useful without it"
        out.append(f"- required ({spec.mandatory}): the tool {effect}{why}")
    if spec.aliases:
        out.append("- also accepted: " + ", ".join(f"`{a}`" for a in spec.aliases))
    if spec.deprecated:
        out.append("- old names, accepted with a warning (S005): " + ", ".join(f"`{a}`" for a in spec.deprecated))
    if spec.repeatable:
        out.append("- may be repeated")
    if spec.seed:
        out.append(f"- manual: {spec.seed}")
    return "\n".join(out)


# ---- variables -----------------------------------------------------------------------------------
def _variable(indexes: list[MissionIndex], text: str, col: int) -> Answer:
    word = tx.variable_at(text, col)
    if word is None:
        return None
    found = [(i, v, a) for i in indexes for v, a in i.accesses(word.text)]
    if not found:
        return None
    writers = [(v, a) for _, v, a in found if a.kind == "write"]
    readers = [(v, a) for _, v, a in found if a.kind == "read"]
    out = [f"**{word.text}** · MOOS variable", ""]
    out.append(f"Written by ({len(writers)}):" if writers else "Written by: nothing in the mission (M103 if a "
               "condition reads it; list it in `external` in ivpc.toml if it comes from outside)")
    out += _listed(writers)
    out.append("")
    out.append(f"Read by ({len(readers)}):" if readers else "Read by: nothing in the mission")
    out += _listed(readers)
    return "\n".join(out), word


def _listed(items: list[tuple[str | None, Access]]) -> list[str]:
    rows = []
    for vehicle, access in items[:_MAX_LISTED]:
        source, span, value = access.source, access.span, access.value
        where = f" — {os.path.basename(span.file)}:{span.line}" if span else ""
        posted = f" = `{value}`" if value is not None else ""
        who = f" ({vehicle})" if vehicle else ""
        rows.append(f"- {source}{posted}{where}{who}")
    if len(items) > _MAX_LISTED:
        rows.append(f"- … and {len(items) - _MAX_LISTED} more")
    return rows


# ---- mode values ---------------------------------------------------------------------------------
_COMPARED = re.compile(r"([A-Za-z_][A-Za-z0-9_\-]*)\s*(==|!=|=)\s*\"?([A-Za-z0-9_:\-]+)")


def mode_value_at(indexes: list[MissionIndex], path: str, lines: list[str], line: int,
                  col: int) -> tuple[str, list[str], tx.Word] | None:
    """(mode variable, the full values meant, word) when the cursor is on a mode value: compared
    with a mode variable in a condition (`MODE == LOITERING` means every value with a `LOITERING`
    component, as the helm's `==` matches), or declared by a `set` block (its value or else value)."""
    from ivpc.ir.evaluate import component_match

    text = lines[line]
    mode_vars = {v.lower(): v for i in indexes for v in i.mode_variables()}
    if not mode_vars:
        return None
    code = tx.strip_comment(text)
    found = tx.param_at(code)
    # A `condition = ...` line: the condition is what follows the first `=`.
    start = (tx.value_start(code) or 0) if found is not None and found[0].lower() == "condition" else 0
    for m in _COMPARED.finditer(code, start):
        if m.start(3) <= col <= m.end(3) and m.group(1).lower() in mode_vars:
            var, written = mode_vars[m.group(1).lower()], m.group(3)
            declared = [v for i in indexes for e in i.mode_entries() if e.var == var
                        for v in (e.full_value, e.full_else_value) if v]
            if m.group(2) == "==":
                meant = [v for v in dict.fromkeys(declared) if component_match(v, written)]
            else:
                meant = [v for v in dict.fromkeys(declared) if v == written]
            return var, meant or [written], tx.Word(written, m.start(3), m.end(3))
    for index in indexes:
        for entry in index.modes_in(path):
            if entry.span is not None and entry.span.line == line + 1:
                at = _find_word(text, entry.value)
                if at is not None and at.start <= col <= at.end:
                    return entry.var, [entry.full_value], at
            else_span = entry.else_span
            if else_span is not None and else_span.line == line + 1 and entry.else_value and entry.full_else_value:
                at = _find_word(text, entry.else_value)
                if at is not None and at.start <= col <= at.end:
                    return entry.var, [entry.full_else_value], at
    return None


def _find_word(text: str, word: str) -> tx.Word | None:
    m = re.search(r"(?<![A-Za-z0-9_])" + re.escape(word) + r"(?![A-Za-z0-9_])", text)
    return tx.Word(word, m.start(), m.end()) if m else None


def _mode_value(indexes: list[MissionIndex], path: str, lines: list[str], line: int, col: int) -> Answer:
    found = mode_value_at(indexes, path, lines, line, col)
    if found is None:
        return None
    var, values, word = found
    out: list[str] = []
    complete = all(i.complete for i in indexes)
    for value in values:
        out += ["", "---", ""] if out else []
        out += [f"**{var} = {value}** · mode value", ""]
        witnesses = [(v, w) for i in indexes for v, w in i.witnesses.get((var, value), {}).items()]
        if witnesses:
            out.append("Reached, for example, when:")
            for vehicle, witness in witnesses:
                shown = ", ".join(f"{k} = {v}" for k, v in sorted(witness.items())) or "nothing is posted yet"
                out.append(f"- {shown}" + (f" ({vehicle})" if vehicle else ""))
        elif any((var, value) in i.unreachable for i in indexes):
            out.append("Unreachable: no assignment of the mission's variables gives it this value (M001).")
        elif not complete:
            out.append("The witness comes with the Z3 pass, which is still running.")
        else:
            out.append("No `set` block of this mission gives it this value (M010 where a condition names it).")
        for index in indexes:
            for span in index.mode_value_spans(var, value)[:3]:
                out.append(f"\nset at {os.path.basename(span.file)}:{span.line}")
    return "\n".join(out), word
