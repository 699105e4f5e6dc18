"""Mission Delta (seed-platform.md §13.4): a UUV loiters at 15 m, surfaces about every 120 s for a
GPS fix and dives again; SURVEY=true flies the lawnmower once, without surfacing, then loiters."""

from __future__ import annotations

from pathlib import Path

import pytest

from ivpc.runtime.runner import CommunityRecord, Poke, RunOptions, run_missions

ROOT = Path(__file__).resolve().parents[2]
DELTA = ROOT / "missions" / "delta" / "delta.moos"
SURVEY_AT = 400.0


@pytest.fixture(scope="module")
def dudley() -> CommunityRecord:
    options = RunOptions(duration=1000.0, pokes=(Poke(SURVEY_AT, "SURVEY", "true"),))
    result, diags = run_missions([str(DELTA)], options)
    assert result is not None, [d.message for d in diags]
    return result.community("dudley")


def _depth_at(record: CommunityRecord, t: float) -> float:
    return next(r[5] for r in record.trajectory if r[0] >= t)


def test_delta_dives_and_surfaces_periodically(dudley: CommunityRecord) -> None:
    assert dudley.modes[0].value == "ACTIVE:LOITERING"
    assert _depth_at(dudley, 100.0) == pytest.approx(15.0, abs=1.0)  # D1
    # D2: PeriodicSurface takes over (DESIRED_DEPTH 0) about 120 s after the dive starts, the
    # vehicle reaches the surface, waits for the GPS fix, and dives again
    ascent = next(r[0] for r in dudley.trajectory if r[0] > 60.0 and r[8] == 0.0)
    assert 115.0 <= ascent <= 135.0
    surfaced = [r[0] for r in dudley.trajectory if ascent <= r[0] <= SURVEY_AT and r[5] < 0.5]
    assert surfaced and surfaced[0] - ascent < 150.0
    dived_again = [r[0] for r in dudley.trajectory if surfaced[0] < r[0] <= SURVEY_AT and r[5] > 12.0]
    assert dived_again, "never dived back to depth after surfacing"
    # it leaves the surface on a changed GPS_UPDATE_RECEIVED (the script posts it 20-120 s after
    # NAV_DEPTH < 0.2) or after max_time_at_surface = 60 s, whichever comes first
    resumed = next(r[0] for r in dudley.trajectory if r[0] > surfaced[0] and r[8] == 15.0)
    assert resumed - surfaced[0] <= 75.0
    fixes = [m.time for m in dudley.messages if m.var == "GPS_UPDATE_RECEIVED"]
    assert all(_depth_at(dudley, t - 0.25) < 0.2 for t in fixes)  # only ever at the surface


def test_delta_flies_its_lawnmower_once_without_surfacing(dudley: CommunityRecord) -> None:
    modes = [(m.time, m.value) for m in dudley.modes]
    surveying = [t for t, v in modes if v == "ACTIVE:SURVEYING"]
    assert surveying and SURVEY_AT <= surveying[0] <= SURVEY_AT + 1.0  # D3
    after = [(t, v) for t, v in modes if t > surveying[0]]
    assert after and after[0][1] == "ACTIVE:LOITERING"  # endflag SURVEY=false: back to loitering
    done = after[0][0]
    assert done - surveying[0] > 60.0
    ends = [m for m in dudley.messages
            if m.var == "SURVEY" and m.source == "pHelmIvP" and m.value == "false" and m.time > SURVEY_AT]
    assert ends and abs(ends[0].time - done) <= 1.0
    # lanes north-south inside the 70 x 30 box centred at (80,-80) (rotated 30 degrees)
    legs = [r for r in dudley.trajectory if surveying[0] + 40.0 <= r[0] <= done]
    assert all(abs(r[1] - 80.0) < 50.0 and abs(r[2] + 80.0) < 50.0 for r in legs)
    assert min(r[5] for r in legs) > 5.0  # no surfacing while surveying
