"""Every diagnostic code that `ivpc check` can report on mission files has a seeded-defect case.

The seeded-defect suite (test_seeded_defects.py) proves a rule fires exactly on its defect and not
on the clean twin; this test keeps that promise complete: a new checkable code without a case
folder under tests/checker/defects/ fails here. Codes `ivpc check` cannot produce on a folder of
mission files are listed in EXEMPT, each with the reason.
"""

from __future__ import annotations

import re

from test_seeded_defects import CASES, _expected, case_names

from ivpc.checker.registry import load_all_codes

# Families `ivpc check` never reports on mission files: R codes come from the runtime
# (`ivpc run`, the plan compiler, the solver), F codes from fleet files and launch scripts
# (`ivpc targ`, a fleet .toml), not from .moos/.bhv files; T codes are declared by test modules
# for themselves (the demo rules of the format and suppression tests).
EXEMPT_FAMILIES = ("R", "F", "T")

EXEMPT = {
    # No file:line: only for a path named on the command line that does not exist.
    "C003": "file named on the command line that does not exist (no span, no mission line to mark)",
    "C900": "internal error of a rule: a bug in ivpc, not a defect a mission can be seeded with",
    "N015": "template that cannot be opened: needs an unreadable file, which git cannot store",
    "N017": "bad line in an nsplug --macros file: only `ivpc nsplug --macros`, never `ivpc check`",
    "P020": "`${NAME}` filled from the environment: depends on the shell the tests run in "
            "(tests/grammar/test_moos_vars.py sets it)",
    "P016": "tokenizer failure: no input is known to cause it (a guard for a bug in the grammar)",
    "P017": "unreadable .moos/.bhv: needs an unreadable file, which git cannot store",
    "P021": "a file that is not text cannot carry an `// expect:` mark; tests/test_terminal_output.py "
            "seeds binary .moos/.bhv files and their clean twins",
    "P072": "unparsable trailing text: no input is known to cause it (a guard for a bug in the grammar)",
    "S007": "a behavior plugin that cannot be used: needs a broken plugin package installed "
            "(tests/test_plugins.py installs one and checks S007)",
}

_CODE = re.compile(r"^[A-Z][0-9]{3}$")


def _covered() -> set[str]:
    """Codes some case's bad/ side marks with `// expect:` (not merely names in its folder)."""
    return {code for case in case_names() for code, _, _ in _expected(CASES / case / "bad")}


def test_every_check_code_has_a_seeded_case() -> None:
    checkable = {c.code for c in load_all_codes()
                 if not c.code.startswith(EXEMPT_FAMILIES) and c.removed is None} - set(EXEMPT)
    missing = sorted(checkable - _covered())
    assert missing == [], f"codes without a seeded-defect case under {CASES}: {missing}"


def test_exemptions_name_real_codes_without_cases() -> None:
    known = {c.code for c in load_all_codes()}
    assert all(_CODE.match(code) for code in EXEMPT)
    assert set(EXEMPT) <= known, f"exempt codes no longer in the catalogue: {sorted(set(EXEMPT) - known)}"
    # An exempt code that gained a case is no longer exempt: drop it from EXEMPT.
    assert set(EXEMPT).isdisjoint(_covered())


def test_case_folders_are_named_after_a_marked_code() -> None:
    for case in case_names():
        code = case.split("_")[0]
        assert _CODE.match(code), f"{case}: folder name must start with CODE_"
        assert code in {c for c, _, _ in _expected(CASES / case / "bad")}, f"{case}: bad/ never marks {code}"
