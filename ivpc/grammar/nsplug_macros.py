"""nsplug macro substitution on one line: `$(X)`, `%(X)`, `$(X=d)`, `$(X:=d)`.

The algorithm follows what today's nsplug does (shared/notes/upstream-parsing.md §1.7), including
the parts that look accidental, because `ivpc nsplug` must produce the same bytes:

* repeated passes over the line; in each pass every macro is tried in byte-lexicographic order of
  its name; passes stop when one substitutes nothing or more than 100 substitutions were made;
* a value of `<defined>` (a bare `NAME` argument or a value-less `#define`) substitutes as "";
* `%(X)` substitutes the ASCII upper-case of the value;
* defaults apply only to references that are still unexpanded after the passes, and an empty
  default (`$(X=)`) is no default;
* anything still looking like `$(` or `%(` afterwards makes the line "undefined".

Besides the expanded text, `expand_line` reports which macro names were substituted and which
references stayed unknown, so the preprocessor can build its source map and findings.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

DEFINED = "<defined>"  # the value nsplug stores for a macro defined without a value
MAX_SUBSTITUTIONS = 100

_UPPER = {c: c - 32 for c in range(ord("a"), ord("z") + 1)}


def ascii_upper(text: str) -> str:
    """C `toupper` in the C locale: only a-z change (Python's str.upper would touch 'ß', 'é', ...)."""
    return text.translate(_UPPER)


def effective_value(raw: str) -> str:
    return "" if raw == DEFINED else raw


@dataclass(frozen=True)
class MacroRef:
    """One `$(body)` or `%(body)` reference in a line; `start`/`end` are 0-based, end exclusive."""

    sigil: str  # "$" or "%"
    body: str
    start: int
    end: int

    @property
    def text(self) -> str:
        return f"{self.sigil}({self.body})"

    @property
    def name(self) -> str:
        """The macro name: the body without its default (`:=` is preferred over `=`)."""
        if ":=" in self.body:
            return self.body.split(":=", 1)[0]
        return self.body.split("=", 1)[0]

    @property
    def default(self) -> str | None:
        """The default value, or None when there is none (an empty default is not a default)."""
        if ":=" in self.body:
            value = self.body.split(":=", 1)[1]
        elif "=" in self.body:
            value = self.body.split("=", 1)[1]
        else:
            return None
        return value or None


# From `$(` or `%(` to the FIRST `)`: a body may contain `$(` but never `)`.
_REF = re.compile(r"([$%])\(([^)]*)\)")


def find_refs(line: str) -> list[MacroRef]:
    """Every `$(...)`/`%(...)` in `line`, left to right, each running to the first `)` after its `(`."""
    if "(" not in line:
        return []
    return [MacroRef(m.group(1), m.group(2), m.start(), m.end()) for m in _REF.finditer(line)]


def has_macro_syntax(line: str) -> bool:
    """What nsplug treats as "may contain an undefined macro": any `$(` or `%(`, closed or not."""
    return "$(" in line or "%(" in line


def _reduce_to_base(line: str, name: str, sep: str) -> str:
    """Rewrite `$(NAME<sep>default)` and `%(NAME<sep>default)` to `$(NAME)` / `%(NAME)`."""
    if sep not in line:
        return line
    for ref in find_refs(line):
        if sep in ref.body and ref.body.split(sep, 1)[0] == name:
            line = line.replace(ref.text, f"{ref.sigil}({name})")
    return line


@dataclass(frozen=True)
class LineExpansion:
    text: str  # the fully substituted line (what `-l` emits); nsplug's default emits it only if `defined`
    substituted: tuple[str, ...]  # names whose values were substituted, in first-use order
    unknown: tuple[str, ...]  # names of references left unexpanded
    capped: bool  # stopped at the substitution cap (a self-referencing value)

    @property
    def defined(self) -> bool:
        return not has_macro_syntax(self.text)


def expand_line(line: str, macros: dict[str, str]) -> LineExpansion:
    """Substitute macros in one line exactly as nsplug does."""
    if not has_macro_syntax(line) or not line.strip(" \t\r\n"):
        return LineExpansion(line, (), (), False)
    substituted: dict[str, None] = {}
    total = 0
    capped = False
    names = sorted(macros)
    while True:
        in_pass = 0
        for name in names:
            if "(" + name not in line:
                continue  # nothing of this macro is on the line: every step below is a no-op
            value = effective_value(macros[name])
            key = f"$({name})"
            upper_key = f"%({name})"
            if value == "":
                line = _reduce_to_base(line, name, "=")
            else:
                line = _reduce_to_base(line, name, ":=")
                line = _reduce_to_base(line, name, "=")
            if upper_key in line:
                line = line.replace(upper_key, ascii_upper(value))
                substituted[name] = None
            if upper_key in line:
                line = line.replace(upper_key, ascii_upper(value))
                in_pass += 1
            if key in line:
                line = line.replace(key, value)
                substituted[name] = None
                in_pass += 1
        total += in_pass
        if in_pass == 0:
            break
        if total > MAX_SUBSTITUTIONS:
            capped = True
            break
    for ref in find_refs(line):
        default = ref.default
        if default is not None:
            line = line.replace(ref.text, default if ref.sigil == "$" else ascii_upper(default))
            substituted[ref.name] = None
    unknown = tuple(dict.fromkeys(ref.name for ref in find_refs(line)))
    if has_macro_syntax(line) and not unknown:
        unknown = ("",)  # an unclosed `$(`: no name to report
    return LineExpansion(line, tuple(substituted), unknown, capped)
