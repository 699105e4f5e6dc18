"""The checker's entry points for editors and hooks: checking the text an editor holds
(`ivpc.sources.overlay`), abandoning a check (`CheckOptions.cancelled`), and finding the missions a
changed file belongs to (`missions_of`, `ivpc check --missions`)."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from conftest import MISSIONS, shared_path

from ivpc import sources
from ivpc.checker.engine import CheckCancelled, CheckOptions, check_paths, missions_of
from ivpc.cli import main


@pytest.fixture
def berta(tmp_path: Path) -> Path:
    target = tmp_path / "berta"
    shutil.copytree(MISSIONS / "berta", target)
    return target


def _codes(paths: list[str], **options: object) -> set[tuple[str, str, int]]:
    result = check_paths(paths, CheckOptions(**options))  # type: ignore[arg-type]
    return {(d.code, Path(d.span.file).name, d.span.line) for d in result.diagnostics if d.span}


def test_overlay_text_is_checked_instead_of_the_file(berta: Path) -> None:
    plug = berta / "plug_pHelmIvP.moos"
    fleet = str(berta / "fleet.toml")
    lines = plug.read_text().split("\n")
    edited = "\n".join([*lines[:6], "  bogus_setting = 12", *lines[6:]])
    clean = _codes([fleet])
    with sources.overlay({str(plug): edited}):
        # The template includes the plug: its cached load must not be reused.
        assert ("S100", "plug_pHelmIvP.moos", 7) in _codes([fleet])
    assert _codes([fleet]) == clean
    assert "bogus_setting" not in plug.read_text()  # the file itself is never touched


def test_overlay_suppression_comments_apply(berta: Path) -> None:
    plug = berta / "plug_pHelmIvP.moos"
    lines = plug.read_text().split("\n")
    edited = "\n".join([*lines[:6], "  bogus_setting = 12   // ivpc: ignore[S100]", *lines[6:]])
    with sources.overlay({str(plug): edited}):
        assert not any(code == "S100" for code, _, _ in _codes([str(berta / "fleet.toml")]))


def test_a_cancelled_check_stops(berta: Path) -> None:
    with pytest.raises(CheckCancelled):
        check_paths([str(berta / "fleet.toml")], CheckOptions(cancelled=lambda: True))


def test_missions_of_a_fleet_mission(berta: Path) -> None:
    fleet = str((berta / "fleet.toml").resolve())
    for name in ("plug_pHelmIvP.moos", "meta_vehicle.bhv", "meta_shoreside.moos", "fleet.toml"):
        assert missions_of(str(berta / name)) == [fleet]


def test_missions_of_a_single_mission() -> None:
    alpha = MISSIONS / "alpha"
    assert missions_of(str(alpha / "alpha.bhv")) == [str((alpha / "alpha.moos").resolve())]
    assert missions_of(str(alpha / "alpha.moos")) == [str((alpha / "alpha.moos").resolve())]


def test_missions_of_a_plug_shared_by_two_templates() -> None:
    folder = shared_path("corpus", "moos-ivp-minicourse", "lab_henry_gilda_baseline")
    owners = sorted(Path(p).name for p in missions_of(str(folder / "plug_origin_warp.moos")))
    assert owners == ["meta_shoreside.moos", "meta_vehicle.moos"]
    assert [Path(p).name for p in missions_of(str(folder / "plug_pHelmIvP.moos"))] == ["meta_vehicle.moos"]


def test_missions_of_an_unowned_file_is_itself(tmp_path: Path) -> None:
    lone = tmp_path / "plug_lonely.moos"
    lone.write_text("ProcessConfig = uXMS\n{\n}\n")
    assert missions_of(str(lone)) == [str(lone.resolve())]


def test_check_missions_checks_the_mission_not_the_plug(berta: Path, capsys: pytest.CaptureFixture[str]) -> None:
    plug = berta / "plug_pHelmIvP.moos"
    lines = plug.read_text().split("\n")
    plug.write_text("\n".join([*lines[:6], "  bogus_setting = 12", *lines[6:]]))
    assert main(["check", "--missions", "--format", "json", str(plug)]) == 1
    out = capsys.readouterr().out
    # The plug's problem, found through the fleet (both vehicles); the fleet's other files were read.
    assert "(for henry, gilda)" in out
    assert "meta_shoreside.moos" in out
