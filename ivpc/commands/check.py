"""`ivpc check PATH... [options]`: lint missions (see docs/check.md)."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from ivpc.cli import EXIT_INPUT_ERRORS, EXIT_OK, EXIT_USAGE
from ivpc.commands._options import add_define_option, parse_args, write_output

if TYPE_CHECKING:  # pydantic-based; imported after argument parsing so --help stays fast
    from ivpc.diagnostics import Diagnostic


def _codes(text: str) -> tuple[str, ...]:
    return tuple(c.strip().upper() for c in text.split(",") if c.strip())


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="ivpc check",
        description="Check MOOS-IvP mission files (.moos, .bhv, nsplug templates, folders).",
        epilog="Exit codes: 0 clean, 1 errors (or warnings with --fail-on warning), 2 usage or I/O error.",
    )
    p.add_argument("paths", nargs="+", metavar="PATH",
                   help="a .moos or .bhv file, a template, a fleet file (fleet.toml), or a folder; or a launch "
                        "script (launch.sh [-- ITS ARGS]), which is RUN under bash with stand-ins (docs/targ.md) "
                        "and the files it makes are checked")
    add_define_option(p, help="define an nsplug macro (repeatable)")
    p.add_argument("--vehicle", help="check only this vehicle of the configuration")
    p.add_argument("--missions", action="store_true",
                   help="PATHs are changed files (a pre-commit hook): check the missions they belong to (the "
                        "fleet file that runs them, the mission files that include or name them), not each alone")
    p.add_argument("--no-expand", action="store_true", help="do not expand templates; macros are unknown values")
    p.add_argument("-I", "--path", action="append", default=[], metavar="DIR",
                   help="extra folder for #include files (like nsplug -p)")
    p.add_argument("--format", choices=("text", "json", "sarif", "github"), default="text")
    p.add_argument("--color", choices=("auto", "always", "never"), default="auto")
    p.add_argument("--fail-on", choices=("error", "warning"), default=None)
    p.add_argument("--select", type=_codes, default=(), metavar="CODES", help="only these codes or prefixes")
    p.add_argument("--ignore", type=_codes, default=(), metavar="CODES", help="never these codes or prefixes")
    p.add_argument("--config", metavar="FILE", help="an ivpc.toml to use instead of searching for one")
    p.add_argument("--z3-rlimit", type=int, default=None, metavar="N",
                   help="per-query Z3 resource limit (the same answer on every machine)")
    p.add_argument("--z3-timeout-ms", type=int, default=None, metavar="N",
                   help="per-query wall-clock guard (only for queries that would run for minutes)")
    p.add_argument("--no-semantic", action="store_true", help="skip the Z3 checks (faster)")
    p.add_argument("-o", "--output", metavar="FILE", help="write the report to FILE (atomically)")
    return p


def run(argv: list[str]) -> int:
    from ivpc.commands._options import split_script_args

    parser = build_parser()
    argv, script_args = split_script_args(argv)
    outcome = parse_args(parser, argv)
    if isinstance(outcome, int):
        return outcome
    args = outcome
    launched, script = None, args.paths[0]
    if any(p.endswith(".sh") for p in args.paths):  # a launch script: trace it, check the fleet it makes
        from ivpc.commands.nsplug import run as nsplug
        from ivpc.fleet.launched import for_check

        traced = for_check(args.paths, script_args, nsplug)
        if isinstance(traced, int):
            return traced
        launched = traced
        if not launched.paths:
            sys.stdout.write(_render(launched.diagnostics, [script], args) or "")
            return EXIT_INPUT_ERRORS
        args.paths = launched.paths

    from ivpc.checker.config import find_config, load_config_file
    from ivpc.checker.engine import CheckOptions, check_paths
    from ivpc.diagnostics import Severity

    missing = [p for p in args.paths if not os.path.exists(p)]
    if missing:
        print(f"ivpc check: {missing[0]}: no such file or folder", file=sys.stderr)
        return EXIT_USAGE
    from ivpc.checker.targets import collect_targets

    empty = [p for p in args.paths if os.path.isdir(p) and not collect_targets([p])]
    if empty:
        # A wrong folder in CI must not pass as "no problems".
        print(f"ivpc check: {empty[0]}: no .moos, .bhv or fleet file in this folder", file=sys.stderr)
        return EXIT_USAGE
    if args.missions:
        from ivpc.checker.engine import missions_of

        wanted = [p for p in args.paths if os.path.isfile(p)]
        owners = [m for p in wanted for m in missions_of(p, find_config(p)[0])]
        args.paths = list(dict.fromkeys(_display(m) for m in owners)) or args.paths
    if args.config:
        config, config_diags = load_config_file(Path(args.config))
        if config is None and not config_diags:
            print(f"ivpc check: {args.config} has no [tool.ivpc] table", file=sys.stderr)
            return EXIT_USAGE
    else:
        config, config_diags = find_config(script if launched is not None else args.paths[0])
    if config is None:
        from ivpc.checker.config import CheckConfig

        config = CheckConfig()
    for key in ("z3_rlimit", "z3_timeout_ms"):
        if getattr(args, key) is not None:
            config = config.model_copy(update={key: getattr(args, key)})
    if args.vehicle:
        from ivpc.checker.engine import vehicle_names
        from ivpc.commands._missions import known_vehicle

        names = sorted({n for p in args.paths for n in vehicle_names(p, config)})
        if not known_vehicle("ivpc check", args.vehicle, names):
            return EXIT_USAGE
    options = CheckOptions(
        defines=dict(args.define),
        vehicle=args.vehicle,
        expand=not args.no_expand,
        include_paths=tuple(args.path),
        semantic=not args.no_semantic,
        select=args.select,
        ignore=args.ignore,
        config=config,
    )
    result = check_paths(args.paths, options)
    diagnostics, files = config_diags + result.diagnostics, result.files
    if launched is not None:
        from ivpc.fleet.launched import remap_findings

        diagnostics = launched.diagnostics + remap_findings(diagnostics, launched, script)
        files = [script if f in launched.paths else f for f in files]
    report = _render(diagnostics, files, args)
    if report is not None:
        if args.output:
            written = write_output(report.encode("utf-8"), args.output, "ivpc check")
            if written != EXIT_OK:
                return written
        else:
            sys.stdout.write(report)
    fail_on = Severity(args.fail_on) if args.fail_on else config.fail_on
    failing = any(d.severity.rank >= fail_on.rank for d in diagnostics)
    return EXIT_INPUT_ERRORS if failing else EXIT_OK


def _display(path: str) -> str:
    rel = os.path.relpath(path)
    return path if rel.startswith("..") else rel


def _render(diagnostics: list[Diagnostic], files: list[str], args: argparse.Namespace) -> str | None:
    from ivpc.checker import formats

    if args.format == "json":
        return formats.to_json(diagnostics, files) + "\n"
    if args.format == "sarif":
        return formats.to_sarif(diagnostics) + "\n"
    if args.format == "github":
        return formats.to_github(diagnostics)
    import io

    from ivpc.report import make_console, print_diagnostics, summary_line

    color = {"always": True, "never": False}.get(args.color)
    buffer = io.StringIO() if args.output else None
    stream = buffer or sys.stdout
    if color is None and not stream.isatty():
        color = False
    console = make_console(stream, color=color)
    print_diagnostics(console, diagnostics)
    n = len(files)
    console.print(f"[bold]{summary_line(diagnostics)}[/bold] in {n} file{'s' if n != 1 else ''}")
    return buffer.getvalue() if buffer else None
