"""pObstacleMgr and uFldObstacleSim: given obstacles, sensed points and their hulls, the alerts the
helm's AvoidObstacleV24 templates ask for, expiry and resolution, the obstacle file."""

from __future__ import annotations

import math
from pathlib import Path

from app_helpers import block_from, build, problems_of

from ivpc.runtime import polyops
from ivpc.runtime.apps.obstacle_mgr import ObstacleMgr
from ivpc.runtime.apps.obstacle_sim import ObstacleSim, build_obstacle_sim
from ivpc.runtime.moosdb import Message, MoosApp, Scheduler

SQUARE = "pts={40,-5:50,-5:50,5:40,5},label=ob_1"
REQUEST = "name=avd_,update_var=OBSTACLE_ALERT,alert_range=20"


class Script(MoosApp):
    """Ownship moving east along y=0 at `speed` from x0; timed posts (t, var, value)."""

    def __init__(self, posts: list[tuple[float, str, str]], x0: float = 0.0, speed: float = 2.0) -> None:
        super().__init__("script", 4.0)
        self.posts = sorted(posts)
        self.x0 = x0
        self.speed = speed

    def iterate(self) -> None:
        t = self.now()
        self.notify("NAV_X", self.x0 + self.speed * t)
        self.notify("NAV_Y", 0.0)
        while self.posts and self.posts[0][0] <= t:
            _, var, value = self.posts.pop(0)
            self.notify(var, value)


def run(body: str, posts: list[tuple[float, str, str]], until: float, **kwargs: float) -> tuple[ObstacleMgr, list[Message]]:
    sched = Scheduler()
    sched.add(Script(posts, **kwargs))
    mgr = build("pObstacleMgr", body)
    assert isinstance(mgr, ObstacleMgr)
    sched.add(mgr)
    seen: list[Message] = []
    sched.db.observers.append(lambda m: seen.append(m) if m.source == "pObstacleMgr" else None)
    sched.run_until(until)
    return mgr, seen


def values(seen: list[Message], var: str) -> list[tuple[float, object]]:
    return [(m.time, m.value) for m in seen if m.var == var]


def test_a_given_obstacle_is_alerted_once_ownship_is_within_the_requested_range() -> None:
    mgr, seen = run("given_max_duration = off", [(0.0, "OBM_ALERT_REQUEST", REQUEST), (0.0, "GIVEN_OBSTACLE", SQUARE)],
                    until=15.0)
    alerts = values(seen, "OBSTACLE_ALERT")
    # Ownship at 2t: the square's west edge (x=40) is within 20 m from t = 10 on.
    assert alerts == [(10.0, "name=avd_ob_1#poly=pts={40,-5:50,-5:50,5:40,5},label=ob_1#id=ob_1")]
    assert values(seen, "OBM_CONNECT") == [(0.0, "true")]
    dists = values(seen, "OBM_DIST_TO_OBJ")
    assert dists[0] == (10.0, "OB_1,20.0") and dists[-1][1] == "OB_1,10.0"


def test_no_alert_before_a_request_and_all_obstacles_again_after_one() -> None:
    _, seen = run("given_max_duration = off", [(0.0, "GIVEN_OBSTACLE", SQUARE), (15.0, "OBM_ALERT_REQUEST", REQUEST)],
                  x0=30.0, until=16.0)
    assert [t for t, _ in values(seen, "OBSTACLE_ALERT")] == [15.0]


def test_given_obstacles_need_a_short_enough_duration_and_expire() -> None:
    mgr, seen = run("", [(0.0, "OBM_ALERT_REQUEST", REQUEST), (0.0, "GIVEN_OBSTACLE", SQUARE),
                         (1.0, "GIVEN_OBSTACLE", SQUARE + ",duration=90"),
                         (2.0, "GIVEN_OBSTACLE", SQUARE + ",duration=5")], x0=40.0, until=9.0)
    assert mgr.warnings[:2] == ["Incoming GIVEN_OBSTACLE has missing duration",
                                "Incoming GIVEN_OBSTACLE has duration exceeding max duration"]
    assert [t for t, _ in values(seen, "OBSTACLE_ALERT")] == [2.0]
    assert values(seen, "OBM_RESOLVED") == [(7.25, "ob_1")]  # 5 s after its last post, at the next tick
    assert "ob_1" not in mgr.obstacles


def test_sensed_points_make_a_hull_that_ages_out() -> None:
    points = [(0.0, "TRACKED_FEATURE", f"x={x},y={y},label=rock") for x, y in ((20, 0), (24, 2), (22, 5), (22, 2))]
    mgr, seen = run("max_age_per_point = 10", [(0.0, "OBM_ALERT_REQUEST", REQUEST), *points], speed=0.0, until=12.0)
    [(when, alert)] = values(seen, "OBSTACLE_ALERT")
    assert when == 0.0 and alert.startswith("name=avd_rock#poly=pts={")  # type: ignore[union-attr]
    hull = [p for p in values(seen, "VIEW_POLYGON") if "label=obmgr_rock" in str(p[1])]
    assert hull and "22,2" not in str(hull[0][1])  # the inside point is not a vertex
    assert values(seen, "OBM_RESOLVED") == [(10.25, "rock")]


def test_two_points_give_a_placeholder_octagon_and_a_warning() -> None:
    points = [(0.0, "TRACKED_FEATURE", "x=20,y=0,key=pair"), (0.0, "TRACKED_FEATURE", "x=22,y=0,key=pair")]
    mgr, _ = run("", [(0.0, "OBM_ALERT_REQUEST", REQUEST), *points], speed=0.0, until=1.0)
    assert len(mgr.obstacles["pair"].polygon) == 8
    assert any("hull failure" in w for w in mgr.warnings)


def test_bad_points_and_bad_configuration_values() -> None:
    mgr, _ = run("", [(0.0, "TRACKED_FEATURE", "x=3,label=nope")], speed=0.0, until=1.0)
    assert mgr.warnings == ["Invalid point:x=3,label=nope"]
    assert problems_of("pObstacleMgr", "alert_range = far\npost_dist_to_polys = sometimes")


FIELD = """// a test field
region    = pts={0,0:100,0:100,-100:0,-100}
min_range = 5
min_size  = 4
max_size  = 8
poly = pts={20,-20:30,-20:30,-30:20,-30},label=ob_a
poly = pts={60,-60:70,-60:70,-70:60,-70},label=ob_b
"""


def sim(tmp_path: Path, body: str) -> ObstacleSim:
    (tmp_path / "field.txt").write_text(FIELD)
    block = block_from("uFldObstacleSim", f"obstacle_file = field.txt\n{body}")
    block = block.model_copy(update={"span": block.span.model_copy(update={"file": str(tmp_path / "m.moos")})})
    import random

    app = build_obstacle_sim(block, "shoreside", random.Random(3))
    assert isinstance(app, ObstacleSim)
    return app


def test_the_simulator_posts_the_file_on_each_refresh_with_durations(tmp_path: Path) -> None:
    app = sim(tmp_path, "min_duration = 40\nmax_duration = 50\nrefresh_interval = 20")
    sched = Scheduler()
    sched.add(app)
    seen: list[Message] = []
    sched.db.observers.append(seen.append)
    sched.run_until(45.0)
    given = [m for m in seen if m.var == "GIVEN_OBSTACLE"]
    assert sorted({m.time for m in given}) == [0.0, 20.25, 40.5]  # more than 20 s apart, at 4 Hz ticks
    durations = {str(m.value).split("duration=")[1] for m in given}
    assert len(durations) == 2 and all(40 <= float(d) <= 50 for d in durations)  # one per obstacle, kept
    assert len([m for m in seen if m.var == "KNOWN_OBSTACLE"]) == len(given)
    assert app.config_problems == []


def test_without_a_refresh_interval_only_a_vehicle_or_the_viewer_triggers_a_refresh(tmp_path: Path) -> None:
    app = sim(tmp_path, "")
    sched = Scheduler()
    sched.add(app)

    class Poster(MoosApp):
        def iterate(self) -> None:
            if self.now() == 5.0:
                self.notify("NODE_REPORT", "NAME=abe,X=0,Y=0,SPD=0,HDG=0")
                self.notify("OBM_CONNECT", "true")  # handled by today's code but never registered

    sched.add(Poster("poster", 1.0))
    seen: list[Message] = []
    sched.db.observers.append(seen.append)
    sched.run_until(10.0)
    assert sorted({m.time for m in seen if m.var == "GIVEN_OBSTACLE"}) == [5.25]  # the report's next tick


def test_points_mode_posts_points_on_the_near_side_of_nearby_obstacles(tmp_path: Path) -> None:
    app = sim(tmp_path, "post_points = true\nrate_points = 3\nsensor_range = 30")
    sched = Scheduler()
    sched.add(app)

    class Vehicle(MoosApp):
        def iterate(self) -> None:
            self.notify("NODE_REPORT", "NAME=abe,X=0,Y=-25,SPD=0,HDG=0")

    sched.add(Vehicle("vehicle", 1.0))
    seen: list[Message] = []
    sched.db.observers.append(seen.append)
    sched.run_until(3.0)
    points = [str(m.value) for m in seen if m.var == "TRACKED_FEATURE_ABE"]
    assert points and all("key=ob_a" in p for p in points)  # ob_b is 60 m away
    square = ((20.0, -20.0), (30.0, -20.0), (30.0, -30.0), (20.0, -30.0))
    for p in points:
        fields = dict(kv.split("=") for kv in p.split(","))
        x, y = float(fields["x"]), float(fields["y"])
        assert polyops.dist_to_poly(square, x, y) < 1e-6 and math.isclose(x, 20.0, abs_tol=1e-6)  # the west side
    assert not [m for m in seen if m.var == "GIVEN_OBSTACLE"]  # points mode: no ground truth to vehicles


def test_a_missing_file_and_a_file_without_sizes(tmp_path: Path) -> None:
    missing = problems_of("uFldObstacleSim", "obstacle_file = /no/such/file.txt")
    assert missing and "Error reading" in missing[0].message
    (tmp_path / "bare.txt").write_text("poly = pts={0,0:10,0:10,10},label=t\n")
    block = block_from("uFldObstacleSim", "obstacle_file = bare.txt")
    block = block.model_copy(update={"span": block.span.model_copy(update={"file": str(tmp_path / "m.moos")})})
    import random

    app = build_obstacle_sim(block, "shoreside", random.Random(1))
    assert isinstance(app, ObstacleSim) and len(app.config.obstacles) == 1
    assert "Unset or non-positive min_poly_size" in app.config_problems[0].message
