"""The server never dies on bad input: random edits (mission tokens, braces, directives, macros,
unicode, line endings, out-of-range incremental changes) sent through the protocol, interleaved
with every request at random (also out-of-range) positions. After each example the server must
still answer, have logged no internal error, and have published diagnostics only inside the
document."""

from __future__ import annotations

import asyncio
import shutil
import sys
import threading
from collections.abc import Coroutine, Iterator
from pathlib import Path
from typing import Any, TypeVar

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from lsprotocol import types
from pytest_lsp import ClientServerConfig, LanguageClient, client_capabilities

from ivpc.lsp.convert import to_uri
from ivpc.lsp.server import CHECKED
from lsp.session import ROOT, WAIT_S

T = TypeVar("T")

TOKENS = [
    "{", "}", "=", "==", "!=", " ", "\n", "\r\n", "\t", "//", "\\", "$(", ")", "%(", "$(VNAME)", "$(LOITER_POS)",
    "#include ", "#include plug_pShare.moos", "#ifdef VNAME henry", "#else", "#endif", "#define X 1",
    "Behavior = BHV_Waypoint", "Behavior = BHV_", "ProcessConfig = pHelmIvP", "ProcessConfig = ", "Run = ",
    "set MODE = ACTIVE {", "} INACTIVE", "condition = MODE == ", "condition = (A = 1) and ", "speed = ",
    "endflag = RETURN = true", "initialize DEPLOY = ", "updates = ", "polygon = 0,0:10,0:5,", "domain = depth:0:1",
    "name = x", "é", "𝄞", "\x00", ":", "ACTIVE:LOITERING", "// ivpc: ignore[S0", "true", "-1e309", "0x10",
]

REQUESTS = ["hover", "completion", "definition", "references", "symbols", "folding", "links", "actions"]


class Driver:
    """A pytest-lsp client on its own event loop thread, so hypothesis can drive it synchronously."""

    def __init__(self) -> None:
        self.loop = asyncio.new_event_loop()
        self.thread = threading.Thread(target=self.loop.run_forever, daemon=True)
        self.thread.start()
        self.checked: list[tuple[str, int | None, str]] = []
        self.client: LanguageClient = self.run(self._start())

    def run(self, coro: Coroutine[Any, Any, T]) -> T:
        return asyncio.run_coroutine_threadsafe(coro, self.loop).result(WAIT_S)

    async def _start(self) -> LanguageClient:
        client = await ClientServerConfig(server_command=[sys.executable, "-m", "ivpc", "lsp"]).start()

        def on_checked(params: Any) -> None:
            self.checked.append((params.uri, params.version, params.phase))

        client.feature(CHECKED)(on_checked)
        await client.initialize_session(types.InitializeParams(
            capabilities=client_capabilities("visual-studio-code"), root_uri=to_uri(str(ROOT))))
        return client

    def errors(self) -> list[str]:
        """What the server logged as an error (a handler that failed, a check that crashed)."""
        return [m.message for m in self.client.log_messages
                if m.type == types.MessageType.Error or "internal error" in m.message]

    async def wait(self, uri: str, version: int, phase: str) -> None:
        while (uri, version, phase) not in self.checked:
            await asyncio.sleep(0.01)

    def stop(self) -> None:
        self.run(self.client.shutdown_session())
        self.run(self.client.stop())
        self.loop.call_soon_threadsafe(self.loop.stop)


@pytest.fixture(scope="module")
def driver() -> Iterator[Driver]:
    d = Driver()
    yield d
    d.stop()


@pytest.fixture(scope="module")
def documents(tmp_path_factory: pytest.TempPathFactory) -> list[Path]:
    base = tmp_path_factory.mktemp("fuzz")
    for name in ("alpha", "berta"):
        shutil.copytree(ROOT / "missions" / name, base / name)
    return [base / "alpha" / "alpha.bhv", base / "alpha" / "alpha.moos", base / "berta" / "plug_pHelmIvP.moos",
            base / "berta" / "fleet.toml"]


positions = st.tuples(st.integers(0, 80), st.integers(0, 90))
edits = st.tuples(st.just("edit"), positions, st.integers(0, 40), st.lists(st.sampled_from(TOKENS), max_size=6))
bad_ranges = st.tuples(st.just("range"), positions, positions, st.sampled_from(TOKENS))
requests = st.tuples(st.just("request"), st.sampled_from(REQUESTS), positions)
operations = st.lists(st.one_of(edits, edits, bad_ranges, requests, requests), min_size=1, max_size=10)


def _edit(text: str, pos: tuple[int, int], delete: int, insert: str) -> str:
    lines = text.split("\n")
    line = min(pos[0], len(lines) - 1)
    offset = sum(len(ln) + 1 for ln in lines[:line]) + min(pos[1], len(lines[line]))
    return text[:offset] + insert + text[offset + delete:]


async def _request(client: LanguageClient, uri: str, kind: str, pos: tuple[int, int]) -> object:
    doc = types.TextDocumentIdentifier(uri=uri)
    at = types.Position(line=pos[0], character=pos[1])
    if kind == "hover":
        return await client.text_document_hover_async(types.HoverParams(text_document=doc, position=at))
    if kind == "completion":
        return await client.text_document_completion_async(types.CompletionParams(text_document=doc, position=at))
    if kind == "definition":
        return await client.text_document_definition_async(types.DefinitionParams(text_document=doc, position=at))
    if kind == "references":
        return await client.text_document_references_async(types.ReferenceParams(
            text_document=doc, position=at, context=types.ReferenceContext(include_declaration=True)))
    if kind == "symbols":
        return await client.text_document_document_symbol_async(types.DocumentSymbolParams(text_document=doc))
    if kind == "folding":
        return await client.text_document_folding_range_async(types.FoldingRangeParams(text_document=doc))
    if kind == "links":
        return await client.text_document_document_link_async(types.DocumentLinkParams(text_document=doc))
    diagnostics = list(client.diagnostics.get(uri, []))
    return await client.text_document_code_action_async(types.CodeActionParams(
        text_document=doc, range=types.Range(start=at, end=at),
        context=types.CodeActionContext(diagnostics=diagnostics)))


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                 HealthCheck.function_scoped_fixture])
@given(document=st.integers(0, 3), ops=operations)
def test_server_survives_random_edits(driver: Driver, documents: list[Path], document: int,
                                      ops: list[tuple[Any, ...]]) -> None:
    path = documents[document]
    uri = to_uri(str(path))
    text = path.read_text()
    client = driver.client
    version = max([v or 0 for u, v, _ in driver.checked if u == uri], default=0) + 1
    client.text_document_did_open(types.DidOpenTextDocumentParams(
        text_document=types.TextDocumentItem(uri=uri, language_id="moos", version=version, text=text)))
    for op in ops:
        if op[0] == "edit":
            _, pos, delete, tokens = op
            text = _edit(text, pos, delete, "".join(tokens))
            version += 1
            client.text_document_did_change(types.DidChangeTextDocumentParams(
                text_document=types.VersionedTextDocumentIdentifier(uri=uri, version=version),
                content_changes=[types.TextDocumentContentChangeWholeDocument(text=text)]))
        elif op[0] == "range":
            # A range the document may not have: the server must survive the client's mistake.
            _, start, end, new = op
            version += 1
            lo, hi = sorted([start, end])
            client.text_document_did_change(types.DidChangeTextDocumentParams(
                text_document=types.VersionedTextDocumentIdentifier(uri=uri, version=version),
                content_changes=[types.TextDocumentContentChangePartial(
                    range=types.Range(start=types.Position(line=lo[0], character=lo[1]),
                                      end=types.Position(line=hi[0], character=hi[1])), text=new)]))
            # Resynchronise (what an editor does after an error): the full text again.
            version += 1
            client.text_document_did_change(types.DidChangeTextDocumentParams(
                text_document=types.VersionedTextDocumentIdentifier(uri=uri, version=version),
                content_changes=[types.TextDocumentContentChangeWholeDocument(text=text)]))
        else:
            _, kind, pos = op
            driver.run(_request(client, uri, kind, pos))
    # The fast pass of the last version; its Z3 pass is cancelled by the next example's edits (or
    # runs to its end), and anything it logs fails a later example.
    driver.run(asyncio.wait_for(driver.wait(uri, version, "fast"), WAIT_S))
    # Still alive and answering.
    assert driver.run(_request(client, uri, "symbols", (0, 0))) is not None
    assert client._server is not None and client._server.returncode is None
    errors = driver.errors()
    assert errors == [], errors[0]
    lines = text.replace("\r\n", "\n").replace("\r", "\n").split("\n")
    for d in client.diagnostics.get(uri, []):
        assert 0 <= d.range.start.line <= d.range.end.line < len(lines) + 1
    client.text_document_did_close(types.DidCloseTextDocumentParams(text_document=types.TextDocumentIdentifier(uri=uri)))
