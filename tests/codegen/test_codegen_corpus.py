"""Every .bhv of ../shared/corpus renders in every `ivpc modes` format without an error."""

from __future__ import annotations

import json
import shutil
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from conftest import shared_path

from ivpc.checker.engine import CheckOptions, load_cached
from ivpc.codegen import render_dot, render_json, render_mermaid, render_tree
from ivpc.codegen.modes import build_mode_model
from ivpc.commands.modes import analyse
from ivpc.diagnostics import Severity
from ivpc.ir.models import BehaviorFile


def _corpus_files() -> list[Path]:
    return sorted(shared_path("corpus").rglob("*.bhv"))


def test_every_corpus_bhv_renders_in_every_format() -> None:
    files = _corpus_files()
    assert files, "the corpus has no .bhv files"
    have_dot = shutil.which("dot") is not None
    for path in files:
        bhv, diags = load_cached(str(path), {}, CheckOptions(), True)
        assert isinstance(bhv, BehaviorFile), (path, diags)
        assert not [d for d in diags if d.severity is Severity.ERROR], path
        model = build_mode_model(bhv, analyse(bhv))
        # Every declared mode value is a node, and every behavior is listed once.
        declared = {(e.var, v) for e in bhv.modes for v in (e.full_value, e.full_else_value) if v}
        nodes = {(n.var, n.value) for var in model.variables for n in var.nodes}
        assert declared <= nodes, path
        assert len(model.behaviors) == len(bhv.behaviors)
        tree = render_tree.render([model], witness=True)
        assert path.name in tree
        doc = json.loads(render_json.render([model]))
        assert sum(len(v["nodes"]) for v in doc["files"][0]["variables"]) == len(nodes)
        assert render_mermaid.render(model).startswith("flowchart TB")
        dot = render_dot.render(model, witness=True)
        if have_dot:
            image, problem = render_dot.run_dot(dot, "svg")
            assert image is not None, (path, problem)
            root = ET.fromstring(image)
            mode_nodes = [
                g for g in root.iter("{http://www.w3.org/2000/svg}g") if "mode" in g.get("class", "").split()
            ]
            assert len(mode_nodes) == len(nodes), path
            png, problem = render_dot.run_dot(dot, "png")
            assert png is not None and png[:4] == b"\x89PNG", (path, problem)
    if not have_dot:
        pytest.skip("graphviz `dot` not installed: SVG/PNG not rendered (apt-get install graphviz)")
