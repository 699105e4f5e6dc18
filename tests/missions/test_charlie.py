"""Mission Charlie (seed-platform.md §13.3): loiter counter-clockwise around the hexagon at
(0,-75); RETURN sends it to (15,0), where it station-keeps on arrival."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from ivpc.runtime.runner import CommunityRecord, Poke, RunOptions, run_missions

ROOT = Path(__file__).resolve().parents[2]
CHARLIE = ROOT / "missions" / "charlie" / "charlie.moos"
CENTRE = (0.0, -75.0)


@pytest.fixture(scope="module")
def charlie() -> CommunityRecord:
    options = RunOptions(duration=750.0, pokes=(Poke(400.0, "RETURN", "true"),))
    result, diags = run_missions([str(CHARLIE)], options)
    assert result is not None, [d.message for d in diags]
    return result.community("charlie")


def test_charlie_loiters_counter_clockwise_around_the_hexagon(charlie: CommunityRecord) -> None:
    assert [m.value for m in charlie.modes][0] == "ACTIVE:LOITERING"
    rows = [r for r in charlie.trajectory if 150.0 <= r[0] <= 400.0]
    distances = [math.hypot(r[1] - CENTRE[0], r[2] - CENTRE[1]) for r in rows]
    assert min(distances) > 25.0 and max(distances) < 48.0  # on the 40 m hexagon (apothem 34.6)
    turned = 0.0
    previous = math.atan2(rows[0][2] - CENTRE[1], rows[0][1] - CENTRE[0])
    for r in rows[1:]:
        angle = math.atan2(r[2] - CENTRE[1], r[1] - CENTRE[0])
        turned += (angle - previous + math.pi) % (2 * math.pi) - math.pi
        previous = angle
    assert turned > 1.5 * math.pi  # counter-clockwise (positive), more than 3/4 of a lap
    speeds = [r[4] for r in rows]
    assert sum(speeds) / len(speeds) == pytest.approx(1.3, abs=0.2)  # 1.3 m/s, slower in the turns


def test_charlie_returns_then_station_keeps_where_it_arrived(charlie: CommunityRecord) -> None:
    modes = [m.value for m in charlie.modes]
    assert modes == ["ACTIVE:LOITERING", "ACTIVE:RETURNING", "ACTIVE:STATION-KEEPING"]
    keeping_since = charlie.modes[2].time
    station = next(r for r in charlie.trajectory if r[0] >= keeping_since)
    assert math.hypot(station[1] - 15.0, station[2]) < 6.0  # arrived at (15,0), capture radius 3
    late = [r for r in charlie.trajectory if r[0] >= keeping_since]
    assert late[-1][0] - keeping_since > 60.0
    assert max(math.hypot(r[1] - station[1], r[2] - station[2]) for r in late) < 12.0  # outer radius 10
