"""`ivpc targ FLEET` / `ivpc targ --from-launch launch.sh`: targ files from a fleet file (docs/targ.md).

    ivpc targ fleet.toml [--out DIR] [--only NAME]... [--check] [--force] [--dry-run] [--warp N] [-D NAME=VALUE]
    ivpc targ --from-launch launch.sh [-o fleet.toml] [--force] [--time-limit S] [--root DIR] [--env N=V]... [-- SCRIPT ARGS...]

`--from-launch` RUNS the script (under bash, in a scratch copy of its folder, with stand-ins for
nsplug, pickpos and the MOOS-IvP programs; see docs/targ.md for what is contained and how).

Exit codes: 0 ok, 1 errors in the fleet, the templates or (with --check) the generated files,
2 usage or I/O error.
"""

from __future__ import annotations

import argparse
import io
import os
import sys

from ivpc.cli import EXIT_INPUT_ERRORS, EXIT_OK, EXIT_USAGE
from ivpc.commands._options import parse_args, parse_define, split_script_args
from ivpc.diagnostics import Diagnostic, has_errors


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="ivpc targ",
        description=(
            "Write every targ_*.moos / targ_*.bhv of a fleet file, byte-identical to what nsplug writes "
            "with the same macros; or translate a launch script into a fleet file (--from-launch), "
            "which RUNS the script: under bash, in a scratch copy of its folder, with stand-ins for "
            "nsplug, pickpos and the MOOS-IvP programs (docs/targ.md says what is contained)."
        ),
        epilog="Exit codes: 0 ok, 1 errors found, 2 usage or I/O error. Reference: docs/targ.md.",
    )
    p.add_argument("fleet", nargs="?", metavar="FLEET", help="the fleet file (fleet.toml)")
    p.add_argument("--out", metavar="DIR", help="write the targ files here (default: the fleet file's folder)")
    p.add_argument("--only", action="append", default=[], metavar="NAME", help="only this vehicle (repeatable)")
    p.add_argument("--check", action="store_true", help="check the fleet and run 'ivpc check' on every targ file")
    p.add_argument("--force", action="store_true", help="overwrite files ivpc did not write (or an existing fleet file)")
    p.add_argument("--dry-run", action="store_true", help="expand and report, write nothing")
    p.add_argument("--warp", metavar="N", help="time warp for this build: the warp macro (WARP) in every targ file")
    p.add_argument("-D", "--define", action="append", type=parse_define, default=[], metavar="NAME=VALUE",
                   help="give every targ file this macro, over the fleet file (repeatable)")
    p.add_argument("--from-launch", metavar="SCRIPT",
                   help="translate this launch script into a fleet file. The script IS RUN: under bash, in a "
                        "scratch copy of its folder, stdin empty, with a time limit, recording stand-ins for "
                        "nsplug, pickpos and the MOOS-IvP programs (nothing is launched; where Linux namespaces "
                        "are available no network and nothing outside the copy writable). Arguments for the "
                        "script go after '--'; its --just_make option is added when it has one")
    p.add_argument("-o", "--output", metavar="FILE", help="with --from-launch: the fleet file to write "
                   "(default: fleet.toml next to the script; '-' prints it)")
    p.add_argument("--time-limit", type=float, default=60.0, metavar="S",
                   help="with --from-launch: stop the script after S seconds (default 60)")
    p.add_argument("--root", metavar="DIR", help="with --from-launch: the folder copied for the trace (default: the "
                   "script's folder, or the ancestor holding the files it names)")
    p.add_argument("--env", action="append", type=parse_define, default=[], metavar="NAME=VALUE",
                   help="with --from-launch: give the script this environment variable (repeatable)")
    p.add_argument("--no-just-make", action="store_true",
                   help="with --from-launch: do not add the script's --just_make option (trace its launch)")
    p.add_argument("--color", choices=("auto", "always", "never"), default="auto")
    return p


def _print(diagnostics: list[Diagnostic], color_choice: str, stream: io.TextIOBase | None = None) -> None:
    from ivpc.report import make_console, print_diagnostics

    out = stream or sys.stderr
    color = {"always": True, "never": False}.get(color_choice)
    if color is None and not out.isatty():
        color = False
    console = make_console(out, color=color)  # type: ignore[arg-type]
    print_diagnostics(console, diagnostics)


def run(argv: list[str]) -> int:
    parser = build_parser()
    argv, script_args = split_script_args(argv)
    outcome = parse_args(parser, argv)
    if isinstance(outcome, int):
        return outcome
    args = outcome
    if args.from_launch:
        if args.fleet:
            print("ivpc targ: give either FLEET or --from-launch SCRIPT, not both", file=sys.stderr)
            return EXIT_USAGE
        return _from_launch(args, script_args)
    if script_args:
        print("ivpc targ: arguments after '--' are for a launch script (--from-launch SCRIPT)", file=sys.stderr)
        return EXIT_USAGE
    if not args.fleet:
        parser.print_usage(sys.stderr)
        print("ivpc targ: a fleet file (or --from-launch SCRIPT) is required", file=sys.stderr)
        return EXIT_USAGE
    return _generate(args)


def _from_launch(args: argparse.Namespace, script_args: list[str]) -> int:
    from ivpc.commands.nsplug import run as nsplug
    from ivpc.fleet.launch import translate
    from ivpc.ioutil import write_atomic

    script = args.from_launch
    if not os.path.isfile(script):
        print(f"ivpc targ: {script}: no such file", file=sys.stderr)
        return EXIT_USAGE
    if args.root and not os.path.isdir(args.root):
        print(f"ivpc targ: --root {args.root}: no such folder", file=sys.stderr)
        return EXIT_USAGE
    if not args.time_limit > 0:
        print("ivpc targ: --time-limit must be > 0 seconds", file=sys.stderr)
        return EXIT_USAGE
    target = args.output or os.path.join(os.path.dirname(script) or ".", "fleet.toml")
    if target != "-" and os.path.exists(target) and not args.force:
        print(f"ivpc targ: {target} exists; not overwritten (use --force, or -o another file)", file=sys.stderr)
        return EXIT_USAGE
    translation = translate(
        script, script_args, None if target == "-" else target, time_limit=args.time_limit, root=args.root,
        add_just_make=not args.no_just_make, env=dict(args.env), nsplug=nsplug,
    )
    _print(translation.diagnostics, args.color)
    if translation.fleet is None:
        return EXIT_INPUT_ERRORS
    if translation.mismatches:
        print(
            "ivpc targ: internal error: the fleet does not reproduce these runs: " + "; ".join(translation.mismatches),
            file=sys.stderr,
        )
        return 3
    if target == "-":
        sys.stdout.write(translation.toml)
        return EXIT_OK
    try:
        write_atomic(target, translation.toml)
    except OSError as exc:
        print(f"ivpc targ: cannot write {target}: {exc.strerror or exc}", file=sys.stderr)
        return EXIT_USAGE
    from ivpc.fleet.trace import describe

    runs = len(translation.invocations)
    if translation.trace is not None:
        for line in describe(translation.trace):
            print(line)
    print(f"wrote {target}: {runs} nsplug run{'s' if runs != 1 else ''} translated")
    return EXIT_INPUT_ERRORS if has_errors(translation.diagnostics) else EXIT_OK


def _generate(args: argparse.Namespace) -> int:
    from ivpc.fleet.checks import check_fleet
    from ivpc.fleet.generate import generate
    from ivpc.fleet.model import load_fleet

    if not os.path.isfile(args.fleet):
        print(f"ivpc targ: {args.fleet}: no such file", file=sys.stderr)
        return EXIT_USAGE
    loaded, diagnostics = load_fleet(args.fleet)
    if loaded is None:
        _print(diagnostics, args.color)
        return EXIT_INPUT_ERRORS
    if args.check:
        diagnostics += check_fleet(loaded)
    overrides = dict(args.define)
    if args.warp is not None:
        overrides[loaded.fleet.fleet.warp_macro or "WARP"] = args.warp
    result = generate(
        loaded, out_dir=args.out, only=args.only, force=args.force, dry_run=args.dry_run, overrides=overrides
    )
    diagnostics += result.diagnostics
    if args.check and result.written:
        diagnostics += _check_generated([f.path for f in result.files if f.status in ("written", "unchanged")])
    _print(_unique(diagnostics), args.color)
    for item in result.files:
        if item.status in ("written", "unchanged") or args.dry_run:
            state = "would write" if args.dry_run else item.status
            print(f"{state:>11}  {os.path.relpath(item.path)}")
    if any(d.code == "F022" for d in diagnostics):
        return EXIT_USAGE
    return EXIT_INPUT_ERRORS if has_errors(diagnostics) else EXIT_OK


def _check_generated(paths: list[str]) -> list[Diagnostic]:
    """`ivpc check` on the targ files (only .moos/.bhv; the checker owns what it checks)."""
    targets = [p for p in paths if p.endswith((".moos", ".bhv")) and os.path.isfile(p)]
    if not targets:
        return []
    from ivpc.checker.engine import CheckOptions, check_paths

    return check_paths(targets, CheckOptions()).diagnostics


def _unique(diagnostics: list[Diagnostic]) -> list[Diagnostic]:
    seen: set[tuple[str, str, str]] = set()
    out = []
    for d in diagnostics:
        key = (d.code, str(d.span), d.message)
        if key not in seen:
            seen.add(key)
            out.append(d)
    return out

