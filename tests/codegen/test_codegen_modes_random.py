"""Random mode declarations: the model is consistent with the evaluator, every format renders, the
JSON validates against the published schema, and `dot` accepts the DOT."""

from __future__ import annotations

import itertools
import json
import shutil
from pathlib import Path

import jsonschema
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ivpc.codegen import render_dot, render_json, render_mermaid, render_tree
from ivpc.codegen.modes import ModeModel, build_mode_model
from ivpc.commands.modes import analyse
from ivpc.grammar.load import load_file
from ivpc.ir.evaluate import evaluate_modes
from ivpc.ir.models import BehaviorFile

NAMES = ["A", "B", "C", "Survey", "Go-Home", "x_1"]
VARS = {"X": ["1", "2"], "Y": ["on", "off"]}


@st.composite
def mode_files(draw: st.DrawFn) -> str:
    lines: list[str] = []
    declared: list[str] = []
    for _ in range(draw(st.integers(1, 5))):
        name = draw(st.sampled_from(NAMES))
        parent = draw(st.sampled_from([None, *declared, "Typo"]))
        var = draw(st.sampled_from(sorted(VARS)))
        value = draw(st.sampled_from(VARS[var]))
        op = draw(st.sampled_from(["=", "!="]))
        else_value = draw(st.sampled_from([None, *NAMES]))
        lines.append(f"set MODE = {name} {{")
        if parent is not None:
            lines.append(f"  MODE = {parent}")
        lines.append(f"  {var} {op} {value}")
        lines.append("}" + (f" {else_value}" if else_value else ""))
        prefix = f"{parent}:" if parent else ""
        declared += [prefix + name] + ([prefix + else_value] if else_value else [])
    for i in range(draw(st.integers(0, 3))):
        target = draw(st.sampled_from([n.split(":")[-1] for n in declared] + ["Nowhere"]))
        op = draw(st.sampled_from(["==", "="]))
        lines += ["Behavior = BHV_ConstantSpeed", "{", f"  name = b{i}", f"  condition = MODE {op} {target}",
                  "  speed = 1", "}"]
    return "\n".join(lines) + "\n"


def _model(tmp_path: Path, text: str) -> tuple[BehaviorFile, ModeModel]:
    path = tmp_path / "r.bhv"
    path.write_text(text)
    bhv, diags = load_file(str(path))
    assert isinstance(bhv, BehaviorFile), diags
    return bhv, build_mode_model(bhv, analyse(bhv, matrix=True))


def _all_assignments(previous: list[str | None]) -> list[dict[str, str]]:
    out = []
    # Each input: unset, each literal the conditions use, and one value no condition names.
    for x, y, mode in itertools.product([None, *VARS["X"], "7"], [None, *VARS["Y"], "other"], previous):
        values = {k: v for k, v in {"X": x, "Y": y, "MODE": mode}.items() if v is not None}
        out.append(values)
    return out


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(text=mode_files())
def test_random_mode_files(tmp_path: Path, text: str) -> None:
    bhv, model = _model(tmp_path, text)
    (variable,) = model.variables
    status = {n.value: n.status for n in variable.nodes}
    realizable = {v for v, s in status.items() if s == "realizable"}
    # Oracle: brute force over every assignment of the inputs and every reachable previous mode.
    reached = {evaluate_modes(bhv.modes, values).get("MODE") for values in _all_assignments([None, *sorted(realizable)])}
    reached.discard(None)
    undecided = {v for v, s in status.items() if s == "unknown"}
    # The inputs' small domains cover every case the conditions distinguish, so equality holds.
    assert reached - undecided == realizable - undecided
    for value, s in status.items():
        below = any(r.startswith(value + ":") for r in realizable)
        assert (s == "inner") == (below and value not in realizable), (value, s)
        if s == "unreachable":
            assert variable.node(value).reason is not None
    for node in variable.nodes:
        assert node.children == tuple(n.value for n in variable.nodes if n.parent == node.value)
    doc = json.loads(render_json.render([model], matrix=True))
    jsonschema.validate(doc, render_json.JSON_SCHEMA)
    assert render_mermaid.render(model, matrix=True).startswith("flowchart TB")
    assert "r.bhv" in render_tree.render([model], witness=True, matrix=True)
    dot = render_dot.render(model, witness=True)
    if shutil.which("dot"):
        image, problem = render_dot.run_dot(dot, "svg")
        assert image is not None, problem
