"""`ivpc compile mission.moos [more.moos ...] [-D NAME=VALUE] -o plan.json`: the compiled plan.

Every file is checked first (`ivpc check`); a mission that `ivpc run` would refuse (what MOOS-IvP
refuses at launch, or what the runtime cannot run) is refused with the same diagnostics (exit 1).
The plan (schema: `ivpc compile --schema`, docs/run.md) holds the IR of
every community, its app schedule, its helm's behavior set and the routes between communities;
`ivpc run plan.json` runs it.

Exit codes: 0 written, 1 errors in the mission, 2 usage or I/O.
"""

from __future__ import annotations

import argparse
import json
import sys

from ivpc.cli import EXIT_INPUT_ERRORS, EXIT_OK, EXIT_USAGE
from ivpc.commands._options import add_define_option, parse_args


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="ivpc compile", description="Compile a mission into a plan (JSON).",
                                epilog="Exit codes: 0 written, 1 errors in the mission, 2 usage or I/O error.")
    p.add_argument("files", nargs="*", help=".moos files, one per community (vehicles, optionally the shoreside)")
    p.add_argument("-o", "--output", help="the plan file to write (default: print it)")
    add_define_option(p, help="an nsplug macro for template files (repeatable)")
    p.add_argument("--schema", action="store_true", help="print the plan's JSON schema and exit")
    return p


def run(argv: list[str]) -> int:
    outcome = parse_args(_parser(), argv)
    if isinstance(outcome, int):
        return outcome
    args = outcome
    if args.schema:
        from ivpc.runtime.plan import plan_json_schema

        sys.stdout.write(json.dumps(plan_json_schema(), indent=1) + "\n")
        return EXIT_OK
    if not args.files:
        print("ivpc compile: give at least one .moos file", file=sys.stderr)
        return EXIT_USAGE
    from ivpc.commands.run import prepare_plan
    from ivpc.report import make_console, print_diagnostics, summary_line

    defines: dict[str, str] = dict(args.define)
    for path in args.files:
        if path.lower().endswith(".json"):
            print(f"ivpc compile: {path} is already a plan; give the .moos files", file=sys.stderr)
            return EXIT_USAGE
    # The same decision as `ivpc run` (prepare_plan builds the runner too): compile refuses exactly
    # what run refuses, with the same diagnostics.
    prepared = prepare_plan(args.files, defines, "ivpc compile")
    if isinstance(prepared, int):
        return prepared
    plan, diagnostics = prepared.plan, prepared.diagnostics
    console = make_console(sys.stderr)
    if diagnostics:
        print_diagnostics(console, diagnostics)
    if plan is None or prepared.runner is None:
        console.print(summary_line(diagnostics) + ": the mission is refused")
        return EXIT_INPUT_ERRORS
    from ivpc.runtime.plan import plan_to_json

    text = plan_to_json(plan)
    if args.output:
        from ivpc.ioutil import write_atomic

        try:
            write_atomic(args.output, text)
        except OSError as exc:
            print(f"ivpc compile: cannot write '{args.output}': {exc.strerror or exc}", file=sys.stderr)
            return EXIT_USAGE
        names = ", ".join(c.name for c in plan.communities)
        print(f"wrote {args.output}: {len(plan.communities)} communit{'y' if len(plan.communities) == 1 else 'ies'}"
              f" ({names}), {len(plan.routes)} routes", file=sys.stderr)
    else:
        sys.stdout.write(text)
    return EXIT_OK
