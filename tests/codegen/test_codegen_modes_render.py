"""`ivpc modes` output: snapshots (tree, DOT, Mermaid, JSON), the SVG's structure, a real SVG
renderer, and the command line's behaviour on errors and without graphviz.

Snapshots live in tests/codegen/snapshots/; regenerate them with IVPC_UPDATE_SNAPSHOTS=1 after a
deliberate change (and read the diff)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from ivpc.codegen import render_dot, render_json, render_mermaid, render_tree
from ivpc.codegen.modes import ModeModel, build_mode_model
from ivpc.commands import modes as modes_command
from ivpc.commands.modes import analyse
from ivpc.grammar.load import load_file
from ivpc.ir.models import BehaviorFile

ROOT = Path(__file__).resolve().parents[2]
SNAPSHOTS = Path(__file__).resolve().parent / "snapshots"
SVG = "{http://www.w3.org/2000/svg}"
CASES = {
    "figure14": "missions/examples/figure14.bhv",
    "figure14_corrected": "missions/examples/figure14_corrected.bhv",
    "bravo": "missions/bravo/bravo.bhv",
}


@pytest.fixture(autouse=True)
def _at_root(monkeypatch: pytest.MonkeyPatch) -> None:
    # Paths in the output are the paths as given: relative to the repository, like a user types them.
    monkeypatch.chdir(ROOT)


def _model(relative: str, matrix: bool = False) -> ModeModel:
    bhv, diags = load_file(relative)
    assert isinstance(bhv, BehaviorFile), diags
    return build_mode_model(bhv, analyse(bhv, matrix=matrix))


def _snapshot(name: str, text: str) -> None:
    path = SNAPSHOTS / name
    if os.environ.get("IVPC_UPDATE_SNAPSHOTS") == "1" or not path.exists():
        if not os.environ.get("IVPC_UPDATE_SNAPSHOTS") and os.environ.get("CI"):
            pytest.fail(f"snapshot {name} is missing")
        SNAPSHOTS.mkdir(exist_ok=True)
        path.write_text(text)
    assert text == path.read_text(), f"{name} changed; rerun with IVPC_UPDATE_SNAPSHOTS=1 if intended"


@pytest.mark.parametrize("case", sorted(CASES))
def test_snapshots(case: str) -> None:
    model = _model(CASES[case], matrix=True)
    _snapshot(f"{case}.tree.txt", render_tree.render([model], witness=True, matrix=True, width=140))
    _snapshot(f"{case}.dot", render_dot.render(model, witness=True))
    _snapshot(f"{case}.mmd", render_mermaid.render(model, matrix=True))
    _snapshot(f"{case}.json", render_json.render([model], matrix=True))


def test_tree_marks_unreachable_and_never_running() -> None:
    text = render_tree.render([_model(CASES["figure14"])], width=200)
    lines = text.splitlines()
    at = next(i for i, line in enumerate(lines) if "Alpha  {" in line)
    assert "UNREACHABLE" in lines[at]
    assert "why: overwritten" in lines[at + 1] and "set MODE = Bravo (line 33)" in lines[at + 1]
    assert "never run: spd_delta" in text
    bravo = next(line for line in text.splitlines() if "Bravo  {" in line)
    assert "reachable" in bravo and "UNREACHABLE" not in bravo


def test_json_document_follows_the_schema() -> None:
    doc = json.loads(render_json.render([_model(CASES["figure14_corrected"])]))
    assert doc["schema_version"] == 1
    (file_doc,) = doc["files"]
    (variable,) = file_doc["variables"]
    nodes = {n["value"]: n for n in variable["nodes"]}
    assert nodes["Alpha:Echo"]["status"] == "realizable" and nodes["Alpha"]["status"] == "inner"
    assert {"from": "MODE=Alpha:Echo", "to": "MODE=Alpha:Echo:Sierra"} in variable["edges"]
    assert len(variable["edges"]) == len(nodes) - len(variable["roots"])
    assert nodes["Alpha:Echo"]["behaviors"][0]["name"] == "spd_echo"


def _svg(model: ModeModel) -> ET.Element:
    image, problem = render_dot.run_dot(render_dot.render(model), "svg")
    assert image is not None, problem
    return ET.fromstring(image)


def _classes(root: ET.Element, kind: str) -> list[tuple[str, ET.Element]]:
    return [(g.get("class", ""), g) for g in root.iter(f"{SVG}g") if g.get("class", "").split()[:1] == [kind]]


def _text(g: ET.Element) -> str:
    return " ".join(t.text or "" for t in g.iter(f"{SVG}text"))


needs_dot = pytest.mark.skipif(shutil.which("dot") is None, reason="graphviz `dot` not installed (apt-get install graphviz)")


@needs_dot
def test_svg_structure_figure14() -> None:
    root = _svg(_model(CASES["figure14"]))
    nodes = _classes(root, "node")
    modes = [(c, g) for c, g in nodes if "mode" in c.split()]
    assert len(modes) == 9  # 7 MODE nodes + Sierra and Tango of `Mode`
    by_label = {_text(g).split()[0]: c for c, g in modes}
    assert "realizable" in by_label["Bravo"].split() and "leaf" in by_label["Bravo"].split()
    assert "unreachable" in by_label["Alpha"].split()
    assert "inner" in by_label["Charlie"].split()
    alpha = next(g for c, g in modes if _text(g).startswith("Alpha "))
    assert "set MODE = Bravo (line 33)" in _text(alpha)
    tooltip = next(a for a in alpha.iter(f"{SVG}a"))
    assert "never survives" in tooltip.get("{http://www.w3.org/1999/xlink}title", "")
    edges = _classes(root, "edge")
    assert sum("child" in c.split() for c, _ in edges) == 4  # Alpha->Delta, Alpha->Echo, Charlie->Foxtrot, ->Golf
    # Behaviors are attached to their mode node (cells of its label), never-running ones marked.
    with_behaviors = {_text(g).split()[0]: (c, _text(g)) for c, g in modes if "has-behaviors" in c.split()}
    assert sorted(with_behaviors) == ["Alpha:Delta", "Alpha:Echo", "Bravo", "Charlie:Foxtrot", "Charlie:Golf"]
    assert "spd_delta: BHV_ConstantSpeed" in with_behaviors["Alpha:Delta"][1]
    assert "NEVER RUNS" in with_behaviors["Alpha:Delta"][1] and "never-runs" in with_behaviors["Alpha:Delta"][0]
    assert "NEVER RUNS" not in with_behaviors["Bravo"][1] and "never-runs" not in with_behaviors["Bravo"][0]


@needs_dot
def test_svg_corrected_fills_exactly_the_manuals_nodes() -> None:
    root = _svg(_model(CASES["figure14_corrected"]))
    filled = {_text(g).split()[0] for c, g in _classes(root, "node") if "realizable" in c.split()}
    assert filled == {
        "Bravo", "Alpha:Delta", "Alpha:Echo", "Alpha:Echo:Sierra", "Alpha:Echo:Tango", "Charlie:Foxtrot", "Charlie:Golf",
    }
    assert not [c for c, _ in _classes(root, "node") if "unreachable" in c.split()]


@needs_dot
@pytest.mark.skipif(shutil.which("rsvg-convert") is None, reason="rsvg-convert not installed (apt-get install librsvg2-bin)")
def test_svg_renders_with_a_real_renderer(tmp_path: Path) -> None:
    svg = tmp_path / "f14.svg"
    assert modes_command.run([CASES["figure14"], "--format", "svg", "-o", str(svg)]) == 0
    png = tmp_path / "f14.png"
    done = subprocess.run(["rsvg-convert", str(svg), "-o", str(png)], capture_output=True, check=False)
    assert done.returncode == 0, done.stderr
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
    assert width > 200 and height > 100


@needs_dot
def test_png_written_by_dot(tmp_path: Path) -> None:
    out = tmp_path / "bravo.png"
    assert modes_command.run([CASES["bravo"], "--format", "png", "-o", str(out)]) == 0
    assert out.read_bytes()[:4] == b"\x89PNG"


def test_without_dot_svg_says_how_to_get_it_and_dot_still_works(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    monkeypatch.setattr("ivpc.codegen.render_dot.shutil.which", lambda name: None)
    out = tmp_path / "x.svg"
    assert modes_command.run([CASES["bravo"], "--format", "svg", "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "apt-get install graphviz" in err
    assert not out.exists()
    assert modes_command.run([CASES["bravo"], "--format", "dot"]) == 0
    assert capsys.readouterr().out.startswith("digraph modes {")


def test_unparseable_file_gives_diagnostics_not_a_picture(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.bhv"
    bad.write_text("Behavior = BHV_Waypoint\n{\n  name = w\n  condition = (MODE == \n}\nset MODE = A {\n")
    for fmt in ("tree", "json", "mermaid", "dot"):
        assert modes_command.run([str(bad), "--format", fmt]) == 1
        captured = capsys.readouterr()
        assert captured.out == ""
        assert "bad.bhv:" in captured.err and "nothing rendered" in captured.err


def test_moos_follows_its_behavior_files(capsys: pytest.CaptureFixture[str]) -> None:
    assert modes_command.run(["missions/bravo/bravo.moos", "--format", "json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert [f["file"] for f in doc["files"]] == ["missions/bravo/bravo.bhv"]


def test_template_renders_per_vehicle_from_the_fleet(capsys: pytest.CaptureFixture[str]) -> None:
    assert modes_command.run(["missions/berta/fleet.toml", "--format", "json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    vehicles = [f["vehicle"] for f in doc["files"]]
    assert len(vehicles) >= 2 and len(set(vehicles)) == len(vehicles)
    for f in doc["files"]:
        statuses = {n["value"]: n["status"] for n in f["variables"][0]["nodes"]}
        assert statuses["ACTIVE:RETURNING"] == "realizable"


def test_png_needs_an_output_file(capsys: pytest.CaptureFixture[str]) -> None:
    assert modes_command.run([CASES["bravo"], "--format", "png"]) == 2
    assert "-o" in capsys.readouterr().err


def test_json_output_validates_against_the_published_schema(capsys: pytest.CaptureFixture[str]) -> None:
    import jsonschema

    assert modes_command.run(["--schema"]) == 0
    schema = json.loads(capsys.readouterr().out)
    assert schema == render_json.JSON_SCHEMA
    assert modes_command.run([CASES["figure14"], "--format", "json", "--matrix"]) == 0
    jsonschema.validate(json.loads(capsys.readouterr().out), schema)


def test_mermaid_for_several_vehicles_is_one_fenced_diagram_each(capsys: pytest.CaptureFixture[str]) -> None:
    assert modes_command.run(["missions/berta/fleet.toml", "--format", "mermaid"]) == 0
    page = capsys.readouterr().out
    assert page.count("```mermaid\nflowchart TB") == page.count("## meta_vehicle.bhv (vehicle ") >= 2
