"""`ivpc parse FILE [-D NAME=VALUE ...] [--json] [--mission]` and `ivpc parse --schema`.

Prints the IR of one `.moos` or `.bhv` file (expanded with nsplug when it is a template), or of a
whole mission with `--mission` (the .moos file plus the behavior files its pHelmIvP block names).
Without `--json` the output is a readable summary followed by the diagnostics with code frames.

Exit codes: 0 parsed without errors, 1 the input has errors, 2 usage or I/O error.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from typing import Literal

from pydantic import BaseModel, ConfigDict

from ivpc.commands._options import add_define_option, parse_args
from ivpc.diagnostics import Diagnostic, has_errors, sort_key
from ivpc.ir.models import IR_VERSION, BehaviorFile, Mission, MoosFile

EXIT_OK, EXIT_INPUT, EXIT_USAGE = 0, 1, 2


class ParseOutput(BaseModel):
    """What `ivpc parse --json` prints: one IR root and the diagnostics, sorted by location."""

    model_config = ConfigDict(frozen=True)

    ir_version: int = IR_VERSION
    kind: Literal["moos", "bhv", "mission", "none"]
    moos: MoosFile | None = None
    bhv: BehaviorFile | None = None
    mission: Mission | None = None
    diagnostics: tuple[Diagnostic, ...] = ()


def schema() -> dict[str, object]:
    """The JSON schema of `ivpc parse --json` output (and so of the whole IR)."""
    out = ParseOutput.model_json_schema(mode="serialization")
    out["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    out["title"] = "ivpc parse output"
    return out


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="ivpc parse",
        description="Parse a .moos or .bhv file (nsplug-expanding templates) and print its IR.",
        epilog="Exit codes: 0 ok, 1 errors in the input, 2 usage or I/O error.",
    )
    p.add_argument("file", nargs="?", help="the .moos or .bhv file")
    add_define_option(p, help="an nsplug macro for the expansion (repeatable); undefined macros stay as written")
    p.add_argument("--json", action="store_true", help="print the IR as JSON")
    p.add_argument("--mission", action="store_true", help="also parse the behavior files a .moos file names")
    p.add_argument("--schema", action="store_true", help="print the JSON schema of the --json output and exit")
    p.add_argument("--no-expand", action="store_true", help="parse the file as written, without nsplug")
    return p


def run(argv: list[str]) -> int:
    outcome = parse_args(_parser(), argv)
    if isinstance(outcome, int):
        return outcome
    args = outcome
    if args.schema:
        print(json.dumps(schema(), indent=2, sort_keys=True))
        return EXIT_OK
    if not args.file:
        print("ivpc parse: a FILE is required (or --schema); see 'ivpc parse --help'", file=sys.stderr)
        return EXIT_USAGE
    defines: dict[str, str] = dict(args.define)
    path: str = args.file
    if not os.path.isfile(path) or not os.access(path, os.R_OK):
        reason = "no such file" if not os.path.exists(path) else "not a readable file"
        print(f"ivpc parse: {path}: {reason}", file=sys.stderr)
        return EXIT_USAGE

    from ivpc.grammar.load import LoadOptions, file_kind, load_file, load_mission

    if args.mission and file_kind(path) == "bhv":
        print(f"ivpc parse: --mission needs a .moos file, {path} is a behavior file", file=sys.stderr)
        return EXIT_USAGE

    options = LoadOptions(expand=False if args.no_expand else None)
    output: ParseOutput
    if args.mission:
        mission, diags = load_mission(path, defines, options)
        output = ParseOutput(kind="mission", mission=mission, diagnostics=tuple(sorted(diags, key=sort_key)))
    else:
        ir, diags = load_file(path, defines, options)
        diags = sorted(diags, key=sort_key)
        if isinstance(ir, MoosFile):
            output = ParseOutput(kind="moos", moos=ir, diagnostics=tuple(diags))
        elif isinstance(ir, BehaviorFile):
            output = ParseOutput(kind="bhv", bhv=ir, diagnostics=tuple(diags))
        else:
            output = ParseOutput(kind="none", diagnostics=tuple(diags))
    if args.json:
        sys.stdout.write(output.model_dump_json(indent=2) + "\n")
    else:
        _print_summary(output)
    return EXIT_INPUT if has_errors(list(output.diagnostics)) else EXIT_OK


def _count(n: int, noun: str) -> str:
    return f"{n} {noun}{'' if n == 1 else 's'}"


def _print_summary(output: ParseOutput) -> None:
    from ivpc.report import escape, make_console, print_diagnostics, summary_line

    console = make_console()
    moos = output.moos or (output.mission.moos if output.mission else None)
    bhvs = [output.bhv] if output.bhv else list(output.mission.behavior_files if output.mission else ())
    if moos is not None:
        console.print(f"[bold]{escape(moos.path)}[/bold]  (.moos)")
        if moos.globals:
            console.print("  globals: " + escape(", ".join(f"{g.name}={g.value}" for g in moos.globals)))
        for block in moos.blocks:
            state = "" if block.terminated else "  [red](not closed)[/red]"
            console.print(f"  ProcessConfig {escape(block.app)}: {_count(len(block.params), 'parameter')}{state}")
        if moos.antler is not None:
            names = ", ".join(f"{r.program}" + (f"~{r.alias}" if r.alias else "") for r in moos.antler.runs)
            console.print(f"  ANTLER runs: {escape(names)}")
        if moos.helm_domain:
            dom = ", ".join(f"{d.name}:{d.low:g}:{d.high:g}:{d.points}" + (":optional" if d.optional else "") for d in moos.helm_domain)
            console.print(f"  helm domain: {escape(dom)}")
        if moos.behavior_files:
            console.print(f"  behavior files: {escape(', '.join(moos.behavior_files))}")
    for bhv in bhvs:
        console.print(f"[bold]{escape(bhv.path)}[/bold]  (.bhv)")
        for init in bhv.initializations:
            kw = "initialize_" if init.deferred else "initialize"
            console.print(f"  {kw} {escape(init.var)} = {escape(init.value)}")
        for mode in bhv.modes:
            cond = " and ".join(c.text for c in mode.conditions)
            other = f" else {mode.full_else_value}" if mode.else_value else ""
            console.print(f"  set {escape(mode.var)} = {escape(mode.full_value)} when {{{escape(cond)}}}{escape(other)}")
        for b in bhv.behaviors:
            cond = " and ".join(c.text for c in b.conditions) or "always"
            state = "" if b.terminated else "  [red](not closed)[/red]"
            console.print(
                f"  Behavior {escape(b.type)} {escape(b.name or '(no name)')}: {_count(len(b.params), 'parameter')}, "
                f"runs when {escape(cond)}{state}"
            )
    diags = list(output.diagnostics)
    if diags:
        console.print()
        print_diagnostics(console, diags)
    console.print(summary_line(diags))
