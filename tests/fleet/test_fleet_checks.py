"""Fleet checks F010-F016: each with a broken fleet and its clean twin."""

from __future__ import annotations

from pathlib import Path

import pytest

from ivpc.commands.targ import run as targ
from ivpc.fleet.checks import check_fleet, fleet_vehicle_defines
from ivpc.fleet.model import load_fleet

VEHICLE_MOOS = """\
ServerHost = localhost
ServerPort = $(VPORT)
Community  = $(VNAME)
MOOSTimeWarp = $(WARP)
ProcessConfig = pShare
{
  input = route=localhost:$(PSHARE_PORT)
}
"""
VEHICLE_BHV = """\
Behavior = BHV_Loiter
{
  name    = loiter_$(VNAME)
  polygon = radial:: $(LOITER_POS), radius=20, pts=8
}
"""
SHORE_MOOS = """\
ServerHost = localhost
ServerPort = $(VPORT)
Community  = shoreside
MOOSTimeWarp = $(WARP)
"""

CLEAN = """\
[fleet]
warp = 10

[ports]
VPORT = 9001
PSHARE_PORT = 9201

[vehicle]
templates = ["meta_vehicle.moos", "meta_vehicle.bhv"]

[[vehicles]]
name = "henry"
macros = { LOITER_POS = "x=0,y=-75" }

[[vehicles]]
name = "gilda"
macros = { LOITER_POS = "x=125,y=-50" }

[shoreside]
templates = ["meta_shoreside.moos"]
macros = { VPORT = "9000" }
"""


def _mission(tmp_path: Path, fleet: str) -> Path:
    (tmp_path / "meta_vehicle.moos").write_text(VEHICLE_MOOS)
    (tmp_path / "meta_vehicle.bhv").write_text(VEHICLE_BHV)
    (tmp_path / "meta_shoreside.moos").write_text(SHORE_MOOS)
    path = tmp_path / "fleet.toml"
    path.write_text(fleet)
    return path


def _codes(tmp_path: Path, fleet: str) -> list[tuple[str, int]]:
    loaded, diags = load_fleet(str(_mission(tmp_path, fleet)))
    assert loaded is not None, diags
    return [(d.code, d.span.line if d.span else 0) for d in diags + check_fleet(loaded)]


def test_clean_fleet_has_no_findings(tmp_path: Path) -> None:
    assert _codes(tmp_path, CLEAN) == []


def _line_of(text: str, needle: str, occurrence: int = 1) -> int:
    lines = text.split("\n")
    hits = [i + 1 for i, line in enumerate(lines) if needle in line]
    return hits[occurrence - 1]


@pytest.mark.parametrize(
    ("code", "broken", "needle", "occurrence"),
    [
        # F010: gilda renamed henry
        ("F010", CLEAN.replace('name = "gilda"', 'name = "henry"'), 'name = "henry"', 2),
        # F011: a fixed output name shared by both vehicles
        (
            "F011",
            CLEAN.replace(
                'templates = ["meta_vehicle.moos", "meta_vehicle.bhv"]',
                'templates = ["meta_vehicle.moos", { template = "meta_vehicle.bhv", output = "targ_vehicle.bhv" }]',
            ),
            "targ_vehicle.bhv",
            1,
        ),
        # F012: gilda given the shoreside's port by hand
        (
            "F012",
            CLEAN.replace('macros = { LOITER_POS = "x=125,y=-50" }', 'macros = { LOITER_POS = "x=125,y=-50", VPORT = "9000" }'),
            'VPORT = "9000"',
            2,  # reported at the shoreside's, with gilda's as the related location
        ),
        # F013: the shoreside at another warp
        ("F013", CLEAN.replace('macros = { VPORT = "9000" }', 'macros = { VPORT = "9000", WARP = "1" }'), 'WARP = "1"', 1),
        # F015: a misspelt macro never reaches the template
        ("F015", CLEAN.replace('{ LOITER_POS = "x=0,y=-75" }', '{ LOITER_POS = "x=0,y=-75", LOITERPOS = "x=1" }'), "LOITERPOS", 1),
        # F016: a misspelt template
        ("F016", CLEAN.replace('templates = ["meta_shoreside.moos"]', 'templates = ["meta_shorside.moos"]'), "meta_shorside", 1),
    ],
)
def test_each_fleet_check_fires_on_its_broken_fleet(
    tmp_path: Path, code: str, broken: str, needle: str, occurrence: int
) -> None:
    found = _codes(tmp_path, broken)
    assert (code, _line_of(broken, needle, occurrence)) in found, found


def test_port_clash_within_one_community(tmp_path: Path) -> None:
    broken = CLEAN.replace('macros = { VPORT = "9000" }', 'macros = { VPORT = "9000", PSHARE_PORT = "9000" }')
    assert ("F012", _line_of(broken, 'PSHARE_PORT = "9000"')) in _codes(tmp_path, broken)


def test_allocated_ports_never_clash_with_given_ones(tmp_path: Path) -> None:
    # henry takes 9002 by hand; the allocator must then give gilda (index 1) something else
    fleet = CLEAN.replace('macros = { LOITER_POS = "x=0,y=-75" }', 'macros = { LOITER_POS = "x=0,y=-75", VPORT = "9002" }')
    assert "F012" not in [c for c, _ in _codes(tmp_path, fleet)]


def test_macro_no_vehicle_defines_points_at_the_template_line(tmp_path: Path) -> None:
    broken = CLEAN.replace('macros = { LOITER_POS = "x=125,y=-50" }', "macros = {}")
    loaded, _ = load_fleet(str(_mission(tmp_path, broken)))
    assert loaded is not None
    found = [d for d in check_fleet(loaded) if d.code == "F014"]
    assert len(found) == 1
    assert found[0].span is not None
    assert found[0].span.file.endswith("meta_vehicle.bhv") and found[0].span.line == 4
    assert found[0].span.col == VEHICLE_BHV.split("\n")[3].index("$(LOITER_POS)") + 1
    assert "gilda" in found[0].message and "henry" in found[0].message  # lacking / defined for


def test_macro_no_vehicle_defines_at_all(tmp_path: Path) -> None:
    broken = CLEAN.replace("[ports]\nVPORT = 9001\n", "[ports]\n").replace('macros = { VPORT = "9000" }', "macros = {}")
    found = [d for d in check_fleet(load_fleet(str(_mission(tmp_path, broken)))[0]) if d.code == "F014"]  # type: ignore[arg-type]
    assert found and all("defines it for no vehicle" in d.message for d in found)
    assert {d.span.line for d in found if d.span} == {2}  # ServerPort = $(VPORT)


def test_runtime_macros_are_not_reported(tmp_path: Path) -> None:
    (tmp_path / "meta_shoreside.moos").write_text(SHORE_MOOS)
    fleet = CLEAN.replace("[fleet]\nwarp = 10\n", '[fleet]\nwarp = 10\nruntime_macros = ["XPOS"]\n')
    path = _mission(tmp_path, fleet)
    (tmp_path / "meta_shoreside.moos").write_text(SHORE_MOOS + "button_one = GO # X=$(XPOS)\n")
    loaded, _ = load_fleet(str(path))
    assert loaded is not None
    assert [d.code for d in check_fleet(loaded)] == []
    path.write_text(CLEAN)
    loaded, _ = load_fleet(str(path))
    assert loaded is not None
    assert [d.code for d in check_fleet(loaded)] == ["F014"]


def test_targ_check_exits_1_on_a_broken_fleet_and_0_on_its_twin(tmp_path: Path) -> None:
    path = _mission(tmp_path, CLEAN.replace('name = "gilda"', 'name = "henry"'))
    assert targ([str(path), "--check", "--dry-run"]) == 1
    path.write_text(CLEAN)
    assert targ([str(path), "--check"]) == 0
    assert "ServerPort = 9002\n" in (tmp_path / "targ_gilda.moos").read_text()


def test_fleet_vehicle_defines_gives_each_community_its_macros(tmp_path: Path) -> None:
    defines, templates, diags = fleet_vehicle_defines(str(_mission(tmp_path, CLEAN)))
    assert diags == []
    assert defines["henry"]["VPORT"] == "9001" and defines["gilda"]["VPORT"] == "9002"
    assert defines["gilda"]["VNAME"] == "gilda" and defines["shoreside"]["WARP"] == "10"
    assert [Path(t).name for t in templates] == ["meta_vehicle.moos", "meta_vehicle.bhv", "meta_shoreside.moos"]


def test_fleet_check_runs_pairs_each_template_with_its_own_macros(tmp_path: Path) -> None:
    from ivpc.fleet.checks import fleet_check_runs

    runs, diags = fleet_check_runs(str(_mission(tmp_path, CLEAN)))
    assert diags == []
    shore = [r for r in runs if r.community == "shoreside"]
    assert [Path(r.template).name for r in shore] == ["meta_shoreside.moos"]
    assert shore[0].macros["VPORT"] == "9000" and "LOITER_POS" not in shore[0].macros
    assert {r.output for r in runs} == {"targ_henry.moos", "targ_henry.bhv", "targ_gilda.moos", "targ_gilda.bhv", "targ_shoreside.moos"}
