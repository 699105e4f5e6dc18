"""Mission Legs (missions/legs): a LegRun/ZigZag survey with today's behaviors: two laps of the leg
with Williamson turns at each end, four zig-zag legs about the heading at the end of the laps, the
return home; the whole run from the command line's runner, to its natural end."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from ivpc.checker.engine import CheckOptions, check_paths, clear_load_cache
from ivpc.runtime.runner import CommunityRecord, RunOptions, run_missions

ROOT = Path(__file__).resolve().parents[2]
LEGS = ROOT / "missions" / "legs" / "legs.moos"
P1, P2 = (0.0, -50.0), (150.0, -50.0)


def helm_posts(record: CommunityRecord, var: str) -> list[tuple[float, object]]:
    return [(m.time, m.value) for m in record.messages if m.var == var and m.source == "pHelmIvP"]


@pytest.fixture(scope="module")
def lima() -> CommunityRecord:
    result, diags = run_missions([str(LEGS)], RunOptions())
    assert result is not None, [d.message for d in diags]
    assert result.stop_reason == "every vehicle idle and stopped", result.stop_reason
    return result.community("lima")


def test_the_mission_checks_clean() -> None:
    clear_load_cache()
    assert list(check_paths([str(LEGS)], CheckOptions()).diagnostics) == []


def test_two_laps_of_the_leg_then_the_zigzag(lima: CommunityRecord) -> None:
    modes = [value for _, value in helm_posts(lima, "LR_MODE")]
    # repeat = 1: two laps; the endflags come with the fourth leg end, as turn2 begins.
    assert modes == ["init", "leg1", "turn1", "leg2", "turn2", "leg1", "turn1", "leg2", "turn2"]
    ends = helm_posts(lima, "LEG_ENDS")
    assert [v for _, v in ends] == ["0", "1", "2", "3"]
    zigging = [t for t, v in helm_posts(lima, "ZIGGING") if v == "true"]
    assert zigging and zigging[0] == pytest.approx(ends[-1][0])
    assert [v for _, v in helm_posts(lima, "MISSION")] == ["complete"]


def test_the_turns_loop_outside_the_ends_and_the_legs_hold_the_line(lima: CommunityRecord) -> None:
    track = lima.trajectory
    laps_end = [t for t, v in helm_posts(lima, "ZIGGING") if v == "true"][0]
    xs = [row[1] for row in track if row[0] <= laps_end]
    # A Williamson turn of radius 15 reaches 15 * (sqrt(3) + 1) = 41 m past the end.
    assert -45 < min(xs) < -35 and 185 < max(xs) < 195
    turns = helm_posts(lima, "TURNS_DONE")
    on_legs = [abs(row[2] + 50) for row in track if turns[0][0] < row[0] < laps_end and 30 < row[1] < 120]
    assert on_legs and max(on_legs) < 4.0


def test_the_zigzag_swings_both_sides_of_the_stem(lima: CommunityRecord) -> None:
    start = [t for t, v in helm_posts(lima, "ZIGGING") if v == "true"][0]
    done = [t for t, v in helm_posts(lima, "ZIGGING") if v == "false" and t > start][0]
    headings = [row[3] for row in lima.trajectory if start < row[0] < done]
    stem = headings[0]
    assert max(headings) > stem + 25 and min(headings) < stem - 25
    assert [v for _, v in helm_posts(lima, "ZIG_LEGS")] == ["1", "2", "3", "4", "5"]


def test_it_returns_home_and_stops(lima: CommunityRecord) -> None:
    last = lima.trajectory[-1]
    assert math.hypot(last[1] - 0.0, last[2] + 20.0) < 8.0 and abs(last[4]) < 0.05
    assert "false" in [v for _, v in helm_posts(lima, "DEPLOY")]


def test_the_run_follows_the_real_helms_within_3_m(lima: CommunityRecord) -> None:
    """tests/data/legs_oracle_track.csv is this mission run by today's MOOS-IvP (pHelmIvP with its
    LegRun, ZigZag and Waypoint, uSimMarine, pMarinePID): at every second of it the ivpc run is
    within 3 m (the ref-runs tolerance), and the mission completes within 2% of its time."""
    rows = [line.split(",") for line in (ROOT / "tests" / "data" / "legs_oracle_track.csv").read_text().splitlines()
            if line and not line.startswith(("#", "t,"))]
    track = lima.trajectory
    times = [row[0] for row in track]
    worst = 0.0
    for t_text, x_text, y_text, *_ in rows:
        t = float(t_text)
        i = next((k for k, tk in enumerate(times) if tk >= t), len(times) - 1)
        a, b = track[max(i - 1, 0)], track[i]
        share = 0.0 if b[0] == a[0] else min(max((t - a[0]) / (b[0] - a[0]), 0.0), 1.0)
        x, y = a[1] + share * (b[1] - a[1]), a[2] + share * (b[2] - a[2])
        worst = max(worst, math.hypot(x - float(x_text), y - float(y_text)))
    assert worst <= 3.0
    complete = [t for t, v in helm_posts(lima, "MISSION") if v == "complete"][0]
    assert complete == pytest.approx(542.37, rel=0.02)
