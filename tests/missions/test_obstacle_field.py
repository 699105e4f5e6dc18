"""Mission obstacle_field (missions/obstacle_field): cross a field of five obstacles and come home.

uFldObstacleSim posts the file's obstacles, pObstacleMgr alerts the helm about each one within
15 m, and the helm spawns one BHV_AvoidObstacleV24 per alert. The outcome the real MOOS-IvP 24.8
gives on the same files (oracle-run-mission, warp 10): MISSION = complete after about 216 s, the
avoidance behaviors of ob_1, ob_2, ob_0 and ob_3 spawned and completed in that order, ob_4 never
alerted, closest approaches 6.3, 7.3, 6.0 and 14.6 m (ivpc: 7.6, 7.9, 7.9, 14.5).
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

from ivpc.checker.engine import CheckOptions, check_paths
from ivpc.diagnostics import Severity
from ivpc.runtime import polyops
from ivpc.runtime.runner import CommunityRecord, RunOptions, run_missions

ROOT = Path(__file__).resolve().parents[2]
MISSION = ROOT / "missions" / "obstacle_field"
MIN_UTIL_CPA = 3.0  # the avoidance behavior's min_util_cpa_dist: no heading passing closer has any utility


def obstacles() -> dict[str, polyops.Vertices]:
    found = {}
    for line in (MISSION / "obstacles.txt").read_text().splitlines():
        match = re.match(r"poly = pts=\{([^}]*)\},label=(\S+)", line.strip())
        if match:
            found[match.group(2)] = tuple((float(p.split(",")[0]), float(p.split(",")[1]))
                                          for p in match.group(1).split(":"))
    return found


def posts(record: CommunityRecord, var: str) -> list[tuple[float, object]]:
    return [(m.time, m.value) for m in record.messages if m.var == var]


@pytest.fixture(scope="module")
def field() -> CommunityRecord:
    result, diags = run_missions([str(MISSION / "obstacle_field.moos")], RunOptions())
    assert result is not None, [d.message for d in diags]
    assert result.stop_reason == "every vehicle idle and stopped", result.stop_reason
    return result.community("alpha")


def test_the_mission_checks_clean() -> None:
    diags = check_paths([str(MISSION / "obstacle_field.moos")], CheckOptions()).diagnostics
    assert [str(d) for d in diags if d.severity is not Severity.INFO] == []


def test_it_crosses_the_field_and_comes_home(field: CommunityRecord) -> None:
    assert [v for _, v in posts(field, "MISSION")] == ["complete"]
    assert [index for _, index, _, _ in field.waypoints][:3] == [0, 1, 2]
    finish = field.trajectory[-1]
    assert abs(finish[4]) < 0.05 and math.hypot(finish[1] - 0.0, finish[2] + 10.0) < 8.0  # stopped at home


def test_it_never_enters_an_obstacle_and_keeps_its_distance(field: CommunityRecord) -> None:
    field_obstacles = obstacles()
    closest = {key: min(polyops.range_to(vertices, row[1], row[2]) for row in field.trajectory)
               for key, vertices in field_obstacles.items()}
    # The straight legs run through ob_1 and ob_0 and graze ob_2: without avoidance they would be hit.
    straight = [(35.0 + (120.0 - 35.0) * k / 200, -25.0 + (-135.0 + 25.0) * k / 200) for k in range(201)]
    assert {key for key, vertices in field_obstacles.items() if any(polyops.contains(vertices, x, y) for x, y in straight)} \
        >= {"ob_1", "ob_0"}
    assert all(distance > MIN_UTIL_CPA for distance in closest.values()), closest
    assert min(closest.values()) >= 5.0, closest


def test_one_avoidance_behavior_per_obstacle_met_spawned_then_completed(field: CommunityRecord) -> None:
    events = [str(v) for _, v in posts(field, "IVPHELM_LIFE_EVENT")]
    spawned = [re.search(r"bname=(\w+)", e).group(1) for e in events  # type: ignore[union-attr]
               if "btype=BHV_AvoidObstacleV24" in e and "event=spawn" in e]
    died = [re.search(r"bname=(\w+)", e).group(1) for e in events  # type: ignore[union-attr]
            if "btype=BHV_AvoidObstacleV24" in e and "event=death" in e]
    assert spawned == ["avd_ob_ob_1", "avd_ob_ob_2", "avd_ob_ob_0", "avd_ob_ob_3"]
    assert sorted(died) == sorted(spawned)
    cpas = [str(v).split(",")[0] for _, v in posts(field, "OBSTACLE_CPA")]
    assert cpas == ["ob_1", "ob_2", "ob_0"]
    assert not [v for _, v in posts(field, "BHV_ERROR") if "Obstacle" in str(v) or "OpRegion" in str(v)]


def test_the_speed_cap_and_the_region_hold(field: CommunityRecord) -> None:
    assert max(row[4] for row in field.trajectory) <= 2.05  # the waypoints ask 2.5; BHV_MaxSpeed caps it at 2
    assert not posts(field, "OPREGION_BREACH")
