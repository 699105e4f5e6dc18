"""BHV_AvoidObstacleV24: rate every heading by how close it passes one convex obstacle.

Facts from today's source (`lib_behaviors-marine/BHV_AvoidObstacleV24.cpp`, `lib_bhvutil/
ObShipModelV24.cpp`, `AOF_AvoidObstacleV24.cpp`, `lib_geometry/PlatModel.cpp`; read, not
copied) and the oracle (a real pHelmIvP 24.8 run, tests/runtime/behaviors/test_avoid_obstacle.py):

Every iteration, whatever its state (onEveryState):

* the obstacle manager's `OBM_RESOLVED` posts are read; one naming this behavior's `id` makes the
  behavior complete (each is echoed as NOTED_RESOLVED);
* the model is updated from ownship's position: the range to the obstacle (0 inside), the buffer
  polygons (the obstacle grown by min_util_cpa_dist and max_util_cpa_dist, each shrunk to one
  metre less than the range when ownship is closer, corners rounded every 30 degrees), the side
  the obstacle's centre (the middle of its bounding box) is on;
* `rng_flag`s are posted while the range is below their threshold (always without one), `cpa_flag`s
  when the range, having fallen by more than 1 m, rises again by more than 1 m within pwt_outer_dist
  ($[CPA] is that encounter's closest range; elsewhere the closest range ever);
* beyond `completed_dist` the behavior completes (and a spawned one dies);
* unless `holonomic_ok`, the warning "holo plat_model not best" is posted (the helm's platform model
  is holonomic unless its `pmgen` says otherwise; ivpc models only the holonomic one).

While running, no function when the obstacle is more than 20 degrees abaft the beam or beyond
`pwt_outer_dist`. Otherwise the weight is priority x relevance, the relevance (pwt_outer - range) /
(pwt_outer - pwt_inner) capped at 1 and discounted by the cosine of the smaller angle between the
heading and the two tangent bearings to the obstacle (no discount when those bearings straddle
north: today's wrap-around case). Above 0.6 relevance the passing side is locked until it falls
below 0.1: headings that would pass the obstacle's centre on the other side get utility 0. The
utility of a heading is that of the ray along it (a holonomic turn): 0 when its closest approach is
at most min_util_cpa_dist, 100 at max_util_cpa_dist or more, linear between; speed does not matter.
The Reflector fits pieces of 3 x 3 grid points. Without min/max_util_cpa_dist or allowable_ttc,
or from inside the obstacle, no function is built and the behavior posts "Allstop: Obstacle
Breached" (BHV_ERROR; a warning with `allstop_on_breach = false`); a function whose best utility
is 0 is "Allstop: obstacle unavoidable". The gut, mid and rim polygons are posted as VIEW_POLYGON.

Not modelled: the refinery (`use_refinery`), `BHV_ABLE_FILTER` (`can_disable`), a Dubins platform
model, `build_info`.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ivpc import geometry
from ivpc.ir.values import Flag
from ivpc.runtime import polyops
from ivpc.runtime.behavior import HelmServices, Pose
from ivpc.runtime.behaviors._common import (
    ParamTableMixin,
    bool_setter,
    fmt,
    reflected,
    typed_setter,
)
from ivpc.runtime.behaviors.cpa import FloatArray
from ivpc.runtime.ivpfunction import IvPDomain, IvPFunction
from ivpc.runtime.zaic import grid_values

BUFFER_STEP_DEGREES = 30.0  # ObShipModelV24's m_obuff_rdegs
AFT_MARGIN_DEGREES = 20.0
RESOLVED_VAR = "OBM_RESOLVED"

# The distances ObShipModelV24 keeps in order, with their defaults: (name, default).
_DEFAULTS = {"pwt_inner_dist": 10.0, "pwt_outer_dist": 50.0, "completed_dist": 50.0,
             "min_util_cpa_dist": 8.0, "max_util_cpa_dist": 16.0, "allowable_ttc": 20.0}
# (low, high) pairs: setting one moves the other when it was not set, else the line is refused.
_ORDERED = (("pwt_inner_dist", "pwt_outer_dist"), ("pwt_outer_dist", "completed_dist"),
            ("pwt_inner_dist", "completed_dist"), ("min_util_cpa_dist", "max_util_cpa_dist"))


def solo_macro(text: str) -> bool:
    """A flag value that is exactly one `$[MACRO]` (posted as a number when it expands to one)."""
    return text.startswith("$[") and text.endswith("]") and text.count("$[") == 1


@dataclass
class ObstacleModel:
    """What one iteration knows about ownship and the obstacle (ObShipModelV24's derived state).
    The buffer polygons (the obstacle grown by `mid_dist` and `rim_dist`) are only drawn, so they
    are made when first asked for (and kept: the distances only change close to the obstacle)."""

    gut: polyops.Vertices
    range: float
    mid_dist: float
    rim_dist: float
    center: polyops.Vertex
    center_bearing: float
    center_relative: float
    passing_side: str

    @property
    def mid(self) -> polyops.Vertices:
        return _grown(self.gut, self.mid_dist)

    @property
    def rim(self) -> polyops.Vertices:
        return _grown(self.gut, self.rim_dist)


@functools.lru_cache(maxsize=256)
def _grown(gut: polyops.Vertices, distance: float) -> polyops.Vertices:
    return polyops.buffer_polygon(gut, distance, BUFFER_STEP_DEGREES)


@functools.lru_cache(maxsize=256)
def _center(gut: polyops.Vertices) -> polyops.Vertex:
    return polyops.center(gut)


class AvoidObstacleV24(ParamTableMixin):
    KIND: ClassVar[str] = "BHV_AvoidObstacleV24"
    DOMAIN_NEEDS: ClassVar[tuple[str, ...]] = ("course", "speed")

    def __init__(self, helm: HelmServices, domain: IvPDomain) -> None:
        super().__init__(helm, domain)
        self.name = "avdobs"
        self.gut: polyops.Vertices | None = None
        self.label = ""
        self.dist = dict(_DEFAULTS)
        self.set_params: set[str] = set()
        self.holonomic_ok = False
        self.draw_buff_min = True
        self.draw_buff_max = True
        self.allstop_on_breach = True
        self.range_flags: list[tuple[float, Flag]] = []
        self.cpa_flags: list[Flag] = []
        self.obstacle_id = ""
        self.resolved_pending = False
        self.model: ObstacleModel | None = None
        self.pose: Pose | None = None  # this iteration's, read once in on_every_state
        self.relevance = 0.0
        self.best_utility = 100.0
        self._specs: dict[tuple[polyops.Vertices, str, str], str] = {}
        self.side_lock = ""
        self.closing = False
        self.cpa_so_far = -1.0
        self.fpa_so_far = -1.0
        self.cpa_ever = -1.0
        self.cpa_reported = -1.0
        self.accept("poly", typed_setter(self._set_poly), "polygon")
        for name in _DEFAULTS:
            self.accept(name, typed_setter(self._distance_setter(name)))
        self.accept("holonomic_ok", bool_setter("holonomic_ok", self._set_holonomic_ok, lambda: self.holonomic_ok))
        self.accept("draw_buff_min_poly", bool_setter("draw_buff_min_poly", self._set_draw_min,
                                                      lambda: self.draw_buff_min))
        self.accept("draw_buff_max_poly", bool_setter("draw_buff_max_poly", self._set_draw_max,
                                                      lambda: self.draw_buff_max))
        self.accept("allstop_on_breach", bool_setter("allstop_on_breach", self._set_allstop,
                                                     lambda: self.allstop_on_breach))
        self.accept("rng_flag", typed_setter(self._add_range_flag))
        self.accept("cpa_flag", typed_setter(self._add_cpa_flag))
        self.accept("id", typed_setter(self._set_id), "obid")
        self.accept("visual_hints", typed_setter(lambda _hints: None))
        self.accept_unmodelled("use_refinery", "can_disable", check=lambda name: bool_setter(name, lambda _v: None))

    # --- configuration ------------------------------------------------------------------------

    def _set_poly(self, value: object) -> str | None:
        if not isinstance(value, geometry.XYPolygon):
            return f"`poly`: {value!r} is not a polygon"
        self.gut = value.vertices
        self.label = value.label or ""
        return None

    def _distance_setter(self, name: str) -> Callable[[object], str | None]:
        def assign(value: object) -> str | None:
            return self._set_distance(name, value)

        return assign

    def _set_distance(self, name: str, value: object) -> str | None:
        """ObShipModelV24's setters: the value is taken, a partner that was not set follows it, and
        a partner that was set and is now out of order makes the line refused."""
        if isinstance(value, bool) or not isinstance(value, int | float):
            return f"`{name}`: {value!r} is not a number"
        self.dist[name] = float(value)
        self.set_params.add(name)
        problem: str | None = None
        for low, high in _ORDERED:
            if name == low and self.dist[high] < self.dist[low]:
                self.dist[high] = self.dist[low]
                if high in self.set_params:
                    problem = problem or f"`{low}` ({fmt(self.dist[low])}) must be <= `{high}`"
            elif name == high and self.dist[low] > self.dist[high]:
                self.dist[low] = self.dist[high]
                if low in self.set_params:
                    problem = problem or f"`{high}` ({fmt(self.dist[high])}) must be >= `{low}`"
        return problem

    def _set_holonomic_ok(self, flag: bool) -> None:
        self.holonomic_ok = flag

    def _set_draw_min(self, flag: bool) -> None:
        self.draw_buff_min = flag

    def _set_draw_max(self, flag: bool) -> None:
        self.draw_buff_max = flag

    def _set_allstop(self, flag: bool) -> None:
        self.allstop_on_breach = flag

    def _add_range_flag(self, value: object) -> str | None:
        if isinstance(value, tuple) and len(value) == 2 and isinstance(value[1], Flag):
            self.range_flags.append((float(value[0]), value[1]))
        return None  # a flag part that does not read is accepted and posts nothing

    def _add_cpa_flag(self, value: object) -> str | None:
        if isinstance(value, Flag):
            self.cpa_flags.append(value)
        elif value is None:
            self.cpa_flags.clear()  # clearall
        return None

    def _set_id(self, value: object) -> str | None:
        text = str(value)
        if self.obstacle_id and self.obstacle_id != text:
            return f"`id`: the obstacle id is already {self.obstacle_id} and cannot change"
        self.obstacle_id = text
        return None

    def info_vars(self) -> tuple[str, ...]:
        return ("NAV_X", "NAV_Y", "NAV_HEADING", "NAV_SPEED", RESOLVED_VAR)

    # --- hooks ----------------------------------------------------------------------------------

    def on_helm_start(self) -> None:
        if self.templating in ("spawn", "clone") and self.updates_var and not self.spawned:
            self.post("OBM_ALERT_REQUEST", f"name={self.name},update_var={self.updates_var},"
                                           f"alert_range={fmt(self.dist['pwt_outer_dist'], 1)}")
        self._post_settings()

    def on_idle_to_run_state(self) -> None:
        self._post_settings()

    def _post_settings(self) -> None:
        d = self.dist
        self.post("BHV_SETTINGS", f"type={self.KIND},name={self.name},allowable_ttc={d['allowable_ttc']:.2f},"
                                  f"min_util_cpa={d['min_util_cpa_dist']:.2f},max_util_cpa={d['max_util_cpa_dist']:.2f},"
                                  f"pwt_outer_dist={d['pwt_outer_dist']:.2f},pwt_inner_dist={d['pwt_inner_dist']:.2f},"
                                  f"completed_dist={d['completed_dist']:.2f}", repeatable=True)

    def on_every_state(self, state: str) -> None:
        for resolved in self.get_all(RESOLVED_VAR):
            self.post("NOTED_RESOLVED", resolved)
            if self.obstacle_id and str(resolved) == self.obstacle_id:
                self.resolved_pending = True
        self.model = self._update_model()
        if self.model is None:
            self.warn("Invalid update of ownship/obship model")
            return
        distance = self.model.range
        if self.cpa_ever < 0 or distance < self.cpa_ever:
            self.cpa_ever = distance
        self.cpa_reported = self.cpa_ever
        self._post_flag_list([f for threshold, f in self.range_flags if threshold <= 0 or distance < threshold])
        if self._cpa_event(distance) and distance < self.dist["pwt_outer_dist"]:
            self.cpa_reported = self.cpa_so_far
            self._post_flag_list(self.cpa_flags)
            self.cpa_reported = self.cpa_ever
        if distance > self.dist["completed_dist"]:
            self.resolved_pending = True
        if not self.holonomic_ok:
            self.warn("holo plat_model not best. Set holonomic_ok=true to silence")

    def _cpa_event(self, distance: float) -> bool:
        """Closing, then opening by more than 1 m: the closest point of approach was passed."""
        if self.cpa_so_far < 0 or self.fpa_so_far < 0:
            self.cpa_so_far = self.fpa_so_far = distance
        if self.closing:
            self.cpa_so_far = min(self.cpa_so_far, distance)
            if distance > self.cpa_so_far + 1:
                self.closing = False
                self.fpa_so_far = distance
                return True
        else:
            self.fpa_so_far = max(self.fpa_so_far, distance)
            if distance < self.fpa_so_far - 1:
                self.closing = True
                self.cpa_so_far = distance
        return False

    def on_idle_state(self) -> None:
        self._post_erasable()
        if self.resolved_pending:
            self.set_complete()

    def on_complete_state(self) -> None:
        self._post_erasable()

    def on_run_state(self) -> IvPFunction | None:
        if self.resolved_pending:
            self.set_complete()
            return None
        model = self.model
        pose = self.pose if self.pose is not None else self.ownship()
        if model is None or self.gut is None:
            return None
        if polyops.is_aft(pose.x, pose.y, pose.heading, self.gut, AFT_MARGIN_DEGREES):
            return None
        self.relevance = self._relevance(model, pose.x, pose.y, pose.heading)
        if self.relevance <= 0:
            return None
        function = self._build(model, pose.x, pose.y)
        if function is None:
            if self.allstop_on_breach:
                self.error("Allstop: Obstacle Breached")
            else:
                self.warn("Obstacle Breached")
            return None
        if self.best_utility <= 0.0:
            self.error("Allstop: obstacle unavoidable")
            return None
        return function

    # --- the model ------------------------------------------------------------------------------

    def _update_model(self) -> ObstacleModel | None:
        pose = self.pose = self.ownship()
        d = self.dist
        if self.gut is None or not pose.has_position or d["completed_dist"] < d["pwt_outer_dist"] \
                or d["max_util_cpa_dist"] < d["min_util_cpa_dist"]:
            return None
        x, y, heading = pose.x, pose.y, polyops.angle360(pose.heading)
        distance = polyops.range_to(self.gut, x, y)
        low, high = d["min_util_cpa_dist"], d["max_util_cpa_dist"]
        if distance < low + 1:
            low = max(distance - 1, 0.0)
        if distance < high + 1:
            high = max(distance - 1, 0.0)
        cx, cy = _center(self.gut)
        relative = polyops.relative_bearing(x, y, heading, cx, cy)
        side = "star" if 0 < relative < 180 else "port" if relative > 180 else "n/a"
        return ObstacleModel(self.gut, distance, low, high, (cx, cy), polyops.bearing(x, y, cx, cy), relative, side)

    def _relevance(self, model: ObstacleModel, x: float, y: float, heading: float) -> float:
        assert self.gut is not None
        inner, outer = self.dist["pwt_inner_dist"], self.dist["pwt_outer_dist"]
        relevance = 0.0
        if outer >= inner and model.range < outer:
            pct = 1.0 if model.range <= inner else (outer - model.range) / (outer - inner)
            span = polyops.bearing_span(x, y, self.gut)
            relevance = pct
            if span is not None and not span[2]:
                theta = min(polyops.angle_gap(heading, span[0]), polyops.angle_gap(heading, span[1]))
                relevance = max(math.cos(math.radians(theta)), 0.0) * pct
                if pct > 0 and relevance == 0:
                    relevance = 0.01
        if relevance <= 0:
            return 0.0
        if relevance > 0.6:
            if not self.side_lock:
                self.side_lock = {"star": "port", "port": "star"}.get(model.passing_side, "")
        elif relevance < 0.1:
            self.side_lock = ""
        return relevance

    def _build(self, model: ObstacleModel, x: float, y: float) -> IvPFunction | None:
        assert self.gut is not None
        for name, shown in (("min_util_cpa_dist", "min_util_cpa"), ("max_util_cpa_dist", "max_util_cpa"),
                            ("allowable_ttc", "allowable_ttc")):
            if name not in self.set_params:
                self.warn(f"Unable to init AOF_AvoidObstacleV24:{shown} is not set")
                return None
        if polyops.contains(self.gut, x, y):
            self.warn("Unable to init AOF_AvoidObstacleV24:m_obstacle contains osx,osy")
            return None
        course_var = self.domain.vars[self.domain.index("course")]
        courses = grid_values(course_var)
        utility = self._course_utilities(model, x, y, courses)
        self.best_utility = float(utility.max()) if utility.size else 0.0
        course_index = self.domain.index("course")
        low, delta = course_var.low, course_var.delta

        def underlying(points: FloatArray) -> FloatArray:
            index = np.rint((points[:, course_index] - low) / delta).astype(np.int64)
            picked: FloatArray = utility[np.clip(index, 0, utility.size - 1)]
            return picked

        function = reflected(self, underlying, {"course": 3, "speed": 3}, {"course": 9, "speed": 9},
                             self.relevance * self.pwt, constant_in=("speed",))
        if function is not None:
            self._post_viewable(model)
        return function

    def _course_utilities(self, model: ObstacleModel, x: float, y: float, courses: FloatArray) -> FloatArray:
        """evalHdgSpd for every course of the domain (speed does not matter)."""
        assert self.gut is not None
        low, high = self.dist["min_util_cpa_dist"], self.dist["max_util_cpa_dist"]
        cpa = polyops.ray_cpas(self.gut, x, y, courses)
        span = high - low
        if span > 0:
            utility = np.clip((cpa - low) / span, 0.0, 1.0) * 100.0
        else:
            utility = np.zeros_like(cpa)
        utility = np.where(cpa >= high, 100.0, np.where(cpa <= low, 0.0, utility))
        if self.side_lock:
            cx, cy = model.center
            relative = np.mod(np.degrees(np.arctan2(cx - x, cy - y)) - courses, 360.0)
            side = np.where((relative > 0) & (relative < 180), "star", "port")
            utility = np.where(side == model.passing_side, utility, 0.0)
        result: FloatArray = utility.astype(np.float64)
        return result

    # --- posts ----------------------------------------------------------------------------------

    def _post_flag_list(self, flags: list[Flag]) -> None:
        """Today's postFlags(flags): through the helm's duplication filter (a range flag posted every
        iteration in range reaches the MOOSDB when its value changes)."""
        for flag in flags:
            expanded = self.expand_macros(flag.value)
            if solo_macro(flag.value):
                try:
                    self.post(flag.var, float(expanded))
                    continue
                except ValueError:
                    pass
            self.post(flag.var, expanded)

    def expand_macros(self, text: str) -> str:
        if "$[" not in text:
            return text
        pose = self.ownship()
        model = self.model
        label = self.label
        suffix = label.rsplit("_", 1)[1] if "_" in label else ""
        numbers = {
            "RNG": model.range if model else -1.0,
            "BNG": model.center_bearing if model else -1.0,
            "CPA": self.cpa_reported,
            "MINU_CPA": self.dist["min_util_cpa_dist"],
            "MAXU_CPA": self.dist["max_util_cpa_dist"],
            "PWT": self.pwt, "UTC": self.now(), "OSX": pose.x, "OSY": pose.y, "OSH": pose.heading,
            "OSV": pose.speed,
        }
        words = {"SIDE": model.passing_side if model else "", "OID": label, "SLOCK": self.side_lock,
                 "OIDX": suffix, "OWNSHIP": self.vehicle_name(), "BHVNAME": self.name, "BHVTYPE": self.KIND,
                 "NAME": self.name}
        for key, number in numbers.items():
            text = text.replace(f"$[{key}]", fmt(number, 3))
        for key, word in words.items():
            text = text.replace(f"$[{key}]", word)
        return text

    def _spec(self, vertices: polyops.Vertices, label: str, fill: str) -> str:
        cache_key = (vertices, label, fill)
        cached = self._specs.get(cache_key)
        if cached is not None:
            return cached
        shape = ":".join(f"{fmt(vx, 5)},{fmt(vy, 5)}" for vx, vy in vertices)
        fill_part = f",fill_color={fill}" if fill != "off" else ""
        spec = (f"pts={{{shape}}},label={label},label_color=white,edge_color=gray50,vertex_color=gray50"
                f"{fill_part},vertex_size=0,edge_size=1")
        if len(self._specs) > 16:  # the polygons change while ownship is close: keep the last few
            self._specs.clear()
        self._specs[cache_key] = spec
        return spec

    def _post_viewable(self, model: ObstacleModel) -> None:
        assert self.gut is not None
        relevant = self.relevance > 0
        gut_fill = ("pink" if self.side_lock else "gray60") if relevant else "off"
        self.post("VIEW_POLYGON", self._spec(self.gut, self.label, gut_fill), key="gut")
        if self.draw_buff_min:
            self.post("VIEW_POLYGON", self._spec(model.mid, f"{self.label}_mid_poly", "gray70" if relevant else "off"),
                      key="mid")
        if self.draw_buff_max:
            self.post("VIEW_POLYGON", self._spec(model.rim, f"{self.label}_rim_poly", "gray70" if relevant else "off"),
                      key="rim")

    def _post_erasable(self) -> None:
        if self.gut is None:
            return
        shapes = [(self.gut, self.label, "gut")]
        if self.model is not None:
            shapes += [(self.model.mid, f"{self.label}_mid_poly", "mid"), (self.model.rim, f"{self.label}_rim_poly", "rim")]
        for vertices, label, key in shapes:
            shape = ":".join(f"{fmt(vx, 5)},{fmt(vy, 5)}" for vx, vy in vertices)
            self.post("VIEW_POLYGON", f"pts={{{shape}}},label={label},active=false", key=key)
