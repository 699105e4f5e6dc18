"""The seeded-defect suite: for each rule, a small mission with the defect (`bad/`) and the same
mission without it (`good/`). Lines marked `// expect: CODE` in `bad/` are where the rule must
fire; it must fire nowhere else, and not at all on the clean twin.

A case folder is named `<CODE>_<what>`; several markers and codes may appear in one case.

Markers:
- `// expect: CODE[, CODE...]` at the end of a line: the code(s) must be reported on that line.
- `// expect-next-line: CODE[, CODE...]` on a line of its own: the code(s) must be reported on the
  next line. For defects whose line cannot carry a trailing comment without changing its meaning
  (an nsplug directive, where `//` is part of the argument; a last line ending in `\\`).
In a TOML file the marker sits inside a TOML comment: `key = 1  # // expect: C001`.

Each side is checked the way `ivpc check <side>/` checks it: with the configuration (`ivpc.toml`)
found walking up from the folder, so a case folder may carry an `ivpc.toml` with `[defines]` for
its templates; configuration errors (C001) count as reported diagnostics.
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest

from ivpc.checker.config import find_config
from ivpc.checker.engine import CheckOptions, check_paths
from ivpc.diagnostics import Diagnostic

CASES = Path(__file__).resolve().parent / "defects"
_CODES = r"([A-Z][0-9]{3}(?:\s*,\s*[A-Z][0-9]{3})*)"
_EXPECT = re.compile(r"//\s*expect:\s*" + _CODES)
_EXPECT_NEXT = re.compile(r"^\s*//\s*expect-next-line:\s*" + _CODES)


def _expected(folder: Path) -> set[tuple[str, str, int]]:
    marks = set()
    for f in sorted(folder.rglob("*")):
        if f.is_file():
            for i, line in enumerate(f.read_text(errors="replace").split("\n"), 1):
                nxt = _EXPECT_NEXT.search(line)
                m = nxt or _EXPECT.search(line)
                if m:
                    for code in m.group(1).split(","):
                        marks.add((code.strip(), f.name, i + 1 if nxt else i))
    return marks


def _check(folder: Path) -> list[Diagnostic]:
    config, config_diags = find_config(str(folder))
    return config_diags + check_paths([str(folder)], CheckOptions(config=config)).diagnostics


def _reported(folder: Path, codes: set[str]) -> set[tuple[str, str, int]]:
    return {(d.code, Path(d.span.file).name, d.span.line) for d in _check(folder) if d.code in codes and d.span}


# Cases whose rule does not fire through `ivpc check` today: bugs in the rule's wiring, kept visible.
# strict=True: the day the rule is fixed the xfail fails, and the entry must go.
KNOWN_BUGS: dict[str, str] = {}


def case_names() -> list[str]:
    return sorted(p.name for p in CASES.iterdir() if p.is_dir())


def _case_params() -> list[object]:
    return [
        pytest.param(name, marks=pytest.mark.xfail(strict=True, reason=KNOWN_BUGS[name])) if name in KNOWN_BUGS else name
        for name in case_names()
    ]


@pytest.mark.parametrize("case", _case_params())
def test_rule_fires_exactly_on_the_defect(case: str) -> None:
    expected = _expected(CASES / case / "bad")
    assert expected, f"{case}/bad has no '// expect: CODE' marker"
    codes = {code for code, _, _ in expected}
    assert case.split("_")[0] in codes
    assert _reported(CASES / case / "bad", codes) == expected
    assert _reported(CASES / case / "good", codes) == set()
    # The twin is a clean mission, not merely free of this one code.
    noisy = [str(d) for d in _check(CASES / case / "good") if d.severity != "info"]
    assert noisy == []


def test_next_line_marker_points_at_the_following_line(tmp_path: Path) -> None:
    (tmp_path / "m.bhv").write_text("a\n// expect-next-line: P068, N001\nb \\\n// expect: S001\n")
    assert _expected(tmp_path) == {("P068", "m.bhv", 3), ("N001", "m.bhv", 3), ("S001", "m.bhv", 4)}


# Cases whose marker comment is itself the defect: `{ // ...` on a declaration line, and a `//`
# inside an nsplug directive argument.
_MARKER_IS_THE_DEFECT = {"P055_brace_then_comment", "N011_comment_in_directive"}


def _without_markers(text: str) -> str:
    # A next-line marker becomes an empty line (line numbers stay); an end-of-line marker goes.
    lines = ["" if _EXPECT_NEXT.search(line) else re.sub(r"\s*//\s*expect:.*$", "", line) for line in text.split("\n")]
    return "\n".join(lines)


@pytest.mark.parametrize("case", [c for c in case_names() if c not in _MARKER_IS_THE_DEFECT])
def test_markers_do_not_change_what_is_reported(case: str, tmp_path: Path) -> None:
    """A marker is a comment; taking it out must leave every finding of the bad side as it was
    (a `//` after a declaration's `{`, for example, would itself be a defect)."""
    bad = CASES / case / "bad"
    copy = tmp_path / "bad"
    shutil.copytree(bad, copy)
    for f in copy.rglob("*"):
        if f.is_file():
            f.write_text(_without_markers(f.read_text(errors="replace")))

    def findings(folder: Path) -> set[tuple[str, str, int]]:
        return {(d.code, Path(d.span.file).name, d.span.line) for d in _check(folder) if d.span}

    assert findings(copy) == findings(bad)
