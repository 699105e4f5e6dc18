"""`ivpc modes FILE [options]`: the mode hierarchy with proved reachability (see docs/modes.md).

This module wires the stages: it loads the file the way `ivpc check` does (templates per vehicle,
a .moos through its pHelmIvP `behaviors` files, a fleet file per run), runs the checker's Z3 mode
analysis, turns the results into plain `ModeFacts` and hands them to `ivpc.codegen`, which builds
the model and renders it.
"""

from __future__ import annotations

import argparse
import os
import sys
from dataclasses import dataclass
from typing import TYPE_CHECKING

from ivpc.cli import EXIT_INPUT_ERRORS, EXIT_OK, EXIT_USAGE
from ivpc.commands._missions import add_mission_options
from ivpc.commands._options import parse_args, write_output

if TYPE_CHECKING:
    from ivpc.checker.config import CheckConfig
    from ivpc.checker.smt.analysis import ModeAnalysis
    from ivpc.checker.smt.decide import SolverConfig
    from ivpc.checker.writers import ValueSets
    from ivpc.codegen.modes import ModeFacts, ModeModel, NodeReason
    from ivpc.diagnostics import Diagnostic
    from ivpc.ir.models import BehaviorFile, MoosFile

FORMATS = ("tree", "dot", "svg", "png", "mermaid", "json")


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="ivpc modes",
        description="Render the hierarchical mode tree of a .bhv file (or of a .moos file's behavior files, a "
        "template, or a fleet file): reachability proved with Z3 and the behaviors that run in each mode.",
        epilog="Exit codes: 0 rendered, 1 the file has errors (they are printed instead), 2 usage or I/O error.",
    )
    p.add_argument("path", metavar="FILE", nargs="?", help="a .bhv, a .moos, a template, or a fleet file (fleet.toml)")
    add_mission_options(p)
    p.add_argument("--format", choices=FORMATS, default="tree")
    p.add_argument("-o", "--output", metavar="OUT", help="write to OUT (atomically) instead of standard output")
    p.add_argument("--witness", action="store_true", help="show the assignment that reaches each node")
    p.add_argument("--matrix", action="store_true", help="a table of behaviors x leaf modes (runs / never)")
    p.add_argument("--color", choices=("auto", "always", "never"), default="auto")
    p.add_argument("--schema", action="store_true", help="print the JSON Schema of --format json and exit")
    p.add_argument("--z3-rlimit", type=int, default=None, metavar="N",
                   help="per-query Z3 resource limit (the same answer on every machine)")
    p.add_argument("--z3-timeout-ms", type=int, default=None, metavar="N",
                   help="per-query wall-clock guard (only for queries that would run for minutes)")
    return p


@dataclass(frozen=True)
class Target:
    vehicle: str | None
    bhv: BehaviorFile
    moos: MoosFile | None = None


def run(argv: list[str]) -> int:
    parser = build_parser()
    outcome = parse_args(parser, argv)
    if isinstance(outcome, int):
        return outcome
    args = outcome
    if args.schema:
        import json

        from ivpc.codegen.render_json import JSON_SCHEMA

        sys.stdout.write(json.dumps(JSON_SCHEMA, indent=2) + "\n")
        return EXIT_OK
    if args.path is None:
        parser.print_usage(sys.stderr)
        print("ivpc modes: FILE is required", file=sys.stderr)
        return EXIT_USAGE
    from ivpc.commands._missions import resolve_config, usable_input

    if not usable_input(args.path, "ivpc modes"):
        return EXIT_USAGE
    if args.format == "png" and not args.output:
        print("ivpc modes: --format png needs -o FILE.png (PNG is binary)", file=sys.stderr)
        return EXIT_USAGE
    config = resolve_config(args, "ivpc modes")
    if config is None:
        return EXIT_USAGE
    targets, diagnostics = load_targets(args.path, dict(args.define), args.vehicle, tuple(args.include), config)
    from ivpc.diagnostics import Severity

    errors = [d for d in diagnostics if d.severity is Severity.ERROR]
    if errors or not targets:
        if errors or diagnostics:
            _print_diagnostics(errors or diagnostics)
        if not targets and not errors:
            print(f"ivpc modes: {args.path}: no behavior file to render", file=sys.stderr)
        return EXIT_INPUT_ERRORS
    from ivpc.checker.smt.decide import SolverConfig
    from ivpc.checker.writers import mission_value_sets

    solver = SolverConfig.from_settings(
        args.z3_rlimit or getattr(config, "z3_rlimit", None),
        args.z3_timeout_ms or getattr(config, "z3_timeout_ms", None),
    )
    from ivpc.codegen.modes import build_mode_model

    models = [
        build_mode_model(
            t.bhv,
            analyse(t.bhv, solver, matrix=args.matrix, value_sets=mission_value_sets(t.bhv, t.moos, config.external)),
            vehicle=t.vehicle,
        )
        for t in targets
    ]
    return _emit(models, args)


def load_targets(
    path: str,
    defines: dict[str, str],
    vehicle: str | None,
    include_paths: tuple[str, ...],
    config: CheckConfig,
) -> tuple[list[Target], list[Diagnostic]]:
    """The behavior files to render, one per vehicle (or one), and every load diagnostic."""
    from ivpc.checker.missions import load_missions

    missions, diagnostics = load_missions(path, defines, vehicle, include_paths, config)
    return [Target(m.vehicle, bhv, m.moos) for m in missions for bhv in m.bhvs], diagnostics


# ---------------------------------------------------------------------------------------------
# The analysis, as data for codegen
# ---------------------------------------------------------------------------------------------


def analyse(
    bhv: BehaviorFile,
    solver: SolverConfig | None = None,
    *,
    matrix: bool = False,
    value_sets: ValueSets | None = None,
) -> ModeFacts:
    """Run the checker's mode analysis on one file (in its mission, with the mission's value sets)
    and return what the renderers need."""
    from ivpc.checker.semantic import analysis_for, mode_findings
    from ivpc.checker.smt.decide import Undecided
    from ivpc.codegen.modes import ModeFacts

    analysis = analysis_for(bhv, solver, value_sets)
    findings = mode_findings(bhv, analysis) if bhv.modes else []
    # None: proved never to run; {}: runs with no witness to show (no conditions, or undecided).
    witnesses: list[dict[str, object] | None] = []
    for b in bhv.behaviors:
        found = analysis.behavior_witness(b) if any(c.root is not None for c in b.conditions) else {}
        witnesses.append({} if isinstance(found, Undecided) else None if found is None else dict(found))
    notes: dict[str, tuple[str, ...]] = {}
    for d in findings:
        if d.code == "M011":  # a mode variable spelled like another one but for case
            var = str(d.data["var"])
            notes[var] = (*notes.get(var, ()), d.message)
    return ModeFacts(
        reachable={var: {k: dict(v) for k, v in values.items()} for var, values in analysis.reachable.items()},
        unknown=tuple((var, value) for var, value, _ in analysis.unknown),
        reasons=_reasons(bhv, analysis, findings),
        behavior_witnesses=tuple(witnesses),
        variable_notes=notes,
        matrix=_matrix(bhv, analysis, tuple(witnesses)) if matrix else {},
    )


def _reasons(bhv: BehaviorFile, analysis: ModeAnalysis, findings: list[Diagnostic]) -> dict[str, dict[str, NodeReason]]:
    """The checker's M001/M002/M003 finding for each dead declared value, shortened for a label
    from the finding's data (never from its message text)."""
    from ivpc.codegen.modes import NodeReason

    out: dict[str, dict[str, NodeReason]] = {}
    for info in analysis.values:
        if not analysis.dead(info.var, info.value):
            continue
        entry = bhv.modes[info.entry_index]
        for d in findings:
            if d.code not in ("M001", "M002", "M003") or d.data.get("var") != info.var:
                continue
            if d.data.get("value") not in (info.value, entry.value):
                continue
            out.setdefault(info.var, {})[info.value] = NodeReason(
                code=d.code, reason=_short_reason(d), message=d.message, overwritten_by=_overwriter_labels(d)
            )
            break
    return out


def _block_label(fact: object) -> str:
    """`set MODE = Bravo (line 33)` from a set-block fact of a finding's data."""
    if not isinstance(fact, dict):
        return "a later block"
    line = f" (line {fact['line']})" if fact.get("line") is not None else ""
    return f"set {fact.get('var')} = {fact.get('value')}{line}"


def _overwriter_labels(d: Diagnostic) -> tuple[str, ...]:
    overwriters = d.data.get("overwriters")
    return tuple(_block_label(o) for o in overwriters) if isinstance(overwriters, list) else ()


def _short_reason(d: Diagnostic) -> str:
    """A one-line reason for a dead mode value, from the facts of its finding."""
    data = d.data
    why = data.get("why")
    if why == "overwritten":
        overwriters = data.get("overwriters")
        if not isinstance(overwriters, list) or not overwriters:
            return "overwritten by a later block"
        first = overwriters[0]
        assigns = first.get("assigns", []) if isinstance(first, dict) else []
        is_else = first.get("else", []) if isinstance(first, dict) else []
        what = " or ".join(
            f"its else value {v}" if k < len(is_else) and is_else[k] else str(v) for k, v in enumerate(assigns)
        )
        return f"overwritten: the later block {_block_label(first)} then assigns {what}"
    if why == "shadowed":
        return (
            f"shadowed: an earlier block with the same parent, {_block_label(data.get('sibling'))}, always matches "
            "first (the first matching sibling wins)"
        )
    if why == "parent-unreachable":
        return f"its parent condition {data.get('var')} = {data.get('parent')} never holds when it is evaluated"
    if why == "conditions-never-hold":
        listed = data.get("conditions")
        conditions = [str(c) for c in listed] if isinstance(listed, list) else []
        return f"{' and '.join(conditions)} never {'holds' if len(conditions) == 1 else 'hold'} when this block is evaluated"
    if why == "earlier-blocks":
        return "its conditions never hold given the blocks before it"
    return "its conditions can never all hold"


def _matrix(bhv: BehaviorFile, analysis: ModeAnalysis, witnesses: tuple[object, ...]) -> dict[str, bool | None]:
    """For each behavior and leaf mode: can the behavior run while the mode is that leaf? True,
    False, or None where Z3 gave no answer (rendered as undecided)."""
    from ivpc.checker.smt.analysis import leaf_modes, runs_at_leaf
    from ivpc.codegen.modes import matrix_key, parent_of

    out: dict[str, bool | None] = {}
    leaves = leaf_modes(analysis, lambda other, value: parent_of(other) == value)
    for index, behavior in enumerate(bhv.behaviors):
        for var, value in leaves:
            key = matrix_key(index, var, value)
            out[key] = False if witnesses[index] is None else runs_at_leaf(analysis, behavior, var, value)
    return out


# ---------------------------------------------------------------------------------------------
# Output
# ---------------------------------------------------------------------------------------------


def _print_diagnostics(diagnostics: list[Diagnostic]) -> None:
    from ivpc.report import make_console, print_diagnostics, summary_line

    console = make_console(sys.stderr, color=None if sys.stderr.isatty() else False)
    print_diagnostics(console, diagnostics)
    console.print(f"{summary_line(diagnostics)}: nothing rendered")


def _emit(models: list[ModeModel], args: argparse.Namespace) -> int:
    from ivpc.codegen import render_dot, render_json, render_mermaid, render_tree

    fmt = args.format
    if fmt == "json":
        text = render_json.render(models, matrix=args.matrix)
    elif fmt == "mermaid":
        if len(models) == 1:
            text = render_mermaid.render(models[0], matrix=args.matrix)
        else:
            # One diagram per vehicle: a Markdown page with one fenced block each (Mermaid takes one
            # diagram per block).
            text = "\n".join(
                f"## {os.path.basename(m.file)}" + (f" (vehicle {m.vehicle})" if m.vehicle else "")
                + f"\n\n```mermaid\n{render_mermaid.render(m)}```\n"
                + (f"\n{render_mermaid.matrix_markdown(m)}" if args.matrix and m.variables else "")
                for m in models
            )
    elif fmt in ("dot", "svg", "png"):
        dot = render_dot.render_many(models, witness=args.witness)
        if fmt == "dot":
            text = dot
        else:
            image, problem = render_dot.run_dot(dot, fmt)
            if image is None:
                print(f"ivpc modes: {problem}", file=sys.stderr)
                return EXIT_USAGE
            return _write_bytes(image, args)
    else:
        color = {"always": True, "never": False}.get(args.color)
        stream = sys.stdout
        if color is None and (args.output or not stream.isatty()):
            color = False
        text = render_tree.render(models, witness=args.witness, matrix=args.matrix, color=bool(color))
    return _write_bytes(text.encode("utf-8"), args)


def _write_bytes(data: bytes, args: argparse.Namespace) -> int:
    return write_output(data, args.output, "ivpc modes")
