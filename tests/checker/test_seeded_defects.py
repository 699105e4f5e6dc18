"""The seeded-defect suite: for each rule, a small mission with the defect (`bad/`) and the same
mission without it (`good/`). Lines marked `// expect: CODE` in `bad/` are where the rule must
fire; it must fire nowhere else, and not at all on the clean twin.

A case folder is named `<CODE>_<what>`; several markers and codes may appear in one case.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from ivpc.checker.engine import CheckOptions, check_paths

CASES = Path(__file__).resolve().parent / "defects"
_EXPECT = re.compile(r"//\s*expect:\s*([A-Z][0-9]{3}(?:\s*,\s*[A-Z][0-9]{3})*)")


def _expected(folder: Path) -> set[tuple[str, str, int]]:
    marks = set()
    for f in sorted(folder.rglob("*")):
        if f.is_file():
            for i, line in enumerate(f.read_text().split("\n"), 1):
                m = _EXPECT.search(line)
                if m:
                    for code in m.group(1).split(","):
                        marks.add((code.strip(), f.name, i))
    return marks


def _reported(folder: Path, codes: set[str]) -> set[tuple[str, str, int]]:
    result = check_paths([str(folder)], CheckOptions())
    return {(d.code, Path(d.span.file).name, d.span.line) for d in result.diagnostics if d.code in codes and d.span}


@pytest.mark.parametrize("case", sorted(p.name for p in CASES.iterdir() if p.is_dir()))
def test_rule_fires_exactly_on_the_defect(case: str) -> None:
    expected = _expected(CASES / case / "bad")
    assert expected, f"{case}/bad has no '// expect: CODE' marker"
    codes = {code for code, _, _ in expected}
    assert case.split("_")[0] in codes
    assert _reported(CASES / case / "bad", codes) == expected
    assert _reported(CASES / case / "good", codes) == set()
    # The twin is a clean mission, not merely free of this one code.
    noisy = [str(d) for d in check_paths([str(CASES / case / "good")], CheckOptions()).diagnostics if d.severity != "info"]
    assert noisy == []
