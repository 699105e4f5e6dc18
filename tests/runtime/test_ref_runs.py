"""`ivpc run` against the real helm's runs of the distribution's Alpha and Charlie missions
(../shared/ref-runs: the mission files as the distribution has them, the pokes and the stop of
each run in its run.md, the real vehicle's trajectory and events).

Each mission is run as its reference was made: the pokes of its run.md table at their mission
times (t = 0 at DEPLOY), after the helm has been running for as long as the real one had (its
HELM_VAR_INIT posts in events.csv) and so that its first iteration after DEPLOY comes as late as
the real one's did (events.csv: 0.42 s in Alpha, 0.25 s in Charlie); for as long as the reference
lasts. Our position is interpolated at every reference instant and the distance taken, and the
time of the end event named in run.md is compared. The tolerance is ref-runs/README.md's: 3 m at
every instant, 2% on the end event's time. The measured numbers are recorded as test properties
(`--junitxml`) and printed: `pytest -s tests/runtime/test_ref_runs.py` gives the numbers of
docs/run.md.
"""

from __future__ import annotations

import bisect
import csv
import math
import re
from collections.abc import Callable
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import pytest
from conftest import shared_path

from ivpc.runtime.runner import Poke, RunOptions, run_missions, typed_value

TOLERANCE_M = 3.0
TOLERANCE_END = 0.02


@dataclass(frozen=True)
class RefRun:
    folder: str
    moos: str
    community: str
    end_var: str  # the end event of run.md: the first helm post of end_var = end_value
    end_value: str


RUNS = {
    "alpha": RefRun("s1_alpha", "alpha.moos", "alpha", "MISSION", "complete"),
    "charlie": RefRun("s3_charlie", "charlie.moos", "charlie", "STATION_KEEP", "true"),
}


@dataclass(frozen=True)
class Comparison:
    instants: int
    max_m: float
    max_t: float
    p95_m: float
    mean_m: float
    end_ref: float
    end_run: float | None

    @property
    def end_error(self) -> float:
        return math.inf if self.end_run is None else abs(self.end_run - self.end_ref) / self.end_ref

    def line(self, name: str) -> str:
        end = "never" if self.end_run is None else f"{self.end_run:.2f}"
        return (f"{name}: {self.instants} instants, max {self.max_m:.2f} m at t={self.max_t:.1f}, p95 "
                f"{self.p95_m:.2f} m, mean {self.mean_m:.2f} m; end event at {end} (ref {self.end_ref:.2f}, "
                f"{100 * self.end_error:.2f}%)")


def ref_pokes(run_md: Path) -> tuple[Poke, ...]:
    """The rows `| t | variable | value |` of run.md's pokes table, in order."""
    rows = re.findall(r"^\|\s*(-?[0-9.]+)\s*\|\s*([A-Za-z_][A-Za-z0-9_]*)\s*\|\s*(.*?)\s*\|\s*$",
                      run_md.read_text(), flags=re.MULTILINE)
    return tuple(Poke(max(float(t), 0.0), var, typed_value(value)) for t, var, value in rows)


def ref_rows(path: Path) -> list[tuple[float, float, float]]:
    with open(path, newline="") as f:
        return [(float(r["t"]), float(r["x"]), float(r["y"])) for r in csv.DictReader(f)]


def ref_event_time(path: Path, var: str, value: str) -> float:
    with open(path, newline="") as f:
        return next(float(r["t"]) for r in csv.DictReader(f) if r["variable"] == var and r["value"] == value
                    and r["source"].startswith("pHelmIvP"))


def ref_helm_times(path: Path) -> tuple[float, float]:
    """(the helm's first post, before DEPLOY; its first post after DEPLOY) in events.csv."""
    with open(path, newline="") as f:
        helm = [float(r["t"]) for r in csv.DictReader(f) if r["source"].startswith("pHelmIvP")]
    return helm[0], next(t for t in helm if t > 0)


def helm_period(moos: Path) -> float:
    block = re.search(r"ProcessConfig\s*=\s*pHelmIvP\s*\{(.*?)\}", moos.read_text(), flags=re.DOTALL)
    tick = re.search(r"^\s*AppTick\s*=\s*([0-9.]+)", block.group(1) if block else "", flags=re.MULTILINE)
    return 1.0 / float(tick.group(1)) if tick else 0.25


def start_lead(helm_start: float, first_iteration: float, period: float) -> float:
    """When to post DEPLOY in our run: at least as long after the helm's start (our t = 0) as in
    the reference, and `first_iteration` before one of our helm's iterations (every `period`)."""
    return period * math.ceil((first_iteration - helm_start) / period - 1e-9) - first_iteration


def compare(ref: list[tuple[float, float, float]], run: list[tuple[float, float, float]], end_ref: float,
            end_run: float | None, until: float | None = None) -> Comparison:
    """Our position interpolated at every reference instant 0 <= t <= until (default: both end)."""
    times = [r[0] for r in run]
    last = min(ref[-1][0], run[-1][0]) if until is None else until
    distances: list[tuple[float, float]] = []
    for t, x, y in ref:
        if t < 0 or t > last:
            continue
        i = bisect.bisect_left(times, t)
        if i == 0 or i >= len(run):
            continue
        (t1, x1, y1), (t2, x2, y2) = run[i - 1], run[i]
        f = (t - t1) / (t2 - t1) if t2 > t1 else 0.0
        distances.append((math.hypot(x - (x1 + f * (x2 - x1)), y - (y1 + f * (y2 - y1))), t))
    ordered = sorted(d for d, _ in distances)
    worst = max(distances)
    return Comparison(len(distances), worst[0], worst[1], ordered[int(0.95 * (len(ordered) - 1))],
                      sum(ordered) / len(ordered), end_ref, end_run)


def run_like_the_reference(name: str, lead: float | None = None) -> tuple[Comparison, Comparison]:
    """(the whole reference run, the reference run up to its end event) for one mission; `lead`:
    post DEPLOY this long after our helm's start (default: `start_lead` of the reference)."""
    spec = RUNS[name]
    folder = shared_path("ref-runs", spec.folder)
    moos = folder / "mission" / spec.moos
    ref = ref_rows(folder / "trajectory.csv")
    end_ref = ref_event_time(folder / "events.csv", spec.end_var, spec.end_value)
    if lead is None:
        lead = start_lead(*ref_helm_times(folder / "events.csv"), helm_period(moos))
    pokes = tuple(Poke(lead + p.time, p.var, p.value) for p in ref_pokes(folder / "run.md"))
    options = RunOptions(duration=lead + ref[-1][0], pokes=pokes, default_pokes=False)
    result, diags = run_missions([str(moos)], options)
    assert result is not None, [d.message for d in diags]
    record = result.community(spec.community)
    run = [(r[0] - lead, r[1], r[2]) for r in record.trajectory]
    end_run = next((m.time - lead for m in record.messages if m.var == spec.end_var
                    and str(m.value) == spec.end_value and m.source == "pHelmIvP"), None)
    return compare(ref, run, end_ref, end_run), compare(ref, run, end_ref, end_run, until=end_ref)


measured = cache(run_like_the_reference)


def _report(record_property: Callable[[str, object], None], name: str, comparison: Comparison) -> None:
    record_property(f"{name}_max_deviation_m", round(comparison.max_m, 3))
    record_property(f"{name}_end_event_error", round(comparison.end_error, 5))
    print(comparison.line(name))


def test_the_pokes_of_run_md_are_read() -> None:
    pokes = ref_pokes(shared_path("ref-runs", "s3_charlie", "run.md"))
    assert [(p.time, p.var, p.value) for p in pokes][:2] == [(0.0, "MOOS_MANUAL_OVERRIDE", "false"),
                                                            (0.0, "DEPLOY", "true")]
    assert [p.var for p in pokes if p.time > 400] == ["STATION_KEEP", "LOITER", "RETURN", "RETURN",
                                                      "STATION_KEEP", "REF_POKES_DONE"]


@pytest.mark.parametrize("name", sorted(RUNS))
def test_the_end_event_comes_within_2_percent_and_the_track_within_3_m_until_then(
    name: str, record_property: Callable[[str, object], None]
) -> None:
    whole, until_end = measured(name)
    _report(record_property, name, whole)
    record_property(f"{name}_max_deviation_until_end_event_m", round(until_end.max_m, 3))
    print(until_end.line(f"{name} (until the end event)"))
    assert whole.end_run is not None, f"{name}: {RUNS[name].end_var}={RUNS[name].end_value} was never posted"
    assert whole.end_error <= TOLERANCE_END, whole.line(name)
    assert until_end.max_m <= TOLERANCE_M, until_end.line(name)


@pytest.mark.parametrize("name", sorted(RUNS))
def test_the_whole_run_stays_within_3_m(name: str, record_property: Callable[[str, object], None]) -> None:
    whole, _ = measured(name)
    _report(record_property, name, whole)
    assert whole.max_m <= TOLERANCE_M, whole.line(name)

