"""Render diagnostics for people: `file:line:col: severity: message [CODE]`, a code frame with a
caret, the hint, related locations and the nsplug include chain.

Rendering is the only place diagnostics become text for a terminal; machine formats (json, sarif,
github) live with the check command. Spans are resolved to source lines here, at render time.
"""

from __future__ import annotations

import re
import sys
from collections.abc import Iterable
from functools import lru_cache
from typing import TextIO

from rich.console import Console
from rich.markup import escape as _escape_markup

from ivpc import sources
from ivpc.diagnostics import Diagnostic, Severity, sort_key
from ivpc.ir.span import Span

_STYLE = {Severity.ERROR: "bold red", Severity.WARNING: "bold yellow", Severity.INFO: "bold cyan"}


# Control characters (an ESC sequence in a value, a bell) would act on the terminal: each is shown
# as one U+FFFD, so a code frame's caret stays under its column. Tabs are kept.
_CONTROL = re.compile(r"[\x00-\x08\x0a-\x1f\x7f-\x9f]")


def escape(text: str) -> str:
    """`text` (a path, a value, a message) as it must reach a rich console: never read as markup,
    with no control character; the console itself has emoji codes and highlighting off."""
    return _escape_markup(_CONTROL.sub("\ufffd", text))


def _read_lines(path: str) -> tuple[str, ...]:
    """The lines of `path` as the checker read it (an editor's text for it included)."""
    return _lines_of(path, sources.stamp(path))


@lru_cache(maxsize=256)
def _lines_of(path: str, _stamp: tuple[str, object]) -> tuple[str, ...]:
    from ivpc.grammar.load import not_text

    try:
        data = sources.read_bytes(path)
    except OSError:
        return ()
    if not_text(data) is not None:
        return ()  # no code frame for a file that is not text (P021)
    return tuple(data.decode("utf-8", errors="replace").split("\n"))


def source_line(span: Span) -> str | None:
    lines = _read_lines(span.file)
    if 1 <= span.line <= len(lines):
        return lines[span.line - 1].rstrip("\r")
    return None


def make_console(stream: TextIO | None = None, color: bool | None = None) -> Console:
    stream = stream or sys.stdout
    return Console(
        file=stream,
        force_terminal=color,
        no_color=color is False,
        # Nothing a mission file or a path contains is styled: our own markup escapes every
        # user string (escape()), and `:100:`-style emoji codes and highlighting are off.
        emoji=False,
        highlight=False,
        soft_wrap=True,
        width=10_000 if not stream.isatty() else None,
    )


def print_diagnostic(console: Console, d: Diagnostic, *, frame: bool = True) -> None:
    where = f"{d.span}: " if d.span else ""
    sev = d.severity.value
    console.print(
        f"[bold]{escape(where)}[/bold][{_STYLE[d.severity]}]{sev}[/]: {escape(d.message)} [dim]{escape(f'[{d.code}]')}[/dim]"
    )
    if frame and d.span is not None:
        text = source_line(d.span)
        if text is not None:
            num = str(d.span.line)
            pad = " " * len(num)
            shown = text.expandtabs(1)
            start = max(d.span.col - 1, 0)
            end = d.span.end_col - 1 if d.span.end_col and d.span.end_line in (None, d.span.line) else start + 1
            width = max(end - start, 1)
            console.print(f"[dim]{pad} |[/dim]")
            console.print(f"[dim]{num} |[/dim] {escape(shown)}")
            console.print(f"[dim]{pad} |[/dim] {' ' * start}[{_STYLE[d.severity]}]{'^' * width}[/]")
    for site in reversed(d.span.chain if d.span else ()):
        console.print(f"  [dim]note: included from {escape(f'{site.file}:{site.line}')}[/dim]")
    if d.span and d.span.macros:
        console.print(f"  [dim]note: line expanded with macros {escape(', '.join(d.span.macros))}[/dim]")
    for rel in d.related:
        console.print(f"  [dim]note: {escape(str(rel.span))}: {escape(rel.message)}[/dim]")
    if d.hint:
        console.print(f"  [green]help[/green]: {escape(d.hint)}")


def print_diagnostics(console: Console, diagnostics: Iterable[Diagnostic], *, frame: bool = True) -> None:
    for d in sorted(diagnostics, key=sort_key):
        print_diagnostic(console, d, frame=frame)


def summary_line(diagnostics: list[Diagnostic]) -> str:
    counts = {s: sum(1 for d in diagnostics if d.severity is s) for s in Severity}
    if not diagnostics:
        return "no problems found"
    parts = [f"{counts[s]} {s.value}{'s' if counts[s] != 1 else ''}" for s in Severity if counts[s]]
    return "found " + ", ".join(parts)
