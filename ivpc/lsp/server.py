"""The language server: pygls wiring of the editor's requests to the analyzer and the features.

Documents are `.moos`, `.bhv` (and their `x`/`++` variants), fleet files (`*.toml` other than
`ivpc.toml` / `pyproject.toml`) and `ivpc.toml`; other files are ignored. Requests that read the
IR (hover, completion, definition, references, symbols) first wait, up to half a second, for the
fast check of the document's current version, so they never answer from a text the user has
already changed; none waits for Z3. Every handler turns an unexpected exception into a log line
and an empty answer: the server never dies on an input.
"""

from __future__ import annotations

import asyncio
import os
import re
import time
import traceback
from collections.abc import Awaitable, Callable
from functools import wraps
from typing import Any, TypeVar

from lsprotocol import types
from pygls.lsp.server import LanguageServer

from ivpc import __version__
from ivpc.lsp import actions, completion, hover, navigation, outline
from ivpc.lsp import text as tx
from ivpc.lsp.analysis import Analyzer
from ivpc.lsp.convert import to_path
from ivpc.lsp.index import MissionIndex

_SUFFIXES = (".moos", ".bhv", ".xmoos", ".xbhv", ".moos++", ".bhv++")
FRESH_WAIT_S = 0.5
CHECKED = "ivpc/checked"

R = TypeVar("R")


_FLEET_TABLE = re.compile(r"^\s*\[\[?\s*(fleet|vehicle|vehicles|shoreside)\s*\]\]?", re.MULTILINE)


def is_mission_document(path: str, text: str | None = None) -> bool:
    """Whether the server answers for this file: mission files, `ivpc.toml`, and fleet files (a
    TOML file with a `[fleet]`, `[vehicle]`, `[[vehicles]]` or `[shoreside]` table; any other TOML
    file, a Cargo.toml say, is not the server's business)."""
    from ivpc.checker.engine import is_fleet_file

    name = os.path.basename(path)
    if name.endswith(_SUFFIXES) or name == "ivpc.toml":
        return True
    if not is_fleet_file(path):
        return False
    if text is None:
        try:
            with open(path, encoding="utf-8", errors="replace") as f:
                text = f.read()
        except OSError:
            return False
    return _FLEET_TABLE.search(text) is not None


class IvpcServer(LanguageServer):
    def __init__(self, *, semantic: bool = True) -> None:
        super().__init__("ivpc", __version__, text_document_sync_kind=types.TextDocumentSyncKind.Incremental)
        self.loop: asyncio.AbstractEventLoop | None = None
        self.analyzer = Analyzer(self._publish_threadsafe, self._checked_threadsafe, self._log_threadsafe,
                                 semantic=semantic)
        self._disk: dict[str, tuple[tuple[str, object], list[str]]] = {}
        self._kinds: dict[str, bool] = {}  # path -> whether it is a mission document

    # ---- from the worker thread -----------------------------------------------------------------
    def _call(self, fn: Callable[[], None]) -> None:
        loop = self.loop
        if loop is None or loop.is_closed():
            return
        try:
            loop.call_soon_threadsafe(fn)
        except RuntimeError:  # the loop closed meanwhile (shutdown)
            pass

    def _publish_threadsafe(self, uri: str, diagnostics: list[types.Diagnostic], version: int | None) -> None:
        params = types.PublishDiagnosticsParams(uri=uri, diagnostics=diagnostics, version=version)
        self._call(lambda: self.text_document_publish_diagnostics(params))

    def _checked_threadsafe(self, uri: str, version: int | None, phase: str) -> None:
        payload = {"uri": uri, "version": version, "phase": phase}
        self._call(lambda: self.protocol.notify(CHECKED, payload))

    def _log_threadsafe(self, message: str) -> None:
        params = types.LogMessageParams(type=types.MessageType.Log, message=message)
        self._call(lambda: self.window_log_message(params))

    def log(self, message: str, kind: types.MessageType = types.MessageType.Log) -> None:
        try:
            self.window_log_message(types.LogMessageParams(type=kind, message=message))
        except Exception:  # no transport yet or any more: nothing to tell
            pass

    # ---- documents ----------------------------------------------------------------------------
    def document_path(self, uri: str) -> str | None:
        path = to_path(uri)
        if path is None:
            return None
        known = self._kinds.get(path)
        if known is None:
            text = self.analyzer.text(path)
            if text is None and uri in self.workspace.text_documents:
                text = self.workspace.get_text_document(uri).source
            known = self._kinds[path] = is_mission_document(path, text)
        return path if known else None

    def forget_kind(self, uri: str) -> None:
        path = to_path(uri)
        if path is not None:
            self._kinds.pop(path, None)

    def lines_of(self, path: str) -> list[str]:
        """A file's current lines: the editor's text when it is open, else the file on disk."""
        text = self.analyzer.text(path)
        if text is not None:
            return tx.split_lines(text)
        from ivpc import sources

        stamp = sources.stamp(path)
        cached = self._disk.get(path)
        if cached is not None and cached[0] == stamp:
            return cached[1]
        try:
            lines = tx.split_lines(sources.read_text(path))
        except OSError:
            lines = []
        if len(self._disk) > 256:
            self._disk.clear()
        self._disk[path] = (stamp, lines)
        return lines

    async def indexes(self, path: str) -> list[MissionIndex]:
        """The missions of `path` once the fast check of its current version is done (or after
        FRESH_WAIT_S: the last ones)."""
        version = self.analyzer.version(path)
        deadline = time.monotonic() + FRESH_WAIT_S
        while (path not in self.analyzer.fresh or self.analyzer.fresh[path] != version) \
                and time.monotonic() < deadline:
            await asyncio.sleep(0.005)
        return self.analyzer.indexes_for(path)


def _guard(fn: Callable[..., Awaitable[R]]) -> Callable[..., Awaitable[R | None]]:
    """Log any exception of a handler and answer null."""

    @wraps(fn)
    async def run(ls: IvpcServer, params: Any) -> R | None:
        try:
            return await fn(ls, params)
        except Exception as exc:
            ls.log(f"ivpc lsp: {fn.__name__} failed: {type(exc).__name__}: {exc}\n"
                   + "".join(traceback.format_exception(exc)[-3:]), types.MessageType.Error)
            return None

    return run


async def _located(ls: IvpcServer, uri: str, position: types.Position
                   ) -> tuple[list[MissionIndex], str, list[str], int, int] | None:
    """(the missions, path, current lines, line, character column) of a position in a mission
    document, once its current version has had its fast pass; None for other documents."""
    path = ls.document_path(uri)
    if path is None:
        return None
    indexes = await ls.indexes(path)
    lines = ls.lines_of(path)
    line = position.line
    text = lines[line] if 0 <= line < len(lines) else ""
    return indexes, path, lines, line, tx.char_col(text, position.character)


def build_server(*, semantic: bool = True) -> IvpcServer:
    server = IvpcServer(semantic=semantic)

    @server.feature(types.INITIALIZED)
    def initialized(ls: IvpcServer, _params: types.InitializedParams) -> None:
        ls.loop = asyncio.get_running_loop()

    @server.feature(types.SHUTDOWN)
    def shutdown(ls: IvpcServer, _params: None) -> None:
        ls.analyzer.stop()

    def changed(ls: IvpcServer, uri: str, closed: bool = False, opened: bool = False) -> None:
        if ls.loop is None:
            ls.loop = asyncio.get_running_loop()
        if opened:
            ls.forget_kind(uri)
        path = ls.document_path(uri)
        if path is None:
            return
        if closed:
            ls.analyzer.update(path, None, None)
            return
        doc = ls.workspace.get_text_document(uri)
        ls.analyzer.update(path, doc.source, doc.version)

    @server.feature(types.TEXT_DOCUMENT_DID_OPEN)
    def did_open(ls: IvpcServer, params: types.DidOpenTextDocumentParams) -> None:
        changed(ls, params.text_document.uri, opened=True)

    @server.feature(types.TEXT_DOCUMENT_DID_CHANGE)
    def did_change(ls: IvpcServer, params: types.DidChangeTextDocumentParams) -> None:
        changed(ls, params.text_document.uri)

    @server.feature(types.TEXT_DOCUMENT_DID_SAVE)
    def did_save(ls: IvpcServer, params: types.DidSaveTextDocumentParams) -> None:
        changed(ls, params.text_document.uri)

    @server.feature(types.TEXT_DOCUMENT_DID_CLOSE)
    def did_close(ls: IvpcServer, params: types.DidCloseTextDocumentParams) -> None:
        changed(ls, params.text_document.uri, closed=True)

    @server.feature(types.WORKSPACE_DID_CHANGE_WATCHED_FILES)
    def did_change_watched(ls: IvpcServer, params: types.DidChangeWatchedFilesParams) -> None:
        # Files changed by other programs (a generator, git): their missions are checked again
        # (the load cache sees the new modification times). Open documents keep the editor's text.
        for change in params.changes:
            ls.forget_kind(change.uri)
            path = ls.document_path(change.uri)
            if path is not None and ls.analyzer.text(path) is None:
                ls.analyzer.touch(path)

    @server.feature(types.TEXT_DOCUMENT_HOVER)
    @_guard
    async def on_hover(ls: IvpcServer, params: types.HoverParams) -> types.Hover | None:
        at = await _located(ls, params.text_document.uri, params.position)
        return hover.hover(*at) if at else None

    @server.feature(types.TEXT_DOCUMENT_COMPLETION,
                    types.CompletionOptions(trigger_characters=["=", "(", " ", ":"]))
    @_guard
    async def on_completion(ls: IvpcServer, params: types.CompletionParams) -> types.CompletionList | None:
        at = await _located(ls, params.text_document.uri, params.position)
        return types.CompletionList(is_incomplete=False, items=completion.completion(*at)) if at else None

    @server.feature(types.TEXT_DOCUMENT_DEFINITION)
    @_guard
    async def on_definition(ls: IvpcServer, params: types.DefinitionParams) -> list[types.Location]:
        at = await _located(ls, params.text_document.uri, params.position)
        if at is None:
            return []
        indexes, path, _, line, col = at
        return navigation.definition(indexes, path, ls.lines_of, line, col)

    @server.feature(types.TEXT_DOCUMENT_REFERENCES)
    @_guard
    async def on_references(ls: IvpcServer, params: types.ReferenceParams) -> list[types.Location]:
        at = await _located(ls, params.text_document.uri, params.position)
        if at is None:
            return []
        indexes, path, _, line, col = at
        return navigation.references(indexes, path, ls.lines_of, line, col, params.context.include_declaration)

    @server.feature(types.TEXT_DOCUMENT_DOCUMENT_SYMBOL)
    @_guard
    async def on_symbols(ls: IvpcServer, params: types.DocumentSymbolParams) -> list[types.DocumentSymbol]:
        path = ls.document_path(params.text_document.uri)
        if path is None:
            return []
        indexes = await ls.indexes(path)
        return outline.symbols(indexes, path, ls.lines_of(path))

    @server.feature(types.TEXT_DOCUMENT_FOLDING_RANGE)
    @_guard
    async def on_folding(ls: IvpcServer, params: types.FoldingRangeParams) -> list[types.FoldingRange]:
        path = ls.document_path(params.text_document.uri)
        return outline.folding(ls.lines_of(path)) if path else []

    @server.feature(types.TEXT_DOCUMENT_DOCUMENT_LINK)
    @_guard
    async def on_links(ls: IvpcServer, params: types.DocumentLinkParams) -> list[types.DocumentLink]:
        path = ls.document_path(params.text_document.uri)
        if path is None:
            return []
        return navigation.document_links(ls.analyzer.indexes_for(path), path, ls.lines_of(path))

    @server.feature(types.TEXT_DOCUMENT_CODE_ACTION,
                    types.CodeActionOptions(code_action_kinds=[types.CodeActionKind.QuickFix]))
    @_guard
    async def on_code_action(ls: IvpcServer, params: types.CodeActionParams) -> list[types.CodeAction]:
        path = ls.document_path(params.text_document.uri)
        if path is None:
            return []
        return actions.code_actions(path, ls.lines_of, list(params.context.diagnostics))

    return server
