"""What the editor's buffer says around the cursor: the word, the block, the kind of line.

Everything here works on the current text of a document as a list of lines, with 0-based line
numbers and columns counted in characters (code points); `utf16_col` / `char_col` convert to and
from the UTF-16 units of LSP positions. The text may be half-typed: nothing here parses it as a
whole, each question is answered from the lines around the cursor.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

_HEADER = re.compile(r"^\s*(ProcessConfig|Behavior)\s*=\s*(\S*)", re.IGNORECASE)
_SET_HEADER = re.compile(r"^\s*set\s+([A-Za-z0-9_.\-]+)\s*=\s*([^\s{]*)", re.IGNORECASE)
_PARAM = re.compile(r"^\s*([^=/\s][^=]*?)\s*=")
_INCLUDE = re.compile(r"^(\s*#include\s+)(?:\"([^\"]+)\"|(\S+))")
_DEFINE = re.compile(r"^\s*#define\s+(\S+)\s*(.*)$")
_DIRECTIVE = re.compile(r"^\s*#(ifdef|ifndef|elseifdef|else|endif)\b")
_WORD = re.compile(r"[A-Za-z0-9_.\-:]+")
_VAR = re.compile(r"[A-Za-z_][A-Za-z0-9_\-]*")


def utf16_col(line: str, col: int) -> int:
    """The LSP (UTF-16) column of character column `col` of `line`."""
    prefix = line[:col]
    return col + sum(1 for ch in prefix if ord(ch) > 0xFFFF)


def char_col(line: str, units: int) -> int:
    """The character column of LSP (UTF-16) column `units` of `line`."""
    count = 0
    for i, ch in enumerate(line):
        if count >= units:
            return i
        count += 2 if ord(ch) > 0xFFFF else 1
    return len(line)


def split_lines(text: str) -> list[str]:
    """Lines as the editor counts them (`\\n`, `\\r\\n` or `\\r` ends a line)."""
    return re.split(r"\r\n|\r|\n", text)


def strip_comment(line: str) -> str:
    """The line without its `//` comment (MOOS and the helm drop everything after `//`)."""
    at = line.find("//")
    return line if at < 0 else line[:at]


@dataclass(frozen=True)
class Word:
    text: str
    start: int  # character columns, end exclusive
    end: int


def word_at(line: str, col: int, pattern: re.Pattern[str] = _WORD) -> Word | None:
    """The token of `pattern` that contains column `col` (or ends there)."""
    for m in pattern.finditer(line):
        if m.start() <= col <= m.end():
            return Word(m.group(), m.start(), m.end())
    return None


def variable_at(line: str, col: int) -> Word | None:
    """A MOOS variable name under the cursor (letters, digits, `_`, `-`)."""
    return word_at(line, col, _VAR)


def macro_at(line: str, col: int) -> Word | None:
    """The macro name of a `$(NAME)` / `%(NAME)` reference containing the cursor."""
    for m in re.finditer(r"[$%]\(([^()\s]*)\)?", line):
        if m.start() <= col <= m.end():
            return Word(m.group(1), m.start(1), m.start(1) + len(m.group(1)))
    return None


def open_macro(line: str, col: int) -> str | None:
    """The name typed so far after an unclosed `$(` / `%(` just before the cursor, else None."""
    m = re.search(r"[$%]\(([A-Za-z0-9_]*)$", line[:col])
    return m.group(1) if m else None


@dataclass
class Block:
    """A `ProcessConfig = APP` or `Behavior = TYPE` block around a line, or a `set` block."""

    kind: str  # "processconfig" | "behavior" | "set"
    name: str  # the app, the behavior type, or the mode variable
    header: int  # line of the header
    value: str = ""  # for a set block: the mode value
    set_names: list[str] = field(default_factory=list)  # parameter names written in the block


def enclosing_block(lines: list[str], line: int) -> Block | None:
    """The block whose `{ ... }` contains `line` (or whose header is above it, not yet closed)."""
    depth = 0
    for i in range(min(line, len(lines) - 1), -1, -1):
        text = strip_comment(lines[i])
        if i < line:
            depth += text.count("}") - text.count("{")
            if depth > 0:
                continue
        header = _HEADER.match(text)
        set_header = _SET_HEADER.match(text)
        if header or set_header:
            if i == line:
                return None  # on the header itself
            if header:
                block = Block(header.group(1).lower(), header.group(2), i)
            else:
                assert set_header is not None
                block = Block("set", set_header.group(1), i, value=set_header.group(2))
            block.set_names = _names_in_block(lines, i + 1)
            return block
        if depth < 0:
            depth = 0
    return None


def _names_in_block(lines: list[str], start: int) -> list[str]:
    names: list[str] = []
    opened = False
    for i in range(start, len(lines)):
        text = strip_comment(lines[i])
        if _HEADER.match(text):
            break
        if "{" in text:
            opened = True
        m = _PARAM.match(text.replace("{", " "))
        if m and opened:
            names.append(m.group(1).strip())
        if "}" in text and opened:
            break
    return names


def header_value_at(line: str, col: int) -> tuple[str, Word] | None:
    """On a `ProcessConfig = X` / `Behavior = X` line with the cursor on or after the `=`: the
    header keyword (lower-cased) and the value word (possibly empty, at the cursor)."""
    m = _HEADER.match(strip_comment(line))
    if not m or col < line.index("=") + 1:
        return None
    return m.group(1).lower(), Word(m.group(2), m.start(2), m.end(2))


def param_at(line: str) -> tuple[str, int, int] | None:
    """`name = ...` on this line: the name and its columns; None for other lines."""
    text = strip_comment(line)
    m = _PARAM.match(text)
    if not m or _HEADER.match(text):
        return None
    return m.group(1).strip(), m.start(1), m.start(1) + len(m.group(1).strip())


def value_start(line: str) -> int | None:
    """The column just after the first `=` of a `name = value` line."""
    at = line.find("=")
    return None if at < 0 else at + 1


def include_at(line: str) -> tuple[str, int, int] | None:
    """An `#include` line: the file name as written and its columns."""
    m = _INCLUDE.match(line.replace("\t", " "))
    if not m:
        return None
    name = m.group(2) or m.group(3)
    start = m.start(2) if m.group(2) else m.start(3)
    return name, start, start + len(name)


def defines(lines: list[str]) -> dict[str, int]:
    """Macro name -> line of its `#define` (the first)."""
    out: dict[str, int] = {}
    for i, text in enumerate(lines):
        m = _DEFINE.match(text)
        if m:
            out.setdefault(m.group(1), i)
    return out


def directive_regions(lines: list[str]) -> list[tuple[int, int]]:
    """(first, last) line of each `#ifdef`/`#ifndef` ... `#endif` region and of each branch."""
    regions: list[tuple[int, int]] = []
    stack: list[int] = []
    for i, text in enumerate(lines):
        m = _DIRECTIVE.match(text)
        if not m:
            continue
        word = m.group(1)
        if word in ("ifdef", "ifndef"):
            stack.append(i)
        elif word in ("elseifdef", "else") and stack:
            regions.append((stack[-1], i - 1))
            stack[-1] = i
        elif word == "endif" and stack:
            regions.append((stack.pop(), i))
    return [(a, b) for a, b in regions if b > a]
