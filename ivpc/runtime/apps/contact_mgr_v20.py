"""pContactMgrV20: today's contact manager, alerts by id, requested by the helm's behaviors.

Facts from today's source (`ivp/src/pContactMgrV20/ContactMgrV20.cpp`, `CMAlert.cpp`; read, not
copied):

* Contacts come from NODE_REPORTs (ownship's own name, any case, is ignored), each kept with its
  last report and extrapolated along its heading, the speed decaying linearly over `decay`
  (start,end s; default 15,30). A contact with no report for `contact_max_age` s (default 60),
  or farther than 1.05 x `reject_range` (default 2000; `off`), is retired.
* **Alerts** are kept by id. `alert = id=ID, var=V, val=PATTERN` (or `on_flag=V=PATTERN`,
  `off_flag=...`, `alert_range=R`, `cpa_range=R2`) lines with one id add to one alert; the block's
  lines are read last line first. A behavior asks for its own alert at helm start with
  `BCM_ALERT_REQUEST = id=avdcol_, on_flag=CONTACT_INFO=name=$[VNAME] # contact=$[VNAME],
  alert_range=80, cpa_range=88`, handled the same way. `alert_range` raises `cpa_range` to it,
  `cpa_range` lowers `alert_range` to it. An alert without `alert_range` (or without any flag) is
  not valid and never fires; `action=disable`/`enable` switch an id off/on.
* Each iteration, per contact and alert id: the alert **applies** when the contact is within
  `cpa_range` and either within `alert_range` or its closest point of approach (ownship's present
  heading and speed, the contact's extrapolated track, no time limit) is within `alert_range`
  (`alert_range = 0` is no range test). Entering: the on-flags are posted once
  (`$[VNAME] $[X] $[Y] $[LAT] $[LON] $[HDG] $[DEP] $[VTYPE] $[GROUP] $[UTIME]`, `%[VNAME]` ...);
  leaving: the off-flags. With `hold_alerts_for_helm`, no alert before the helm was seen in
  DRIVE (IVPHELM_STATE).
* Posts, each when it changes: CONTACTS_LIST, CONTACTS_ALERTED (`(name,id)` pairs),
  CONTACTS_COUNT (alerted contacts), CONTACTS_RETIRED, CONTACT_CLOSEST (+ _TIME),
  CONTACT_CLOSEST_RANGE with `post_closest_range`; CONTACTS_RECAP every `recap_interval` s;
  ALERT_VERBOSE on each transition with `alert_verbose`; a VIEW_CIRCLE of the largest alert range
  with `display_radii`.

Not modelled: contact filters of the manager and of alerts (match_/ignore_ name, group, type,
region), early warnings, range reports (BCM_REPORT_REQUEST), enable/disable/expunge variables,
max_contacts culling. Ages are on the manager's clock from the time a report arrived.
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass, field

from ivpc.geometry import GeoOrigin, latlon_to_local, local_to_latlon
from ivpc.ir.models import ProcessConfig
from ivpc.ir.values import is_number_literal, split_quoted, strip_quotes
from ivpc.runtime.apps.base import R102, ConfigReader, SimApp, format_value
from ivpc.runtime.apps.contact_mgr import cpa_distance
from ivpc.runtime.apps.node_reporter import NodeRecord, parse_node_report
from ivpc.runtime.behaviors._common import decayed_travel
from ivpc.runtime.moosdb import Message, Value
from ivpc.schemas.apps import CONTACT_MGR_V20

CPA_HORIZON = 36000.0  # today's updateRanges: "10 hours"


@dataclass
class AlertSpec:
    """One alert id (today's CMAlert)."""

    on_flags: list[tuple[str, str]] = field(default_factory=list)
    off_flags: list[tuple[str, str]] = field(default_factory=list)
    alert_range: float = -1.0
    cpa_range: float = -1.0
    disabled: bool = False
    _raw: set[str] = field(default_factory=set)

    def set_range(self, value: float) -> None:
        self.alert_range = value
        self.cpa_range = max(self.cpa_range, value)

    def set_cpa_range(self, value: float) -> None:
        self.cpa_range = value
        self.alert_range = min(self.alert_range, value)

    def add_flag(self, flags: list[tuple[str, str]], text: str) -> bool:
        text = text.strip()
        if text in self._raw:
            return True
        var, _, value = text.partition("=")
        if not var.strip() or not value.strip():
            return False
        self._raw.add(text)
        flags.append((var.strip(), value.strip()))
        return True

    @property
    def valid(self) -> bool:
        return self.alert_range != -1 and bool(self.on_flags or self.off_flags)


def add_alert(alerts: dict[str, AlertSpec], text: str) -> str | None:
    """One `alert =` line or BCM_ALERT_REQUEST value into `alerts`; the problem, or None."""
    parts = split_quoted(text, ",")
    fields = [(k.strip().lower(), v.strip()) for k, _, v in (p.partition("=") for p in parts)]
    alert_id = next((v for k, v in fields if k == "id"), "") or "no_id"
    if "action=disable" in text.lower() or "action=enable" in text.lower():
        if alert_id != "no_id" and alert_id in alerts:
            alerts[alert_id].disabled = "action=disable" in text.lower()
        return None
    alert = alerts.setdefault(alert_id, AlertSpec())
    var = pattern = ""
    for key, raw in fields:
        value = strip_quotes(raw)
        ok = True
        if key == "id":
            continue
        if key == "var":
            var = value
        elif key in ("val", "pattern"):
            pattern = value
        elif key in ("on_flag", "onflag"):
            ok = alert.add_flag(alert.on_flags, value)
        elif key in ("off_flag", "offflag"):
            ok = all(alert.add_flag(alert.off_flags, part) for part in value.split("#"))
        elif key in ("alert_range", "cpa_range") and is_number_literal(value):
            if float(value) < 0:
                ok = False
            elif key == "alert_range":
                alert.set_range(float(value))
            else:
                alert.set_cpa_range(float(value))
        elif key in ("match_name", "ignore_name", "match_group", "ignore_group", "match_type", "ignore_type",
                     "match_region", "ignore_region", "strict_ignore"):
            continue  # filters: accepted, not modelled
        else:
            ok = False
        if not ok:
            return f"unhandled alert config component: {key}"
    if var and pattern:
        alert.add_flag(alert.on_flags, f"{var}={pattern}")
    return None


@dataclass
class Tracked:
    record: NodeRecord
    x: float
    y: float
    received: float
    alerted: set[str] = field(default_factory=set)


@dataclass(frozen=True)
class ContactMgrV20Config:
    decay: tuple[float, float] = (15.0, 30.0)
    contact_max_age: float = 60.0
    reject_range: float = 2000.0
    recap_interval: float = 1.0
    display_radii: bool = False
    post_closest_range: bool = False
    alert_verbose: bool = False
    hold_alerts_for_helm: bool = False
    app_tick: float = 4.0


class ContactMgrV20(SimApp):
    def __init__(self, name: str, ownship: str, config: ContactMgrV20Config, alerts: dict[str, AlertSpec], *,
                 origin: GeoOrigin | None = None) -> None:
        super().__init__(name, config.app_tick)
        self.ownship = ownship
        self.config = config
        self.alerts = alerts
        self.origin = origin
        self.contacts: dict[str, Tracked] = {}
        self.nav: dict[str, float] = {}
        self.retired: list[str] = []
        self.helm_in_drive = False
        self._posted: dict[str, Value] = {}
        self._recap_posted = 0.0

    def on_startup(self) -> None:
        for var in ("NODE_REPORT", "BCM_ALERT_REQUEST", "BCM_DISPLAY_RADII", "IVPHELM_STATE",
                    "NAV_X", "NAV_Y", "NAV_HEADING", "NAV_SPEED"):
            self.register(var)

    def on_new_mail(self, mail: list[Message]) -> None:
        now = self.now()
        for message in mail:
            value = message.value
            if message.var == "NODE_REPORT" and isinstance(value, str):
                self._report(value, now)
            elif message.var == "BCM_ALERT_REQUEST" and isinstance(value, str):
                problem = add_alert(self.alerts, value)
                if problem is not None:
                    self.notify("CONTACT_MGR_WARNING", f"Unhandled Alert Request: {value}")
            elif message.var == "IVPHELM_STATE" and value == "DRIVE":
                self.helm_in_drive = True
            elif message.var == "BCM_DISPLAY_RADII" and isinstance(value, str):
                self.config = _replace_radii(self.config, value)
            elif isinstance(value, float):
                self.nav[message.var] = value

    def _report(self, text: str, now: float) -> None:
        record = parse_node_report(text)
        if record is None or record.name.lower() == self.ownship.lower():
            return
        if record.x is not None and record.y is not None:
            x, y = record.x, record.y
        elif self.origin is not None and record.lat is not None and record.lon is not None:
            x, y = latlon_to_local(self.origin, record.lat, record.lon)
        else:
            return
        known = self.contacts.get(record.name)
        if known is None:
            self.contacts[record.name] = Tracked(record, x, y, now)
            if self.config.alert_verbose:
                self.notify("ALERT_VERBOSE", f"new_contact={record.name}")
        else:
            known.record, known.x, known.y, known.received = record, x, y, now
        if record.name in self.retired:
            self.retired.remove(record.name)

    # --- per tick --------------------------------------------------------------------------------

    def _extrapolated(self, contact: Tracked, now: float) -> tuple[float, float]:
        start, end = self.config.decay
        travel = decayed_travel(contact.record.speed, max(0.0, now - contact.received), start, end)
        heading = math.radians(contact.record.heading)
        return contact.x + travel * math.sin(heading), contact.y + travel * math.cos(heading)

    def iterate(self) -> None:
        now = self.now()
        osx, osy = self.nav.get("NAV_X"), self.nav.get("NAV_Y")
        own = (osx or 0.0, osy or 0.0, self.nav.get("NAV_HEADING", 0.0), self.nav.get("NAV_SPEED", 0.0))
        ranges: dict[str, tuple[float, float]] = {}
        for name, contact in self.contacts.items():
            cx, cy = self._extrapolated(contact, now)
            actual = math.hypot(own[0] - cx, own[1] - cy)
            cpa = cpa_distance(own, (cx, cy, contact.record.heading, contact.record.speed), CPA_HORIZON)
            ranges[name] = (actual, cpa)
        if osx is not None and osy is not None and (not self.config.hold_alerts_for_helm or self.helm_in_drive):
            for name, contact in self.contacts.items():
                self._check_alerts(contact, now, *ranges[name])
        self._retire(now, ranges)
        self._post_summaries(now, ranges)
        if self.config.display_radii and self.alerts and osx is not None and osy is not None:
            radius = max(a.alert_range for a in self.alerts.values())
            if radius > 0:
                self.notify("VIEW_CIRCLE", f"x={format_value(round(osx, 2))},y={format_value(round(osy, 2))},"
                                           f"radius={format_value(radius)},label=alert_{self.ownship},"
                                           "edge_color=gray65,vertex_size=0,edge_size=1,duration=3")

    def _applies(self, alert: AlertSpec, contact: Tracked, now: float, actual: float, cpa: float) -> bool:
        if alert.disabled or not alert.valid or now - contact.received > self.config.contact_max_age:
            return False
        if alert.alert_range > 0:
            if actual > alert.cpa_range:
                return False
            if actual > alert.alert_range and cpa > alert.alert_range:
                return False
        return True

    def _check_alerts(self, contact: Tracked, now: float, actual: float, cpa: float) -> None:
        for alert_id, alert in sorted(self.alerts.items()):
            applies = self._applies(alert, contact, now, actual, cpa)
            if applies == (alert_id in contact.alerted):
                continue
            flags = alert.on_flags if applies else alert.off_flags
            if applies:
                contact.alerted.add(alert_id)
            else:
                contact.alerted.discard(alert_id)
            for var, pattern in flags:
                self._post_flag(var, pattern, contact, now)
            if self.config.alert_verbose:
                transition = "off-->alerted" if applies else "alerted-->off"
                text = (f"contact={contact.record.name},alert_id={alert_id},{transition},"
                        f"alert_range={alert.alert_range:.1f},alert_range_cpa={alert.cpa_range:.1f},"
                        f"range_actual={actual:.1f}")
                self.notify("ALERT_VERBOSE", text + (f",range_cpa={cpa:.1f}" if applies else ""))

    def _post_flag(self, var: str, pattern: str, contact: Tracked, now: float) -> None:
        record = contact.record
        lat, lon = record.lat, record.lon
        if (lat is None or lon is None) and self.origin is not None:
            lat, lon = local_to_latlon(self.origin, contact.x, contact.y)
        macros = {
            "$[X]": format_value(round(contact.x, 2)), "$[Y]": format_value(round(contact.y, 2)),
            "$[LAT]": "" if lat is None else f"{lat:.6f}", "$[LON]": "" if lon is None else f"{lon:.6f}",
            "$[HDG]": format_value(round(record.heading, 2)), "$[DEP]": format_value(round(record.depth, 2)),
            "$[VNAME]": record.name, "$[VTYPE]": record.type, "$[GROUP]": "",
            "$[UTIME]": "" if record.time is None else format_value(round(record.time, 2)),
            "%[VNAME]": record.name, "%[VTYPE]": record.type.lower(), "%[GROUP]": "",
        }
        for macro, text in macros.items():
            var = var.replace(macro, text) if macro not in ("$[GROUP]", "%[GROUP]") else var
            pattern = pattern.replace(macro, text)
        unquoted = strip_quotes(pattern)
        if is_number_literal(pattern) and unquoted == pattern:
            self.notify(var, float(pattern))
        else:
            self.notify(var, unquoted)

    def _retire(self, now: float, ranges: dict[str, tuple[float, float]]) -> None:
        reject = self.config.reject_range
        for name in list(self.contacts):
            contact = self.contacts[name]
            too_far = reject > 0 and ranges[name][0] > reject * 1.05
            if now - contact.received > self.config.contact_max_age or too_far:
                del self.contacts[name]
                self.retired.insert(0, name)
                del self.retired[5:]

    def _post_changed(self, var: str, value: Value) -> None:
        if self._posted.get(var) != value:
            self._posted[var] = value
            self.notify(var, value)

    def _post_summaries(self, now: float, ranges: dict[str, tuple[float, float]]) -> None:
        self._post_changed("CONTACTS_RETIRED", ",".join(self.retired))
        names = list(self.contacts)
        self._post_changed("CONTACTS_LIST", ",".join(names))
        alerted = [(n, a) for n in names for a in sorted(self.contacts[n].alerted)]
        self._post_changed("CONTACTS_ALERTED", ",".join(f"({n},{a})" for n, a in alerted))
        self._post_changed("CONTACTS_COUNT", float(len({n for n, _ in alerted})))
        if names:
            closest = min(names, key=lambda n: ranges[n][0])
            if self._posted.get("CONTACT_CLOSEST") != closest:
                self._post_changed("CONTACT_CLOSEST", closest)
                self.notify("CONTACT_CLOSEST_TIME", now)
            if self.config.post_closest_range:
                self._post_changed("CONTACT_CLOSEST_RANGE", float(int(ranges[closest][0])))
        interval = self.config.recap_interval
        if interval > 0 and now - self._recap_posted > interval:
            self._recap_posted = now
            recap = " # ".join(f"vname={n},range={ranges[n][0]:.2f},age={now - self.contacts[n].received:.2f}"
                               for n in names)
            self.notify("CONTACTS_RECAP", recap)


def _replace_radii(config: ContactMgrV20Config, text: str) -> ContactMgrV20Config:
    from dataclasses import replace

    word = text.strip().lower()
    if word in ("true", "false"):
        return replace(config, display_radii=word == "true")
    return config


def _off_or_number(text: str, default: float) -> float:
    """`off` (-1: no limit) or a number > 0 (recap_interval, reject_range); else the default."""
    raw = strip_quotes(text).strip()
    if raw.lower() == "off":
        return -1.0
    return float(raw) if is_number_literal(raw) and float(raw) > 0 else default


def build_contact_mgr_v20(block: ProcessConfig, community: str, rng: random.Random, *,
                          origin: GeoOrigin | None = None) -> ContactMgrV20:
    r = ConfigReader(block, CONTACT_MGR_V20)
    alerts: dict[str, AlertSpec] = {}
    for p in reversed(r.all("alert")):  # today's OnStartUp reads the block last line first
        problem = add_alert(alerts, p.value)
        if problem is not None:
            r.problem(p, f"alert: {problem}", code=R102,
                      hint='write `alert = id=avd, var=CONTACT_INFO, val="name=$[VNAME] # contact=$[VNAME]", '
                           'alert_range=80, cpa_range=100`')
    decay = r.value("decay")
    config = ContactMgrV20Config(
        decay=(float(decay[0]), float(decay[1])) if isinstance(decay, tuple) and len(decay) == 2 else (15.0, 30.0),
        contact_max_age=r.number("contact_max_age"),
        reject_range=_off_or_number(r.text("reject_range"), 2000.0),
        recap_interval=_off_or_number(r.text("recap_interval"), 1.0),
        display_radii=r.flag("display_radii"),
        post_closest_range=r.flag("post_closest_range"),
        alert_verbose=r.flag("alert_verbose"),
        hold_alerts_for_helm=r.flag("hold_alerts_for_helm"),
        app_tick=r.app_tick(),
    )
    app = ContactMgrV20(block.app, community, config, alerts, origin=origin)
    app.config_problems = r.problems
    return app
