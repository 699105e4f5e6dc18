"""The checker thread: checks what the editor holds, fast findings first, Z3 findings after.

The server hands every change of an open document to `Analyzer.update` (the event loop never
checks anything itself). One worker thread takes the changed files, finds the missions they belong
to (`missions_of`: the fleet file that runs them, the mission files that include or name them) and
checks each as `ivpc check MISSION` would, with the editor's texts in place of the files
(`ivpc.sources.overlay`):

1. the fast pass (`semantic=False`: expansion, parsing, schema and structural rules), published
   at once, then the index the requests answer from (`index.py`);
2. the complete pass (every rule, Z3 included) in a child process per mission (`complete.py`),
   started with the fast pass and running beside it, published when it ends, with the mode
   witnesses for the index.

A new edit bumps the generation: the fast pass polls it between rules (`CheckOptions.cancelled`)
and stops, the complete pass's child is killed, and the worker starts over with every file still
pending, the last edited first. So typing is never behind a Z3 query.
Unused-suppression findings (C002) wait for the complete pass, which alone knows whether a
suppression of a Z3 code is used.

Diagnostics are grouped by the file their span names (a plug file's problems in the plug file,
a template's in the template) and merged over every mission that reads the file. After each pass
the server is sent an `ivpc/checked` notification (uri, version, phase) for each edited file.
"""

from __future__ import annotations

import os
import threading
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, replace

from lsprotocol import types

from ivpc import sources
from ivpc.diagnostics import Diagnostic
from ivpc.lsp import complete
from ivpc.lsp.convert import to_lsp, to_uri
from ivpc.lsp.index import MissionIndex, build_index

Publish = Callable[[str, list[types.Diagnostic], "int | None"], None]
Checked = Callable[[str, "int | None", str], None]
Log = Callable[[str], None]

UNUSED_SUPPRESSION = "C002"
# Complete passes running at once (a file read by several missions, an ivpc.toml with many).
MAX_CHILDREN = max(2, os.cpu_count() or 2)


@dataclass(frozen=True)
class _Job:
    generation: int
    changed: list[str]  # latest edit last
    texts: dict[str, str]
    versions: dict[str, int]


def line_text(path: str, line: int) -> str:
    """The text of 0-based `line` of `path` as the checker read it (overlay included)."""
    from ivpc.report import _read_lines

    lines = _read_lines(path)
    return lines[line].rstrip("\r") if 0 <= line < len(lines) else ""


class Analyzer:
    def __init__(self, publish: Publish, checked: Checked, log: Log, *, semantic: bool = True) -> None:
        self._publish = publish
        self._checked = checked
        self._log = log
        self.semantic = semantic
        self._cond = threading.Condition()
        self._texts: dict[str, str] = {}
        self._versions: dict[str, int] = {}
        self._pending: dict[str, int] = {}  # path -> generation of its last change
        self._generation = 0
        self._stopped = False
        # Written by the worker only (whole-value assignments), read by the requests.
        self.roots_of: dict[str, list[str]] = {}
        self.indexes: dict[str, MissionIndex] = {}
        self.fresh: dict[str, int | None] = {}  # path -> document version of its last fast pass
        self.complete: dict[str, int | None] = {}  # path -> document version of its last complete pass
        self._results: dict[str, dict[str, list[types.Diagnostic]]] = {}
        self._shown: dict[str, list[types.Diagnostic]] = {}
        self._sent: set[str] = set()  # files published in the current pass
        self._thread = threading.Thread(target=self._loop, name="ivpc-check", daemon=True)
        self._thread.start()

    # ---- called from the event loop ----------------------------------------------------------
    def update(self, path: str, text: str | None, version: int | None) -> None:
        """A document was opened, changed or saved (`text`), or closed (`None`)."""
        with self._cond:
            if text is None:
                self._texts.pop(path, None)
                self._versions.pop(path, None)
            else:
                self._texts[path] = text
                if version is not None:
                    self._versions[path] = version
            self._generation += 1
            self._pending.pop(path, None)
            self._pending[path] = self._generation
            self._cond.notify()

    def touch(self, path: str) -> None:
        """A file changed on disk (not through the editor): check its missions again."""
        with self._cond:
            self._generation += 1
            self._pending.pop(path, None)
            self._pending[path] = self._generation
            self._cond.notify()

    def version(self, path: str) -> int | None:
        return self._versions.get(path)

    def text(self, path: str) -> str | None:
        return self._texts.get(path)

    def indexes_for(self, path: str) -> list[MissionIndex]:
        return [i for r in self.roots_of.get(path, ()) if (i := self.indexes.get(r)) is not None]

    def stop(self) -> None:
        with self._cond:
            self._stopped = True
            self._generation += 1
            self._cond.notify()
        self._thread.join(timeout=5)

    # ---- the worker ------------------------------------------------------------------------------
    def _loop(self) -> None:
        if self.semantic:
            try:
                complete.start()
            except Exception as exc:
                self._log(f"ivpc lsp: cannot start the checker processes ({exc}); Z3 findings are off")
                self.semantic = False
        while True:
            with self._cond:
                while not self._pending and not self._stopped:
                    self._cond.wait()
                if self._stopped:
                    return
                job = _Job(self._generation, list(self._pending), dict(self._texts), dict(self._versions))
            self._sent = set()
            done = False
            try:
                with sources.overlay(job.texts):
                    done = self._run(job)
            except Exception as exc:  # never let one bad input stop the checker
                self._log(f"ivpc lsp: internal error while checking: {type(exc).__name__}: {exc}\n"
                          + "".join(traceback.format_exception(exc)[-3:]))
                done = True
            if done:
                with self._cond:
                    for path in job.changed:
                        if self._pending.get(path, job.generation + 1) <= job.generation:
                            del self._pending[path]

    def _cancelled(self, job: _Job) -> bool:
        return self._generation != job.generation

    def _run(self, job: _Job) -> bool:
        """Check the missions of the changed files; False when a newer edit cancelled it."""
        from ivpc.checker.config import find_config
        from ivpc.checker.engine import CheckCancelled, missions_of

        roots: list[str] = []
        for path in reversed(job.changed):
            config, _ = find_config(path)
            owners = [os.path.abspath(r) for r in missions_of(path, config)]
            self.roots_of[path] = owners
            roots += [r for r in owners if r not in roots]
        # The complete passes start at once, in their children, beside the fast passes here.
        waiting = roots[:] if self.semantic else []
        running: list[complete.Pass] = []
        try:
            self._start_passes(waiting, running, job)
            for root in roots:
                if self._cancelled(job):
                    return False
                self._fast(root, job)
            self._mark(job, roots, self.fresh, "fast")
            while waiting or running:
                if self._cancelled(job):
                    return False
                self._start_passes(waiting, running, job)
                complete.wait(running)
                for one in list(running):
                    try:
                        result = one.poll()
                    except complete.PassFailed as exc:
                        self._log(f"ivpc lsp: internal error in the complete check of {one.root}: {exc}")
                        running.remove(one)  # the fast findings stay; the next edit tries again
                        continue
                    if result is not None:
                        running.remove(one)
                        self._completed(one.root, result, job)
            self._mark(job, roots, self.complete, "complete")
        except CheckCancelled:
            return False
        finally:
            for one in running:
                one.close()
        return True

    def _start_passes(self, waiting: list[str], running: list[complete.Pass], job: _Job) -> None:
        while waiting and len(running) < MAX_CHILDREN:
            root = waiting.pop(0)
            try:
                running.append(complete.Pass(root, job.texts))
            except Exception as exc:  # no process could be made: the fast findings stay
                self._log(f"ivpc lsp: cannot start the complete check of {root}: {exc}")

    def _fast(self, root: str, job: _Job) -> None:
        """The fast pass of one mission, in this thread, then its index."""
        from ivpc.checker.config import find_config
        from ivpc.checker.engine import CheckOptions, check_paths

        config, config_diags = find_config(root)
        options = CheckOptions(config=config, semantic=False, cancelled=lambda: self._cancelled(job))
        started = time.perf_counter()
        result = check_paths([root], options)
        diags = [d for d in config_diags + result.diagnostics if d.code != UNUSED_SUPPRESSION]
        self._store(root, diags, job)
        self.indexes[root] = build_index(root, config)
        self._log_timing(root, "fast", time.perf_counter() - started)

    def _completed(self, root: str, result: complete.CompleteResult, job: _Job) -> None:
        self._store(root, result.diagnostics, job)
        index = self.indexes.get(root)
        if index is not None:
            self.indexes[root] = replace(index, witnesses=result.witnesses, unreachable=result.unreachable,
                                         complete=True)

    def _log_timing(self, root: str, phase: str, seconds: float) -> None:
        if os.environ.get("IVPC_LSP_TRACE"):
            self._log(f"checked {root} ({phase}) in {seconds * 1000:.1f} ms")

    def _store(self, root: str, diags: list[Diagnostic], job: _Job) -> None:
        by_file: dict[str, list[types.Diagnostic]] = {}
        for d in diags:
            file = os.path.abspath(d.span.file) if d.span else root
            by_file.setdefault(file, []).append(to_lsp(d, root, line_text))
        before = set(self._results.get(root, {}))
        self._results[root] = by_file
        for file in sorted(before | set(by_file)):
            self._show(file, job)

    def _show(self, file: str, job: _Job, *, force: bool = False) -> None:
        merged: list[types.Diagnostic] = []
        seen: set[tuple[object, ...]] = set()
        for per_file in list(self._results.values()):
            for d in per_file.get(file, ()):
                r = d.range
                key = (d.code, r.start.line, r.start.character, r.end.line, r.end.character, d.message)
                if key not in seen:
                    seen.add(key)
                    merged.append(d)
        if not force and self._shown.get(file, []) == merged:
            return
        self._shown[file] = merged
        self._sent.add(file)
        self._publish(to_uri(file), merged, job.versions.get(file))

    def _mark(self, job: _Job, roots: list[str], table: dict[str, int | None], phase: str) -> None:
        files = set(job.changed)
        for root in roots:
            index = self.indexes.get(root)
            if index is not None:
                files |= index.files()
        for path in files:
            if path in job.texts:
                table[path] = job.versions.get(path)
        for path in job.changed:
            if path not in self._sent:  # the editor hears about every version it sent
                self._show(path, job, force=True)
            self._checked(to_uri(path), job.versions.get(path), phase)
        self._sent = set()
