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

_SEVERITY_MEANS = {
    "error": "the real helm or app refuses the mission, or the mission certainly does not do what it says",
    "warning": "the mission runs, but not as written",
    "info": "style, or what ivpc cannot judge",
}


def in_a_run(code: Code) -> str:
    """What `ivpc run` does with an error of this code (the severity policy, docs/check.md)."""
    if code.refuses_launch:
        return ("**refused**. As an error, it is what the real MOOS-IvP refuses at launch (the helm's MALCONFIG, an "
                "app that exits) or what the runtime cannot run; `ivpc run` and `ivpc compile` refuse the mission")
    return ("**runs**. The real helm launches the mission; `ivpc run` prints the finding, runs the mission and its "
            "summary shows what happens (the all-stop, the behavior that never runs)")


def rule_page(code: Code) -> str:
    body = code.doc.strip() or "_No documentation yet._"
    if code.removed is not None:
        return (f"# {code.code}: {code.title} (removed)\n\n**Removed**: {code.removed} It is no longer reported; "
                f"the code keeps this meaning and is never reused.\n\n{body}\n")
    severity = code.severity.value
    return (f"# {code.code}: {code.title}\n\nDefault severity: **{severity}** ({_SEVERITY_MEANS[severity]}; "
            f"[severity policy](../check.md#severities))\n\nAn error of this code in a run: {in_a_run(code)}.\n\n{body}\n")


def index_page(codes: list[Code]) -> str:
    lines = [
        "# Rule reference",
        "",
        "Every diagnostic ivpc reports has a stable code. This reference is generated from the code",
        "catalogue (`python -m ivpc.checker.rule_docs`); `ivpc rules` lists the same table and",
        "`ivpc explain CODE` prints one page in the terminal.",
        "",
        "Severities follow what the real system does ([severity policy](../check.md#severities)):",
        "**error** = the real helm or app refuses the mission (MALCONFIG, the app exits), or the mission",
        "certainly does not do what it says in every run; **warning** = it runs, but not as written;",
        "**info** = style. The column \"an error in a run\" says whether `ivpc run` refuses the mission for",
        "an error of that code (what MOOS-IvP refuses at launch) or runs it and shows the effect.",
        "",
    ]
    family = ""
    for code in codes:
        if code.family != family:
            family = code.family
            lines += ["", f"## {family}: {family_title(family)}", "", "| code | severity | an error in a run | title |",
                      "|---|---|---|---|"]
        run = "refused" if code.refuses_launch else "runs"
        if code.removed is not None:
            severity, run = "removed", "-"
        else:
            severity = code.severity.value
        lines.append(f"| [{code.code}]({code.code}.md) | {severity} | {run} | {code.title} |")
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
