"""Fixtures: a real `ivpc lsp` process per test module (pytest-lsp), a `Session` on it, and copies
of mission folders to edit."""

from __future__ import annotations

import shutil
import sys
from collections.abc import AsyncIterator, Callable
from pathlib import Path
from typing import Any

import pytest
import pytest_lsp
from lsprotocol import types
from pytest_lsp import ClientServerConfig, LanguageClient, client_capabilities

from ivpc.lsp.convert import to_uri
from ivpc.lsp.server import CHECKED
from lsp.session import ROOT, Session


@pytest_lsp.fixture(
    config=ClientServerConfig(server_command=[sys.executable, "-m", "ivpc", "lsp"]),
    scope="module",
)
async def lsp_client(lsp_client: LanguageClient) -> AsyncIterator[None]:
    await lsp_client.initialize_session(types.InitializeParams(
        capabilities=client_capabilities("visual-studio-code"), root_uri=to_uri(str(ROOT))))
    yield
    await lsp_client.shutdown_session()


@pytest.fixture(scope="module")
def lsp(lsp_client: LanguageClient) -> Session:
    session = Session(lsp_client)

    def on_checked(params: Any) -> None:
        session.on_checked(params)

    lsp_client.feature(CHECKED)(on_checked)
    return session


@pytest.fixture(scope="module")
def mission_copy(tmp_path_factory: pytest.TempPathFactory) -> Callable[[Path], Path]:
    """Copy a mission folder to a temporary folder (the server reads files beside the edited one)."""

    def copy(folder: Path) -> Path:
        target = tmp_path_factory.mktemp(folder.name) / folder.name
        shutil.copytree(folder, target)
        return target

    return copy
