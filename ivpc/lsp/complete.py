"""The complete pass (every rule, Z3 included) in a child process that a new edit kills.

A Z3 query cannot be stopped from Python between its steps, and encoding a mode set is seconds of
Python on a big fleet, so a thread could only give up between rules. A child process can be
killed at once: the next edit never waits for stale Z3 work, no Z3 code ever runs in the server
process (its requests never wait on Z3), and a crash inside Z3 costs one pass, not the server.

Children are forked from a fork server that has imported the checker, z3 and the grammars once
(`multiprocessing` "forkserver" start method, preloading this module), so a pass starts in a few
milliseconds. Each pass checks the mission as `ivpc check MISSION` does, with the editor's texts
overlaid, and sends back the diagnostics and the mode witnesses of the analysis it made.
"""

from __future__ import annotations

import multiprocessing
import os
import threading
import traceback
from dataclasses import dataclass, field
from multiprocessing.connection import Connection
from typing import Any

from ivpc.diagnostics import Diagnostic

POLL_S = 0.005
CHILD_NICENESS = 10


@dataclass
class CompleteResult:
    diagnostics: list[Diagnostic]
    witnesses: dict[tuple[str, str], dict[str | None, dict[str, object]]] = field(default_factory=dict)
    unreachable: set[tuple[str, str]] = field(default_factory=set)


class PassFailed(Exception):
    """The child failed (an exception in the checker, or the process died)."""


_LOCK = threading.Lock()
_CONTEXT: Any = None


def _context() -> Any:
    global _CONTEXT
    with _LOCK:
        if _CONTEXT is None:
            if "forkserver" in multiprocessing.get_all_start_methods():
                server = multiprocessing.get_context("forkserver")
                server.set_forkserver_preload(["ivpc.lsp._preload"])
                _CONTEXT = server
            else:  # Windows: each pass starts a fresh interpreter (slower, same results)
                _CONTEXT = multiprocessing.get_context("spawn")
        return _CONTEXT


def start() -> None:
    """Start the fork server now (it imports the checker once), rather than at the first pass."""
    ctx = _context()
    if ctx.get_start_method() == "forkserver":
        from multiprocessing import forkserver

        forkserver.ensure_running()


class Pass:
    """One complete check of `root`, running in its own child process from the moment it is made."""

    def __init__(self, root: str, texts: dict[str, str]) -> None:
        ctx = _context()
        self.root = root
        self.receive, send = ctx.Pipe(duplex=False)
        self.process = ctx.Process(target=_child, args=(send, root, texts), daemon=True, name="ivpc-lsp-complete")
        self.process.start()
        send.close()
        self.finished = False

    def poll(self) -> CompleteResult | None:
        """The result when the child has sent it, else None (PassFailed if it failed or died)."""
        if self.finished:
            return None
        if not self.receive.poll():
            if self.process.is_alive() or self.receive.poll():
                return None
            self.close()
            raise PassFailed(f"the checker process ended (exit code {self.process.exitcode})")
        try:
            status, payload = self.receive.recv()
        except EOFError as exc:
            self.close()
            raise PassFailed(f"the checker process ended (exit code {self.process.exitcode})") from exc
        self.close()
        if status != "ok":
            raise PassFailed(str(payload))
        assert isinstance(payload, CompleteResult)
        return payload

    def close(self) -> None:
        """Stop the child (at once, if it is still checking) and release it."""
        if self.finished:
            return
        self.finished = True
        if self.process.is_alive():
            self.process.kill()
        self.process.join(timeout=1)
        self.receive.close()


def wait(passes: list[Pass], timeout: float = POLL_S) -> None:
    """Until one of the passes has something to say, or `timeout`."""
    from multiprocessing.connection import wait as wait_any

    live = [p.receive for p in passes if not p.finished]
    if live:
        wait_any(live, timeout)


def _child(send: Connection, root: str, texts: dict[str, str]) -> None:
    if hasattr(os, "nice"):
        # Behind the server's fast pass on the CPU: the fast findings of the next edit come first.
        try:
            os.nice(CHILD_NICENESS)
        except OSError:
            pass
    try:
        send.send(("ok", _complete(root, texts)))
    except Exception as exc:
        send.send(("error", f"{type(exc).__name__}: {exc}\n" + "".join(traceback.format_exception(exc)[-4:])))
    finally:
        send.close()


def _complete(root: str, texts: dict[str, str]) -> CompleteResult:
    from ivpc import sources
    from ivpc.checker.config import find_config
    from ivpc.checker.engine import CheckOptions, check_paths
    from ivpc.lsp.index import add_witnesses, build_index

    with sources.overlay(texts):
        config, config_diags = find_config(root)
        result = check_paths([root], CheckOptions(config=config))
        index = build_index(root, config)
        add_witnesses(index)
    return CompleteResult(config_diags + result.diagnostics, index.witnesses, index.unreachable)
