"""Shared test fixtures. Tests that need ../shared (the manual, corpus, reference cases) skip with
a clear reason when it is absent: a user's fresh clone has no ../shared; CI has it."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SHARED = Path(os.environ.get("IVPC_SHARED", ROOT.parent / "shared"))
MISSIONS = ROOT / "missions"


def shared_path(*parts: str) -> Path:
    """A path under ../shared, or skip the test when ../shared is not there."""
    path = SHARED.joinpath(*parts)
    if not path.exists():
        pytest.skip(f"needs ../shared ({path} not found): the reference data is only in CI and dev checkouts")
    return path


@pytest.fixture
def shared() -> Path:
    return shared_path()
