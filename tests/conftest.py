"""Shared test fixtures. Tests that need ../shared (the manual, corpus, reference cases) skip with
a clear reason when it is absent: a user's fresh clone has no ../shared; CI has it."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import settings

# The test command (scripts/test.sh, hence CI) runs the property tests seeded: the same examples on
# every run, so a red CI always reproduces. Exploring new examples is a deliberate act:
#   .venv/bin/python -m pytest --hypothesis-profile=explore tests/...
settings.register_profile("seeded", derandomize=True, print_blob=True)
settings.register_profile("explore", derandomize=False, print_blob=True)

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
