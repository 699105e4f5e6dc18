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
    from ivpc.checker.semantic import ModeAnalysis
    from ivpc.checker.z3_encoding import SolverConfig
    from ivpc.codegen.modes import ModeFacts, ModeModel, NodeReason
    from ivpc.diagnostics import Diagnostic
    from ivpc.ir.models import BehaviorFile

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
    from ivpc.checker.z3_encoding import SolverConfig

    solver = SolverConfig.from_settings(
        args.z3_rlimit or getattr(config, "z3_rlimit", None),
        args.z3_timeout_ms or getattr(config, "z3_timeout_ms", None),
    )
    from ivpc.codegen.modes import build_mode_model

    models = [
        build_mode_model(t.bhv, analyse(t.bhv, solver, matrix=args.matrix), vehicle=t.vehicle) for t in targets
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
    return [Target(m.vehicle, bhv) for m in missions for bhv in m.bhvs], diagnostics


# ---------------------------------------------------------------------------------------------
# The analysis, as data for codegen
# ---------------------------------------------------------------------------------------------


def analyse(bhv: BehaviorFile, solver: SolverConfig | None = None, *, matrix: bool = False) -> ModeFacts:
    """Run the checker's mode analysis on one file and return what the renderers need."""
    from ivpc.checker.semantic import analysis_for, behavior_witness, mode_findings
    from ivpc.codegen.modes import ModeFacts

    analysis = analysis_for(bhv, solver)
    findings = mode_findings(bhv, analysis) if bhv.modes else []
    witnesses = tuple(
        (behavior_witness(analysis, b) if any(c.root is not None for c in b.conditions) else {})
        for b in bhv.behaviors
    )
    notes: dict[str, tuple[str, ...]] = {}
    for d in findings:
        if d.code == "M011":  # a mode variable spelled like another one but for case
            entry = next((e for e in bhv.modes if e.span is not None and e.span == d.span), None)
            if entry is not None:
                notes[entry.var] = (*notes.get(entry.var, ()), d.message)
    return ModeFacts(
        reachable={var: {k: dict(v) for k, v in values.items()} for var, values in analysis.reachable.items()},
        unknown=tuple((var, value) for var, value, _ in analysis.unknown),
        reasons=_reasons(bhv, analysis, findings),
        behavior_witnesses=witnesses,
        variable_notes=notes,
        matrix=_matrix(bhv, analysis, witnesses) if matrix else {},
    )


def _reasons(bhv: BehaviorFile, analysis: ModeAnalysis, findings: list[Diagnostic]) -> dict[str, dict[str, NodeReason]]:
    """The checker's M001/M002/M003 finding for each dead declared value, shortened for a label."""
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
            overwriters = tuple(
                f"line {r.span.line}" for r in d.related if r.message == "overwrites it" and r.span is not None
            )
            names = d.data.get("overwritten_by")
            labels = tuple(
                f"set {info.var} = {name} ({where})"
                for name, where in zip(names if isinstance(names, list) else [], overwriters, strict=False)
            )
            out.setdefault(info.var, {})[info.value] = NodeReason(
                code=d.code, reason=_short_reason(d), message=d.message, overwritten_by=labels
            )
            break
    return out


def _short_reason(d: Diagnostic) -> str:
    message = d.message
    if d.code == "M002":
        # "... never survives the iteration: the later block `set MODE = Bravo` (line 33) then assigns ..."
        how = message.split(": ", 1)[1] if ": " in message else message
        how = how.split(";")[0].split(". Under")[0]
        return "overwritten: " + how.replace("`", "")
    if d.code == "M003":
        return "shadowed: " + message.split(": ", 1)[-1].replace("`", "")
    return message.split(": ", 1)[-1].replace("`", "")


def _matrix(bhv: BehaviorFile, analysis: ModeAnalysis, witnesses: tuple[object, ...]) -> dict[str, bool]:
    """For each behavior and leaf mode: can the behavior run while the mode is that leaf? (Z3)"""
    import z3

    from ivpc.checker.z3_encoding import Verdict, solve
    from ivpc.codegen.modes import matrix_key, parent_of

    out: dict[str, bool] = {}
    leaves: list[tuple[str, str]] = []
    for var in analysis.mode_vars:
        values = [i.value for i in analysis.values if i.var == var]
        leaves += [(var, v) for v in values if not any(parent_of(o) == v for o in values)]
    for index, behavior in enumerate(bhv.behaviors):
        roots = [c.root for c in behavior.conditions]
        for var, value in leaves:
            key = matrix_key(index, var, value)
            if witnesses[index] is None or value not in analysis.reachable.get(var, {}):
                out[key] = False
                continue
            encoder, encoding, restriction = analysis.fresh()
            goal = encoder.conditions(roots, dict(encoding.final))
            at_leaf = encoding.final[var].s == z3.StringVal(value)
            result = solve(encoder, z3.And(goal, at_leaf, restriction), analysis.config)
            out[key] = result.verdict is not Verdict.UNSAT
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
    sys.stdout.buffer.write(data) if hasattr(sys.stdout, "buffer") else sys.stdout.write(data.decode("utf-8"))
    sys.stdout.flush()
    return EXIT_OK
