"""Helpers to drive a real `ivpc lsp` process through the protocol: open and edit documents, wait for
the server's passes (its `ivpc/checked` notification), find positions in the text."""

from __future__ import annotations

import asyncio
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

from lsprotocol import types
from pytest_lsp import LanguageClient

from ivpc.lsp.convert import to_uri

ROOT = Path(__file__).resolve().parents[2]
WAIT_S = float(os.environ.get("IVPC_LSP_TEST_WAIT", "120"))  # only against a hang: no test asserts on time


class Session:
    """One client session: documents opened and edited with full-text changes."""

    def __init__(self, client: LanguageClient) -> None:
        self.client = client
        self.checked: list[dict[str, Any]] = []
        self.versions: dict[str, int | None] = {}  # None: not open (its passes carry no version)
        self.texts: dict[str, str] = {}

    def on_checked(self, params: Any) -> None:
        self.checked.append({"uri": params.uri, "version": params.version, "phase": params.phase})

    def open(self, path: Path) -> str:
        uri = to_uri(str(path))
        text = path.read_text(encoding="utf-8", errors="replace")
        self.versions[uri] = 1
        self.texts[uri] = text
        self.client.text_document_did_open(types.DidOpenTextDocumentParams(
            text_document=types.TextDocumentItem(uri=uri, language_id="moos", version=1, text=text)))
        return uri

    def change(self, uri: str, text: str) -> int:
        version = (self.versions[uri] or 0) + 1
        self.versions[uri] = version
        self.texts[uri] = text
        self.client.text_document_did_change(types.DidChangeTextDocumentParams(
            text_document=types.VersionedTextDocumentIdentifier(uri=uri, version=version),
            content_changes=[types.TextDocumentContentChangeWholeDocument(text=text)]))
        return version

    def edit(self, uri: str, fn: Callable[[list[str]], list[str]]) -> int:
        return self.change(uri, "\n".join(fn(self.texts[uri].split("\n"))))

    def close(self, uri: str) -> None:
        self.client.text_document_did_close(types.DidCloseTextDocumentParams(
            text_document=types.TextDocumentIdentifier(uri=uri)))

    async def wait(self, uri: str, phase: str = "complete", version: int | None = None) -> None:
        """Until the server has finished `phase` of `version` (default: the latest) of `uri`."""
        wanted = self.versions[uri] if version is None else version

        async def done() -> None:
            while not any(c["uri"] == uri and c["version"] == wanted and c["phase"] == phase for c in self.checked):
                await asyncio.sleep(0.01)

        await asyncio.wait_for(done(), WAIT_S)

    def diagnostics(self, uri: str) -> list[types.Diagnostic]:
        return list(self.client.diagnostics.get(uri, []))

    def codes_at(self, uri: str) -> set[tuple[str, int]]:
        """(code, 0-based line) of the diagnostics shown for `uri`."""
        return {(str(d.code), d.range.start.line) for d in self.diagnostics(uri)}

    def position(self, uri: str, needle: str, offset: int = 0, occurrence: int = 0) -> types.Position:
        """The position of the `occurrence`-th `needle` in the text (plus `offset` characters)."""
        text = self.texts[uri]
        at = -1
        for _ in range(occurrence + 1):
            at = text.index(needle, at + 1)
        at += offset
        line = text.count("\n", 0, at)
        col = at - (text.rfind("\n", 0, at) + 1)
        return types.Position(line=line, character=col)

    def doc(self, uri: str) -> types.TextDocumentIdentifier:
        return types.TextDocumentIdentifier(uri=uri)

    def apply(self, edit: types.WorkspaceEdit) -> dict[str, int]:
        """Apply a workspace edit to the open documents (as the editor would) and send the changes."""
        versions = {}
        for uri, edits in (edit.changes or {}).items():
            lines = self.texts[uri].split("\n")
            for e in sorted(edits, key=lambda e: (e.range.start.line, e.range.start.character), reverse=True):
                start, end = e.range.start, e.range.end
                head = lines[start.line][:start.character]
                tail = lines[end.line][end.character:]
                lines[start.line:end.line + 1] = (head + e.new_text + tail).split("\n")
            versions[uri] = self.change(uri, "\n".join(lines))
        return versions

    async def actions(self, uri: str, diagnostic: types.Diagnostic) -> list[types.CodeAction]:
        result = await self.client.text_document_code_action_async(types.CodeActionParams(
            text_document=self.doc(uri), range=diagnostic.range,
            context=types.CodeActionContext(diagnostics=[diagnostic])))
        return [a for a in result or [] if isinstance(a, types.CodeAction)]
