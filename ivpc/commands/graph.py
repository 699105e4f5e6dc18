"""`ivpc graph FILE [--format tree|dot|svg|json] [--var NAME]`: who writes and who reads each MOOS
variable of a mission (see docs/modes.md, "ivpc graph")."""

from __future__ import annotations

import argparse
import sys

from ivpc.cli import EXIT_INPUT_ERRORS, EXIT_USAGE
from ivpc.commands._missions import add_mission_options
from ivpc.commands._options import parse_args, write_output


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="ivpc graph",
        description="The variable read/write cross-reference of a mission: which behaviors, mode entries, "
        "initializations and apps write each MOOS variable and which conditions and apps read it. A template "
        "is expanded per configured vehicle and a fleet file per run, as `ivpc check` does; each vehicle is "
        "its own MOOS community, so each gets its own graph.",
        epilog="Exit codes: 0 rendered, 1 the file has errors (printed instead), 2 usage or I/O error.",
    )
    p.add_argument("path", metavar="FILE", help="a .moos (with its behavior files), a .bhv, a template, or a "
                   "fleet file (fleet.toml)")
    add_mission_options(p)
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
    from ivpc.checker.missions import load_missions, mission_xref
    from ivpc.commands._missions import resolve_config, usable_input

    if not usable_input(args.path, "ivpc graph"):
        return EXIT_USAGE
    from ivpc.codegen import xref_graph
    from ivpc.diagnostics import Severity

    config = resolve_config(args, "ivpc graph")
    if config is None:
        return EXIT_USAGE
    missions, diags = load_missions(args.path, dict(args.define), args.vehicle, tuple(args.include), config,
                                    context=True)
    missions = [m for m in missions if m.moos is not None or m.bhvs]
    errors = [d for d in diags if d.severity is Severity.ERROR]
    if not missions or errors:
        from ivpc.report import make_console, print_diagnostics, summary_line

        console = make_console(sys.stderr, color=None if sys.stderr.isatty() else False)
        print_diagnostics(console, errors or diags)
        console.print(f"{summary_line(errors or diags)}: nothing rendered")
        return EXIT_INPUT_ERRORS
    graphs = [(mission.vehicle, xref_graph.build_graph(mission_xref(mission, missions))) for mission in missions]
    if args.var:
        around = [(vehicle, xref_graph.neighbourhood(graph, args.var)) for vehicle, graph in graphs]
        found = [(vehicle, sub) for vehicle, sub in around if sub is not None]
        if not found:
            from difflib import get_close_matches

            names = sorted({g.nodes[n]["name"] for _, g in graphs for n in xref_graph.variables(g)})
            near = get_close_matches(args.var, names, n=1)
            hint = f" (did you mean {near[0]}?)" if near else ""
            print(f"ivpc graph: no variable {args.var} in this mission{hint}", file=sys.stderr)
            return EXIT_INPUT_ERRORS
        graphs = found
    if args.format == "json":
        data = xref_graph.render_json(graphs).encode("utf-8")
    elif args.format == "tree":
        data = xref_graph.render_trees(graphs, only_marked=args.marked).encode("utf-8")
    else:
        dot = xref_graph.render_dot(graphs)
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
