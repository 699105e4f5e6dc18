"""MOOS's own substitution in `.moos` files (shared/notes/upstream-parsing.md §2.1, seed-platform.md
§2): a line containing `define: NAME = value` defines NAME for the whole file (whitespace removed,
as the MOOS reader removes it), and `${NAME}` on any line is replaced by the file's value, else by
the environment variable NAME, else by the bare `NAME` (MOOS then prints "no shell or mission file
expansion found"). It runs after nsplug, on what MOOS itself would read.

The environment is read because MOOS reads it: a mission that relies on it checks and runs as it
would when launched from the same shell, and says so (P020). A substitution changes the length of
its line, so columns after it on that line point a little off; lines stay where they are.
"""

from __future__ import annotations

import os
import re
from collections.abc import Mapping

from ivpc.diagnostics import Code, Diagnostic, Severity
from ivpc.ir.sourcemap import SourceMap

P019 = Code(
    "P019",
    Severity.WARNING,
    "`${NAME}` with no definition",
    """What it detects: `${NAME}` in a .moos file with no `define: NAME = value` line in the file and no
environment variable NAME.

Why it matters: MOOS replaces it with the bare text `NAME` and prints "no shell or mission file
expansion found for ${NAME}"; the app then reads `NAME` as the value.

Example: `START_SPEED = ${SPEED}` with no `define: SPEED = 2` line.

Fix: add `define: SPEED = 2` to the file, or export SPEED in the shell that launches the mission.""",
)
P020 = Code(
    "P020",
    Severity.INFO,
    "`${NAME}` taken from the environment",
    """What it detects: `${NAME}` in a .moos file that no `define:` line defines, filled from the
environment variable NAME of the shell ivpc runs in.

Why it matters: the mission depends on the environment it is launched from; another shell, or CI,
may give another value or none.

Example: `Community = ${VNAME}` with `VNAME=henry` exported.

Fix: nothing, if that is intended; otherwise add `define: VNAME = henry` to the file.""",
)

_REFERENCE = re.compile(r"\$\{([^}]*)\}")
# Enough for any real chain of definitions that name each other; a cycle stops here.
_MAX_PASSES = 16


def file_definitions(lines: list[str]) -> dict[str, str]:
    """`define: NAME = value` lines, whitespace removed; a later definition replaces an earlier one."""
    defined: dict[str, str] = {}
    for line in lines:
        head, found, rest = line.partition("define:")
        if not found or head.strip().startswith("//"):
            continue
        compact = "".join(rest.split("//", 1)[0].split())
        name, equals, value = compact.partition("=")
        if equals and name:
            defined[name] = value
    return defined


def expand_moos_variables(
    text: str, source_map: SourceMap, environ: Mapping[str, str] | None = None
) -> tuple[str, list[Diagnostic]]:
    """`text` with every `${NAME}` replaced as MOOS replaces it, and a diagnostic for each name that
    came from the environment (P020, once per name) or from nowhere (P019, each place)."""
    if "${" not in text:
        return text, []
    env = os.environ if environ is None else environ
    lines = text.split("\n")
    defined = file_definitions(lines)
    diags: list[Diagnostic] = []
    from_environment: set[str] = set()
    for index, line in enumerate(lines):
        code, comment_mark, comment = line.partition("//")  # a comment is cut, never expanded
        if "${" not in code:
            continue
        for _ in range(_MAX_PASSES):
            match = _REFERENCE.search(code)
            if match is None:
                break
            name = match.group(1)
            if name in defined:
                value = defined[name]
            elif name in env:
                value = env[name]
                if name not in from_environment:
                    from_environment.add(name)
                    diags.append(P020(
                        f"`${{{name}}}` has no `define:` line in this file; it is taken from the environment "
                        f"({name}={value})",
                        source_map.span(index + 1, match.start() + 1, index + 1, match.end() + 1),
                        hint=f"add `define: {name} = {value}` to make the mission independent of the shell",
                    ))
            else:
                value = name
                diags.append(P019(
                    f"`${{{name}}}` is defined neither by a `define:` line nor by the environment; MOOS uses "
                    f"the bare text `{name}`",
                    source_map.span(index + 1, match.start() + 1, index + 1, match.end() + 1),
                    hint=f"add `define: {name} = VALUE` to the file, or export {name} before launching",
                ))
            code = code[: match.start()] + value + code[match.end() :]
        lines[index] = code + comment_mark + comment
    return "\n".join(lines), diags
