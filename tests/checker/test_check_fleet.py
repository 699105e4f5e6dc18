from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from ivpc.checker.engine import CheckOptions, check_paths

BERTA = Path(__file__).resolve().parents[2] / "missions" / "berta"


def _copy(tmp_path: Path) -> Path:
    target = tmp_path / "berta"
    shutil.copytree(BERTA, target, ignore=shutil.ignore_patterns("targ_*", ".ivpc-targ.json"))
    return target


def test_berta_fleet_checks_clean_for_every_vehicle(tmp_path: Path) -> None:
    berta = _copy(tmp_path)
    result = check_paths([str(berta / "fleet.toml")], CheckOptions())
    assert [str(d) for d in result.diagnostics if d.severity != "info"] == []
    assert {Path(f).name for f in result.files} >= {"meta_vehicle.moos", "meta_vehicle.bhv", "meta_shoreside.moos"}


def test_broken_fleet_and_template_are_reported_per_vehicle(tmp_path: Path) -> None:
    berta = _copy(tmp_path)
    fleet = berta / "fleet.toml"
    # Both vehicles given the same MOOSDB port: a fleet-level clash.
    text = fleet.read_text()
    for peer in ('PEER_LISTEN = "9302"\n', 'PEER_LISTEN = "9301"\n'):
        text = text.replace(peer, peer + 'VPORT = "9005"\n', 1)
    fleet.write_text(text)
    bhv = berta / "meta_vehicle.bhv"
    lines = bhv.read_text().split("\n")
    # A defect in the shared template: a condition on a variable nothing writes.
    at = next(i for i, line in enumerate(lines) if line.strip().startswith("condition"))
    lines.insert(at + 1, "  condition = DEPLOYYY = true")
    bhv.write_text("\n".join(lines))
    result = check_paths([str(fleet)], CheckOptions())
    codes = {d.code for d in result.diagnostics}
    unwritten = [d for d in result.diagnostics if d.code == "M103"]
    assert len(unwritten) == 1, "one finding, however many vehicles and files share the template"
    assert unwritten[0].span is not None and unwritten[0].span.line == at + 2
    assert Path(unwritten[0].span.file).name == "meta_vehicle.bhv"
    assert "F012" in codes, codes


def test_vehicle_option_checks_only_that_community(tmp_path: Path) -> None:
    berta = _copy(tmp_path)
    result = check_paths([str(berta / "fleet.toml")], CheckOptions(vehicle="shoreside"))
    names = {Path(f).name for f in result.files}
    assert "meta_shoreside.moos" in names
    assert "meta_vehicle.moos" not in names and "meta_vehicle.bhv" not in names


def test_unknown_fleet_vehicle_is_a_usage_error(capsys: pytest.CaptureFixture[str]) -> None:
    from ivpc.commands import check as check_command

    assert check_command.run([str(BERTA / "fleet.toml"), "--vehicle", "nobody"]) == 2
    assert "unknown vehicle 'nobody' (vehicles: gilda, henry, shoreside)" in capsys.readouterr().err
