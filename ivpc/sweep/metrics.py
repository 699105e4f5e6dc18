"""What one run measured, as a flat row of named numbers (docs/sweep.md lists the columns).

Per run: `mission_time` (the simulated time the run ended at) and `stop_reason`. Per vehicle V
(a community with a trajectory): `distance:V` (metres travelled), `waypoints:V` (waypoints
reached), `allstops:V` (times the helm went to an all-stop), `mode_time:V:MODE` (seconds in each
MODE value). Per pair A-B of vehicles: `closest:A-B` (metres), `collisions:A-B` (times their
distance fell below `collision_range`), `near_misses:A-B` (times it fell below `near_miss_range`
without a collision in the same encounter); `closest` / `collisions` / `near_misses` are the
minimum and the totals over every pair. User metrics: `STAT:VAR` (`last`, `min`, `max`, or the
time-weighted `mean` from its first post to the end; every community's posts, or one's with
`STAT:COMMUNITY/VAR`), and `when:NAME`, the first time a condition held in some community (NaN if
never). With a mission evaluator (pMissionEval, ivpc.runtime.evaluation): `grade` (pass/fail),
`passed` (1/0), `evaluated_at`, and each report column `key=number` as `COMMUNITY.key`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from ivpc.ir.condition import Condition
from ivpc.ir.evaluate import holds
from ivpc.runtime.evaluation import run_evaluation
from ivpc.runtime.moosdb import Value
from ivpc.runtime.runner import CommunityRecord, RunResult, pair_distances
from ivpc.sweep.spec import MetricsSection, UserMetric

Row = dict[str, float | str]


def distance_travelled(record: CommunityRecord) -> float:
    total = 0.0
    rows = record.trajectory
    for before, after in zip(rows, rows[1:], strict=False):
        step = math.hypot(after[1] - before[1], after[2] - before[2])
        if math.isfinite(step):
            total += step
    return total


def encounters(distances: Sequence[tuple[float, float]], collision: float, near: float) -> tuple[int, int]:
    """(collisions, near misses) along a distance series: an encounter starts when the distance
    falls below `near` (or `collision`, if larger) and ends when it rises above it again; it is a
    collision when the distance fell below `collision` during it, else a near miss."""
    outer = max(collision, near)
    collisions = near_misses = 0
    inside = False
    hit = False
    for _t, d in distances:
        if d < outer:
            if not inside:
                inside, hit = True, False
            if d < collision:
                hit = True
            continue
        if inside:
            collisions += hit
            near_misses += not hit and near > collision
            inside = False
    if inside:
        collisions += hit
        near_misses += not hit and near > collision
    return collisions, near_misses


def mode_times(record: CommunityRecord, end: float) -> dict[str, float]:
    times: dict[str, float] = {}
    modes = record.modes
    for i, change in enumerate(modes):
        until = modes[i + 1].time if i + 1 < len(modes) else end
        times[change.value] = times.get(change.value, 0.0) + max(0.0, min(until, end) - change.time)
    return times


def _number(value: Value) -> float | None:
    if isinstance(value, float):
        return value
    try:
        number = float(value)
    except ValueError:
        return None
    return number


def user_metric(result: RunResult, metric: UserMetric) -> float:
    """The statistic of a variable's numeric posts (own posts of each community, not bridged copies)."""
    series: list[tuple[float, float]] = []
    for record in result.communities:
        if metric.community is not None and record.name != metric.community:
            continue
        for message in record.messages:
            if message.var == metric.var and message.community == record.name:
                number = _number(message.value)
                if number is not None:
                    series.append((message.time, number))
    if not series:
        return math.nan
    series.sort(key=lambda p: p[0])
    values = [v for _t, v in series]
    if metric.stat == "last":
        return values[-1]
    if metric.stat == "min":
        return min(values)
    if metric.stat == "max":
        return max(values)
    span = result.end_time - series[0][0]
    if span <= 0:
        return values[-1]
    area = 0.0
    for (t0, v0), (t1, _v1) in zip(series, [*series[1:], (result.end_time, 0.0)], strict=True):
        area += v0 * (t1 - t0)
    return area / span


def first_time(result: RunResult, condition: Condition) -> float:
    """The first time `condition` held in some community, replaying each community's posts."""
    best = math.inf
    for record in result.communities:
        values: dict[str, Value] = {}
        if holds(condition, values):
            return 0.0
        for message in record.messages:
            if message.time >= best:
                break
            values[message.var] = message.value
            if holds(condition, values):
                best = message.time
                break
    return best if math.isfinite(best) else math.nan


def measure(result: RunResult, settings: MetricsSection, user: Sequence[UserMetric],
            conditions: Mapping[str, Condition]) -> Row:
    row: Row = {"mission_time": result.end_time, "stop_reason": result.stop_reason}
    vehicles = [r for r in result.communities if r.trajectory]
    for record in vehicles:
        row[f"distance:{record.name}"] = distance_travelled(record)
        row[f"waypoints:{record.name}"] = float(len(record.waypoints))
        row[f"allstops:{record.name}"] = float(sum(1 for a in record.allstops if a.value != "clear"))
        for mode, seconds in sorted(mode_times(record, result.end_time).items()):
            row[f"mode_time:{record.name}:{mode}"] = seconds
    if len(vehicles) > 1:
        closest = math.inf
        collisions = near_misses = 0
        for i, first in enumerate(vehicles):
            for second in vehicles[i + 1:]:
                series = pair_distances(first, second)
                pair = f"{first.name}-{second.name}"
                low = min((d for _t, d in series if math.isfinite(d)), default=math.nan)
                hits, nears = encounters(series, settings.collision_range, settings.near_miss_range)
                row[f"closest:{pair}"] = low
                row[f"collisions:{pair}"] = float(hits)
                row[f"near_misses:{pair}"] = float(nears)
                closest = min(closest, low) if math.isfinite(low) else closest
                collisions += hits
                near_misses += nears
        row["closest"] = closest if math.isfinite(closest) else math.nan
        row["collisions"] = float(collisions)
        row["near_misses"] = float(near_misses)
    evaluation = run_evaluation(result.evaluations)
    if evaluation.grade is not None:
        row["grade"] = evaluation.grade
        row.update(evaluation.metrics)
    for metric in user:
        row[metric.column] = user_metric(result, metric)
    for name, condition in conditions.items():
        row[f"when:{name}"] = first_time(result, condition)
    return row
