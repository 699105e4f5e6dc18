"""The rule reference in docs/rules/, generated from the code catalogue.

`python -m ivpc.checker.rule_docs` rewrites docs/rules/; tests/checker/test_rule_docs.py fails when
the committed pages differ from what the catalogue produces.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from ivpc.checker.registry import family_title, load_all_codes
from ivpc.diagnostics import Code
from ivpc.ioutil import write_atomic


def rule_page(code: Code) -> str:
    body = code.doc.strip() or "_No documentation yet._"
    return f"# {code.code}: {code.title}\n\nDefault severity: **{code.severity.value}**\n\n{body}\n"


def index_page(codes: list[Code]) -> str:
    lines = [
        "# Rule reference",
        "",
        "Every diagnostic ivpc reports has a stable code. This reference is generated from the code",
        "catalogue (`python -m ivpc.checker.rule_docs`); `ivpc rules` lists the same table and",
        "`ivpc explain CODE` prints one page in the terminal.",
        "",
    ]
    family = ""
    for code in codes:
        if code.family != family:
            family = code.family
            lines += ["", f"## {family}: {family_title(family)}", "", "| code | severity | title |", "|---|---|---|"]
        lines.append(f"| [{code.code}]({code.code}.md) | {code.severity.value} | {code.title} |")
    return "\n".join(lines) + "\n"


def expected_pages() -> dict[str, str]:
    codes = load_all_codes()
    pages = {f"{c.code}.md": rule_page(c) for c in codes}
    pages["README.md"] = index_page(codes)
    return pages


def write_pages(directory: Path) -> list[str]:
    directory.mkdir(parents=True, exist_ok=True)
    pages = expected_pages()
    for name, text in pages.items():
        target = directory / name
        if not target.exists() or target.read_text(encoding="utf-8") != text:
            write_atomic(str(target), text)
    stale = [p.name for p in directory.glob("*.md") if p.name not in pages]
    for name in stale:
        os.unlink(directory / name)
    return sorted(pages)


if __name__ == "__main__":
    root = Path(__file__).resolve().parents[2]
    written = write_pages(root / "docs" / "rules")
    print(f"docs/rules: {len(written)} pages", file=sys.stderr)
