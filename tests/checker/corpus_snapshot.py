"""The `ivpc check` report over ../shared/corpus, as a reviewed snapshot.

Each line of corpus_report.txt is `severity code file:line` for one diagnostic; an error line
carries ` -- <why this is a real defect>` after it. `python tests/checker/corpus_snapshot.py`
rewrites the file from the current checker, keeping the justifications of lines that stay;
tests/checker/test_corpus_report.py fails when the report changes or an error has no
justification.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
SNAPSHOT = HERE / "corpus_report.txt"
CORPORA = ("moos-ivp-minicourse", "moos-ivp-monte-carlo", "language-server-examples")


def current_report(corpus_root: Path) -> list[str]:
    from ivpc.checker.engine import CheckOptions, check_paths

    old = os.getcwd()
    os.chdir(corpus_root)
    try:
        result = check_paths(list(CORPORA), CheckOptions())
    finally:
        os.chdir(old)
    lines = set()
    for d in result.diagnostics:
        where = f"{d.span.file}:{d.span.line}" if d.span else "-"
        lines.add(f"{d.severity.value} {d.code} {where}")
    order = {"error": 0, "warning": 1, "info": 2}
    return sorted(lines, key=lambda s: (order[s.split()[0]], s.split()[2], s.split()[1]))


def read_snapshot() -> dict[str, str]:
    """report line -> justification ('' when none)."""
    entries: dict[str, str] = {}
    if not SNAPSHOT.exists():
        return entries
    for raw in SNAPSHOT.read_text().splitlines():
        if not raw.strip() or raw.startswith("#"):
            continue
        line, _, why = raw.partition(" -- ")
        entries[line.strip()] = why.strip()
    return entries


def write_snapshot(report: list[str], justifications: dict[str, str]) -> None:
    header = [
        "# ivpc check over ../shared/corpus: severity code file:line [-- why an error is a real defect]",
        "# Regenerate with: python tests/checker/corpus_snapshot.py (justifications are kept).",
    ]
    body = [f"{line} -- {justifications[line]}" if justifications.get(line) else line for line in report]
    SNAPSHOT.write_text("\n".join(header + body) + "\n")


if __name__ == "__main__":
    sys.path.insert(0, str(HERE.parent))
    from conftest import SHARED

    report = current_report(SHARED / "corpus")
    write_snapshot(report, read_snapshot())
    errors = [line for line in report if line.startswith("error")]
    missing = [line for line in errors if not read_snapshot().get(line)]
    print(f"{len(report)} report lines, {len(errors)} errors, {len(missing)} without a justification")
