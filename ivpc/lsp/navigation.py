"""Go to definition, find references and document links.

Definition: an `#include` line goes to the included file, `behaviors = file.bhv` to the behavior
file, a macro to its `#define` lines or the fleet file / `ivpc.toml` lines that set it, a variable
to the places that write it, a mode value to the `set` block that produces it. References: every
place the mission reads or writes a variable. Links: the `#include` and `behaviors =` targets.
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable

from lsprotocol import types

from ivpc.ir.span import Span
from ivpc.lsp import text as tx
from ivpc.lsp.convert import location, to_uri
from ivpc.lsp.hover import mode_value_at
from ivpc.lsp.index import MissionIndex

Lines = Callable[[str], list[str]]  # absolute path -> its current lines ([] when unreadable)


def _line_text(lines_of: Lines) -> Callable[[str, int], str]:
    def get(path: str, line: int) -> str:
        lines = lines_of(path)
        return lines[line] if 0 <= line < len(lines) else ""

    return get


def _file_location(path: str) -> types.Location:
    start = types.Position(line=0, character=0)
    return types.Location(uri=to_uri(path), range=types.Range(start=start, end=start))


def _search_folders(indexes: list[MissionIndex], path: str) -> list[str]:
    folders = [os.path.dirname(path)]
    for index in indexes:
        folders.append(os.path.dirname(os.path.abspath(index.root)))
        base = os.path.dirname(index.config.source) if index.config.source else os.getcwd()
        folders += [p if os.path.isabs(p) else os.path.join(base, p) for p in index.config.include_paths]
    return list(dict.fromkeys(folders))


def expand_macros(text: str, macros: dict[str, str]) -> str:
    """`$(NAME)` / `%(NAME)` replaced by the macro's value where it has one."""

    def value(m: re.Match[str]) -> str:
        return macros.get(m.group(1), m.group(0))

    return re.sub(r"[$%]\(([^()]*)\)", value, text)


def resolve_include(indexes: list[MissionIndex], path: str, name: str) -> str | None:
    """The file an `#include` names: next to the file, the mission's folder, the include paths;
    a name with macros is tried with each vehicle's values."""
    names = [name]
    for index in indexes:
        for view in index.views:
            expanded = expand_macros(name, view.macros)
            if expanded not in names:
                names.append(expanded)
    for candidate in names:
        for folder in _search_folders(indexes, path):
            full = os.path.normpath(os.path.join(folder, candidate))
            if os.path.isfile(full):
                return full
    return None


def _behaviors_target(indexes: list[MissionIndex], path: str, lines: list[str], line: int) -> tuple[str, int, int] | None:
    """On a `behaviors = file.bhv` line: the behavior file and the columns of its name."""
    found = tx.param_at(lines[line])
    if found is None or found[0].lower() != "behaviors":
        return None
    start = tx.value_start(lines[line])
    if start is None:
        return None
    value = tx.strip_comment(lines[line])[start:]
    name = value.strip()
    if not name:
        return None
    begin = start + value.index(name)
    from ivpc.checker.engine import resolve_behavior_file

    target = os.path.abspath(resolve_behavior_file(path, name))
    if not os.path.isfile(target):
        for index in indexes:
            for view in index.views:
                expanded = expand_macros(name, view.macros)
                candidate = os.path.abspath(resolve_behavior_file(path, expanded))
                if os.path.isfile(candidate):
                    return candidate, begin, begin + len(name)
        return None
    return target, begin, begin + len(name)


def definition(indexes: list[MissionIndex], path: str, lines_of: Lines, line: int, col: int) -> list[types.Location]:
    lines = lines_of(path)
    if not 0 <= line < len(lines):
        return []
    text = lines[line]
    include = tx.include_at(text)
    if include is not None and include[1] <= col <= include[2]:
        target = resolve_include(indexes, path, include[0])
        return [_file_location(target)] if target else []
    behaviors = _behaviors_target(indexes, path, lines, line)
    if behaviors is not None and behaviors[1] <= col <= behaviors[2]:
        return [_file_location(behaviors[0])]
    macro = tx.macro_at(text, col)
    if macro is not None and macro.text:
        return _macro_definitions(indexes, path, lines_of, macro.text)
    line_text = _line_text(lines_of)
    mode = mode_value_at(indexes, path, lines, line, col)
    if mode is not None:
        var, values, _ = mode
        return _locations([s for value in values for i in indexes for s in i.mode_value_spans(var, value)], line_text)
    word = tx.variable_at(text, col)
    if word is None:
        return []
    spans = [a.span for i in indexes for _, a in i.accesses(word.text) if a.kind == "write" and a.span is not None]
    return _locations(spans, line_text)


def references(indexes: list[MissionIndex], path: str, lines_of: Lines, line: int, col: int,
               include_declaration: bool) -> list[types.Location]:
    lines = lines_of(path)
    if not 0 <= line < len(lines):
        return []
    word = tx.variable_at(lines[line], col)
    if word is None:
        return []
    spans = [a.span for i in indexes for _, a in i.accesses(word.text)
             if a.span is not None and (include_declaration or a.kind == "read")]
    return _locations(spans, _line_text(lines_of))


def _locations(spans: list[Span], line_text: Callable[[str, int], str]) -> list[types.Location]:
    out: list[types.Location] = []
    seen: set[tuple[str, int, int]] = set()
    for span in spans:
        key = (os.path.abspath(span.file), span.line, span.col)
        if key not in seen:
            seen.add(key)
            out.append(location(span, line_text))
    return out


def _macro_definitions(indexes: list[MissionIndex], path: str, lines_of: Lines, name: str) -> list[types.Location]:
    from ivpc.checker.engine import mission_files

    files = [path]
    for index in indexes:
        include_paths = [p for p in _search_folders(indexes, path)]
        files += sorted(mission_files(index.root, include_paths) - {path})
    out: list[types.Location] = []
    define = re.compile(r"^\s*#define\s+" + re.escape(name) + r"(\s|$)")
    for file in dict.fromkeys(files):
        for i, text in enumerate(lines_of(file)):
            if define.match(text):
                out.append(_line_location(file, i, text))
    assignment = re.compile(r"^\s*\"?" + re.escape(name) + r"\"?\s*=")
    settings = [i.fleet for i in indexes if i.fleet] + [i.config.source for i in indexes if i.config.source]
    for file in dict.fromkeys(f for f in settings if f):
        for i, text in enumerate(lines_of(file)):
            if assignment.match(text):
                out.append(_line_location(file, i, text))
    return out


def _line_location(path: str, line: int, text: str) -> types.Location:
    indent = len(text) - len(text.lstrip())
    return types.Location(
        uri=to_uri(path),
        range=types.Range(start=types.Position(line=line, character=tx.utf16_col(text, indent)),
                          end=types.Position(line=line, character=tx.utf16_col(text, len(text.rstrip())))),
    )


def document_links(indexes: list[MissionIndex], path: str, lines: list[str]) -> list[types.DocumentLink]:
    links: list[types.DocumentLink] = []
    for i, text in enumerate(lines):
        target: str | None = None
        start = end = 0
        include = tx.include_at(text)
        if include is not None:
            target = resolve_include(indexes, path, include[0])
            start, end = include[1], include[2]
        else:
            behaviors = _behaviors_target(indexes, path, lines, i)
            if behaviors is not None:
                target, start, end = behaviors
        if target is not None:
            links.append(types.DocumentLink(
                range=types.Range(start=types.Position(line=i, character=tx.utf16_col(text, start)),
                                  end=types.Position(line=i, character=tx.utf16_col(text, end))),
                target=to_uri(target),
            ))
    return links
