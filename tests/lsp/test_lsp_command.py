"""`ivpc lsp` as a command: --tcp serves a client on a port and exits 0 after its shutdown/exit;
bad options are usage errors (exit 2) with a one-line message."""

from __future__ import annotations

import asyncio
import socket
import subprocess
import sys
import time

import pytest
from lsprotocol import types
from pygls.lsp.client import BaseLanguageClient

from ivpc.cli import main
from ivpc.lsp.convert import to_uri
from lsp.session import ROOT, WAIT_S


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


async def _session(port: int) -> str:
    client = BaseLanguageClient("test", "1")
    for _ in range(int(WAIT_S * 10)):
        try:
            await client.start_tcp("127.0.0.1", port)
            break
        except OSError:  # not listening yet
            await asyncio.sleep(0.1)
    result = await client.initialize_async(types.InitializeParams(capabilities=types.ClientCapabilities()))
    client.initialized(types.InitializedParams())
    path = ROOT / "missions" / "alpha" / "alpha.bhv"
    uri = to_uri(str(path))
    client.text_document_did_open(types.DidOpenTextDocumentParams(text_document=types.TextDocumentItem(
        uri=uri, language_id="moos", version=1, text=path.read_text())))
    hover = await client.text_document_hover_async(types.HoverParams(
        text_document=types.TextDocumentIdentifier(uri=uri), position=types.Position(line=27, character=8)))
    await client.shutdown_async(None)
    client.exit(None)
    await client.stop()
    assert result.server_info is not None and result.server_info.name == "ivpc"
    assert hover is not None and isinstance(hover.contents, types.MarkupContent)
    return hover.contents.value.split("\n")[0]


def test_tcp_server_answers_and_exits_cleanly() -> None:
    port = _free_port()
    server = subprocess.Popen([sys.executable, "-m", "ivpc", "lsp", "--tcp", str(port)],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert asyncio.run(_session(port)) == "**speed** · BHV_Waypoint"
        deadline = time.monotonic() + WAIT_S
        while server.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        assert server.returncode == 0, server.stderr.read() if server.stderr else ""
    finally:
        if server.poll() is None:
            server.kill()
        server.wait()


@pytest.mark.parametrize("argv, message", [
    (["lsp", "--tcp", "0"], "a port is 1-65535"),
    (["lsp", "--stdio", "--tcp", "2087"], "not both"),
])
def test_usage_errors(argv: list[str], message: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1
