"""`ivpc graph`: who writes and reads each variable, the two marks, `--var`, and the formats."""

from __future__ import annotations

import json
import shutil
import textwrap
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from ivpc.codegen import xref_graph
from ivpc.commands import graph as graph_command
from ivpc.ir.xref import Access

ROOT = Path(__file__).resolve().parents[2]
BRAVO = str(ROOT / "missions" / "bravo" / "bravo.moos")


def _json(capsys: pytest.CaptureFixture[str], *args: str) -> dict[str, dict[str, object]]:
    assert graph_command.run([*args, "--format", "json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["schema_version"] == 1
    return {v["name"]: v for v in doc["variables"]}


def test_bravo_deploy_writers_and_readers(capsys: pytest.CaptureFixture[str]) -> None:
    variables = _json(capsys, BRAVO, "--var", "DEPLOY")
    assert list(variables) == ["DEPLOY"]
    deploy = variables["DEPLOY"]
    writers = {w["source"] for w in deploy["written_by"]}  # type: ignore[attr-defined]
    assert "initialize DEPLOY = false" in writers
    assert "app pMarineViewer" in writers
    assert any(w.startswith("behavior waypt_return") for w in writers)
    readers = {r["source"] for r in deploy["read_by"]}  # type: ignore[attr-defined]
    assert readers == {"set MODE = ACTIVE"}
    assert deploy["read_never_written"] is False and deploy["written_never_read"] is False


def test_marks_read_never_written_and_written_never_read(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bhv = tmp_path / "m.bhv"
    bhv.write_text(
        textwrap.dedent(
            """
            initialize UNUSED_FLAG = true

            Behavior = BHV_Waypoint
            {
              name = w
              condition = OPERATOR_GO = true
              endflag = DONE_NOBODY_READS = true
              points = 0,0
            }
            """
        )
    )
    variables = _json(capsys, str(bhv))
    assert variables["OPERATOR_GO"]["read_never_written"] is True
    assert variables["UNUSED_FLAG"]["written_never_read"] is True
    assert variables["DONE_NOBODY_READS"]["written_never_read"] is True
    # Status variables every behavior publishes are not flagged.
    assert variables["WPT_STAT"]["written_never_read"] is False
    assert graph_command.run([str(bhv), "--marked"]) == 0
    marked = capsys.readouterr().out
    assert "OPERATOR_GO  [READ BUT NEVER WRITTEN]" in marked
    assert "WPT_STAT" not in marked


def test_unknown_var_suggests_a_close_name(capsys: pytest.CaptureFixture[str]) -> None:
    assert graph_command.run([BRAVO, "--var", "DEPLOI"]) == 1
    assert "did you mean DEPLOY" in capsys.readouterr().err


def test_edges_point_from_writer_to_variable_to_reader() -> None:
    graph = xref_graph.build_graph(
        [Access("X", "write", "initialize X = 1", "initialize", None, "1"), Access("X", "read", "behavior b", "condition")]
    )
    assert graph.has_edge("src:initialize X = 1", "var:X")
    assert graph.has_edge("var:X", "src:behavior b")
    assert not graph.nodes["var:X"]["read_never_written"]


@pytest.mark.skipif(shutil.which("dot") is None, reason="graphviz `dot` not installed (apt-get install graphviz)")
def test_svg_of_one_variable(tmp_path: Path) -> None:
    out = tmp_path / "deploy.svg"
    assert graph_command.run([BRAVO, "--var", "DEPLOY", "--format", "svg", "-o", str(out)]) == 0
    root = ET.fromstring(out.read_bytes())
    classes = [g.get("class", "") for g in root.iter("{http://www.w3.org/2000/svg}g")]
    assert sum(c.startswith("node var") for c in classes) == 1
    assert sum(c.startswith("node source") for c in classes) == 4  # 3 writers + 1 reader
    assert sum(c == "edge write" for c in classes) == 3 and sum(c == "edge read" for c in classes) == 1


def test_dot_and_tree_formats(capsys: pytest.CaptureFixture[str]) -> None:
    assert graph_command.run([BRAVO, "--format", "dot"]) == 0
    assert capsys.readouterr().out.startswith("digraph xref {")
    assert graph_command.run([BRAVO]) == 0
    tree = capsys.readouterr().out
    assert "DEPLOY\n" in tree and "  read by: set MODE = ACTIVE" in tree


BERTA_FLEET = str(ROOT / "missions" / "berta" / "fleet.toml")


def test_fleet_file_gives_one_graph_per_community(capsys: pytest.CaptureFixture[str]) -> None:
    assert graph_command.run([BERTA_FLEET, "--format", "json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    by_vehicle = {v["vehicle"]: {var["name"] for var in v["variables"]} for v in doc["vehicles"]}
    assert set(by_vehicle) == {"henry", "gilda", "shoreside"}
    assert "DEPLOY" in by_vehicle["henry"] and "DEPLOY" in by_vehicle["gilda"]
    assert "DEPLOY_ALL" in by_vehicle["shoreside"]  # the viewer's button, shared to the vehicles
    henry = next(v for v in doc["vehicles"] if v["vehicle"] == "henry")
    deploy = next(var for var in henry["variables"] if var["name"] == "DEPLOY")
    assert "pShare of meta_shoreside.moos" in {w["source"] for w in deploy["written_by"]}
    assert graph_command.run([BERTA_FLEET, "--var", "DEPLOY"]) == 0
    tree = capsys.readouterr().out
    assert "== vehicle henry ==" in tree and "== vehicle gilda ==" in tree
    assert "== vehicle shoreside ==" not in tree  # no DEPLOY in the shoreside community


def test_fleet_vehicle_option_keeps_one_community(capsys: pytest.CaptureFixture[str]) -> None:
    assert graph_command.run([BERTA_FLEET, "--vehicle", "gilda", "--format", "json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert "vehicles" not in doc and any(v["name"] == "DEPLOY" for v in doc["variables"])
    assert graph_command.run([BERTA_FLEET, "--vehicle", "nobody"]) == 2
    assert "unknown vehicle 'nobody' (vehicles: henry, gilda, shoreside)" in capsys.readouterr().err


def test_template_is_expanded_per_configured_vehicle(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "ivpc.toml").write_text(
        '[vehicles.alder]\nSTART = "ALDER_GO"\n[vehicles.birch]\nSTART = "BIRCH_GO"\n'
    )
    (tmp_path / "meta.bhv").write_text(textwrap.dedent("""\
        initialize $(START) = false
        Behavior = BHV_ConstantSpeed
        {
          name = go
          condition = $(START) = true
          speed = 1
        }
        """))
    assert graph_command.run([str(tmp_path / "meta.bhv"), "--format", "json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    names = {v["vehicle"]: {var["name"] for var in v["variables"]} for v in doc["vehicles"]}
    assert "ALDER_GO" in names["alder"] and "ALDER_GO" not in names["birch"]
    assert "BIRCH_GO" in names["birch"]
    dot_exit = graph_command.run([str(tmp_path / "meta.bhv"), "--format", "dot"])
    dot = capsys.readouterr().out
    assert dot_exit == 0 and "subgraph cluster_0" in dot and 'label="vehicle birch"' in dot
