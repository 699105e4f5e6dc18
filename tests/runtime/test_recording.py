"""A run in bounded memory (issue 18): the streamed outputs are the bytes the whole-run outputs
were, the online closest approach is the whole-track one, the plot's track sample stays bounded
and keeps what the plot draws, and `run_metrics` keeps no log."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ivpc.runtime.outputs import OutputStream, summary_data, write_outputs
from ivpc.runtime.plan import compile_plan
from ivpc.runtime.recording import ClosestApproaches, TrackSampler, TrajectoryRow
from ivpc.runtime.runner import (
    CommunityRecord,
    Runner,
    RunOptions,
    RunResult,
    closest_approaches,
    run_metrics,
    simulated_app_names,
)

ROOT = Path(__file__).resolve().parents[2]
ALPHA = ROOT / "missions" / "alpha" / "alpha.moos"
FLEET = ROOT / "missions" / "berta" / "fleet.toml"
NAN = math.nan


def _row(t: float, x: float, y: float, mode: str = "") -> TrajectoryRow:
    return (t, x, y, NAN, NAN, NAN, NAN, NAN, NAN, mode)


def _whole_track_closest(tracks: list[list[TrajectoryRow]]) -> list[tuple[str, str, float, float]]:
    """The closest approaches from whole kept tracks (the runner's `closest_approaches`)."""
    records = [CommunityRecord(f"v{i}", trajectory=rows) for i, rows in enumerate(tracks)]
    return closest_approaches(records)


coords = st.floats(-300, 300)
track = st.tuples(st.integers(0, 5), st.integers(1, 4), st.lists(st.tuples(coords, coords), max_size=30))


@settings(max_examples=200, deadline=None)
@given(st.lists(track, min_size=2, max_size=4), st.randoms(use_true_random=False))
def test_online_closest_approach_is_the_whole_track_one(specs: list[tuple[int, int, list[tuple[float, float]]]],
                                                        rng: object) -> None:
    # Tracks at different rates and start times, fed interleaved in any order that keeps each
    # track's own order (the way lock-stepped communities produce them).
    tracks = [[_row((start + step * rate) / 10, x, y) for step, (x, y) in enumerate(points)]
              for start, rate, points in specs]
    feed = [(i, row) for i, rows in enumerate(tracks) for row in rows]
    rng.shuffle(feed)  # type: ignore[attr-defined]
    order: dict[int, list[TrajectoryRow]] = {i: list(rows) for i, rows in enumerate(tracks)}
    closest = ClosestApproaches([f"v{i}" for i in range(len(tracks))])
    for i, _ in feed:
        closest.add(i, order[i].pop(0))
    assert closest.result() == _whole_track_closest(tracks)


def test_the_closest_approach_holds_few_rows_beside_a_community_without_a_track() -> None:
    closest = ClosestApproaches(["henry", "shoreside", "gilda"], [True, False, True])
    for step in range(5000):
        closest.add(0, _row(step / 10, step, 0.0))
        closest.add(2, _row(step / 10, step, 30.0 - step / 100))
        assert closest.held() <= 2
    assert [(a, b) for a, b, _, _ in closest.result()] == [("henry", "gilda")]


def test_the_track_sample_keeps_every_row_of_a_short_run() -> None:
    rows = [_row(i / 10, i, -i, "A" if i < 50 else "B") for i in range(100)]
    sampler = TrackSampler(capacity=100)
    for row in rows:
        sampler.add(row)
    assert sampler.rows() == rows


def test_the_track_sample_of_a_long_run_is_bounded_and_keeps_modes_and_ends() -> None:
    modes = ["A"] * 3000 + ["B"] * 7 + ["A"] * 20000 + ["C"] * 3
    rows = [_row(i / 10, math.cos(i / 500), math.sin(i / 500), mode) for i, mode in enumerate(modes)]
    sampler = TrackSampler(capacity=500)
    for row in rows:
        sampler.add(row)
    kept = sampler.rows()
    assert sampler.count == len(rows)
    assert len(kept) <= 500 + 2 * 3 + 1
    assert kept[0] == rows[0] and kept[-1] == rows[-1]
    assert [r[0] for r in kept] == sorted({r[0] for r in kept})  # in time order, each once
    # every mode change is drawn where it happened: its first row and the row before it
    for i in (3000, 3007, 23007):
        assert rows[i] in kept and rows[i - 1] in kept
    assert len(kept) > 250  # thinned by halves, never to less than half the capacity


def _berta_files(tmp_path: Path) -> list[str]:
    subprocess.run([sys.executable, "-m", "ivpc", "targ", str(FLEET), "--out", str(tmp_path)], check=True,
                   capture_output=True, cwd=ROOT)
    return [str(tmp_path / f"targ_{name}.moos") for name in ("henry", "gilda", "shoreside")]


def _runner(files: list[str], options: RunOptions) -> Runner:
    from ivpc.grammar.load import load_mission

    missions = []
    for path in files:
        mission, _ = load_mission(path)
        assert mission is not None
        missions.append(mission)
    plan, diags = compile_plan(missions, simulated_app_names())
    assert plan is not None, [d.message for d in diags]
    runner, diags = Runner.build(plan, options)
    assert runner is not None, [d.message for d in diags]
    return runner


@pytest.mark.parametrize("mission", ["alpha", "berta"])
def test_streamed_outputs_are_the_bytes_of_the_whole_run_outputs(mission: str, tmp_path: Path) -> None:
    files = [str(ALPHA)] if mission == "alpha" else _berta_files(tmp_path)
    options = RunOptions(duration=60.0, post_ipf=True)
    kept = _runner(files, options).run()
    write_outputs(kept, str(tmp_path / "kept"), "m.moos", logstart=12.5)

    runner = _runner(files, RunOptions(duration=60.0, post_ipf=True, keep_logs=False))
    stream = OutputStream(str(tmp_path / "streamed"), "m.moos", runner.records, logstart=12.5)

    seen: list[str] = []

    def progress(now: float, end: float) -> None:
        seen.extend(p.name for p in (tmp_path / "streamed").iterdir() if not p.name.startswith(".ivpc-"))

    streamed = runner.run(progress, sink=stream)
    assert seen == []  # nothing under its real name while the run goes
    assert all(not c.messages and not c.trajectory for c in streamed.communities)
    write_outputs(streamed, str(tmp_path / "streamed"), "m.moos", logstart=12.5, stream=stream)

    names = sorted(p.name for p in (tmp_path / "kept").iterdir())
    assert names == sorted(p.name for p in (tmp_path / "streamed").iterdir())  # no temporary file left
    assert "run.alog" in names and (mission == "alpha" or "henry.alog" in names)
    for name in names:
        assert (tmp_path / "kept" / name).read_bytes() == (tmp_path / "streamed" / name).read_bytes(), name


def test_a_discarded_stream_leaves_nothing(tmp_path: Path) -> None:
    runner = _runner([str(ALPHA)], RunOptions(duration=5.0, keep_logs=False))
    stream = OutputStream(str(tmp_path), "alpha.moos", runner.records)
    runner.run(sink=stream)
    stream.discard()
    assert list(tmp_path.iterdir()) == []


def test_run_metrics_keeps_no_log_and_reports_what_a_full_run_does(tmp_path: Path) -> None:
    files = _berta_files(tmp_path)
    full = _runner(files, RunOptions(duration=120.0)).run()
    runner = _runner(files, RunOptions(duration=120.0))
    metrics, diags = run_metrics(runner.plan, RunOptions(duration=120.0))
    assert metrics is not None, [d.message for d in diags]
    assert not metrics.logs_kept
    assert all(not c.messages and not c.trajectory for c in metrics.communities)
    assert [c.message_count for c in metrics.communities] == [len(c.messages) for c in full.communities]
    assert [c.last_row for c in metrics.communities] == [c.trajectory[-1] if c.trajectory else None
                                                         for c in full.communities]
    assert metrics.closest == full.closest and metrics.closest[0][:2] == ("henry", "gilda")
    assert summary_data(metrics) == summary_data(full)
    # without a stream and without kept logs, only the summary is written
    written = write_outputs(metrics, str(tmp_path / "out"), "m.moos", plots=False)
    assert [Path(p).name for p in written] == ["summary.json"]


def test_kept_logs_and_the_online_measures_agree(tmp_path: Path) -> None:
    result: RunResult = _runner(_berta_files(tmp_path), RunOptions(duration=60.0)).run()
    assert result.closest == closest_approaches(result.communities)
    for record in result.communities:
        assert record.message_count == len(record.messages)
        assert record.track.rows() == record.trajectory  # a short run's plot uses every row
