"""docs/rules/ is generated from the code catalogue; it must not drift from it."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

# Run in a fresh interpreter: test modules declare demo codes that are not part of ivpc.
_SCRIPT = "import json; from ivpc.checker.rule_docs import expected_pages; print(json.dumps(expected_pages()))"


def _expected() -> dict[str, str]:
    out = subprocess.run([sys.executable, "-c", _SCRIPT], capture_output=True, text=True, check=True).stdout
    pages: dict[str, str] = json.loads(out)
    return pages


def test_docs_rules_match_the_catalogue() -> None:
    pages = _expected()
    folder = ROOT / "docs" / "rules"
    on_disk = {p.name: p.read_text(encoding="utf-8") for p in folder.glob("*.md")}
    stale = sorted(set(on_disk) - set(pages))
    missing = sorted(set(pages) - set(on_disk))
    differ = sorted(n for n in pages if n in on_disk and on_disk[n] != pages[n])
    assert (missing, stale, differ) == ([], [], []), "run: python -m ivpc.checker.rule_docs"


def test_every_code_is_documented_with_the_four_sections() -> None:
    pages = _expected()
    undocumented = []
    for name, text in pages.items():
        if name == "README.md":
            continue
        lowered = text.lower()
        if not all(h in lowered for h in ("detects", "matters", "example", "fix")):
            undocumented.append(name)
    assert undocumented == []
