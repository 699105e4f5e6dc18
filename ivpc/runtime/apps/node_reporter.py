"""pNodeReporter: wraps the navigation variables into NODE_REPORT_LOCAL, and the node-report parser.

Facts from shared/notes/seed-platform.md §11.4. The report is the manual's format, fields in this
order (LAT/LON only when known, ALLSTOP only when the helm reports one):

    NAME=alpha,TYPE=KAYAK,MOOSDB_TIME=2327.07,UTC_TIME=10229133704.48,X=0.00,Y=0.00,
    LAT=43.825300,LON=-70.330400,SPD=0.00,HDG=180.00,YAW=180.00000,DEPTH=0.00,LENGTH=4.0,
    MODE=DISENGAGED,ALLSTOP=ManualOverride

NAME is the community (the vehicle). MODE is DISENGAGED while the helm is not engaged, else the
helm's mode (the value of the first `modes=VAR@VALUE` in IVPHELM_SUMMARY, e.g. ACTIVE:LOITERING),
or ENGAGED when the helm has no modes; NOHELM-EVER / NOHELM-<secs> once NOHELM_THRESHOLD (5 s)
has passed without a helm message. Times are simulated: MOOSDB_TIME is the app's MOOS time and
UTC_TIME is `utc_offset` plus it (0 by default, so runs are reproducible).

`parse_node_report` reads this format and the 2011 variant (`DEP`, `TIME`, `SPEED`, `HEADING`,
`LEN`), keys case-insensitive, unknown keys ignored.
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass

from ivpc.geometry import GeoOrigin, local_to_latlon
from ivpc.ir.models import ProcessConfig
from ivpc.ir.values import is_number_literal, key_value_fields, strip_quotes
from ivpc.runtime.apps.base import ConfigProblem, ConfigReader, SimApp
from ivpc.runtime.moosdb import Message
from ivpc.schemas.apps import NODE_REPORTER


@dataclass(frozen=True)
class NodeRecord:
    """One parsed node report."""

    name: str
    x: float | None = None
    y: float | None = None
    lat: float | None = None
    lon: float | None = None
    speed: float = 0.0
    heading: float = 0.0
    depth: float = 0.0
    time: float | None = None
    type: str = ""
    mode: str = ""
    allstop: str = ""
    length: float = 0.0
    group: str = ""


_ALIASES = {"utc_time": "time", "time": "time", "spd": "speed", "speed": "speed", "hdg": "heading",
            "heading": "heading", "dep": "depth", "depth": "depth", "length": "length", "len": "length",
            "lat": "lat", "lon": "lon", "x": "x", "y": "y", "name": "name", "type": "type", "mode": "mode",
            "allstop": "allstop", "group": "group"}


def parse_node_report(text: str) -> NodeRecord | None:
    """A NODE_REPORT string, or None without a NAME or a position (x/y or lat/lon)."""
    fields: dict[str, str] = {}
    for key, value in key_value_fields(text).items():
        canonical = _ALIASES.get(key)
        if canonical is not None:
            fields.setdefault(canonical, strip_quotes(value))
    name = fields.get("name", "")
    if not name:
        return None

    def number(key: str) -> float | None:
        raw = fields.get(key)
        return float(raw) if raw is not None and is_number_literal(raw) and math.isfinite(float(raw)) else None

    x, y, lat, lon = number("x"), number("y"), number("lat"), number("lon")
    if (x is None or y is None) and (lat is None or lon is None):
        return None
    return NodeRecord(
        name=name, x=x, y=y, lat=lat, lon=lon, speed=number("speed") or 0.0, heading=(number("heading") or 0.0) % 360.0,
        depth=number("depth") or 0.0, time=number("time"), type=fields.get("type", ""), mode=fields.get("mode", ""),
        allstop=fields.get("allstop", ""), length=number("length") or 0.0, group=fields.get("group", ""),
    )


@dataclass(frozen=True)
class ReporterConfig:
    platform_type: str = "unknown"
    platform_length: float = 0.0
    output: str = "NODE_REPORT_LOCAL"
    alt_nav_prefix: str | None = None
    alt_nav_name: str | None = None
    nohelm_threshold: float = 5.0
    app_tick: float = 4.0


HELM_VARS = ("IVPHELM_SUMMARY", "IVPHELM_ENGAGED", "IVPHELM_ALLSTOP")


class NodeReporter(SimApp):
    def __init__(self, name: str, community: str, config: ReporterConfig, *, origin: GeoOrigin | None = None) -> None:
        super().__init__(name, config.app_tick)
        self.community = community
        self.config = config
        self.origin = origin
        self.utc_offset = 0.0
        self.values: dict[str, float] = {}
        self.engaged = False
        self.helm_mode = ""
        self.allstop = ""
        self._helm_last: float | None = None
        self._start: float | None = None

    def _prefixes(self) -> list[str]:
        return ["NAV"] + ([self.config.alt_nav_prefix] if self.config.alt_nav_prefix else [])

    def on_startup(self) -> None:
        for prefix in self._prefixes():
            for suffix in ("X", "Y", "SPEED", "HEADING", "DEPTH", "LAT", "LONG", "YAW"):
                self.register(f"{prefix}_{suffix}")
        for var in HELM_VARS:
            self.register(var)

    def on_new_mail(self, mail: list[Message]) -> None:
        for message in mail:
            if message.var in HELM_VARS:
                self._helm_last = self.now()
                text = str(message.value)
                if message.var == "IVPHELM_ENGAGED":
                    self.engaged = text.strip().upper() == "ENGAGED"
                elif message.var == "IVPHELM_ALLSTOP":
                    self.allstop = text.strip()
                else:
                    modes = key_value_fields(text).get("modes")
                    if modes is not None:
                        first = modes.split("#", 1)[0]
                        self.helm_mode = "" if first in ("", "none") else first.split("@", 1)[-1]
            elif isinstance(message.value, float):
                self.values[message.var] = message.value

    def mode(self, now: float) -> str:
        since_start = now - (self._start if self._start is not None else now)
        threshold = self.config.nohelm_threshold
        if threshold > 0:
            if self._helm_last is None and since_start > threshold:
                return "NOHELM-EVER"
            if self._helm_last is not None and now - self._helm_last > threshold:
                return f"NOHELM-{int(now - self._helm_last)}"
        if not self.engaged:
            return "DISENGAGED"
        return self.helm_mode or "ENGAGED"

    def report(self, prefix: str, name: str, now: float) -> str | None:
        v = self.values
        x, y = v.get(f"{prefix}_X"), v.get(f"{prefix}_Y")
        if x is None or y is None:
            return None
        heading = v.get(f"{prefix}_HEADING", 0.0) % 360.0
        fields = [f"NAME={name}", f"TYPE={self.config.platform_type}", f"MOOSDB_TIME={now:.2f}",
                  f"UTC_TIME={self.utc_offset + now:.2f}", f"X={x:.2f}", f"Y={y:.2f}"]
        lat, lon = v.get(f"{prefix}_LAT"), v.get(f"{prefix}_LONG")
        if (lat is None or lon is None) and self.origin is not None:
            lat, lon = local_to_latlon(self.origin, x, y)
        if lat is not None and lon is not None:
            fields += [f"LAT={lat:.6f}", f"LON={lon:.6f}"]
        fields += [f"SPD={v.get(f'{prefix}_SPEED', 0.0):.2f}", f"HDG={heading:.2f}", f"YAW={heading:.5f}",
                   f"DEPTH={v.get(f'{prefix}_DEPTH', 0.0):.2f}", f"LENGTH={self.config.platform_length:.1f}",
                   f"MODE={self.mode(now)}"]
        if self.allstop and self.allstop.lower() != "clear":
            fields.append(f"ALLSTOP={self.allstop}")
        return ",".join(fields)

    def iterate(self) -> None:
        now = self.now()
        if self._start is None:
            self._start = now
        main = self.report("NAV", self.community, now)
        if main is not None:
            self.notify(self.config.output, main)
        if self.config.alt_nav_prefix:
            alt_name = self.config.alt_nav_name or f"{self.community}_GT"
            alt = self.report(self.config.alt_nav_prefix, alt_name, now)
            if alt is not None:
                self.notify(self.config.output, alt)


def build_node_reporter(block: ProcessConfig, community: str, rng: random.Random, *,
                        origin: GeoOrigin | None = None) -> NodeReporter | list[ConfigProblem]:
    r = ConfigReader(block, NODE_REPORTER)
    alt_prefix = r.param("ALT_NAV_PREFIX")
    config = ReporterConfig(
        platform_type=r.text("PLATFORM_TYPE"),
        platform_length=r.number("PLATFORM_LENGTH"),
        output=r.text("NODE_REPORT_OUTPUT"),
        alt_nav_prefix=alt_prefix.value.rstrip("_") if alt_prefix is not None else None,
        alt_nav_name=r.text("ALT_NAV_NAME") or None,
        nohelm_threshold=r.number("NOHELM_THRESHOLD"),
        app_tick=r.app_tick(),
    )
    app = NodeReporter(block.app, community or "unknown", config, origin=origin)
    app.config_problems = r.problems
    return app
