"""The fleet file: validation errors with their lines, macro precedence, port allocation."""

from __future__ import annotations

from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st

from ivpc.fleet.model import Fleet, PortAllocation, Shoreside, Vehicle, allocate_ports, load_fleet, resolve


def _load(tmp_path: Path, text: str) -> tuple[object, list[tuple[str, int]]]:
    path = tmp_path / "fleet.toml"
    path.write_text(text)
    loaded, diags = load_fleet(str(path))
    return loaded, [(d.code, d.span.line if d.span else 0) for d in diags]


def test_misspelt_key_is_reported_at_its_line(tmp_path: Path) -> None:
    text = '[vehicle]\ntemplates = ["m.moos"]\n\n[[vehicles]]\nname = "a"\n\n[[vehicles]]\nnmae = "b"\n'
    loaded, found = _load(tmp_path, text)
    assert loaded is None
    assert ("F002", 8) in found


def test_toml_syntax_error_is_reported_at_its_line(tmp_path: Path) -> None:
    loaded, found = _load(tmp_path, '[macros]\nWARP = "1"\n[[vehicles]\nname = "a"\n')
    assert loaded is None
    assert found == [("F001", 3)]


def test_missing_file_is_a_diagnostic_not_an_exception(tmp_path: Path) -> None:
    loaded, diags = load_fleet(str(tmp_path / "nope.toml"))
    assert loaded is None and [d.code for d in diags] == ["F001"]


def test_macro_name_nsplug_cannot_receive(tmp_path: Path) -> None:
    text = '[vehicle]\ntemplates = ["m.moos"]\n[[vehicles]]\nname = "a"\n[vehicles.macros]\n"START POS" = "0,0"\n'
    _, found = _load(tmp_path, text)
    assert ("F003", 6) in found


def test_fleet_without_templates_warns(tmp_path: Path) -> None:
    _, found = _load(tmp_path, '[[vehicles]]\nname = "a"\n')
    assert [c for c, _ in found] == ["F004"]


def test_precedence_of_macro_sources() -> None:
    fleet = Fleet.model_validate(
        {
            "fleet": {"warp": 4},
            "macros": {"A": "shared", "B": "shared", "C": "shared", "D": "shared", "E": "shared"},
            "ports": {"VPORT": 9001},
            "vehicle": {
                "templates": [
                    "meta_vehicle.moos",
                    {"template": "meta_vehicle.bhv", "macros": {"D": "template"}, "unset": ["E"]},
                ],
                "macros": {"B": "defaults", "C": "defaults"},
            },
            "vehicles": [{"name": "abe", "macros": {"C": "vehicle", "VNAME": "abe_x"}}, {"name": "ben"}],
        }
    )
    runs = {r.output: r for r in resolve(fleet)}
    assert set(runs) == {"targ_abe.moos", "targ_abe.bhv", "targ_ben.moos", "targ_ben.bhv"}
    abe_moos, abe_bhv, ben_bhv = runs["targ_abe.moos"], runs["targ_abe.bhv"], runs["targ_ben.bhv"]
    assert abe_moos.macros["A"] == "shared" and abe_moos.macros["B"] == "defaults" and abe_moos.macros["C"] == "vehicle"
    assert abe_moos.macros["WARP"] == "4" and abe_moos.macros["VPORT"] == "9001"
    assert abe_moos.macros["VNAME"] == "abe_x"  # an explicit value wins over the derived name
    assert ben_bhv.macros["VNAME"] == "ben" and ben_bhv.macros["VPORT"] == "9002"
    assert abe_bhv.macros["D"] == "template" and "E" not in abe_bhv.macros and abe_moos.macros["E"] == "shared"


def test_toml_values_reach_nsplug_as_text() -> None:
    fleet = Fleet.model_validate(
        {"macros": {"GUI": True, "ZOOM": 0.65, "N": 3}, "vehicle": {"templates": ["m.moos"]}, "vehicles": [{"name": "a"}]}
    )
    (run,) = resolve(fleet)
    assert (run.macros["GUI"], run.macros["ZOOM"], run.macros["N"]) == ("true", "0.65", "3")


@settings(max_examples=200, deadline=None)
@given(
    count=st.integers(min_value=1, max_value=12),
    start=st.integers(min_value=9000, max_value=9010),
    step=st.integers(min_value=1, max_value=3),
    explicit=st.dictionaries(st.integers(min_value=0, max_value=11), st.integers(min_value=9000, max_value=9040)),
    shore=st.one_of(st.none(), st.integers(min_value=9000, max_value=9040)),
)
def test_allocated_ports_are_distinct_and_avoid_given_ports(
    count: int, start: int, step: int, explicit: dict[int, int], shore: int | None
) -> None:
    vehicles = [
        Vehicle(name=f"v{i}", macros={"VPORT": str(explicit[i])} if i in explicit else {}) for i in range(count)
    ]
    fleet = Fleet(
        vehicles=vehicles,
        ports={"VPORT": PortAllocation(start=start, step=step)},
        shoreside=None if shore is None else Shoreside(macros={"VPORT": str(shore)}),
    )
    allocated = allocate_ports(fleet)
    given_ports = {explicit[i] for i in explicit if i < count} | ({shore} if shore is not None else set())
    new = [a["VPORT"] for a in allocated if "VPORT" in a]
    assert len(new) == count - len([i for i in explicit if i < count])
    assert len(set(new)) == len(new)
    assert not {int(p) for p in new} & given_ports
    for index, ports in enumerate(allocated):
        if "VPORT" in ports:
            assert int(ports["VPORT"]) >= start + index * step  # never below its slot


def test_indexed_macros_follow_the_vehicles() -> None:
    fleet = Fleet.model_validate(
        {
            "fleet": {"indexed": ["VNAME", "VPORT"]},
            "ports": {"VPORT": 9001},
            "vehicle": {"templates": ["meta_vehicle.moos"]},
            "vehicles": [{"name": "abe"}, {"name": "ben", "macros": {"VPORT": "9100"}}, {"name": "cal"}],
            "shoreside": {"templates": ["meta_shoreside.moos"]},
        }
    )
    shore = next(r for r in resolve(fleet) if r.role == "shoreside")
    assert [shore.macros[f"VNAME{i}"] for i in (1, 2, 3)] == ["abe", "ben", "cal"]
    assert [shore.macros[f"VPORT{i}"] for i in (1, 2, 3)] == ["9001", "9100", "9003"]
