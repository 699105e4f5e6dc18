"""`ivpc graph FILE [--format tree|dot|svg|json] [--var NAME]`: who writes and who reads each MOOS
variable of a mission (see docs/modes.md, "ivpc graph")."""

from __future__ import annotations

import argparse
import os
import sys

from ivpc.cli import EXIT_INPUT_ERRORS, EXIT_USAGE
from ivpc.commands._options import add_define_option, parse_args, write_output


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="ivpc graph",
        description="The variable read/write cross-reference of a mission: which behaviors, mode entries, "
        "initializations and apps write each MOOS variable and which conditions and apps read it.",
        epilog="Exit codes: 0 rendered, 1 the file has errors (printed instead), 2 usage or I/O error.",
    )
    p.add_argument("path", metavar="FILE", help="a .moos (with its behavior files), a .bhv, or a template")
    add_define_option(p)
    p.add_argument("--format", choices=("tree", "dot", "svg", "json"), default="tree")
    p.add_argument("--var", metavar="NAME", help="only this variable, its writers and its readers")
    p.add_argument("--marked", action="store_true", help="tree: only variables read-never-written or written-never-read")
    p.add_argument("-o", "--output", metavar="OUT", help="write to OUT (atomically)")
    return p


def run(argv: list[str]) -> int:
    parser = build_parser()
    outcome = parse_args(parser, argv)
    if isinstance(outcome, int):
        return outcome
    args = outcome
    if not os.path.isfile(args.path):
        print(f"ivpc graph: {args.path}: no such file", file=sys.stderr)
        return EXIT_USAGE
    defines: dict[str, str] = dict(args.define)

    from ivpc.checker.engine import CheckOptions, find_context_moos, load_cached, resolve_behavior_file
    from ivpc.codegen import xref_graph
    from ivpc.diagnostics import Severity
    from ivpc.ir.models import BehaviorFile, MoosFile
    from ivpc.ir.xref import behavior_accesses, mission_accesses

    options = CheckOptions(defines=defines)
    unknown = not defines
    ir, diags = load_cached(args.path, defines, options, unknown)
    moos: MoosFile | None = ir if isinstance(ir, MoosFile) else None
    bhvs: list[BehaviorFile] = [ir] if isinstance(ir, BehaviorFile) else []
    if isinstance(ir, BehaviorFile):
        context = find_context_moos(args.path)
        if context is not None:
            loaded, _ = load_cached(context, defines, options, unknown)
            moos = loaded if isinstance(loaded, MoosFile) else None
    elif moos is not None:
        for name in moos.behavior_files:
            bhv_path = resolve_behavior_file(args.path, name)
            if os.path.isfile(bhv_path):
                bhv, bdiags = load_cached(bhv_path, defines, options, unknown)
                diags += bdiags
                if isinstance(bhv, BehaviorFile):
                    bhvs.append(bhv)
    errors = [d for d in diags if d.severity is Severity.ERROR]
    if ir is None or errors:
        from ivpc.report import make_console, print_diagnostics, summary_line

        console = make_console(sys.stderr, color=None if sys.stderr.isatty() else False)
        print_diagnostics(console, errors or diags)
        console.print(f"{summary_line(errors or diags)}: nothing rendered")
        return EXIT_INPUT_ERRORS
    groups = [mission_accesses(bhvs[0] if bhvs else None, moos)] + [behavior_accesses(b) for b in bhvs[1:]]
    graph = xref_graph.build_graph(xref_graph.combine(groups))
    if args.var:
        sub = xref_graph.neighbourhood(graph, args.var)
        if sub is None:
            from difflib import get_close_matches

            names = [graph.nodes[n]["name"] for n in xref_graph.variables(graph)]
            near = get_close_matches(args.var, names, n=1)
            hint = f" (did you mean {near[0]}?)" if near else ""
            print(f"ivpc graph: no variable {args.var} in this mission{hint}", file=sys.stderr)
            return EXIT_INPUT_ERRORS
        graph = sub
    if args.format == "json":
        data = xref_graph.render_json(graph).encode("utf-8")
    elif args.format == "tree":
        data = xref_graph.render_tree(graph, only_marked=args.marked).encode("utf-8")
    else:
        dot = xref_graph.render_dot(graph)
        if args.format == "dot":
            data = dot.encode("utf-8")
        else:
            from ivpc.codegen.render_dot import run_dot

            image, problem = run_dot(dot, "svg")
            if image is None:
                print(f"ivpc graph: {problem}", file=sys.stderr)
                return EXIT_USAGE
            data = image
    return write_output(data, args.output, "ivpc graph")
