"""`ivpc check` and `ivpc run` against the real helm: shared/helm-accept holds 792 verdicts of
pHelmIvP (MOOS-IvP 24.8) on probed behavior parameter values (its README says how a case becomes a
.moos and a .bhv). For every case of a behavior ivpc models:

- `ivpc check` reports an error on the probed line exactly for the `malconfig` cases, and none on
  that line for the `ok` ones (a warning is right where the helm accepts a value but clips or
  ignores it, or where its run-time warnings show the value does nothing);
- the runtime's helm (`ivpc run` builds it from the same files) refuses exactly the `malconfig`
  cases, so an accepted value also works in a run.

Cases of behaviors ivpc does not model yet are collected and skipped, each saying so; modelling a
behavior means adding its schema (and runtime behavior) and removing it from NOT_MODELLED.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from conftest import SHARED

from ivpc.checker.engine import CheckOptions, check_paths, clear_load_cache
from ivpc.diagnostics import Diagnostic, Severity
from ivpc.runtime.helm_script import load_helm

CASES_FILE = SHARED / "helm-accept" / "cases.jsonl"

# Behaviors of the cases whose schemas ivpc does not have yet (none: all 29 are modelled).
NOT_MODELLED: frozenset[str] = frozenset()

# Cases the real helm accepts at start but that break the run: errors all the same (the README of
# shared/helm-accept). BHV_Timer `status_suffix =` (the helm aborts at start) is not among the
# recorded cases; tests/checker/test_helm_accept_bounds.py covers it.
ERROR_THOUGH_ACCEPTED = {
    ("BHV_GoToDepth", "depth", ""): "accepted, then the helm crashes once the behavior runs",
}

MOOS_TEMPLATE = """\
ServerHost = localhost
ServerPort = 9000
Community  = alpha
MOOSTimeWarp = 1
LatOrigin  = 43.825300
LongOrigin = -70.330400

ProcessConfig = pHelmIvP
{{
  AppTick   = 4
  CommsTick = 4
  Behaviors = test.bhv
{domains}
}}
"""


def _cases() -> list[Any]:
    if not CASES_FILE.exists():
        return [pytest.param(None, marks=pytest.mark.skip(reason=f"needs ../shared ({CASES_FILE} not found)"))]
    cases = [json.loads(line) for line in CASES_FILE.read_text(encoding="utf-8").splitlines() if line.strip()]
    params = []
    for case in cases:
        marks = ()
        if case["behavior"] in NOT_MODELLED:
            marks = (pytest.mark.skip(reason=f"{case['behavior']}: behavior not modelled yet"),)
        shown = case["value"] if case["value"] is not None else "<bare>"
        params.append(pytest.param(case, marks=marks, id=f"{case['id']}-{case['behavior']}-{case['param']}={shown}"))
    return params


def _write(case: dict[str, Any], folder: Path) -> tuple[Path, int]:
    """The case as files (README of shared/helm-accept) and the 1-based line of the probe."""
    (folder / "test.bhv").write_text(case["bhv_block"], encoding="utf-8")
    domains = "\n".join(f"  Domain    = {d}" for d in case["domain"])
    (folder / "test.moos").write_text(MOOS_TEMPLATE.format(domains=domains), encoding="utf-8")
    lines = case["bhv_block"].splitlines()
    if case["value"] is None:
        probe = [i for i, line in enumerate(lines, 1) if line.strip() == case["param"]]
    else:
        probe = [i for i, line in enumerate(lines, 1)
                 if "=" in line and line.split("=", 1)[0].strip() == case["param"]
                 and line.split("=", 1)[1].strip() == case["value"].strip()]
    return folder / "test.moos", probe[-1]


def _expected(case: dict[str, Any]) -> bool:
    """Whether an error belongs on the probed line."""
    return case["verdict"] == "malconfig" or (case["behavior"], case["param"], case["value"]) in ERROR_THOUGH_ACCEPTED


def _errors_on(diags: list[Diagnostic], line: int) -> list[Diagnostic]:
    return [d for d in diags if d.severity is Severity.ERROR and d.span is not None
            and Path(d.span.file).name == "test.bhv" and d.span.line == line]


def _shown(diags: list[Diagnostic]) -> str:
    return "; ".join(f"{d.code} {d.severity.value} line {d.span.line if d.span else '?'}: {d.message}" for d in diags)


@pytest.mark.parametrize("case", _cases())
def test_check_errs_on_the_probed_line_exactly_when_the_helm_refuses(case: dict[str, Any], tmp_path: Path) -> None:
    moos, probe = _write(case, tmp_path)
    if case["verdict"] == "malconfig":
        # The helm counts lines from 0 (README): its message names the line before the probe.
        assert any(f"Line {probe - 1}:" in m for m in case["messages"]), (probe, case["messages"])
    clear_load_cache()
    diags = check_paths([str(moos)], CheckOptions()).diagnostics
    errors = _errors_on(diags, probe)
    context = f"{case['param']} = {case['value']!r}: the helm says {case['verdict']} {case['messages']}; ivpc: " + _shown(diags)
    if _expected(case):
        assert errors, context
    else:
        assert not errors, context


@pytest.mark.parametrize("case", _cases())
def test_run_builds_the_helm_exactly_when_the_helm_accepts(case: dict[str, Any], tmp_path: Path) -> None:
    moos, probe = _write(case, tmp_path)
    _helm, diags = load_helm(str(moos))
    errors = _errors_on(diags, probe)
    context = f"{case['param']} = {case['value']!r}: the helm says {case['verdict']}; ivpc run: " + _shown(diags)
    if _expected(case):
        assert errors, context
    else:
        assert not [d for d in diags if d.severity is Severity.ERROR], context
