"""Each code action through the protocol, on copies of the example missions: apply a did-you-mean,
suppress a code on its line, mark a domain variable optional; each applied edit clears its
diagnostic (and leaves no unused suppression behind)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest

from lsp.session import ROOT, Session

pytestmark = pytest.mark.asyncio(loop_scope="module")


def _one(lsp: Session, uri: str, code: str):  # type: ignore[no-untyped-def]
    found = [d for d in lsp.diagnostics(uri) if d.code == code]
    assert len(found) == 1, f"expected one {code}, got {lsp.codes_at(uri)}"
    return found[0]


async def test_apply_did_you_mean(lsp: Session, mission_copy: Callable[[Path], Path]) -> None:
    folder = mission_copy(ROOT / "missions" / "alpha")
    uri = lsp.open(folder / "alpha.bhv")
    version = lsp.change(uri, lsp.texts[uri].replace("  speed = 2.0", "  spead = 2.0", 1))
    await lsp.wait(uri, "fast", version)
    typo = _one(lsp, uri, "S001")
    fixes = [a for a in await lsp.actions(uri, typo) if a.title.startswith("Replace")]
    assert [a.title for a in fixes] == ["Replace `spead` with `speed`"]
    assert fixes[0].edit is not None
    version = lsp.apply(fixes[0].edit)[uri]
    await lsp.wait(uri, "complete", version)
    assert "spead" not in lsp.texts[uri]
    assert not any(d.code == "S001" for d in lsp.diagnostics(uri))


async def test_suppress_on_the_line(lsp: Session, mission_copy: Callable[[Path], Path]) -> None:
    folder = mission_copy(ROOT / "missions" / "alpha")
    uri = lsp.open(folder / "alpha.bhv")
    await lsp.wait(uri, "complete")
    warning = _one(lsp, uri, "S205")
    actions = [a for a in await lsp.actions(uri, warning) if a.title.startswith("Suppress")]
    assert [a.title for a in actions] == ["Suppress S205 on this line (// ivpc: ignore[S205])"]
    assert actions[0].edit is not None
    version = lsp.apply(actions[0].edit)[uri]
    line = lsp.texts[uri].split("\n")[warning.range.start.line]
    assert line.endswith("condition = RETURN = false  // ivpc: ignore[S205]")
    await lsp.wait(uri, "complete", version)
    codes = {d.code for d in lsp.diagnostics(uri)}
    assert "S205" not in codes and "C002" not in codes


async def test_mark_domain_variable_optional(lsp: Session, mission_copy: Callable[[Path], Path]) -> None:
    folder = mission_copy(ROOT / "missions" / "alpha")
    bhv = lsp.open(folder / "alpha.bhv")
    moos = lsp.open(folder / "alpha.moos")
    version = lsp.change(moos, lsp.texts[moos].replace("  Domain     = speed:0:4:21",
                                                       "  Domain     = speed:0:4:21\n  Domain     = depth:0:100:101"))
    await lsp.wait(moos, "complete", version)
    # The helm now needs a depth decision whenever the survey runs: M105 on the behavior, in alpha.bhv.
    missing = _one(lsp, bhv, "M105")
    actions = [a for a in await lsp.actions(bhv, missing) if a.title.startswith("Mark")]
    assert [a.title for a in actions] == ["Mark the domain variable 'depth' optional"]
    assert actions[0].edit is not None and list(actions[0].edit.changes or {}) == [moos]
    version = lsp.apply(actions[0].edit)[moos]
    assert "  Domain     = depth:0:100:101:optional" in lsp.texts[moos].split("\n")
    await lsp.wait(moos, "complete", version)
    assert not any(d.code == "M105" for d in lsp.diagnostics(bhv))
