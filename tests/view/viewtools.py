"""Helpers and fixtures of the view tests: runs of Alpha and Berta made with `ivpc run`, the real
s1_alpha log, and a headless Debian Chromium driven by Playwright.

The fixtures are imported by the test modules (this folder has no conftest.py: other suites
import the top-level `conftest` by name). Runs are made once per session, whichever module asks
first (`_MADE`).

The browser is the system's (`/usr/bin/chromium`, or `IVPC_CHROMIUM`), never one Playwright
downloads. It starts as this machine needs it: headless, no sandbox (root), no GPU, and with
the background networking off (this machine's network refuses those connections), in a new
empty profile folder. Tests that need it skip with the reason when it or the `playwright`
package is missing; `scripts/test.sh` installs both where it can.
"""

from __future__ import annotations

import gzip
import os
import shutil
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest

from ivpc.cli import main

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data" / "view"
MISSIONS = ROOT / "missions"
REAL_LOG = DATA / "s1_alpha_real.alog.gz"
CHROMIUM = os.environ.get("IVPC_CHROMIUM", "/usr/bin/chromium")
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync"]
# Where the tests leave their screenshots for docs/view.md (IVPC_VIEW_SCREENSHOTS=docs/img).
SCREENSHOTS = os.environ.get("IVPC_VIEW_SCREENSHOTS")


def ivpc(*args: str) -> int:
    return main([str(a) for a in args])


OpenView = Callable[..., Any]


def screenshot(page: Any, name: str, tmp: Path, **options: Any) -> Path:
    """Take a screenshot; also into $IVPC_VIEW_SCREENSHOTS (docs/img) when set."""
    path = tmp / name
    page.evaluate("window.scrollTo(0, 0)")
    page.screenshot(path=str(path), **options)
    if SCREENSHOTS:
        os.makedirs(SCREENSHOTS, exist_ok=True)
        shutil.copy(path, os.path.join(SCREENSHOTS, name))
    return path


_MADE: dict[str, Path] = {}


@pytest.fixture(scope="session")
def alpha_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Alpha to its default stop, with the helm's functions logged."""
    if "alpha" not in _MADE:
        out = tmp_path_factory.mktemp("alpha") / "run_alpha"
        assert ivpc("run", MISSIONS / "alpha" / "alpha.moos", "--ipf", "--no-plot", "-q", "--out", out) == 0
        _MADE["alpha"] = out
    return _MADE["alpha"]


@pytest.fixture(scope="session")
def berta_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Berta's two vehicles and shoreside for 300 s (they meet and avoid each other)."""
    if "berta" in _MADE:
        return _MADE["berta"]
    work = tmp_path_factory.mktemp("berta")
    mission = work / "berta"
    shutil.copytree(MISSIONS / "berta", mission)
    cwd = os.getcwd()
    try:
        os.chdir(mission)
        assert ivpc("targ", "fleet.toml") == 0
    finally:
        os.chdir(cwd)
    out = work / "run_berta"
    targs = [mission / f"targ_{n}.moos" for n in ("henry", "gilda", "shoreside")]
    assert ivpc("run", *targs, "--duration", "300", "--no-plot", "-q", "--out", out) == 0
    _MADE["berta"] = out
    return out


@pytest.fixture(scope="session")
def real_log_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The real pLogger log, uncompressed into a log folder as pLogger leaves it."""
    if "real" not in _MADE:
        folder = tmp_path_factory.mktemp("real") / "MOOSLog_22_12_2026_____11_32_34"
        folder.mkdir()
        with gzip.open(REAL_LOG, "rb") as src:
            (folder / "MOOSLog_22_12_2026_____11_32_34.alog").write_bytes(src.read())
        _MADE["real"] = folder
    return _MADE["real"]


@pytest.fixture(scope="session")
def browser() -> Iterator[Any]:
    if not os.path.exists(CHROMIUM):
        pytest.skip(f"no Chromium at {CHROMIUM}: scripts/test.sh installs Debian's chromium when run as root")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        pytest.skip("the playwright package is not installed (pip install -e '.[dev]')")
    profile = tempfile.mkdtemp(prefix="ivpc-chromium-")
    with sync_playwright() as p:
        context = p.chromium.launch_persistent_context(
            profile, executable_path=CHROMIUM, headless=True, args=CHROMIUM_ARGS,
            viewport={"width": 1400, "height": 1000})
        try:
            yield context
        finally:
            context.close()
            shutil.rmtree(profile, ignore_errors=True)


@pytest.fixture
def open_view(browser: Any) -> Iterator[OpenView]:
    """Open a page (optionally at `#t=`), wait until every panel is up; the page must log no error."""
    pages: list[tuple[Any, list[str]]] = []

    def opener(path: Path, t: float | None = None, ready: bool = True, allow_errors: bool = False) -> Any:
        page = browser.new_page()
        errors: list[str] = []
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
        page.goto(path.resolve().as_uri() + (f"#t={t}" if t is not None else ""))
        if ready:
            page.wait_for_function("window.ivpcView && window.ivpcView.ready", timeout=30_000)
        pages.append((page, [] if allow_errors else errors))
        return page

    yield opener
    for page, _ in pages:
        page.close()
    for _, errors in pages:
        assert not errors, f"the page logged errors: {errors}"


