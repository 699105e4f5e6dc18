"""`ivpc graph FILE [--format tree|dot|svg|json] [--var NAME]`: who writes and who reads each MOOS
variable of a mission (see docs/modes.md, "ivpc graph")."""

from __future__ import annotations

import argparse
import sys
from typing import TYPE_CHECKING

from ivpc.cli import EXIT_INPUT_ERRORS, EXIT_USAGE
from ivpc.commands._missions import add_mission_options
from ivpc.commands._options import parse_args, write_output

if TYPE_CHECKING:
    from ivpc.commands._missions import Mission
    from ivpc.ir.models import MoosFile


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
    from ivpc.commands._missions import load_missions, resolve_config, usable_input

    if not usable_input(args.path, "ivpc graph"):
        return EXIT_USAGE
    from ivpc.codegen import xref_graph
    from ivpc.diagnostics import Severity
    from ivpc.ir.xref import behavior_accesses, mission_accesses, shared_into_peers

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
    graphs = []
    for mission in missions:
        first = mission.bhvs[0] if mission.bhvs else None
        groups = [mission_accesses(first, mission.moos)] + [behavior_accesses(b) for b in mission.bhvs[1:]]
        # What the other communities share into this one (pShare, uFldShoreBroker), as the
        # checker's "nothing writes this variable" rule sees it.
        groups += [shared_into_peers(peer) for peer in _peers(mission, missions)]
        graphs.append((mission.vehicle, xref_graph.build_graph(xref_graph.combine(groups))))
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


def _peers(mission: Mission, missions: list[Mission]) -> list[MoosFile]:
    """The other communities that can deliver variables into this one: the fleet's others, or for a
    single mission file the .moos files beside it that share (as `ivpc check` finds them). None
    when this community receives nothing (no pShare, no uFldNodeBroker)."""
    moos = mission.moos
    if moos is None or (moos.block("pShare") is None and moos.block("uFldNodeBroker") is None):
        return []
    others = [m.moos for m in missions if m is not mission and m.moos is not None]
    if others:
        return others
    from ivpc.checker.mission_rules import peer_communities

    return peer_communities(moos)
