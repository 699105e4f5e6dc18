"""`ivpc lsp [--tcp PORT]`: the language server (see docs/editors.md)."""

from __future__ import annotations

import argparse
import sys

from ivpc.cli import EXIT_OK, EXIT_USAGE
from ivpc.commands._options import parse_args


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="ivpc lsp",
        description="The ivpc language server: the diagnostics of `ivpc check` while you type (fast findings "
        "first, Z3 findings after), hover, completion, go to definition, references, symbols, folding, "
        "links and quick fixes for .moos, .bhv, plug and fleet files. Editors start it; see docs/editors.md.",
        epilog="Exit codes: 0 after the editor's shutdown/exit, 2 usage error (or the port cannot be opened).",
    )
    p.add_argument("--stdio", action="store_true", help="talk over standard input/output (the default)")
    p.add_argument("--tcp", type=int, metavar="PORT", help="listen on this TCP port instead (one client)")
    p.add_argument("--host", default="127.0.0.1", help="address to listen on with --tcp (default 127.0.0.1)")
    p.add_argument("--no-semantic", action="store_true", help="skip the Z3 checks (only the fast findings)")
    return p


def run(argv: list[str]) -> int:
    parser = build_parser()
    outcome = parse_args(parser, argv)
    if isinstance(outcome, int):
        return outcome
    args = outcome
    if args.tcp is not None and args.stdio:
        print("ivpc lsp: give --stdio or --tcp PORT, not both", file=sys.stderr)
        return EXIT_USAGE
    if args.tcp is not None and not 0 < args.tcp < 65536:
        print(f"ivpc lsp: --tcp {args.tcp}: a port is 1-65535", file=sys.stderr)
        return EXIT_USAGE
    import logging

    # pygls logs every message at INFO; stderr is the editor's log, keep it to warnings.
    logging.basicConfig(level=logging.WARNING, stream=sys.stderr)
    from ivpc.lsp.server import build_server

    server = build_server(semantic=not args.no_semantic)
    if args.tcp is not None:
        try:
            server.start_tcp(args.host, args.tcp)
        except OSError as exc:
            print(f"ivpc lsp: cannot listen on {args.host}:{args.tcp}: {exc.strerror or exc}", file=sys.stderr)
            return EXIT_USAGE
    else:
        server.start_io()
    server.analyzer.stop()
    return EXIT_OK
