"""pSpoofNode: node reports of contacts that do not exist.

Modelled on today's app (moos-ivp `ivp/src/pSpoofNode/`). A spoof is requested by a `spoof = ...`
line of the block or a SPOOF post: `x=12, y=9[, hdg=180, spd=0.1, name=zed, group=blue, type=kayak,
vsource=ais, len=5, color=green, dur=20]` (the request is lower-cased; x and y are required, names
letters and digits only; an unnamed spoof is `c0000`, `c0001`, ...). Every `refresh_interval`
seconds (0.5) the app moves each spoof along its heading at its speed and posts its NODE_REPORT
(`NAME=..,X=..,Y=..,SPD=..,HDG=..,TYPE=..,COLOR=..[,GROUP=..][,VSOURCE=..],TIME=..,LENGTH=..`); a
spoof with a duration is dropped after it. `SPOOF_CANCEL = vname=zed` (or `contact=`) and
`= group=blue` remove spoofs. Defaults: `default_hdg` 45, `default_spd` 0, `default_length` 5,
`default_vtype` kayak, `default_color` purple, `default_group`, `default_vsource`,
`default_duration` 0 (forever). The block is walked from the end of MOOS's reversed list: a
repeated default keeps its first line, and configured spoofs are made last line first.

Difference: the real app's first posting moves configured spoofs by the elapsed time since the
epoch (its first elapsed time is the UTC clock), so a configured spoof with a speed starts far
away; in a run the first posting is at the first iteration and moves nothing.
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass, replace

from ivpc.geometry import GeoOrigin
from ivpc.ir.models import ProcessConfig
from ivpc.ir.values import is_number_literal, strip_quotes
from ivpc.runtime.apps.base import R102, ConfigProblem, ConfigReader, SimApp
from ivpc.runtime.apps.postings import double_to_string_x
from ivpc.runtime.moosdb import Message
from ivpc.schemas.apps import SPOOF_NODE

KNOWN_TYPES = frozenset((
    "auv", "kayak", "uuv", "usv", "glider", "asv", "ship", "mokai", "longship", "buoy", "heron", "swimmer",
    "cray", "bcray", "crayx", "wamv", "bcrayx", "smr", "smrx", "skyw", "skywalker", "quad", "quadcopter",
))


@dataclass(frozen=True)
class SpoofDefaults:
    refresh_interval: float = 0.5
    heading: float = 45.0
    speed: float = 0.0
    length: float = 5.0
    vtype: str = "kayak"
    color: str = "purple"
    group: str = ""
    vsource: str = ""
    duration: float = 0.0
    app_tick: float = 4.0


@dataclass(frozen=True)
class Spoof:
    name: str
    x: float
    y: float
    heading: float
    speed: float
    length: float
    vtype: str
    color: str
    group: str
    vsource: str
    duration: float
    start: float

    def report(self, now: float) -> str:
        text = (f"NAME={self.name},X={double_to_string_x(self.x, 2)},Y={double_to_string_x(self.y, 2)},"
                f"SPD={double_to_string_x(self.speed, 2)},HDG={double_to_string_x(self.heading, 2)},TYPE={self.vtype}")
        if self.color:
            text += f",COLOR={self.color}"
        if self.group:
            text += f",GROUP={self.group}"
        if self.vsource:
            text += f",VSOURCE={self.vsource}"
        return text + f",TIME={double_to_string_x(now, 2)},LENGTH={double_to_string_x(self.length, 2)}"


def _fields(text: str) -> dict[str, str] | None:
    """tokStringParse's view of `k=v, k=v`: None when a part is not exactly one `=`."""
    out: dict[str, str] = {}
    for part in text.split(","):
        pieces = part.split("=")
        if len(pieces) != 2:
            return None
        out.setdefault(pieces[0].strip(), pieces[1].strip())
    return out


def _alnum(text: str) -> bool:
    return bool(text) and all(c.isascii() and c.isalnum() for c in text)


class SpoofNode(SimApp):
    """pSpoofNode in simulated time (see the module docstring)."""

    def __init__(self, name: str, defaults: SpoofDefaults, requests: tuple[str, ...]) -> None:
        super().__init__(name, defaults.app_tick)
        self.defaults = defaults
        self.config = (defaults, requests)  # what the block configured
        self.spoofs: dict[str, Spoof] = {}
        self.requests_made = 0
        self._initial = requests
        self._last_post: float | None = None

    def request(self, text: str) -> bool:
        """handleSpoofRequest: False when the request is refused."""
        fields = _fields(text.lower())
        if fields is None:
            return False
        x, y = fields.get("x", ""), fields.get("y", "")
        if not (is_number_literal(x) and is_number_literal(y)):
            return False
        for key in ("name", "group", "type", "vsource"):
            if fields.get(key) and not _alnum(fields[key]):
                return False
        for key in ("hdg", "spd", "len", "dur"):
            if fields.get(key) and not is_number_literal(fields[key]):
                return False
        d = self.defaults
        name = fields.get("name") or f"c{self.requests_made:04d}"
        self.spoofs[name] = Spoof(
            name=name, x=float(x), y=float(y),
            heading=float(fields["hdg"]) if fields.get("hdg") else d.heading,
            speed=float(fields["spd"]) if fields.get("spd") else d.speed,
            length=d.length, vtype=fields.get("type") or d.vtype, color=fields.get("color") or d.color,
            group=fields.get("group", ""), vsource=fields.get("vsource", ""),
            duration=float(fields["dur"]) if fields.get("dur") else d.duration, start=self.now())
        self.requests_made += 1
        return True

    def cancel(self, text: str) -> None:
        fields = _fields(text.lower()) or {}
        vname = fields.get("vname") or fields.get("contact", "")
        if vname:
            self.spoofs.pop(vname, None)
        group = fields.get("group", "")
        if group:
            self.spoofs = {n: s for n, s in self.spoofs.items() if s.group != group}

    def on_startup(self) -> None:
        for text in self._initial:
            self.request(text)
        self.register("SPOOF")
        self.register("SPOOF_CANCEL")

    def on_new_mail(self, mail: list[Message]) -> None:
        for message in mail:
            if isinstance(message.value, str):
                if message.var == "SPOOF":
                    self.request(message.value)
                elif message.var == "SPOOF_CANCEL":
                    self.cancel(message.value)

    def iterate(self) -> None:
        now = self.now()
        elapsed = now - (self._last_post if self._last_post is not None else now)
        if self._last_post is None or elapsed > self.defaults.refresh_interval:
            moved: dict[str, Spoof] = {}
            for name in sorted(self.spoofs):
                spoof = self.spoofs[name]
                dist = spoof.speed * elapsed
                if dist != 0:
                    rad = math.radians(spoof.heading)
                    spoof = replace(spoof, x=spoof.x + dist * math.sin(rad), y=spoof.y + dist * math.cos(rad))
                moved[name] = spoof
                self.notify("NODE_REPORT", spoof.report(now))
            self.spoofs = moved
            self._last_post = now
        self.spoofs = {n: s for n, s in self.spoofs.items() if s.duration <= 0 or now - s.start <= s.duration}


def build_spoof_node(block: ProcessConfig, community: str, rng: random.Random, *,
                     origin: GeoOrigin | None = None) -> SpoofNode | list[ConfigProblem]:
    r = ConfigReader(block, SPOOF_NODE)

    def number(name: str, default: float, *, rule: str = ">= 0") -> float:
        """setDoubleOnString (rule "any"), setNonNegDoubleOnString (">= 0"), setPosDoubleOnString ("> 0")."""
        p = r.param(name)
        if p is None:
            return default
        text = strip_quotes(p.value)
        if is_number_literal(text):
            value = float(text)
            if rule == "any" or (rule == ">= 0" and value >= 0) or (rule == "> 0" and value > 0):
                return value
        shown = "a number" if rule == "any" else f"a number {rule}"
        r.problem(p, f"`{p.name} = {p.value}` is not {shown}; {default:g} is used", hint=f"write e.g. `{p.name} = {default:g}`")
        return default

    def word(name: str, default: str) -> str:
        p = r.param(name)
        if p is None:
            return default
        if name == "default_vtype" and p.value.lower() not in KNOWN_TYPES:
            r.problem(p, f"`{p.name} = {p.value}` is not a vehicle type today's tools know; {default} is used",
                      hint="write e.g. `default_vtype = kayak`")
            return default
        return p.value

    defaults = SpoofDefaults(
        refresh_interval=number("refresh_interval", 0.5), heading=number("default_hdg", 45.0, rule="any"),
        speed=number("default_spd", 0.0, rule="> 0"), length=number("default_length", 5.0, rule="> 0"),
        vtype=word("default_vtype", "kayak"), color=word("default_color", "purple"),
        group=word("default_group", ""), vsource=word("default_vsource", ""),
        duration=number("default_duration", 0.0), app_tick=r.app_tick())
    requests = tuple(p.value for p in reversed(r.all("spoof")) if p.value)
    app = SpoofNode(block.app, defaults, requests)
    probe = SpoofNode(block.app, defaults, ())
    for p in r.all("spoof"):
        if p.value and not probe.request(p.value):
            r.problem(p, f"`{p.name} = {p.value}` is not a spoof request (x=, y= numbers; names letters and digits)",
                      code=R102, hint="write e.g. `spoof = x=20, y=-40, name=zed, hdg=90, spd=1`")
    app.config_problems = r.problems
    return app
