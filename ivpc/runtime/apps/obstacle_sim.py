"""uFldObstacleSim: a field of obstacles from a file, posted as ground truth or as sensed points.

Facts from today's source (`ivp/src/uFldObstacleSim/ObstacleSim.cpp`; read, not copied):

* `obstacle_file` lines `poly = <polygon>` (convex; `label=` is the key) are the obstacles;
  `region`, `min_range`, `min_size` and `max_size` describe the field for resets (a missing one is a
  configuration warning); `//` lines are comments. A polygon that is not convex stops the reading;
* the obstacles are posted on a refresh: after a PMV_CONNECT, after the first NODE_REPORT of each
  vehicle, and every `refresh_interval` seconds (at the first iteration too) when it is set; a
  refresh posts each obstacle as VIEW_POLYGON (with `post_visuals`; the region too with
  `draw_region`), KNOWN_OBSTACLE (ground truth) and, unless `post_points`, GIVEN_OBSTACLE =
  `pts={...},label=KEY[,duration=D]`. With `max_duration` > 0 each obstacle has a random duration
  in [max(min_duration, 0), max_duration], drawn once at startup (from the run's seed);
* with `post_points`, every iteration and for each vehicle heard from (NODE_REPORT), each obstacle
  within `sensor_range` gives `rate_points` points on its side facing the vehicle, posted as
  `TRACKED_FEATURE_<VNAME> = x=..,y=..,key=KEY` (and VIEW_POINT with `post_visuals`);
* OBM_CONNECT is handled but never registered for in today's code: it does not cause a refresh.

Not simulated: field resets (`reset_interval`, UFOS_RESET), UFOS_POINT_SIZE.
"""

from __future__ import annotations

import math
import os
import random
from dataclasses import dataclass

from ivpc import geometry
from ivpc.geometry import GeoOrigin
from ivpc.ir.models import ProcessConfig
from ivpc.ir.values import Invalid
from ivpc.runtime import polyops
from ivpc.runtime.apps.base import ConfigProblem, ConfigReader, SimApp
from ivpc.runtime.apps.node_reporter import parse_node_report
from ivpc.runtime.moosdb import Message
from ivpc.schemas.apps import OBSTACLE_SIM


@dataclass(frozen=True)
class SimObstacle:
    vertices: polyops.Vertices
    label: str
    duration: float = -1.0


@dataclass(frozen=True)
class ObstacleSimConfig:
    obstacles: tuple[SimObstacle, ...] = ()
    region: polyops.Vertices = ()
    post_points: bool = False
    rate_points: int = 5
    sensor_range: float = 50.0
    refresh_interval: float = -1.0
    post_visuals: bool = True
    draw_region: bool = True
    poly_colors: str = ""
    app_tick: float = 4.0


def _pts(vertices: polyops.Vertices) -> str:
    return "pts={" + ":".join(f"{_num(x)},{_num(y)}" for x, y in vertices) + "}"


def _num(value: float) -> str:
    text = f"{value:.2f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


class ObstacleSim(SimApp):
    def __init__(self, name: str, config: ObstacleSimConfig, rng: random.Random) -> None:
        super().__init__(name, config.app_tick)
        self.config = config
        self.rng = rng
        self.vehicles: dict[str, tuple[float, float]] = {}
        self.refresh_needed = False
        self.refreshed_at: float | None = None
        self.refreshes = 0

    def on_startup(self) -> None:
        for var in ("PMV_CONNECT", "VEHICLE_CONNECT", "UFOS_RESET", "UFOS_POINT_SIZE", "NODE_REPORT"):
            self.register(var)

    def on_new_mail(self, mail: list[Message]) -> None:
        for message in mail:
            if message.var == "PMV_CONNECT":
                self.refresh_needed = True
            elif message.var == "NODE_REPORT" and isinstance(message.value, str):
                record = parse_node_report(message.value)
                if record is None or record.x is None or record.y is None:
                    self.notify("UFOS_WARNING", f"Bad Mail: NODE_REPORT {message.value[:60]}")
                    continue
                if record.name not in self.vehicles:
                    self.refresh_needed = True  # a vehicle's first report is also a query
                self.vehicles[record.name] = (record.x, record.y)

    def iterate(self) -> None:
        now = self.now()
        interval = self.config.refresh_interval
        if interval > 0 and (self.refreshed_at is None or now - self.refreshed_at > interval):
            self.refresh_needed = True
        if self.config.post_points:
            self._post_points()
        if self.refresh_needed:
            self._refresh(now)

    def _refresh(self, now: float) -> None:
        for obstacle in self.config.obstacles:
            spec = f"{_pts(obstacle.vertices)},label={obstacle.label}"
            if self.config.post_visuals:
                self.notify("VIEW_POLYGON", spec + self.config.poly_colors)
            if obstacle.duration >= 0:
                spec += f",duration={_num(obstacle.duration)}"
            self.notify("KNOWN_OBSTACLE", spec)
            if not self.config.post_points:
                self.notify("GIVEN_OBSTACLE", spec)
        if self.config.post_visuals and self.config.draw_region and len(self.config.region) >= 3:
            self.notify("VIEW_POLYGON", f"{_pts(self.config.region)},label=obs_region")
        self.refresh_needed = False
        self.refreshed_at = now
        self.refreshes += 1

    def _post_points(self) -> None:
        for name, (x, y) in sorted(self.vehicles.items()):
            for obstacle in self.config.obstacles:
                if polyops.range_to(obstacle.vertices, x, y) > self.config.sensor_range:
                    continue
                for _ in range(self.config.rate_points):
                    point = self._point_facing(obstacle.vertices, x, y)
                    if point is None:
                        continue
                    msg = f"x={_num(point[0])},y={_num(point[1])},key={obstacle.label}"
                    self.notify(f"TRACKED_FEATURE_{name.upper()}", msg)
                    if self.config.post_visuals:
                        self.notify("VIEW_POINT", f"{msg},label={name}:{obstacle.label},duration=10")

    def _point_facing(self, vertices: polyops.Vertices, x: float, y: float) -> tuple[float, float] | None:
        """A point where a random whole-degree bearing within the obstacle's span meets it."""
        span = polyops.bearing_span(x, y, vertices)
        if span is None:
            return None
        low, high, _wraps = span
        choices = int(polyops.angle360(high - low) + 1)
        heading = polyops.angle360(low + self.rng.randrange(max(choices, 1)))
        distance = polyops.ray_distance(vertices, x, y, heading)
        if distance < 0:
            return None
        return polyops.project(x, y, heading, distance)


def read_obstacle_file(path: str) -> tuple[list[SimObstacle], polyops.Vertices, list[str]]:
    """The obstacles and the region of an obstacle file, and what is wrong with it (warnings)."""
    try:
        with open(path, encoding="utf-8", errors="replace") as f:
            lines = f.read().splitlines()
    except OSError as exc:
        return [], (), [f"Error reading: {path} ({exc.strerror})"]
    obstacles: list[SimObstacle] = []
    region: polyops.Vertices = ()
    sizes: dict[str, float] = {}
    problems: list[str] = []
    for raw in lines:
        line = raw.strip()
        if not line or line.startswith("//"):
            continue
        left, _, right = (p.strip() for p in line.partition("="))
        if left in ("region", "poly"):
            polygon = geometry.parse_polygon(right)
            if isinstance(polygon, Invalid):
                problems.append(f"Poorly specified {'region' if left == 'region' else 'obstacle'}: {right}")
                return obstacles, region, problems
            if left == "region":
                region = polygon.value.vertices
            else:
                obstacles.append(SimObstacle(polygon.value.vertices, polygon.value.label or ""))
        elif left in ("min_range", "min_size", "max_size"):
            try:
                sizes[left] = max(float(right), 0.0)
            except ValueError:
                problems.append(f"Poorly specified {left}: {right}")
    for key, what in (("min_size", "Unset or non-positive min_poly_size"), ("max_size", "Unset max_poly_size"),
                      ("min_range", "Unset or non-positive min_range")):
        if sizes.get(key, 0.0) == 0.0:
            problems.append(what)
            break
    return obstacles, region, problems


def build_obstacle_sim(block: ProcessConfig, community: str, rng: random.Random, *,
                       origin: GeoOrigin | None = None) -> ObstacleSim | list[ConfigProblem]:
    r = ConfigReader(block, OBSTACLE_SIM)
    file_param = r.param("obstacle_file")
    obstacles: list[SimObstacle] = []
    region: polyops.Vertices = ()
    if file_param is None:
        r.problem(None, "no `obstacle_file`: the simulator has no obstacles", hint="add `obstacle_file = obstacles.txt`")
    else:
        base = os.path.dirname(block.span.file) if block.span is not None else "."
        path = os.path.join(base, file_param.value.strip())
        obstacles, region, problems = read_obstacle_file(path)
        for problem in problems:
            r.problem(file_param, f"`obstacle_file = {file_param.value}`: {problem}")
    min_duration = float(low) if isinstance(low := r.value("min_duration"), int | float) else -1.0
    max_duration = float(high) if isinstance(high := r.value("max_duration"), int | float) else -1.0
    if max_duration < min_duration:
        min_duration = max_duration
    if max_duration > 0:
        low = max(min_duration, 0.0)
        obstacles = [SimObstacle(o.vertices, o.label, low + rng.random() * (max_duration - low)) for o in obstacles]
    colors = (f",edge_color={r.text('poly_edge_color')},vertex_color={r.text('poly_vert_color')}"
              f",fill_color={r.text('poly_fill_color')}")
    config = ObstacleSimConfig(
        obstacles=tuple(obstacles),
        region=region,
        post_points=r.flag("post_points"),
        rate_points=int(math.floor(r.number("rate_points"))),
        sensor_range=r.number("sensor_range"),
        refresh_interval=float(every) if isinstance(every := r.value("refresh_interval"), int | float) else -1.0,
        post_visuals=r.flag("post_visuals"),
        draw_region=r.flag("draw_region"),
        poly_colors=colors,
        app_tick=r.app_tick(),
    )
    app = ObstacleSim(block.app, config, rng)
    app.config_problems = r.problems
    return app
