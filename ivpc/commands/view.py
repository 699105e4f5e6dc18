"""`ivpc view RUN_DIR|FILE.alog ...`: replay a run in the browser.

Writes one self-contained `view.html` (script, style and data inside; it opens from disk with no
network) and opens it in the browser unless `--no-open`. Inputs: an ivpc run folder, a pLogger
log folder, or `.alog` files (one per community; several are one run, aligned on LOGSTART).
`--compare A B ...` puts several runs side by side with one cursor. `--serve` serves the page on
127.0.0.1 only (until Ctrl-C). `--mission` gives the .moos/.bhv files for the behaviors'
conditions (pLogger's `._moos` / `._bhv` copies beside a log are found by themselves).

Exit codes: 0 written (or served), 1 the input cannot be viewed (a message says why),
2 usage or I/O error.
"""

from __future__ import annotations

import argparse
import os
import sys

from ivpc.cli import EXIT_INPUT_ERRORS, EXIT_OK, EXIT_USAGE
from ivpc.commands._options import parse_args


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="ivpc view", description="Replay a run in the browser: map, helm scope, "
                                "objective functions, variables, ranges and events on one time cursor.",
                                epilog="Exit codes: 0 written, 1 input that cannot be viewed, 2 usage or I/O error.")
    p.add_argument("inputs", nargs="+", metavar="RUN_DIR|FILE.alog",
                   help="an ivpc run folder, a pLogger log folder, or .alog files (one per community)")
    p.add_argument("-o", "--out", help="the page to write (default: view.html in the run folder, or beside the first log)")
    p.add_argument("--mission", action="append", default=[], metavar="FILE",
                   help="the mission's .moos (or .bhv) file, to show the behaviors' conditions; repeatable")
    p.add_argument("--compare", action="store_true",
                   help="each input is a separate run: show them side by side with one cursor")
    p.add_argument("--no-open", action="store_true", help="write the page but do not open a browser")
    p.add_argument("--serve", action="store_true", help="serve the page on 127.0.0.1 (until Ctrl-C) instead of file://")
    p.add_argument("--port", type=int, default=0, help="port for --serve (default: any free port)")
    p.add_argument("--quiet", "-q", action="store_true", help="print only problems")
    return p


def make_view(inputs: list[str], out: str | None, missions: list[str], *, compare: bool = False,
              quiet: bool = False, prog: str = "ivpc view") -> str | int:
    """Write the page; its path, or an exit code after printing why not."""
    from ivpc.view import ViewInputError, write_compare, write_view
    from ivpc.view.write import default_output

    for path in inputs + missions:
        if not os.path.exists(path):
            print(f"{prog}: cannot read '{path}': no such file or folder", file=sys.stderr)
            return EXIT_USAGE
    target = out or default_output(inputs)
    try:
        if compare:
            outcome = write_compare([[p] for p in inputs], target)
        else:
            outcome = write_view(inputs, target, missions)
    except ViewInputError as exc:
        print(f"{prog}: {exc}", file=sys.stderr)
        return EXIT_INPUT_ERRORS
    except OSError as exc:
        where = exc.filename or target
        print(f"{prog}: cannot write '{where}': {exc.strerror or exc} (choose another place with -o FILE)", file=sys.stderr)
        return EXIT_USAGE
    for problem in outcome.problems:
        print(f"{prog}: warning: {problem}", file=sys.stderr)
    for note in outcome.notes:
        print(f"{prog}: note: {note}", file=sys.stderr)
    if not quiet:
        mb = outcome.size / 1e6
        print(f"wrote {outcome.path} ({mb:.1f} MB; vehicles: {', '.join(outcome.vehicles)})")
    return outcome.path


def open_page(path: str, *, serve: bool, port: int, no_open: bool, prog: str = "ivpc view") -> int:
    if serve:
        return _serve(path, port, no_open, prog)
    if not no_open:
        import webbrowser

        url = "file://" + os.path.abspath(path)
        try:
            opened = webbrowser.open(url)
        except Exception:  # noqa: BLE001 - no usable browser is not an error of ours
            opened = False
        if not opened:
            print(f"{prog}: no browser to open it here; open {url}", file=sys.stderr)
    return EXIT_OK


def _serve(path: str, port: int, no_open: bool, prog: str) -> int:
    import functools
    import http.server

    folder, name = os.path.split(os.path.abspath(path))

    class Handler(http.server.SimpleHTTPRequestHandler):
        def log_message(self, format: str, *args: object) -> None:  # noqa: A002 - the base class's name
            return

    handler = functools.partial(Handler, directory=folder)
    try:
        server = http.server.ThreadingHTTPServer(("127.0.0.1", port), handler)
    except OSError as exc:
        print(f"{prog}: cannot serve on 127.0.0.1:{port}: {exc.strerror or exc}", file=sys.stderr)
        return EXIT_USAGE
    url = f"http://127.0.0.1:{server.server_address[1]}/{name}"
    print(f"serving {url} (127.0.0.1 only; Ctrl-C stops)", flush=True)
    if not no_open:
        import webbrowser

        webbrowser.open(url)
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        server.server_close()
    return EXIT_OK


def run(argv: list[str]) -> int:
    outcome = parse_args(_parser(), argv)
    if isinstance(outcome, int):
        return outcome
    args = outcome
    if args.compare and len(args.inputs) < 2:
        print("ivpc view: --compare needs two runs or more", file=sys.stderr)
        return EXIT_USAGE
    if args.compare and args.mission:
        print("ivpc view: --mission applies to one run; with --compare give each run's log folder", file=sys.stderr)
        return EXIT_USAGE
    written = make_view(args.inputs, args.out, args.mission, compare=args.compare, quiet=args.quiet)
    if isinstance(written, int):
        return written
    return open_page(written, serve=args.serve, port=args.port, no_open=args.no_open)
