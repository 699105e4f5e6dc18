"""MOOS's `define: NAME = value` and `${NAME}` substitution in .moos files."""

from __future__ import annotations

from pathlib import Path

import pytest

from ivpc.grammar.load import load_file
from ivpc.grammar.moos_vars import expand_moos_variables
from ivpc.ir.models import MoosFile
from ivpc.ir.sourcemap import SourceMap

MISSION = """\
ServerHost = localhost
ServerPort = 9000
Community  = ${VNAME}
define: SPEED = 2.5
define:   START =  10,  -20

ProcessConfig = uSimMarine
{
  AppTick = 4
  START_SPEED = ${SPEED}
  START_POS = x=${START}
  // START_DEPTH = ${NOT_READ}
  START_HEADING = ${HEADING}
}
"""


def _params(moos: MoosFile, app: str) -> dict[str, str]:
    block = next(b for b in moos.blocks if b.app == app)
    return {p.name: p.value for p in block.params}


def _load(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, env: dict[str, str]) -> tuple[MoosFile, list[str]]:
    for name in ("VNAME", "HEADING", "SPEED", "NOT_READ"):
        monkeypatch.delenv(name, raising=False)
    for name, value in env.items():
        monkeypatch.setenv(name, value)
    path = tmp_path / "m.moos"
    path.write_text(MISSION)
    moos, diags = load_file(str(path))
    assert isinstance(moos, MoosFile)
    return moos, [f"{d.code}:{d.span.line if d.span else 0}" for d in diags]


def test_file_definitions_are_substituted_without_whitespace(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    moos, codes = _load(tmp_path, monkeypatch, {"VNAME": "henry", "HEADING": "90"})
    params = _params(moos, "uSimMarine")
    assert params["START_SPEED"] == "2.5"
    assert params["START_POS"] == "x=10,-20"
    assert params["START_HEADING"] == "90"
    community = moos.global_value("Community")
    assert community is not None and community.value == "henry"
    assert codes == ["P020:3", "P020:13"]  # from the environment, said once per name; comments skipped


def test_undefined_name_becomes_the_bare_name_with_a_warning(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    moos, codes = _load(tmp_path, monkeypatch, {})
    assert _params(moos, "uSimMarine")["START_HEADING"] == "HEADING"
    assert codes == ["P019:3", "P019:13"]


def test_a_file_definition_wins_over_the_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    text = "define: X = file\nA = ${X}\n"
    expanded, diags = expand_moos_variables(text, SourceMap.identity("f.moos", 3), {"X": "env"})
    assert expanded.splitlines()[1] == "A = file" and diags == []


def test_definitions_that_name_each_other_and_cycles_terminate() -> None:
    text = "define: A = ${B}\ndefine: B = ${A}\nV = ${A}\n"
    expanded, _ = expand_moos_variables(text, SourceMap.identity("f.moos", 4), {})
    assert "V = " in expanded  # a cycle stops after a bounded number of passes


def test_check_reads_the_substituted_value(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from ivpc.checker.engine import CheckOptions, check_paths

    monkeypatch.setenv("HEADING", "90")
    monkeypatch.setenv("VNAME", "henry")
    path = tmp_path / "m.moos"
    path.write_text(MISSION)
    found = {d.code for d in check_paths([str(path)], CheckOptions(semantic=False)).diagnostics}
    assert "S010" not in found  # START_SPEED = 2.5 after substitution, not `${SPEED}`


def test_a_reference_inside_a_trailing_comment_is_not_expanded() -> None:
    text = "A = 1   // see ${NOPE}\n"
    expanded, diags = expand_moos_variables(text, SourceMap.identity("f.moos", 2), {})
    assert expanded == text and diags == []
