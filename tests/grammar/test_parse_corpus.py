"""Every mission file of ../shared/corpus parses: as written, expanded with each nsplug case's
macros, and nsplug's own expected outputs. The files that are genuinely malformed are listed here
with the codes and lines they must produce; every other file must produce no P diagnostic.

Also: a diagnostic about a line that came from a plug file or a macro names the original
file:line:col and the include chain."""

from __future__ import annotations

import json
import os
from collections import Counter
from pathlib import Path

import pytest
from conftest import shared_path

from ivpc.diagnostics import Diagnostic, Severity
from ivpc.grammar.bhv_parser import parse_bhv
from ivpc.grammar.load import LoadOptions, file_kind, load_file, load_mission
from ivpc.grammar.moos_parser import parse_moos
from ivpc.ir.models import BehaviorFile, MoosFile
from ivpc.ir.span import IncludeSite


def _corpus_files() -> list[Path]:
    root = shared_path("corpus")
    return sorted(
        p for p in root.rglob("*") if p.suffix in (".moos", ".bhv") and "nsplug-expected" not in p.parts
    )


def _rel(path: str | Path) -> str:
    return os.path.relpath(str(path), str(shared_path("corpus")))


def _p_codes(diags: list[Diagnostic]) -> Counter[tuple[str, str, int]]:
    return Counter((d.code, _rel(d.span.file), d.span.line) for d in diags if d.code.startswith("P") and d.span)


# Files that are genuinely malformed (loaded with default options: templates expanded with no
# macros given, unknown macros left in place). Values: (code, file, line) -> count.
MALFORMED: dict[tuple[str, bool], dict[tuple[str, str, int], int]] = {
    # A second `ProcessConfig = uProcessWatch` block: MOOS reads only the first.
    ("moos-ivp-minicourse/lab_charlie_dana_baseline/meta_shoreside.moos", True): {
        ("P013", "moos-ivp-minicourse/lab_charlie_dana_baseline/meta_shoreside.moos", 115): 1,
    },
    # Mode-block conditions made of macros that the template never defines: `$(PATH_FOUND_VAR) = true`.
    ("moos-ivp-monte-carlo/missions/monte_carlo/meta_vehicle.bhv", True): {
        ("P103", "moos-ivp-monte-carlo/missions/monte_carlo/meta_vehicle.bhv", line): 1
        for line in (22, 23, 28, 29, 34)
    },
    # The same kind of template handed to the helm without nsplug: its directives are fatal `#`
    # lines and its macros stay in the conditions.
    ("moos-ivp-monte-carlo/missions/meta_vehicle.bhv", False): {
        **{("P051", "moos-ivp-monte-carlo/missions/meta_vehicle.bhv", n): 1 for n in (4, 5, 6, 7, 8, 11, 18, 20, 22)},
        **{("P103", "moos-ivp-monte-carlo/missions/meta_vehicle.bhv", n): 1 for n in (35, 36, 41, 42, 47, 52)},
    },
}
# `templating = false` in every block of the language-server inventory: the helm ignores it.
TEMPLATING_FALSE = "language-server-examples/all_behaviors.bhv"


def test_every_corpus_file_parses() -> None:
    files = _corpus_files()
    assert len(files) > 100
    for path in files:
        ir, diags = load_file(str(path))
        assert isinstance(ir, MoosFile | BehaviorFile), path
        found = _p_codes(diags)
        rel = _rel(path)
        if rel == TEMPLATING_FALSE:
            assert set(found) and {c for c, _, _ in found} == {"P066"}
            assert sum(found.values()) == 40
            continue
        assert dict(found) == MALFORMED.get((rel, True), {}), rel


@pytest.mark.parametrize(("rel", "expand"), sorted(MALFORMED))
def test_malformed_files_report_at_the_right_lines(rel: str, expand: bool) -> None:
    path = shared_path("corpus", rel)
    _, diags = load_file(str(path), options=LoadOptions(expand=None if expand else False))
    assert dict(_p_codes(diags)) == MALFORMED[(rel, expand)]


def _cases() -> list[dict[str, object]]:
    with open(shared_path("corpus", "nsplug-cases.jsonl"), encoding="utf-8") as f:
        return [json.loads(line) for line in f if line.strip()]


def _macros(args: list[str]) -> dict[str, str]:
    return dict(a.split("=", 1) for a in args[2:] if "=" in a and not a.startswith("-"))


def test_every_nsplug_case_parses_after_expansion_with_its_macros() -> None:
    root = shared_path("corpus")
    checked = 0
    for case in _cases():
        rel_input = str(case["input"])
        if not rel_input.endswith((".moos", ".bhv")):
            continue
        path = root / str(case["corpus"]) / str(case["dir"]) / rel_input
        args = [str(a) for a in case["args"]]  # type: ignore[attr-defined]
        ir, diags = load_file(str(path), _macros(args))
        assert isinstance(ir, MoosFile | BehaviorFile), case["id"]
        errors = {(d.code, _rel(d.span.file)) for d in diags if d.code.startswith("P") and d.severity is Severity.ERROR and d.span}
        kind = str(case["kind"])
        if kind.startswith(("real", "all", "branch")):
            # every macro the mission uses is defined: the expanded file must be clean
            assert errors == set(), (case["id"], errors)
        checked += 1
    assert checked > 400


def test_empty_macro_values_make_initialize_pairs_without_values() -> None:
    # `initialize X = $(MACRO)` with MACRO defined empty: the helm rejects the pair.
    path = shared_path("corpus", "moos-ivp-monte-carlo/missions/monte_carlo/meta_vehicle.bhv")
    text = path.read_text()
    names = {n for line in text.splitlines() if line.lstrip().lower().startswith("initialize") for n in _refs(line)}
    assert names
    _, diags = load_file(str(path), {n: "" for n in names})
    assert {d.code for d in diags if d.code.startswith("P0")} == {"P058"}


def _refs(line: str) -> list[str]:
    out = []
    rest = line
    while "$(" in rest:
        rest = rest[rest.index("$(") + 2 :]
        out.append(rest.split(")", 1)[0])
    return out


def test_nsplug_expected_outputs_parse() -> None:
    root = shared_path("corpus")
    parsed = 0
    for case in _cases():
        rel_input = str(case["input"])
        out = root / "nsplug-expected" / f"{case['id']}.out"
        if not out.exists() or not rel_input.endswith((".moos", ".bhv")):
            continue
        text = out.read_text(encoding="utf-8", errors="replace")
        parse = parse_moos if file_kind(rel_input) == "moos" else parse_bhv
        ir, diags = parse(text, path=str(out))
        assert ir is not None
        if str(case["kind"]).startswith(("real", "all", "branch")):
            assert not [d for d in diags if d.code.startswith("P") and d.severity is Severity.ERROR], case["id"]
        parsed += 1
    assert parsed > 300


# ---- spans through the source map ---------------------------------------------------------------


def test_diagnostic_in_a_plug_file_names_the_plug_line_and_the_include_chain(tmp_path: Path) -> None:
    (tmp_path / "meta.moos").write_text("ServerPort = 9000\n\n#include plug_helm.moos\n")
    (tmp_path / "plug_helm.moos").write_text(
        "// helm\nProcessConfig = pHelmIvP\n{\n  domain = speed:0:$(MAXSPD)\n  domain = course:0:359:360\n}\n"
    )
    moos, diags = load_file(str(tmp_path / "meta.moos"), {"MAXSPD": "4"})
    assert isinstance(moos, MoosFile)
    (bad,) = [d for d in diags if d.code == "P012"]
    assert bad.span is not None
    assert bad.span.file == str(tmp_path / "plug_helm.moos")
    assert (bad.span.line, bad.span.col) == (4, 12)
    assert bad.span.chain == (IncludeSite(file=str(tmp_path / "meta.moos"), line=3),)
    assert "MAXSPD" in bad.span.macros
    # the good domain line still made it into the IR, with its own original span
    (course,) = moos.helm_domain
    assert course.span.file.endswith("plug_helm.moos") and course.span.line == 5


def test_bhv_spans_after_macro_substitution_point_at_the_template(tmp_path: Path) -> None:
    (tmp_path / "meta.bhv").write_text(
        "initialize DEPLOY = false\n"
        "Behavior = BHV_Waypoint\n"
        "{\n"
        "  name = wpt_$(VNAME)\n"
        "  points = $(START_POS)\n"
        "  speed 2\n"
        "}\n"
    )
    bhv, diags = load_file(str(tmp_path / "meta.bhv"), {"VNAME": "henry", "START_POS": "10,-20"})
    assert isinstance(bhv, BehaviorFile)
    (wpt,) = bhv.behaviors
    assert wpt.name == "wpt_henry"
    points = wpt.get("points")[0]
    assert points.value == "10,-20" and points.value_span.line == 5 and points.value_span.col == 12
    (bad,) = [d for d in diags if d.code == "P062"]
    assert bad.span is not None and bad.span.file == str(tmp_path / "meta.bhv") and bad.span.line == 6


def test_mission_follows_the_helm_behaviors_line(tmp_path: Path) -> None:
    (tmp_path / "alpha.moos").write_text(
        "Community = alpha\nProcessConfig = pHelmIvP\n{\n  behaviors = alpha.bhv\n  behaviors = missing.bhv\n}\n"
    )
    (tmp_path / "alpha.bhv").write_text("Behavior = BHV_Loiter\n{\n  name = l\n}\n")
    mission, diags = load_mission(str(tmp_path / "alpha.moos"))
    assert mission is not None
    assert [b.path for b in mission.behavior_files] == [str(tmp_path / "alpha.bhv")]
    assert [(d.code, d.span.line if d.span else 0) for d in diags] == [("P017", 5)]


def test_real_berta_mission_with_its_launch_macros() -> None:
    path = shared_path("corpus", "moos-ivp-minicourse/lab_henry_gilda_baseline/meta_vehicle.bhv")
    bhv, diags = load_file(str(path), {"VNAME": "henry", "START_POS": "0,0", "LOITER_POS": "x=0,y=-75"})
    assert isinstance(bhv, BehaviorFile) and not [d for d in diags if d.severity is Severity.ERROR]
    assert [m.full_value for m in bhv.modes] == [
        "ACTIVE",
        "ACTIVE:STATION-KEEPING",
        "ACTIVE:RETURNING",
        "ACTIVE:LOITERING",
    ]
    loiter = bhv.behaviors[0].get("polygon")[0]
    assert "x=0,y=-75" in loiter.value and "henry_LOITER" in loiter.value


def test_bhv_plug_error_is_rendered_with_its_include_chain(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from ivpc.cli import main

    (tmp_path / "meta_vehicle.bhv").write_text(
        "initialize DEPLOY = false\n#include plug_loiter.bhv\nBehavior = BHV_Waypoint\n{\n  name = w\n}\n"
    )
    (tmp_path / "plug_loiter.bhv").write_text("// loiter\nBehavior = BHV_Loiter\n{\n  name = $(VNAME)_loiter\n  pwt 100\n}\n")
    bhv, diags = load_file(str(tmp_path / "meta_vehicle.bhv"), {"VNAME": "henry"})
    assert isinstance(bhv, BehaviorFile)
    assert [b.name for b in bhv.behaviors] == ["henry_loiter", "w"]
    loiter_name = bhv.behaviors[0].get("name")[0]
    assert loiter_name.span.file == str(tmp_path / "plug_loiter.bhv") and loiter_name.span.line == 4
    assert loiter_name.span.macros == ("VNAME",)
    (bad,) = [d for d in diags if d.code == "P062"]
    assert bad.span is not None and (bad.span.file, bad.span.line, bad.span.col) == (str(tmp_path / "plug_loiter.bhv"), 5, 3)
    assert bad.span.chain == (IncludeSite(file=str(tmp_path / "meta_vehicle.bhv"), line=2),)

    assert main(["parse", str(tmp_path / "meta_vehicle.bhv"), "-D", "VNAME=henry"]) == 1
    out = capsys.readouterr().out
    assert f"{tmp_path / 'plug_loiter.bhv'}:5:3: error" in out
    assert f"included from {tmp_path / 'meta_vehicle.bhv'}:2" in out
    assert "5 |   pwt 100" in out
