"""The `ivpc` command line: a thin dispatcher.

Each subcommand lives in its own module with a `run(argv: list[str]) -> int` function and is
imported only when it is used, so `ivpc --help` stays fast (z3, numpy and lark are not loaded).

Exit codes (every subcommand): 0 ok, 1 errors found in the input, 2 usage or I/O error,
3 internal error (a bug in ivpc: please report it), 130 interrupted.
"""

from __future__ import annotations

import importlib
import sys
from dataclasses import dataclass

EXIT_OK = 0
EXIT_INPUT_ERRORS = 1
EXIT_USAGE = 2
EXIT_INTERNAL = 3
EXIT_INTERRUPTED = 130


@dataclass(frozen=True)
class Command:
    name: str
    target: str  # "module:function"
    summary: str


COMMANDS: tuple[Command, ...] = (
    Command("check", "ivpc.commands.check:run", "lint .moos/.bhv files, templates or a mission folder"),
    Command("modes", "ivpc.commands.modes:run", "render the mode hierarchy (tree, DOT/SVG, Mermaid, JSON)"),
    Command("graph", "ivpc.commands.graph:run", "who reads and writes each MOOS variable"),
    Command("parse", "ivpc.commands.parse:run", "parse a file and print its IR (or the IR's JSON schema)"),
    Command("nsplug", "ivpc.commands.nsplug:run", "nsplug-compatible template expansion"),
    Command("targ", "ivpc.commands.targ:run", "per-vehicle targ files from a fleet description"),
    Command("pickpos", "ivpc.commands.pickpos:run", "what MOOS-IvP's pickpos prints (names, colors, positions)"),
    Command("solve", "ivpc.commands.solve:run", "solve an IvP problem file (.ipp) with the C solver"),
    Command("helm", "ivpc.commands.helm:run", "run the helm alone against a scripted stream of mail"),
    Command("compile", "ivpc.commands.compile:run", "compile a mission into a plan (JSON)"),
    Command("run", "ivpc.commands.run:run", "run a mission in simulated time"),
    Command("sweep", "ivpc.commands.sweep:run", "many runs of a mission: factors, designs, repeats, metrics"),
    Command("test", "ivpc.commands.test:run", "run self-grading missions (pMissionEval) and check their grades"),
    Command("view", "ivpc.commands.view:run", "replay a run or a MOOS-IvP log in the browser"),
    Command("rules", "ivpc.commands.rules:run_rules", "list the diagnostic codes"),
    Command("explain", "ivpc.commands.rules:run_explain", "print the documentation of one code"),
    Command("lsp", "ivpc.commands.lsp:run", "the language server for editors (stdio, or --tcp PORT)"),
)


def _usage() -> str:
    width = max(len(c.name) for c in COMMANDS)
    lines = [
        "usage: ivpc COMMAND [ARGS...]",
        "",
        "ivpc checks, renders, expands and runs MOOS-IvP missions without a MOOS install.",
        "",
        "commands:",
    ]
    lines += [f"  {c.name.ljust(width)}  {c.summary}" for c in COMMANDS]
    lines += [
        "",
        "Run 'ivpc COMMAND --help' for a command's options.",
        "Exit codes: 0 ok, 1 errors in the input, 2 usage or I/O error, 3 internal error.",
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    if not args or args[0] in ("-h", "--help", "help"):
        print(_usage())
        return EXIT_OK if args else EXIT_USAGE
    if args[0] in ("-V", "--version"):
        from ivpc import __version__

        print(f"ivpc {__version__}")
        return EXIT_OK
    by_name = {c.name: c for c in COMMANDS}
    command = by_name.get(args[0])
    if command is None:
        from difflib import get_close_matches

        near = get_close_matches(args[0], list(by_name), n=1)
        hint = f" (did you mean '{near[0]}'?)" if near else ""
        print(f"ivpc: unknown command '{args[0]}'{hint}; run 'ivpc --help'", file=sys.stderr)
        return EXIT_USAGE
    module_name, func_name = command.target.split(":")
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        if exc.name and module_name.startswith(exc.name):
            print(f"ivpc: '{command.name}' is not available in this version yet", file=sys.stderr)
            return EXIT_USAGE
        return _internal_error(exc)
    try:
        code: int = getattr(module, func_name)(args[1:])
        return code
    except KeyboardInterrupt:
        print("ivpc: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        return EXIT_OK
    except Exception as exc:  # the last line of defence: never a traceback for a user
        return _internal_error(exc)


def _internal_error(exc: BaseException) -> int:
    import os
    import traceback

    where = traceback.extract_tb(exc.__traceback__)[-1] if exc.__traceback__ else None
    loc = f" at {os.path.basename(where.filename)}:{where.lineno}" if where else ""
    print(
        f"ivpc: internal error: {type(exc).__name__}: {exc}{loc}; this is a bug in ivpc, "
        "please report it with the input that caused it (set IVPC_TRACEBACK=1 for details)",
        file=sys.stderr,
    )
    if os.environ.get("IVPC_TRACEBACK"):
        traceback.print_exception(exc)
    return EXIT_INTERNAL
