"""Suppression comments: `// ivpc: ignore[CODE, ...]` and `// ivpc: ignore-file[CODE, ...]`.

A comment on a line of its own applies to the next line; at the end of a line it applies to that
line. Without `[...]` it applies to every code. A code may be a prefix (`ignore[M0]`). Comments
that suppress nothing are reported (C002) so stale ones get cleaned up.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, field

from ivpc.diagnostics import Code, Diagnostic, Severity
from ivpc.ir.span import Span
from ivpc.report import _read_lines

UNUSED_SUPPRESSION = Code(
    "C002",
    Severity.INFO,
    "suppression comment suppresses nothing",
    doc="""\
## What it detects
An `// ivpc: ignore[CODE]` comment for which no diagnostic of that code was reported on the line it
covers.

## Why it matters
Stale suppressions hide the next real problem on that line.

## Example
```
speed = 2   // ivpc: ignore[S010]
```
when `speed = 2` is fine.

## Fix
Delete the comment, or correct the code it names.
""",
)

_PATTERN = re.compile(r"//\s*ivpc:\s*(ignore-file|ignore)\b(?:\[([^\]]*)\])?")


@dataclass
class _Suppression:
    file: str
    line: int  # the line the comment is on
    target: int | None  # the line it covers; None for ignore-file
    codes: tuple[str, ...]  # empty = every code
    used: set[str] = field(default_factory=set)

    def covers(self, d: Diagnostic) -> bool:
        return not self.codes or any(d.code.startswith(c) for c in self.codes)


def _scan(file: str) -> list[_Suppression]:
    found = []
    for i, line in enumerate(_read_lines(file), 1):
        m = _PATTERN.search(line)
        if not m:
            continue
        codes = tuple(c.strip().upper() for c in (m.group(2) or "").split(",") if c.strip())
        if m.group(1) == "ignore-file":
            found.append(_Suppression(file, i, None, codes))
        else:
            own_line = line[: m.start()].strip() == ""
            found.append(_Suppression(file, i, i + 1 if own_line else i, codes))
    return found


def apply_suppressions(diagnostics: Sequence[Diagnostic], files: Sequence[str]) -> list[Diagnostic]:
    """Drop suppressed diagnostics; add C002 for suppressions in `files` that matched nothing."""
    by_file: dict[str, list[_Suppression]] = {}
    for f in {*files, *(d.span.file for d in diagnostics if d.span)}:
        by_file[f] = _scan(f)
    kept: list[Diagnostic] = []
    for d in diagnostics:
        hit = None
        if d.span is not None:
            for s in by_file.get(d.span.file, ()):
                if (s.target is None or s.target == d.span.line) and s.covers(d):
                    hit = s
                    break
        if hit is None:
            kept.append(d)
        else:
            hit.used.add(d.code)
    for f in files:
        for s in by_file.get(f, ()):
            if not s.used:
                what = ", ".join(s.codes) if s.codes else "any code"
                kept.append(
                    UNUSED_SUPPRESSION(
                        f"this suppression of {what} matched no diagnostic",
                        Span(file=f, line=s.line),
                        hint="remove the comment, or name the code it should suppress",
                    )
                )
    return kept
