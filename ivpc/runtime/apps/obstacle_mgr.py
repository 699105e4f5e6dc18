"""pObstacleMgr: obstacles from given polygons and sensed points, and the alerts that spawn the
helm's obstacle-avoidance behaviors, as an in-process app.

Facts from today's source (`ivp/src/pObstacleMgr/ObstacleManager.cpp`, `lib_obstacles/
Obstacle.cpp`; read, not copied):

* `GIVEN_OBSTACLE = pts={...},label=KEY[,duration=D]` (and `given_obstacle` config lines) make or
  replace the obstacle KEY. With `given_max_duration` > 0 (60 by default) a post without a
  `duration=`, or with a longer one, is refused with a run warning. A given obstacle expires D
  seconds after its last post (never without a duration); a key already used by sensed points is
  refused;
* `<point_var> = x=..,y=..,label=KEY` (or `key=`; TRACKED_FEATURE by default) adds a point to
  obstacle KEY (the newest `max_pts_per_cluster` kept, each for `max_age_per_point` seconds; points
  beyond `ignore_range` from ownship are ignored). The obstacle is the points' convex hull (a
  `lasso` polygon round their mean with `lasso`; an octagon when the hull is degenerate), labelled
  `obmgr_KEY`;
* `OBM_ALERT_REQUEST = name=N,update_var=VAR,alert_range=R` (posted at startup by a spawning
  AvoidObstacle template) turns alerts on: every iteration, each obstacle whose hull changed (or
  that just came within R of ownship, or all of them after a new request) and is within R is posted
  as `VAR = name=N<KEY>#poly=pts={...},label=KEY#id=KEY`; OBM_DIST_TO_OBJ = `KEY,dist` while within
  R (`post_dist_to_polys`); OBM_MIN_DIST_EVER when the closest range to any obstacle falls;
* an obstacle whose points have all aged out, or whose given duration ran out, is dropped:
  `OBM_RESOLVED = KEY` (the behavior of that id completes) and an inactive VIEW_POLYGON;
* OBM_CONNECT = true at startup; the hulls are posted as VIEW_POLYGON when `post_view_polys`.

Ranges are the distances to the nearest edge (also from inside, as today's `dist_to_poly`).
Not modelled: `general_alert`, `mailflag`, `new_obs_flag` macros, the disable/enable/expunge
variables (BHV_ABLE_FILTER), `vsource`.
"""

from __future__ import annotations

import random
from dataclasses import dataclass, field

from ivpc import geometry
from ivpc.geometry import GeoOrigin
from ivpc.ir.condition import atof
from ivpc.ir.models import ProcessConfig
from ivpc.ir.values import Invalid, helm_is_number, key_value_fields, strip_quotes
from ivpc.runtime import polyops
from ivpc.runtime.apps.base import ConfigProblem, ConfigReader, SimApp
from ivpc.runtime.moosdb import Message
from ivpc.schemas.apps import OBSTACLE_MGR

LASSO_SNAP = 0.01


@dataclass(frozen=True)
class ObstacleMgrConfig:
    point_var: str = "TRACKED_FEATURE"
    given: tuple[str, ...] = ()
    alert_range: float = 20.0
    ignore_range: float = -1.0
    max_points: int = 20
    max_age: float = 20.0
    post_dist: str = "close"
    post_view_polys: bool = True
    color: str = "blue"
    given_max_duration: float = 60.0
    lasso: bool = False
    lasso_points: int = 6
    lasso_radius: float = 5.0
    app_tick: float = 4.0


@dataclass
class Obstacle:
    """One obstacle: its points (sensed) or none (given), its polygon and bookkeeping."""

    points: list[tuple[float, float, float]] = field(default_factory=list)  # x, y, time received
    polygon: polyops.Vertices = ()
    label: str = ""
    spec: str = ""
    duration: float = -1.0
    stamp: float = 0.0
    changed: bool = False
    range: float = 0.0

    @property
    def given(self) -> bool:
        return not self.points and bool(self.polygon)

    def set_polygon(self, vertices: polyops.Vertices, label: str) -> None:
        """Replace the polygon; a polygon equal to the old one to 0.1 m is no change."""
        spec = ":".join(f"{x:.1f},{y:.1f}" for x, y in vertices) + label
        if spec == self.spec:
            return
        self.polygon, self.label, self.spec = vertices, label, spec
        self.changed = True


def _pts(vertices: polyops.Vertices, digits: int) -> str:
    return "pts={" + ":".join(f"{_num(x, digits)},{_num(y, digits)}" for x, y in vertices) + "}"


def _num(value: float, digits: int) -> str:
    text = f"{value:.{digits}f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


class ObstacleMgr(SimApp):
    def __init__(self, name: str, config: ObstacleMgrConfig) -> None:
        super().__init__(name, config.app_tick)
        self.config = config
        self.obstacles: dict[str, Obstacle] = {}
        self.nav_x = 0.0
        self.nav_y = 0.0
        self.alert_var = ""
        self.alert_name = ""
        self.alert_range = config.alert_range
        self.min_dist_ever = -1.0
        self.alerts_posted = 0
        self.resolved: list[str] = []
        self.warnings: list[str] = []

    def on_startup(self) -> None:
        for var in (self.config.point_var, "NAV_X", "NAV_Y", "GIVEN_OBSTACLE", "OBM_ALERT_REQUEST"):
            self.register(var)
        for text in self.config.given:
            self._given(text, mail=False)
        self.notify("OBM_CONNECT", "true")

    # --- mail -----------------------------------------------------------------------------------

    def on_new_mail(self, mail: list[Message]) -> None:
        for message in mail:
            value = message.value
            if message.var == self.config.point_var and isinstance(value, str):
                self._point(value)
            elif message.var == "NAV_X" and isinstance(value, float):
                self.nav_x = value
            elif message.var == "NAV_Y" and isinstance(value, float):
                self.nav_y = value
            elif message.var == "GIVEN_OBSTACLE" and isinstance(value, str):
                self._given(value, mail=True)
            elif message.var == "OBM_ALERT_REQUEST" and isinstance(value, str):
                self._alert_request(value)

    def _warn(self, text: str) -> None:
        self.warnings.append(text)
        self.notify("OBM_WARNING", text)

    def _given(self, text: str, *, mail: bool) -> None:
        polygon = geometry.parse_polygon(text)
        if isinstance(polygon, Invalid):
            self._warn(f"Bad given obstacle: {text[:80]}")
            return
        fields = key_value_fields(strip_quotes(text))
        duration_text = fields.get("duration", "")
        duration = float(duration_text) if helm_is_number(duration_text) else -1.0
        if mail and self.config.given_max_duration > 0:
            if not duration_text:
                self._warn("Incoming GIVEN_OBSTACLE has missing duration")
                return
            if duration > self.config.given_max_duration:
                self._warn("Incoming GIVEN_OBSTACLE has duration exceeding max duration")
                return
        key = polygon.value.label or ""
        known = self.obstacles.get(key)
        if known is not None and not known.given:
            self._warn("Reject given obst: already known as data obstacle")
            return
        obstacle = self.obstacles.setdefault(key, Obstacle())
        obstacle.set_polygon(polygon.value.vertices, key)
        obstacle.duration = duration
        obstacle.stamp = self.now()
        obstacle.changed = True

    def _point(self, text: str) -> None:
        fields = key_value_fields(strip_quotes(text))
        x, y = fields.get("x", ""), fields.get("y", "")
        key = fields.get("key") or fields.get("label") or ""
        if not x or not y or not key:
            self._warn(f"Invalid point:{text}")
            return
        px, py = atof(x), atof(y)
        if self.config.ignore_range > 0 and ((px - self.nav_x) ** 2 + (py - self.nav_y) ** 2) ** 0.5 > \
                self.config.ignore_range:
            return
        obstacle = self.obstacles.setdefault(key, Obstacle())
        obstacle.points.insert(0, (px, py, self.now()))
        del obstacle.points[self.config.max_points:]
        obstacle.duration = 0.0
        obstacle.changed = True

    def _alert_request(self, text: str) -> None:
        fields: dict[str, str] = {}
        for part in strip_quotes(text).split(","):
            key, _, value = (p.strip() for p in part.partition("="))
            if key.lower() not in ("name", "update_var", "alert_range"):
                return
            fields[key.lower()] = value
        name, var, rng = fields.get("name", ""), fields.get("update_var", ""), fields.get("alert_range", "")
        if not name or not var or not helm_is_number(rng) or float(rng) <= 0:
            return
        self.alert_name, self.alert_var, self.alert_range = name, var, float(rng)
        for obstacle in self.obstacles.values():
            obstacle.changed = True

    # --- per tick -------------------------------------------------------------------------------

    def iterate(self) -> None:
        self._forget_old()
        self._update_hulls()
        self._update_ranges()
        self._post_alerts()

    def _forget_old(self) -> None:
        now = self.now()
        gone: list[str] = []
        for key, obstacle in self.obstacles.items():
            if not obstacle.points:
                if obstacle.duration >= 0 and now - obstacle.stamp > obstacle.duration:
                    gone.append(key)
                continue
            kept = [p for p in obstacle.points if now - p[2] <= self.config.max_age]
            if len(kept) != len(obstacle.points):
                obstacle.points = kept
                obstacle.changed = True
            if not kept:
                gone.append(key)
        for key in sorted(gone):
            obstacle = self.obstacles.pop(key)
            if self.config.post_view_polys and obstacle.polygon:
                self.notify("VIEW_POLYGON", f"{_pts(obstacle.polygon, 2)},label={obstacle.label},active=false")
            self.notify("OBM_RESOLVED", key)
            self.resolved.append(key)

    def _update_hulls(self) -> None:
        for key, obstacle in sorted(self.obstacles.items()):
            if not obstacle.points or not obstacle.changed:
                continue
            points = [(x, y) for x, y, _ in obstacle.points]
            if self.config.lasso:
                cx = sum(p[0] for p in points) / len(points)
                cy = sum(p[1] for p in points) / len(points)
                hull = tuple((round(x / LASSO_SNAP) * LASSO_SNAP, round(y / LASSO_SNAP) * LASSO_SNAP)
                             for x, y in polyops.radial(round(cx, 2), round(cy, 2), self.config.lasso_radius,
                                                        self.config.lasso_points))
            else:
                hull = polyops.convex_hull(points)
            if len(hull) < 3:
                self._warn(f"hull failure - Placeholder needed {len(hull)}")
                hull = self._placeholder(points)
            obstacle.set_polygon(hull, f"obmgr_{key}")
            if self.config.post_view_polys:
                color = self.config.color
                self.notify("VIEW_POLYGON", f"{_pts(hull, 5)},label=obmgr_{key},edge_color={color},"
                                            f"vertex_color={color},fill_color={color},fill_transparency=0.15")

    @staticmethod
    def _placeholder(points: list[tuple[float, float]]) -> polyops.Vertices:
        cx = sum(p[0] for p in points) / len(points)
        cy = sum(p[1] for p in points) / len(points)
        radius = max(0.5, max(((x - cx) ** 2 + (y - cy) ** 2) ** 0.5 for x, y in points))
        return polyops.radial(cx, cy, radius, 8)

    def _update_ranges(self) -> None:
        for obstacle in self.obstacles.values():
            if not obstacle.polygon:
                continue
            distance = polyops.dist_to_poly(obstacle.polygon, self.nav_x, self.nav_y)
            if self.min_dist_ever < 0 or distance < self.min_dist_ever:
                self.min_dist_ever = distance
                self.notify("OBM_MIN_DIST_EVER", distance)
            if obstacle.range > self.alert_range >= distance:
                obstacle.changed = True
            obstacle.range = distance

    def _post_alerts(self) -> None:
        if not self.alert_var:
            return
        for key, obstacle in sorted(self.obstacles.items()):
            if len(obstacle.polygon) < 3:
                continue
            distance = polyops.dist_to_poly(obstacle.polygon, self.nav_x, self.nav_y)
            close = distance <= self.alert_range
            if self.config.post_dist == "true" or (self.config.post_dist == "close" and close):
                self.notify("OBM_DIST_TO_OBJ", f"{key.upper()},{distance:.1f}")
            if not obstacle.changed:
                continue
            obstacle.changed = False
            if close:
                self.alerts_posted += 1
                self.notify(self.alert_var, f"name={self.alert_name}{key}#poly={_pts(obstacle.polygon, 5)},label={key}"
                                            f"#id={key}")


def build_obstacle_mgr(block: ProcessConfig, community: str, rng: random.Random, *,
                       origin: GeoOrigin | None = None) -> ObstacleMgr | list[ConfigProblem]:
    r = ConfigReader(block, OBSTACLE_MGR)
    ignore_range = r.value("ignore_range")
    config = ObstacleMgrConfig(
        point_var=r.text("point_var").strip() or "TRACKED_FEATURE",
        given=tuple(p.value for p in r.all("given_obstacle")),
        alert_range=r.number("alert_range"),
        ignore_range=float(ignore_range) if isinstance(ignore_range, int | float) else -1.0,
        max_points=int(r.number("max_pts_per_cluster")),
        max_age=r.number("max_age_per_point"),
        post_dist=r.text("post_dist_to_polys").strip().lower(),
        post_view_polys=r.flag("post_view_polys"),
        color=r.text("obstacles_color").strip() or "blue",
        given_max_duration=r.number("given_max_duration"),  # -1 for `off`
        lasso=r.flag("lasso"),
        lasso_points=max(3, int(r.number("lasso_points"))),
        lasso_radius=r.number("lasso_radius"),
        app_tick=r.app_tick(),
    )
    app = ObstacleMgr(block.app, config)
    app.config_problems = r.problems
    return app
