from __future__ import annotations

import json
from pathlib import Path

import jsonschema

from ivpc.checker.formats import to_github, to_json, to_sarif
from ivpc.diagnostics import Code, Related, Severity
from ivpc.ir.span import IncludeSite, Span

SCHEMA = Path(__file__).resolve().parent.parent / "data" / "sarif-schema-2.1.0.json"

DEMO = Code("T900", Severity.WARNING, "demo rule for format tests", doc="## What it detects\nNothing real.")


def _sample(tmp_path: Path) -> list:
    f = str(tmp_path / "meta_vehicle.bhv")
    plug = str(tmp_path / "plug_a.moos")
    return [
        DEMO("speed is 100, above 5", Span(file=f, line=3, col=5, end_line=3, end_col=8), hint="use 2"),
        DEMO(
            "included line: a, b: c%",
            Span(file=plug, line=2, col=1, chain=(IncludeSite(file=f, line=9),), macros=("VNAME",)),
            related=(Related(span=Span(file=f, line=1), message="declared here"),),
            severity=Severity.ERROR,
        ),
        DEMO("no location", None, severity=Severity.INFO),
    ]


def test_sarif_validates_against_official_schema(tmp_path: Path) -> None:
    log = json.loads(to_sarif(_sample(tmp_path), base=str(tmp_path)))
    jsonschema.validate(log, json.loads(SCHEMA.read_text()))
    results = log["runs"][0]["results"]
    assert [r["level"] for r in results] == ["note", "warning", "error"]
    loc = results[1]["locations"][0]["physicalLocation"]
    assert loc["artifactLocation"]["uri"] == "meta_vehicle.bhv"
    assert loc["region"] == {"startLine": 3, "startColumn": 5, "endLine": 3, "endColumn": 8}
    # the include chain becomes a related location pointing at the #include line
    related = results[2]["relatedLocations"]
    assert any(r["message"]["text"] == "included from here" and r["physicalLocation"]["region"]["startLine"] == 9 for r in related)
    assert log["runs"][0]["tool"]["driver"]["rules"][0]["id"] == "T900"


def test_github_annotations_escape_and_locate(tmp_path: Path) -> None:
    out = to_github(_sample(tmp_path), base=str(tmp_path)).splitlines()
    assert out[0].startswith("::notice title=T900::no location")
    assert out[1] == "::warning file=meta_vehicle.bhv,line=3,col=5,endLine=3,title=T900::speed is 100, above 5 (help: use 2)"
    assert out[2].startswith("::error file=plug_a.moos,line=2,col=1,title=T900::included line: a, b: c%25")


def test_json_output_keeps_chain_and_counts(tmp_path: Path) -> None:
    doc = json.loads(to_json(_sample(tmp_path), [str(tmp_path / "meta_vehicle.bhv")]))
    assert doc["summary"] == {"error": 1, "warning": 1, "info": 1}
    chained = [d for d in doc["diagnostics"] if d["severity"] == "error"][0]
    assert chained["span"]["include_chain"] == [{"file": str(tmp_path / "meta_vehicle.bhv"), "line": 9}]
    assert chained["span"]["macros"] == ["VNAME"]
