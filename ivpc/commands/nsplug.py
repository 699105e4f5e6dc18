"""`ivpc nsplug IN OUT [MACRO=VAL ...] [options]`: a drop-in for MOOS-IvP's nsplug.

Command line, messages (on stdout, as nsplug prints them), prompts and exit statuses follow today's
nsplug (shared/notes/upstream-parsing.md §1.1, §1.9), quirks included: arguments are scanned left to
right, IN and OUT must be the first two, an unknown option becomes a macro, `-p DIR` also defines
the macro `DIR`, and a declined overwrite still exits 0. ivpc additions: `--json` prints the
findings (N-codes) as JSON on stderr; an include loop stops with an error instead of crashing.
"""

from __future__ import annotations

import json
import os
import sys
from typing import BinaryIO

from ivpc.grammar.nsplug import DEFINED, NsplugOptions, expand_file, read_macro_file
from ivpc.ioutil import write_atomic

_HELP = """\
Usage: ivpc nsplug filename newfilename [OPTIONS] [MACRO=VAL ...] [MACRO ...]

Expand an nsplug template (meta_*.moos / meta_*.bhv) into a target file, exactly as MOOS-IvP's
nsplug does: #include, #define, #ifdef/#ifndef/#elseifdef/#else/#endif, $(X), %(X), $(X=d), $(X:=d).
The input and output files must be the first two arguments.

Options:
  -f, --force         overwrite the output file without asking
  -s, --strict        exit 1 at the first undefined macro (or mixed &&/|| #ifdef)
  -l, --lenient       expand the defined macros of a line that also has undefined ones
  -i, --interactive   ask "Continue?" at each line with an undefined macro
  -I, --impatient     like -i, but any answer other than y/Enter exits 1
  -p, --path DIR      add DIR to the include path (DIR is also defined as a macro, as in nsplug)
  --path=D1:D2        add directories to the include path (searched after ".")
  --tag=TAG           expand only the <tag><TAG> section of the input
  -x, --xfile         try <filename>x first
  -t, --terminal      print the result on stdout instead of writing newfilename
  --macros=FILE       read NAME=value lines from FILE
  --json              (ivpc) print the findings as JSON on stderr
  -v, --version       print the version
  -h, --help          print this help
  -m, --manual        print a longer description

A bare MACRO defines it as "<defined>" (set, with an empty value). Exit status: 0 success (also when
the overwrite is declined), 1 on an error in the input.
"""

_MANUAL = """\
ivpc nsplug reproduces nsplug byte for byte; see docs/nsplug.md for the directives, the macro
forms, the include search (relative to the current directory, then --path), the quirks that are
reproduced on purpose, and the N-codes reported with --json and by 'ivpc check'.
"""


def _write(data: bytes) -> None:
    """Write bytes to stdout (file content may hold any bytes), flushed so prompts show in order."""
    buffer: BinaryIO | None = getattr(sys.stdout, "buffer", None)
    if buffer is None:  # a text-only stream (some test harnesses)
        sys.stdout.write(data.decode("utf-8", errors="surrogateescape"))
        sys.stdout.flush()
        return
    sys.stdout.flush()
    buffer.write(data)
    buffer.flush()


def _say(text: str) -> None:
    _write(text.encode("utf-8", errors="surrogateescape"))


def _ask() -> str:
    """One key from stdin; "" at end of input. A terminal gives a line; its first key counts."""
    try:
        if sys.stdin is None:
            return ""
        if sys.stdin.isatty():
            line = sys.stdin.readline()
            return line[:1] if line else ""
        return sys.stdin.read(1)
    except (OSError, ValueError):
        return ""


def run(argv: list[str]) -> int:
    force = strict = lenient = interactive = impatient = xfile = terminal = want_json = False
    paths: list[str] = []
    tag = ""
    infile: str | None = None
    outfile: str | None = None
    macros: dict[str, str] = {}
    for index, arg in enumerate(argv, start=1):  # nsplug's argv index: 1 is the first argument
        if arg in ("-v", "--version", "-version"):
            from ivpc import __version__

            _say(f"nsplug (ivpc {__version__}), compatible with MOOS-IvP nsplug\n")
            return 0
        if arg in ("-h", "--help", "-help"):
            _say(_HELP)
            return 0
        if arg in ("-m", "--manual"):
            _say(_HELP + "\n" + _MANUAL)
            return 0
        if arg in ("-f", "--force"):
            force = True
        elif arg in ("-x", "--xfile"):
            xfile = True
        elif arg.startswith("--path="):
            paths.extend(part.strip(" \t") for part in arg[len("--path=") :].split(":"))
        elif arg.startswith("--tag="):
            tag = arg[len("--tag=") :]
        elif arg in ("-p", "--path"):
            # nsplug does not skip DIR: it is scanned again as an ordinary argument (a macro).
            if index < len(argv):
                paths.append(argv[index].strip(" \t"))
        elif arg in ("-s", "--strict"):
            strict = True
        elif arg in ("-l", "--lenient"):
            lenient = True
        elif arg in ("-i", "--interactive"):
            interactive = True
        elif arg in ("-I", "--impatient"):
            interactive = impatient = True
        elif arg.startswith("--macros="):
            loaded, console, _ = read_macro_file(arg[len("--macros=") :], macros)
            if console:
                _say(console)
            macros.update(loaded)
        elif arg in ("-t", "--terminal"):
            terminal = True
        elif arg == "--json":
            want_json = True
        elif index == 1:
            infile = arg
        elif index == 2:
            outfile = arg
        elif "=" in arg:
            name, _, value = arg.partition("=")
            macros[name.strip(" \t")] = value.strip(" \t")
        else:
            macros[arg] = DEFINED
    if infile is None:
        _say("Aborted: An input file must be provided.\n")
        return 1
    if outfile is None:
        _say("Aborted: An output file must be provided\n")
        return 1
    options = NsplugOptions(
        force=force,
        strict=strict,
        lenient=lenient,
        interactive=interactive,
        impatient=impatient,
        paths=tuple(paths),
        tag=tag,
        xfile=xfile,
        terminal=terminal,
        outfile=outfile,
    )
    expansion = expand_file(infile, macros, options, echo=_say, ask=_ask)
    if want_json:
        findings = [d.model_dump(mode="json") for d in expansion.findings]
        print(json.dumps(findings, indent=2), file=sys.stderr)
    if not expansion.ok:
        return expansion.exit_code
    _write_output(outfile, expansion.output, force=force, terminal=terminal)
    return 0  # nsplug ignores whether the output was written


def _write_output(outfile: str, data: bytes, *, force: bool, terminal: bool) -> None:
    if terminal:
        _write(data)
    else:
        if os.path.exists(outfile):
            if not os.access(outfile, os.W_OK) or os.path.isdir(outfile):
                _say(f"Aborted: The file {outfile} already exists and cannot be overwritten.\n")
                return
            if not force and not _confirm_overwrite(outfile):
                _say(f"Aborted: The file {outfile} will not be created\n")
                return
        try:
            write_atomic(outfile, data)
        except OSError:
            _say(f"Aborted: The file [{outfile}] cannot be written to\n")
            return
    if not force:
        _say("...successfully completed\n")


def _confirm_overwrite(outfile: str) -> bool:
    while True:
        _say(f"Warning: File {outfile} already exists. Replace? (y/N)\n")
        key = _ask()
        if key in ("y", "Y"):
            return True
        if key in ("n", "N", "\n", "\r", ""):  # "" = end of input: nsplug would ask forever
            return False
