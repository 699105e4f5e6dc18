"""Mission Alpha (seed-platform.md §13.1): deploy, survey the five waypoints twice in order (repeat
= 1), return to (0,0) and stop; the whole run from the command line, outputs and determinism."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import pytest

from ivpc.cli import main
from ivpc.runtime.alog import parse_alog
from ivpc.runtime.runner import CommunityRecord, RunOptions, TrajectoryRow, run_missions

ROOT = Path(__file__).resolve().parents[2]
ALPHA = ROOT / "missions" / "alpha" / "alpha.moos"
SURVEY = [(60.0, -40.0), (60.0, -160.0), (150.0, -160.0), (180.0, -100.0), (150.0, -40.0)]


def first_near(track: list[TrajectoryRow], point: tuple[float, float], radius: float, after: float) -> float | None:
    for row in track:
        if row[0] > after and math.hypot(row[1] - point[0], row[2] - point[1]) <= radius:
            return row[0]
    return None


def helm_posts(record: CommunityRecord, var: str) -> list[tuple[float, object]]:
    return [(m.time, m.value) for m in record.messages if m.var == var and m.source == "pHelmIvP"]


@pytest.fixture(scope="module")
def alpha() -> CommunityRecord:
    result, diags = run_missions([str(ALPHA)], RunOptions())
    assert result is not None, [d.message for d in diags]
    assert result.stop_reason == "every vehicle idle and stopped", result.stop_reason
    return result.community("alpha")


def test_alpha_surveys_in_order_twice_then_returns_and_stops(alpha: CommunityRecord) -> None:
    track = alpha.trajectory
    assert track[0][1:3] == (0.0, 0.0) and track[0][3] == 180.0  # A1: starts at (0,0) heading 180
    t = 0.0
    for point in SURVEY * 2:  # A2: repeat = 1 means two passes, each in order (nm_radius 10)
        found = first_near(track, point, 10.0, t)
        assert found is not None, f"never came within 10 m of {point} after t={t:.1f}"
        t = found
    returns = [time for time, value in helm_posts(alpha, "RETURN") if value == "true"]
    assert returns and returns[0] >= t  # A3: the survey's endflag after the second pass
    home = first_near(track, (0.0, 0.0), 8.0, returns[0])
    assert home is not None
    assert ("false" in [v for _, v in helm_posts(alpha, "DEPLOY")])  # waypt_return's endflags
    last = track[-1]
    assert abs(last[4]) < 0.05 and math.hypot(last[1], last[2]) < 10.0  # A4: stopped near home
    assert alpha.allstops[0].value == "clear" and alpha.allstops[-1].value != "clear"
    assert [e.value for e in alpha.engaged] == ["ENGAGED"]  # stays engaged after the all-stop
    # the survey's speed: about 2 m/s mid-leg
    mid = [row[4] for row in track if 60.0 <= row[0] <= 90.0]
    assert mid and all(1.7 <= s <= 2.3 for s in mid)
    assert [index for _, index, _, _ in alpha.waypoints][:10] == [0, 1, 2, 3, 4] * 2


def test_alpha_command_line_outputs_and_byte_identical_logs(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    first, second = tmp_path / "one", tmp_path / "two"
    assert main(["run", str(ALPHA), "--out", str(first)]) == 0
    out = capsys.readouterr().out
    assert "every vehicle idle and stopped" in out and "not simulated: pLogger, pMarineViewer" in out
    assert main(["run", str(ALPHA), "--out", str(second), "-q", "--no-plot"]) == 0
    log = (first / "run.alog").read_bytes()
    assert log == (second / "run.alog").read_bytes()
    logstart, rows = parse_alog(log.decode())
    assert logstart == 0.0 and len(rows) > 10_000
    assert {"NAV_X", "DESIRED_HEADING", "IVPHELM_SUMMARY", "WPT_INDEX"} <= {r.var for r in rows}
    assert [r.time for r in rows] == sorted(r.time for r in rows)
    with open(first / "alpha.csv", newline="") as f:
        table = list(csv.DictReader(f))
    assert list(table[0]) == ["t", "x", "y", "heading", "speed", "depth", "desired_heading", "desired_speed",
                              "desired_depth", "mode"]
    times = [float(r["t"]) for r in table]
    assert times[1] - times[0] == pytest.approx(0.1)  # uSimMarine's AppTick 10: one row per step
    summary = json.loads((first / "summary.json").read_text())
    assert summary["stop_reason"] == "every vehicle idle and stopped"
    assert [w["index"] for w in summary["vehicles"]["alpha"]["waypoints_reached"]][:5] == [0, 1, 2, 3, 4]
    assert (first / "track.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert b"<svg" in (first / "track.svg").read_bytes()[:400]
