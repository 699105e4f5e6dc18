"""uFldCollisionDetect: encounters, near misses and collisions between vehicles, from node reports.

Modelled on today's app (moos-ivp `ivp/src/uFldCollisionDetect/`, its CPAMonitor), usually run in
the shoreside. It reads every NODE_REPORT (latest position of each vehicle, no extrapolation) and,
at each iteration, the range of every pair of vehicles of which one reported since the last
iteration:

* a pair is *closing* once its range has fallen more than 1 m (the swing range) below the last
  range at which it was opening, and *opening* again once the range has risen more than 1 m above
  the last range at which it was closing; pairs farther apart than 1.5 x `encounter_range` are
  forgotten;
* when a closing pair turns to opening, the last closing range is the CPA. A CPA within
  `encounter_range` (default 20 m) is an encounter; within `near_miss_range` (default 6) a near
  miss; within `collision_range` (default 3) a collision. (A near-miss range below the collision
  range is raised to it, an encounter range below the near-miss range likewise, each with a
  warning.)

Posts: at start-up COLLISION_DETECT_PARAMS and ENCOUNTER_TOTAL / NEAR_MISS_TOTAL / COLLISION_TOTAL
= 0; the first report of each vehicle, COLLISION_DETECT_PARAMS_<VNAME>. Per encounter: the
`encounter_flag`s and ENCOUNTER_TOTAL; per collision the `collision_flag`s and COLLISION_TOTAL,
per near miss the `near_miss_flag`s and NEAR_MISS_TOTAL; then (for near misses and collisions, or
every encounter with `report_all_encounters`) UCD_REPORT = `cpa=..,vname1=..,vname2=..,rank=..`
with the relative bearings (alpha, beta, ptype, xtype), and VIEW_RANGE_PULSE unless
`pulse_render = false`. `post_closest_range` posts UCD_CLOSEST_RANGE (this iteration's closest
pair), `post_closest_range_ever` UCD_CLOSEST_RANGE_EVER (`UCD_RESET` clears it). With
`encounter_rings` (default true) a VIEW_CIRCLE of the encounter range around each vehicle every
iteration. Flags are `VAR=value`; in the variable and in string values `$V1`, `$V2`, `$UP_V1`,
`$UP_V2` (the two names), `$IDX` (the encounter count) and in values `$CPA` expand, a value that is
exactly `$CPA` or `$IDX` (or a number) is posted as a double, and `$[NAME@RANGE]` (NAME may be V1
or V2) is the number of other vehicles within RANGE of NAME. `condition` lines (all must hold)
gate the events; `ignore_group` (both vehicles in it: no event) and `reject_group` (its reports
are dropped) filter by the reports' GROUP.

The app walks its block from the end of MOOS's reversed list: a repeated scalar keeps its first
line and flags of one kind are posted in reverse file order.
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass, field

from ivpc.geometry import GeoOrigin, latlon_to_local
from ivpc.grammar.logic import parse_condition
from ivpc.ir.condition import Condition, variables
from ivpc.ir.evaluate import holds
from ivpc.ir.models import ProcessConfig
from ivpc.ir.values import helm_is_number, is_number_literal, strip_quotes
from ivpc.runtime.apps.base import R100, R102, ConfigProblem, ConfigReader, SimApp
from ivpc.runtime.apps.node_reporter import parse_node_report
from ivpc.runtime.apps.postings import Posting, double_to_string_x, parse_var_data_pair
from ivpc.runtime.moosdb import Message, Value
from ivpc.schemas.apps import COLLISION_DETECT

SWING_RANGE = 1.0


@dataclass(frozen=True)
class CollisionConfig:
    collision_range: float = 3.0
    near_miss_range: float = 6.0
    encounter_range: float = 20.0
    pulse_render: bool = True
    pulse_range: float = 20.0
    pulse_duration: float = 10.0
    encounter_rings: bool = True
    post_closest_range: bool = False
    post_closest_range_ever: bool = False
    report_all_encounters: bool = False
    encounter_flags: tuple[Posting, ...] = ()
    near_miss_flags: tuple[Posting, ...] = ()
    collision_flags: tuple[Posting, ...] = ()
    ignore_groups: tuple[str, ...] = ()
    reject_groups: tuple[str, ...] = ()
    conditions: tuple[Condition, ...] = ()
    app_tick: float = 4.0

    @property
    def summary(self) -> str:
        return (f"collision_range={double_to_string_x(self.collision_range)}, "
                f"near_miss_range={double_to_string_x(self.near_miss_range)}, "
                f"encounter_range={double_to_string_x(self.encounter_range)}")


@dataclass
class _Vehicle:
    x: float
    y: float
    heading: float
    group: str


@dataclass
class _Pair:
    """CPAMonitor's state of one pair (its maps, with their default values)."""

    dist: float = 0.0
    min_running: float = 0.0
    max_running: float = 0.0
    midx: float = 0.0
    midy: float = 0.0
    closing: bool = False
    valid: bool = False


@dataclass(frozen=True)
class Encounter:
    """One CPA event: the two vehicles (the one examined first is v1), the CPA, and where."""

    v1: str
    v2: str
    cpa: float
    midx: float
    midy: float
    alpha: float
    beta: float
    time: float


def relative_bearing(x: float, y: float, heading: float, cx: float, cy: float) -> float:
    """The bearing of (cx, cy) from (x, y) relative to `heading`, in [0, 360)."""
    bearing = math.degrees(math.atan2(cx - x, cy - y)) % 360.0
    return (bearing - heading) % 360.0


@dataclass
class EncounterLog:
    """Every event the detector posted, for tests and summaries."""

    events: list[tuple[Encounter, str]] = field(default_factory=list)


class CollisionDetect(SimApp):
    """uFldCollisionDetect in simulated time (see the module docstring)."""

    def __init__(self, name: str, config: CollisionConfig, origin: GeoOrigin | None) -> None:
        super().__init__(name, config.app_tick)
        self.config = config
        self.origin = origin
        self.vehicles: dict[str, _Vehicle] = {}
        self.updated: dict[str, bool] = {}
        self.pairs: dict[str, _Pair] = {}
        self.values: dict[str, Value] = {}
        self.notified: set[str] = set()
        self.closest = -1.0
        self.closest_ever = -1.0
        self.total_encounters = 0
        self.total_near_misses = 0
        self.total_collisions = 0
        self.log = EncounterLog()
        self._examined: set[str] = set()
        self._events: list[Encounter] = []

    def on_startup(self) -> None:
        self.notify("COLLISION_DETECT_PARAMS", self.config.summary)
        for var in ("ENCOUNTER_TOTAL", "NEAR_MISS_TOTAL", "COLLISION_TOTAL"):
            self.notify(var, 0.0)
        names = {"NODE_REPORT", "UCD_RESET"}
        for condition in self.config.conditions:
            if condition.root is not None:
                names.update(variables(condition.root))
        for name in sorted(names):
            self.register(name)

    # --- mail --------------------------------------------------------------------------------------

    def on_new_mail(self, mail: list[Message]) -> None:
        for message in mail:
            if message.var == "NODE_REPORT" and isinstance(message.value, str):
                self._node_report(message.value)
            if message.var == "UCD_RESET":
                self.closest_ever = -1.0
            else:
                self.values[message.var] = message.value

    def _node_report(self, text: str) -> None:
        record = parse_node_report(text)
        if record is None or record.time is None:
            return
        x, y = record.x, record.y
        if (x is None or y is None) and self.origin is not None and record.lat is not None and record.lon is not None:
            x, y = latlon_to_local(self.origin, record.lat, record.lon)
        if x is None or y is None:
            return
        name = record.name
        if record.group.lower() in self.config.reject_groups:
            self.vehicles.pop(name, None)
        else:
            self.vehicles[name] = _Vehicle(x, y, record.heading, record.group)
        self.updated[name] = True
        if name not in self.notified:
            self.notified.add(name)
            self.notify(f"COLLISION_DETECT_PARAMS_{name.upper()}", self.config.summary)

    # --- the CPA monitor ---------------------------------------------------------------------------

    def _examine(self, now: float) -> None:
        self.closest = -1.0
        names = sorted(self.updated)
        for vname in names:
            if not self.updated[vname]:
                continue
            for contact in names:
                if contact != vname:
                    self._examine_pair(vname, contact, now)

    def _examine_pair(self, vname: str, contact: str, now: float) -> None:
        own, other = self.vehicles.get(vname), self.vehicles.get(contact)
        if own is None or other is None:
            return
        ignore = self.config.ignore_groups
        if own.group.lower() in ignore and other.group.lower() in ignore:
            return
        tag = f"{vname}#{contact}" if vname < contact else f"{contact}#{vname}"
        if tag in self._examined:
            return
        pair = self.pairs.setdefault(tag, _Pair())
        prev_closing, prev_valid = pair.closing, pair.valid
        self._update_pair(pair, own, other)
        self._examined.add(tag)
        if not prev_valid or not pair.valid or not (prev_closing and not pair.closing):
            return
        if pair.min_running <= self.config.encounter_range:
            beta = relative_bearing(own.x, own.y, own.heading, other.x, other.y)
            alpha = relative_bearing(other.x, other.y, other.heading, own.x, own.y)
            self._events.append(Encounter(vname, contact, pair.min_running, pair.midx, pair.midy, alpha, beta, now))

    def _update_pair(self, pair: _Pair, own: _Vehicle, other: _Vehicle) -> None:
        dist = math.hypot(own.x - other.x, own.y - other.y)
        if self.closest < 0 or dist < self.closest:
            self.closest = dist
        if self.closest_ever < 0 or dist < self.closest_ever:
            self.closest_ever = dist
        if dist > 1.5 * self.config.encounter_range:
            pair.dist, pair.closing, pair.valid, pair.midx, pair.midy = 0.0, False, False, 0.0, 0.0
            return
        if pair.dist == dist:
            return
        if pair.dist > dist:
            if not pair.closing and pair.max_running - dist > SWING_RANGE:
                pair.closing = True
            pair.min_running = dist
        else:
            if pair.closing and dist - pair.min_running > SWING_RANGE:
                pair.closing = False
            pair.max_running = dist
        pair.dist, pair.valid = dist, True
        pair.midx, pair.midy = own.x + (other.x - own.x) / 2, own.y + (other.y - own.y) / 2

    def contact_density(self, vname: str, rng: float) -> int:
        own = self.vehicles.get(vname)
        if not vname or rng <= 0 or own is None:
            return 0
        return sum(1 for name, v in self.vehicles.items()
                   if name != vname and math.hypot(own.x - v.x, own.y - v.y) <= rng)

    # --- iteration ---------------------------------------------------------------------------------

    def iterate(self) -> None:
        now = self.now()
        self._examine(now)
        cfg = self.config
        if cfg.post_closest_range and self.closest > 0:
            self.notify("UCD_CLOSEST_RANGE", self.closest)
        if cfg.post_closest_range_ever and self.closest_ever > 0:
            self.notify("UCD_CLOSEST_RANGE_EVER", self.closest_ever)
        if all(holds(c, self.values) for c in cfg.conditions):
            for event in self._events:
                self._handle(event, now)
        for name in self.updated:
            self.updated[name] = False
        self._examined.clear()
        self._events = []
        if cfg.encounter_rings:
            for name in sorted(self.vehicles):
                if name == "badguy":
                    continue
                v = self.vehicles[name]
                self.notify("VIEW_CIRCLE", f"x={double_to_string_x(v.x, 2)},y={double_to_string_x(v.y, 2)},"
                                           f"radius={double_to_string_x(cfg.encounter_range, 2)},label={name}rng,"
                                           "edge_color=white")

    def _handle(self, event: Encounter, now: float) -> None:
        cfg = self.config
        self.total_encounters += 1
        self._post_flags(cfg.encounter_flags, event)
        self.notify("ENCOUNTER_TOTAL", float(self.total_encounters))
        rank = "clear"
        if event.cpa <= cfg.collision_range:
            rank = "collision"
            self.total_collisions += 1
            self._post_flags(cfg.collision_flags, event)
            self.notify("COLLISION_TOTAL", float(self.total_collisions))
        elif event.cpa <= cfg.near_miss_range:
            rank = "near_miss"
            self.total_near_misses += 1
            self._post_flags(cfg.near_miss_flags, event)
            self.notify("NEAR_MISS_TOTAL", float(self.total_near_misses))
        self.log.events.append((event, rank))
        if rank == "clear" and not cfg.report_all_encounters:
            return
        report = f"cpa={double_to_string_x(event.cpa, 2)},vname1={event.v1},vname2={event.v2},rank={rank}"
        if event.alpha > 0:
            report += f", alpha={double_to_string_x(event.alpha, 3)}"
        if event.beta > 0:
            report += f", beta={double_to_string_x(event.beta, 3)}"
        if event.alpha > 0 and event.beta > 0:
            ptype = f"{'port' if event.beta > 180 else 'star'}:{'port' if event.alpha > 180 else 'star'}"
            fore_os = event.beta <= 90 or event.beta >= 270
            fore_cn = event.alpha <= 90 or event.alpha >= 270
            xtype = f"{'fore' if fore_os else 'aft'}:{'fore' if fore_cn else 'aft'}"
            report += f", ptype={ptype}, xtype={xtype}"
        self.notify("UCD_REPORT", report)
        if rank != "clear" and cfg.pulse_render:
            color = "yellow" if rank == "near_miss" else "red"
            self.notify("VIEW_RANGE_PULSE",
                        f"x={double_to_string_x(event.midx)},y={double_to_string_x(event.midy)},"
                        f"radius={double_to_string_x(cfg.pulse_range)},fill=0.25,edge_color={color},"
                        f"fill_color={color},time={double_to_string_x(now, 2)},"
                        f"duration={double_to_string_x(cfg.pulse_duration, 2)},edge_size=1")

    def _expand_density(self, text: str, event: Encounter) -> str:
        result = text
        for piece in text.split("$"):
            if not (piece.startswith("[") and "]" in piece):
                continue
            inner = piece[1:].rsplit("]", 1)[0]
            parts = inner.split("@")
            if len(parts) != 2 or not helm_is_number(parts[1]) or float(parts[1]) < 0:
                continue
            vname = {"V1": event.v1, "v1": event.v1, "V2": event.v2, "v2": event.v2}.get(parts[0], parts[0])
            result = result.replace(f"$[{inner}]", str(self.contact_density(vname, float(parts[1]))))
        return result

    def _post_flags(self, flags: tuple[Posting, ...], event: Encounter) -> None:
        def names(text: str) -> str:
            text = text.replace("$V1", event.v1).replace("$V2", event.v2)
            text = text.replace("$UP_V1", event.v1.upper()).replace("$UP_V2", event.v2.upper())
            return text

        for item in flags:
            var = names(item.var).replace("$IDX", str(self.total_encounters))
            if not isinstance(item.value, str):
                self.notify(var, item.value)
                continue
            text = self._expand_density(item.value, event)
            if helm_is_number(text):
                self.notify(var, float(text))
            elif text == "$CPA":
                self.notify(var, event.cpa)
            elif text == "$IDX":
                self.notify(var, float(self.total_encounters))
            else:
                text = names(text).replace("$CPA", double_to_string_x(event.cpa, 4))
                self.notify(var, text.replace("$IDX", str(self.total_encounters)))


# ------------------------------------------------------------------------------------ configuration


def _range(r: ConfigReader, name: str, default: float) -> float:
    p = r.param(name)
    if p is None:
        return default
    text = strip_quotes(p.value)
    if is_number_literal(text) and float(text) >= 0:
        return float(text)
    r.problem(p, f"`{p.name} = {p.value}` is not a number >= 0; {default:g} is used", hint=f"write e.g. `{p.name} = {default:g}`")
    return default


def build_collision_detect(block: ProcessConfig, community: str, rng: random.Random, *,
                           origin: GeoOrigin | None = None) -> CollisionDetect | list[ConfigProblem]:
    r = ConfigReader(block, COLLISION_DETECT)
    collision = _range(r, "collision_range", 3.0)
    near_miss = _range(r, "near_miss_range", 6.0)
    encounter = _range(r, "encounter_range", 20.0)
    if near_miss < collision:
        r.problem(r.param("near_miss_range"), f"near_miss_range ({near_miss:g}) is below collision_range "
                  f"({collision:g}): it is raised to {collision:g}", code=R100, hint="make near_miss_range >= collision_range")
        near_miss = collision
    if encounter < near_miss:
        r.problem(r.param("encounter_range"), f"encounter_range ({encounter:g}) is below near_miss_range "
                  f"({near_miss:g}): it is raised to {near_miss:g}", code=R100, hint="make encounter_range >= near_miss_range")
        encounter = near_miss
    flags: dict[str, list[Posting]] = {"encounter_flag": [], "near_miss_flag": [], "collision_flag": []}
    groups: dict[str, list[str]] = {"ignore_group": [], "reject_group": []}
    conditions: list[Condition] = []
    for p in reversed(block.params):  # processed last line first
        if not p.value:
            continue
        if p.key in flags:
            item = parse_var_data_pair(p.value)
            if item is None:
                r.problem(p, f"`{p.name} = {p.value}` is not VAR=value; the flag is dropped", code=R102,
                          hint=f"write e.g. `{p.name} = COLLISION = $V1_$V2`")
            else:
                flags[p.key].append(item)
        elif p.key in groups:
            group = p.value.lower()
            if group not in groups[p.key]:
                groups[p.key].append(group)
        elif p.key == "condition":
            condition, diagnostics = parse_condition(p.value, span=p.value_span)
            if condition.root is None:
                why = diagnostics[0].message if diagnostics else "it does not parse"
                r.problem(p, f"condition dropped: {why}", code=R102, hint="write e.g. `condition = DEPLOY_ALL = true`")
            else:
                conditions.append(condition)
    config = CollisionConfig(
        collision_range=collision, near_miss_range=near_miss, encounter_range=encounter,
        pulse_render=r.flag("pulse_render"), pulse_range=_range(r, "pulse_range", 20.0),
        pulse_duration=_range(r, "pulse_duration", 10.0), encounter_rings=r.flag("encounter_rings"),
        post_closest_range=r.flag("post_closest_range"),
        post_closest_range_ever=r.flag("post_closest_range_ever"),
        report_all_encounters=r.flag("report_all_encounters"),
        encounter_flags=tuple(flags["encounter_flag"]), near_miss_flags=tuple(flags["near_miss_flag"]),
        collision_flags=tuple(flags["collision_flag"]), ignore_groups=tuple(groups["ignore_group"]),
        reject_groups=tuple(groups["reject_group"]), conditions=tuple(conditions), app_tick=r.app_tick(),
    )
    app = CollisionDetect(block.app, config, origin)
    app.config_problems = r.problems
    return app
