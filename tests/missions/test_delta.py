"""Mission Delta (seed-platform.md §13.4): a UUV loiters at 15 m, surfaces about every 120 s for a
GPS fix and dives again; SURVEY=true flies the lawnmower once, without surfacing, then loiters."""

from __future__ import annotations

from pathlib import Path

import pytest

from ivpc.runtime.runner import CommunityRecord, Poke, RunOptions, run_missions

ROOT = Path(__file__).resolve().parents[2]
DELTA = ROOT / "missions" / "delta" / "delta.moos"
SURVEY_AT = 400.0
DEPTH_MISSING = pytest.mark.xfail(
    strict=True,
    reason="ivpc/runtime/sim_marine.py leaves out the pitch term of uSimMarine's propagateDepth "
           "(upstream-runtime.md §6.3 item 3: depth rate = -buoyancy + pitch_rate + elevator part): with "
           "pMarinePID's elevator of 7.5 the UUV sinks 0.004 m/s and never reaches 15 m",
)


@pytest.fixture(scope="module")
def dudley() -> CommunityRecord:
    options = RunOptions(duration=1000.0, pokes=(Poke(SURVEY_AT, "SURVEY", "true"),))
    result, diags = run_missions([str(DELTA)], options)
    assert result is not None, [d.message for d in diags]
    return result.community("dudley")


def _depth_at(record: CommunityRecord, t: float) -> float:
    return next(r[5] for r in record.trajectory if r[0] >= t)


@DEPTH_MISSING
def test_delta_dives_and_surfaces_periodically(dudley: CommunityRecord) -> None:
    assert dudley.modes[0].value == "ACTIVE:LOITERING"
    assert _depth_at(dudley, 100.0) == pytest.approx(15.0, abs=1.0)  # D1
    surfaced = [r[0] for r in dudley.trajectory if r[0] <= SURVEY_AT and r[5] < 0.5 and r[0] > 60.0]
    assert surfaced and 120.0 <= surfaced[0] <= 200.0  # D2: about every 120 s
    dived_again = [r[0] for r in dudley.trajectory if surfaced[0] < r[0] <= SURVEY_AT and r[5] > 12.0]
    assert dived_again, "never dived back to depth after surfacing"
    fixes = [m for m in dudley.messages if m.var == "GPS_UPDATE_RECEIVED"]
    assert fixes and fixes[0].time > surfaced[0]  # the GPS script answers at the surface


@DEPTH_MISSING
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
