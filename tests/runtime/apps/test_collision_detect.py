"""uFldCollisionDetect: a pass by at a given range is a collision, a near miss, a clear encounter or
nothing, by the configured ranges; flags and reports carry the names and the CPA. The moving
contacts are pSpoofNode's, so the two apps are tested together."""

from __future__ import annotations

import pytest
from app_helpers import Posted, build, drive, problems_of

from ivpc.runtime.apps.collision_detect import CollisionDetect, relative_bearing
from ivpc.runtime.apps.spoof_node import SpoofNode

DETECT = """AppTick = 4
encounter_flag = ENCOUNTER_$UP_V1_$UP_V2 = $CPA
collision_flag = COLLISION = $V1-hit-$V2-at-$CPA
near_miss_flag = NEAR = $IDX
encounter_flag = CROWD = $[V1@30]
"""


def pass_by(offset: float, detect_body: str = DETECT, until: float = 60.0) -> tuple[list[Posted], CollisionDetect]:
    """ben passes abe (at rest at 0,0) along y = offset at 2 m/s, east-bound."""
    spoof = build("pSpoofNode", f"AppTick = 4\nspoof = x=0, y=0, name=abe, spd=0, hdg=0\n"
                                f"spoof = x=-50, y={offset}, name=ben, spd=2, hdg=90")
    detector = build("uFldCollisionDetect", detect_body)
    assert isinstance(spoof, SpoofNode) and isinstance(detector, CollisionDetect)
    posts, _ = drive([spoof, detector], until, sources=("uFldCollisionDetect",))
    return posts, detector


def values(posts: list[Posted], var: str) -> list[str | float]:
    return [v for _, name, v in posts if name == var]


@pytest.mark.parametrize(("offset", "rank"), [(2.0, "collision"), (5.0, "near_miss"), (10.0, "clear"), (30.0, None)])
def test_the_cpa_range_ranks_the_encounter(offset: float, rank: str | None) -> None:
    posts, detector = pass_by(offset)
    assert values(posts, "ENCOUNTER_TOTAL") == ([0.0, 1.0] if rank else [0.0])
    assert values(posts, "COLLISION_TOTAL") == ([0.0, 1.0] if rank == "collision" else [0.0])
    assert values(posts, "NEAR_MISS_TOTAL") == ([0.0, 1.0] if rank == "near_miss" else [0.0])
    assert [r for _, r in detector.log.events] == ([rank] if rank else [])
    reports = values(posts, "UCD_REPORT")
    if rank in ("collision", "near_miss"):
        assert len(reports) == 1 and f"rank={rank}" in str(reports[0])
        assert str(reports[0]).startswith("cpa=") and "vname1=abe,vname2=ben" in str(reports[0])
        assert len(values(posts, "VIEW_RANGE_PULSE")) == 1
    else:
        assert reports == [] and values(posts, "VIEW_RANGE_PULSE") == []


def test_flags_expand_names_cpa_index_and_density() -> None:
    posts, detector = pass_by(2.0)
    (event, _), = detector.log.events
    assert event.cpa == pytest.approx(2.0, abs=0.1)
    # $CPA alone is a double; $UP_V1 in the name; in text $CPA has 4 decimals.
    assert values(posts, "ENCOUNTER_ABE_BEN") == [event.cpa]
    collision = values(posts, "COLLISION")
    # (MOOS removes the blanks of a configuration line: write `-` or `_` between words.)
    assert collision == [f"abe-hit-ben-at-{event.cpa:.4f}"]
    assert values(posts, "CROWD") == [1.0]  # ben is within 30 m of abe: a number is posted as a double
    assert values(posts, "NEAR") == []


def test_report_all_encounters_and_the_closest_range() -> None:
    body = "AppTick = 4\nreport_all_encounters = true\npost_closest_range_ever = true\npulse_render = false"
    posts, _ = pass_by(10.0, body)
    (report,) = values(posts, "UCD_REPORT")
    assert "rank=clear" in str(report)
    assert min(v for v in values(posts, "UCD_CLOSEST_RANGE_EVER") if isinstance(v, float)) == pytest.approx(10.0, abs=0.1)
    assert values(posts, "VIEW_RANGE_PULSE") == []


def test_conditions_gate_the_events_and_ranges_move_the_thresholds() -> None:
    posts, detector = pass_by(2.0, "AppTick = 4\ncondition = COUNTING = true")
    assert detector.log.events == [] and values(posts, "ENCOUNTER_TOTAL") == [0.0]
    posts, detector = pass_by(5.0, "AppTick = 4\ncollision_range = 6\nnear_miss_range = 8")
    assert [r for _, r in detector.log.events] == ["collision"]


def test_ranges_below_each_other_are_raised_with_a_warning() -> None:
    problems = problems_of("uFldCollisionDetect", "collision_range = 10\nnear_miss_range = 4\nencounter_range = 5")
    messages = [p.message for p in problems]
    assert any("near_miss_range (4) is below collision_range" in m for m in messages)
    assert any("encounter_range (5) is below near_miss_range (10)" in m for m in messages)


def test_params_and_per_vehicle_params_are_posted() -> None:
    posts, _ = pass_by(30.0, "AppTick = 4\nencounter_range = 25", until=3.0)
    assert values(posts, "COLLISION_DETECT_PARAMS") == ["collision_range=3, near_miss_range=6, encounter_range=25"]
    assert values(posts, "COLLISION_DETECT_PARAMS_ABE") == values(posts, "COLLISION_DETECT_PARAMS")
    assert values(posts, "COLLISION_DETECT_PARAMS_BEN") == values(posts, "COLLISION_DETECT_PARAMS")


def test_relative_bearing() -> None:
    assert relative_bearing(0, 0, 0, 0, 10) == pytest.approx(0.0)
    assert relative_bearing(0, 0, 90, 0, 10) == pytest.approx(270.0)
    assert relative_bearing(0, 0, 0, 10, 0) == pytest.approx(90.0)
