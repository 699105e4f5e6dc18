"""The mode-tree model: reachability as the checker proves it, behaviors per mode, the matrix."""

from __future__ import annotations

import textwrap
from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st

from ivpc.codegen.modes import ModeModel, build_mode_model, matrix_key
from ivpc.commands.modes import analyse
from ivpc.grammar.load import load_file
from ivpc.ir.evaluate import evaluate_modes
from ivpc.ir.models import BehaviorFile

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "missions" / "examples"

# The manual's realizable nodes (seed L2903-2908; missions/examples/README.md).
MANUAL_REALIZABLE = {
    "Bravo",
    "Alpha:Delta",
    "Alpha:Echo",
    "Alpha:Echo:Sierra",
    "Alpha:Echo:Tango",
    "Charlie:Foxtrot",
    "Charlie:Golf",
}


def load(path: Path) -> BehaviorFile:
    bhv, diags = load_file(str(path))
    assert isinstance(bhv, BehaviorFile), diags
    return bhv


def model(path: Path, matrix: bool = False) -> ModeModel:
    bhv = load(path)
    return build_mode_model(bhv, analyse(bhv, matrix=matrix))


def write_bhv(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "m.bhv"
    path.write_text(textwrap.dedent(text))
    return path


def statuses(m: ModeModel, var: str = "MODE") -> dict[str, str]:
    variable = next(v for v in m.variables if v.var == var)
    return {n.value: n.status for n in variable.nodes}


def test_figure14_alpha_branch_is_unreachable_and_names_the_overwriting_entry() -> None:
    m = model(EXAMPLES / "figure14.bhv")
    status = statuses(m)
    assert {v for v, s in status.items() if s == "realizable"} == {"Bravo", "Charlie:Foxtrot", "Charlie:Golf"}
    assert status["Charlie"] == "inner"
    for value in ("Alpha", "Alpha:Delta", "Alpha:Echo"):
        assert status[value] == "unreachable"
    alpha = next(v for v in m.variables if v.var == "MODE").node("Alpha")
    assert alpha.reason is not None and alpha.reason.code == "M002"
    assert any("set MODE = Bravo (line 33)" == label for label in alpha.reason.overwritten_by)
    # The two "Set Mode" blocks form their own (dead) tree, with the case note.
    mode_lower = next(v for v in m.variables if v.var == "Mode")
    assert {n.status for n in mode_lower.nodes} == {"unreachable"}
    assert mode_lower.notes and "case-sensitive" in mode_lower.notes[0]
    never = {b.name for b in m.behaviors if not b.runs}
    assert never == {"spd_delta", "spd_echo", "spd_sierra", "spd_tango"}


def test_figure14_corrected_highlights_exactly_the_manuals_realizable_nodes() -> None:
    m = model(EXAMPLES / "figure14_corrected.bhv")
    status = statuses(m)
    assert {v for v, s in status.items() if s == "realizable"} == MANUAL_REALIZABLE
    assert status["Alpha"] == "inner" and status["Charlie"] == "inner"
    assert all(b.runs for b in m.behaviors)


def test_behaviors_attach_directly_and_by_inheritance(tmp_path: Path) -> None:
    path = write_bhv(
        tmp_path,
        """
        set MODE = ACTIVE {
          DEPLOY = true
        } INACTIVE

        set MODE = SURVEYING {
          MODE = ACTIVE
          RETURN != true
        } RETURNING

        Behavior = BHV_OpRegion
        {
          name = opreg
          condition = MODE == ACTIVE
        }

        Behavior = BHV_Waypoint
        {
          name = survey
          condition = MODE == SURVEYING
        }

        Behavior = BHV_Waypoint
        {
          name = exact
          condition = MODE = ACTIVE
        }
        """,
    )
    m = model(path)
    variable = m.variables[0]
    surveying = variable.node("ACTIVE:SURVEYING")
    attached = {b.name: b.attachment for b in surveying.behaviors}
    assert attached == {"opreg": "inherited", "survey": "direct"}
    active = {b.name: b.attachment for b in variable.node("ACTIVE").behaviors}
    assert active == {"opreg": "direct", "exact": "direct"}
    assert variable.node("INACTIVE").behaviors == ()


def test_a_typo_in_a_parent_condition_shows_the_undeclared_parent(tmp_path: Path) -> None:
    path = write_bhv(
        tmp_path,
        """
        set MODE = ACTIVE {
          DEPLOY = true
        } INACTIVE

        set MODE = SURVEY {
          MODE = ACTIV
        }
        """,
    )
    variable = model(path).variables[0]
    dangling = variable.node("ACTIV")
    assert not dangling.declared and dangling.status == "unreachable"
    assert dangling.children == ("ACTIV:SURVEY",)
    child = variable.node("ACTIV:SURVEY")
    assert child.status == "unreachable" and child.reason is not None


def test_matrix_bravo() -> None:
    m = model(ROOT / "missions" / "bravo" / "bravo.bhv", matrix=True)
    index = {b.name: b.index for b in m.behaviors}
    cell = {(name, leaf.value): m.matrix[matrix_key(i, "MODE", leaf.value)] for name, i in index.items() for leaf in m.leaves()}
    assert cell[("waypt_survey", "ACTIVE:SURVEYING")] is True
    assert cell[("waypt_survey", "ACTIVE:RETURNING")] is False
    assert cell[("waypt_survey", "INACTIVE")] is False
    assert cell[("waypt_return", "ACTIVE:RETURNING")] is True


def test_witnesses_reach_their_nodes_under_the_evaluator() -> None:
    for name in ("figure14.bhv", "figure14_corrected.bhv"):
        bhv = load(EXAMPLES / name)
        m = build_mode_model(bhv, analyse(bhv))
        for variable in m.variables:
            for node in variable.nodes:
                if node.status == "realizable":
                    assert node.witness is not None
                    values = {k: v for k, v in node.witness.items() if isinstance(v, str | float)}
                    assert evaluate_modes(bhv.modes, values).get(variable.var) == node.value, (name, node.value)


_CORRECTED = load(EXAMPLES / "figure14_corrected.bhv")
_CORRECTED_MODEL = build_mode_model(_CORRECTED, analyse(_CORRECTED))
_REALIZABLE = {n.value for v in _CORRECTED_MODEL.variables for n in v.nodes if n.status == "realizable"}


@settings(max_examples=200, deadline=None)
@given(
    mission=st.sampled_from([None, "SURVEYING", "LOITERING", "TRANSITING"]),
    site=st.sampled_from([None, "Archipelagos", "Reef"]),
    video=st.sampled_from([None, "Streaming", "Off"]),
    depth=st.sampled_from([None, "Shallow", "Deep", "Medium"]),
    previous=st.sampled_from([None, *sorted(MANUAL_REALIZABLE)]),
)
def test_every_mode_the_evaluator_reaches_is_drawn_realizable(
    mission: str | None, site: str | None, video: str | None, depth: str | None, previous: str | None
) -> None:
    values = {
        k: v
        for k, v in {"MISSION": mission, "SITE": site, "VIDEO": video, "WATER_DEPTH": depth, "MODE": previous}.items()
        if v is not None
    }
    final = evaluate_modes(_CORRECTED.modes, values).get("MODE")
    if final is not None:
        assert final in _REALIZABLE


def test_matrix_shows_an_undecided_cell_as_undecided() -> None:
    # With a tiny resource limit Z3 answers the modes but not the component match between two
    # variables: the cell is neither `runs` nor `never` (issue 19: no answer is no claim).
    from ivpc.checker.smt.decide import SolverConfig
    from ivpc.codegen import render_json, render_mermaid, render_tree

    bhv = load(ROOT / "tests" / "data" / "z3_heavy.bhv")
    m = build_mode_model(bhv, analyse(bhv, SolverConfig(rlimit=20_000), matrix=True))
    survey = next(b for b in m.behaviors if b.name == "survey")
    assert survey.runs  # not proved never to run
    assert m.matrix[matrix_key(survey.index, "MODE", "ACTIVE:SURVEYING")] is None
    assert m.matrix[matrix_key(survey.index, "MODE", "INACTIVE")] is False  # its mode condition fails
    assert "undecided" in render_tree.render([m], matrix=True, width=160)
    assert "| undecided |" in render_mermaid.matrix_markdown(m)
    rows = {r["behavior"]: r["runs"] for r in json_rows(render_json.render([m], matrix=True))}
    assert None in rows["survey"] and False in rows["survey"]


def json_rows(text: str) -> list[dict[str, object]]:
    import json

    matrix = json.loads(text)["files"][0]["matrix"]
    return list(matrix["rows"])


def test_dead_mode_reasons_come_from_the_findings_data_not_their_text() -> None:
    from ivpc.checker.semantic import analysis_for, mode_findings
    from ivpc.commands.modes import _reasons

    bhv = load(EXAMPLES / "figure14.bhv")
    analysis = analysis_for(bhv)
    findings = mode_findings(bhv, analysis)
    reworded = [d.model_copy(update={"message": "reworded: " + d.message.replace(":", ";")}) for d in findings]
    short = {var: {value: r.reason for value, r in reasons.items()} for var, reasons in _reasons(bhv, analysis, findings).items()}
    again = {var: {value: r.reason for value, r in reasons.items()} for var, reasons in _reasons(bhv, analysis, reworded).items()}
    assert short == again and short["MODE"]["Alpha"].startswith("overwritten: the later block set MODE = Bravo")
