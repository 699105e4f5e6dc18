"""Options and argument handling shared by the subcommands, so every command reads `-D` the same
way and maps argparse's own exits to ivpc's exit codes (0 for --help, 2 for a usage error)."""

from __future__ import annotations

import argparse

from ivpc.cli import EXIT_OK, EXIT_USAGE


def parse_define(text: str) -> tuple[str, str]:
    """`NAME=VALUE` -> (NAME, VALUE); the value may contain `=` and may be empty."""
    name, sep, value = text.partition("=")
    if not sep or not name:
        raise argparse.ArgumentTypeError(f"'{text}' is not NAME=VALUE")
    return name, value


def add_define_option(parser: argparse.ArgumentParser, help: str = "define an nsplug macro (repeatable)") -> None:
    parser.add_argument(
        "-D", "--define", action="append", type=parse_define, default=[], metavar="NAME=VALUE", help=help
    )


def parse_args(parser: argparse.ArgumentParser, argv: list[str]) -> argparse.Namespace | int:
    """The parsed arguments, or the exit code when argparse has already answered (help, usage error)."""
    try:
        return parser.parse_args(argv)
    except SystemExit as exc:
        return EXIT_OK if exc.code == 0 else EXIT_USAGE


def write_output(data: bytes, output: str | None, prog: str) -> int:
    """Write a command's result to `output` (atomically) or to standard output; a file that cannot
    be written is a one-line error and exit 2."""
    import sys

    if output:
        from ivpc.ioutil import write_atomic

        try:
            write_atomic(output, data)
        except OSError as exc:
            print(f"{prog}: cannot write {output}: {exc.strerror or exc}", file=sys.stderr)
            return EXIT_USAGE
        return EXIT_OK
    if hasattr(sys.stdout, "buffer"):
        sys.stdout.buffer.write(data)
    else:  # a text stream without bytes (captured output in tests)
        sys.stdout.write(data.decode("utf-8"))
    sys.stdout.flush()
    return EXIT_OK


def split_script_args(argv: list[str]) -> tuple[list[str], list[str]]:
    """A command's own arguments and, after the first `--`, a launch script's (`ivpc run launch.sh -- 10`)."""
    if "--" in argv:
        cut = argv.index("--")
        return argv[:cut], argv[cut + 1:]
    return argv, []
