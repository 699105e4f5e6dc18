"""Diagnostics through the protocol: the template's own lines, fast then Z3, cleared by a fix, the
plug file's problems in the plug file, a vehicle's in the template naming the vehicle, and
exactly what `ivpc check` reports."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest
from conftest import shared_path
from lsprotocol import types

from ivpc.checker.config import find_config
from ivpc.checker.engine import CheckOptions, check_paths, missions_of
from ivpc.lsp.convert import to_uri
from lsp.session import ROOT, Session

pytestmark = pytest.mark.asyncio(loop_scope="module")


async def test_template_defect_at_its_line_then_fixed(lsp: Session, mission_copy: Callable[[Path], Path]) -> None:
    folder = mission_copy(shared_path("corpus", "language-server-examples"))
    uri = lsp.open(folder / "meta_vehicle.bhv")
    await lsp.wait(uri, "fast")
    # `perpetual = false` on line 35 has no effect with `repeat = 1`: S041, found by the fast pass.
    assert ("S041", 34) in lsp.codes_at(uri)
    await lsp.wait(uri, "complete")
    codes = lsp.codes_at(uri)
    assert ("S041", 34) in codes
    # StationKeep on all_apps.moos's course-only helm, and STATION_KEEP can be poked true: the Z3
    # pass proves it can run, so its null domain is an error.
    assert ("M101", 45) in codes
    version = lsp.edit(uri, lambda lines: [ln for ln in lines if not ln.strip().startswith("perpetual")])
    await lsp.wait(uri, "fast", version)
    assert not any(code == "S041" for code, _ in lsp.codes_at(uri))
    await lsp.wait(uri, "complete", version)
    assert not any(code == "S041" for code, _ in lsp.codes_at(uri))
    assert any(code == "M101" for code, _ in lsp.codes_at(uri))


async def test_plug_file_problem_in_the_plug_file(lsp: Session, mission_copy: Callable[[Path], Path]) -> None:
    folder = mission_copy(ROOT / "missions" / "berta")
    plug = lsp.open(folder / "plug_pHelmIvP.moos")
    await lsp.wait(plug, "fast")
    assert not lsp.diagnostics(plug)
    version = lsp.edit(plug, lambda lines: [*lines[:6], "  bogus_setting = 12", *lines[6:]])
    await lsp.wait(plug, "fast", version)
    found = [d for d in lsp.diagnostics(plug) if d.code == "S100"]
    assert [d.range.start.line for d in found] == [6]
    # Once for the fleet's two vehicles (the shoreside does not include the plug), in the plug
    # file only, with the template's #include line as the include chain.
    assert "(for henry, gilda)" in found[0].message
    template = to_uri(str(folder / "meta_vehicle.moos"))
    assert not any(d.code == "S100" for d in lsp.client.diagnostics.get(template, []))
    chain = [r.location for r in found[0].related_information or [] if r.message == "included from here"]
    assert [(c.uri, c.range.start.line) for c in chain] == [(template, 36)]
    lsp.close(plug)


async def test_vehicle_specific_problem_names_the_vehicle(lsp: Session, mission_copy: Callable[[Path], Path]) -> None:
    folder = mission_copy(ROOT / "missions" / "berta")
    fleet = lsp.open(folder / "fleet.toml")
    await lsp.wait(fleet, "fast")
    template = to_uri(str(folder / "meta_vehicle.bhv"))
    before = {d.code for d in lsp.client.diagnostics.get(template, [])}
    # henry's loiter position becomes unreadable; gilda's stays fine.
    version = lsp.change(fleet, lsp.texts[fleet].replace('LOITER_POS = "x=125,y=-50"', 'LOITER_POS = "x=abc,y=-50"'))
    await lsp.wait(fleet, "fast", version)
    new = [d for d in lsp.client.diagnostics.get(template, []) if d.code not in before]
    assert new, "the bad macro value must be reported in the template"
    line = (folder / "meta_vehicle.bhv").read_text().split("\n")[new[0].range.start.line]
    assert "$(LOITER_POS)" in line
    assert "(for henry)" in new[0].message


@pytest.mark.parametrize("name", ["alpha/alpha.bhv", "berta/meta_vehicle.bhv", "berta/plug_uSimMarine.moos",
                                  "charlie/charlie.moos"])
async def test_exactly_what_ivpc_check_reports(lsp: Session, name: str) -> None:
    path = ROOT / "missions" / name
    uri = lsp.open(path)
    await lsp.wait(uri, "complete")
    config, _ = find_config(str(path))
    expected = set()
    for mission in missions_of(str(path), config):
        config, _ = find_config(mission)
        for d in check_paths([mission], CheckOptions(config=config)).diagnostics:
            if d.span is not None and Path(d.span.file).resolve() == path.resolve():
                expected.add((d.code, d.span.line - 1, d.severity.value))
    severities = {1: "error", 2: "warning", 3: "info"}
    shown = {(str(d.code), d.range.start.line, severities[int(d.severity or 1)]) for d in lsp.diagnostics(uri)}
    assert shown == expected
    lsp.close(uri)


async def test_ivpc_toml_as_typed_configures_the_check(lsp: Session, mission_copy: Callable[[Path], Path]) -> None:
    folder = mission_copy(ROOT / "missions" / "alpha")
    (folder / "ivpc.toml").write_text('disable = ["S205"]\n')
    bhv = lsp.open(folder / "alpha.bhv")
    await lsp.wait(bhv, "complete")
    assert not any(code == "S205" for code, _ in lsp.codes_at(bhv))
    config = lsp.open(folder / "ivpc.toml")
    version = lsp.change(config, 'disabel = ["S205"]\n')  # not saved: the editor's text counts
    await lsp.wait(config, "complete", version)
    assert ("C001", 0) in lsp.codes_at(config)
    assert ("S205", 20) in lsp.codes_at(bhv)  # the configuration is invalid: the defaults apply


async def test_file_changed_on_disk_is_checked_again(lsp: Session, mission_copy: Callable[[Path], Path]) -> None:
    folder = mission_copy(ROOT / "missions" / "alpha")
    bhv = lsp.open(folder / "alpha.bhv")
    await lsp.wait(bhv, "fast")
    moos_path = folder / "alpha.moos"
    moos = to_uri(str(moos_path))
    assert not any(d.code == "S100" for d in lsp.client.diagnostics.get(moos, []))
    moos_path.write_text(moos_path.read_text().replace("  Domain     = speed:0:4:21",
                                                       "  Domain     = speed:0:4:21\n  bogus_setting = 1"))
    lsp.client.workspace_did_change_watched_files(types.DidChangeWatchedFilesParams(
        changes=[types.FileEvent(uri=moos, type=types.FileChangeType.Changed)]))
    lsp.versions[moos] = None  # not open: its passes carry no version
    await lsp.wait(moos, "fast", None)
    assert any(d.code == "S100" for d in lsp.client.diagnostics.get(moos, []))
