"""pBasicContactMgr: contact records from NODE_REPORTs, alerts that cue the helm, as an in-process app.

Facts from shared/notes/seed-platform.md §16 (manual L10163-10573) and §13.6 (Berta):

* Every NODE_REPORT (either format, `ivpc.runtime.apps.node_reporter.parse_node_report`) updates the
  record of the contact it names; reports carrying ownship's name (the community) are ignored.
* An unalerted contact is alerted when `range < ALERT_RANGE`, or when `range < ALERT_CPA_RANGE`
  and the closest point of approach within ALERT_CPA_TIME s (both tracks extrapolated in straight
  lines) is below ALERT_RANGE. Then each `ALERT = var=<VAR>, val=<content>` is posted once, with
  the macros `$[VNAME] $[X] $[Y] $[LAT] $[LON] $[HDG] $[SPD] $[DEP] $[VTYPE] $[UTIME]` filled
  in (in the var too). An ALERT line may carry its own `alert_range=` / `cpa_range=`; each
  alert fires once per contact, at its own range.
* `CONTACT_RESOLVED = <name>` moves the contact back to the unalerted list; it can alert again.
* A contact without a report for CONTACT_MAX_AGE s is retired (dropped from the other lists).
* CONTACTS_LIST, CONTACTS_ALERTED, CONTACTS_UNALERTED, CONTACTS_RETIRED, CONTACTS_RECAP are
  posted only when their content changes; DISPLAY_RADII posts the two ranges as VIEW_POLYGONs
  around ownship.

Ages are measured on the manager's clock from the time it received a report (report times are
simulated and carry no other meaning here).
"""

from __future__ import annotations

import math
import random
import re
from dataclasses import dataclass, field

from ivpc.geometry import GeoOrigin, XYPolygon, latlon_to_local, local_to_latlon, radial_vertices
from ivpc.ir.models import Param, ProcessConfig
from ivpc.ir.values import strip_quotes
from ivpc.runtime.apps.base import R102, ConfigProblem, ConfigReader, SimApp, format_value
from ivpc.runtime.apps.node_reporter import NodeRecord, parse_node_report
from ivpc.runtime.moosdb import Message
from ivpc.schemas.apps import CONTACT_MGR, CONTACT_MGR_ALERT, AlertSpec


@dataclass(frozen=True)
class ContactMgrConfig:
    alerts: tuple[AlertSpec, ...] = ()
    alert_range: float = 1000.0
    alert_cpa_range: float = 1000.0
    alert_cpa_time: float = 0.0
    contact_max_age: float = 3600.0
    display_radii: bool = False
    app_tick: float = 4.0


@dataclass
class Contact:
    record: NodeRecord
    x: float
    y: float
    received: float
    # Indices of the ALERT lines already posted for this contact (each alert fires once, so an
    # alert with a smaller range still fires after a wider one has).
    fired: set[int] = field(default_factory=set)
    retired: bool = False

    @property
    def alerted(self) -> bool:
        return bool(self.fired)


def cpa_distance(own: tuple[float, float, float, float], other: tuple[float, float, float, float],
                 horizon: float) -> float:
    """Closest distance over [0, horizon] s; each track is (x, y, heading deg, speed m/s)."""
    px, py = other[0] - own[0], other[1] - own[1]
    vx = other[3] * math.sin(math.radians(other[2])) - own[3] * math.sin(math.radians(own[2]))
    vy = other[3] * math.cos(math.radians(other[2])) - own[3] * math.cos(math.radians(own[2]))
    speed2 = vx * vx + vy * vy
    t = 0.0 if speed2 == 0 or horizon <= 0 else max(0.0, min(horizon, -(px * vx + py * vy) / speed2))
    return math.hypot(px + vx * t, py + vy * t)


_MACRO = re.compile(r"\$\[([A-Za-z]+)\]")


class ContactMgr(SimApp):
    def __init__(self, name: str, ownship: str, config: ContactMgrConfig, *, origin: GeoOrigin | None = None) -> None:
        super().__init__(name, config.app_tick)
        self.ownship = ownship
        self.config = config
        self.origin = origin
        self.contacts: dict[str, Contact] = {}
        self.nav: dict[str, float] = {}
        self.alert_log: list[tuple[float, str]] = []
        self._posted: dict[str, str] = {}

    def on_startup(self) -> None:
        for var in ("CONTACT_RESOLVED", "NODE_REPORT", "NAV_X", "NAV_Y", "NAV_HEADING", "NAV_SPEED", "NAV_DEPTH"):
            self.register(var)

    def on_new_mail(self, mail: list[Message]) -> None:
        now = self.now()
        for message in mail:
            if message.var == "NODE_REPORT" and isinstance(message.value, str):
                self._handle_report(message.value, now)
            elif message.var == "CONTACT_RESOLVED" and isinstance(message.value, str):
                name = strip_quotes(message.value)
                contact = self._find(name)
                if contact is not None and contact.alerted:
                    contact.fired.clear()
                    self.alert_log.append((now, f"Resolved: {contact.record.name}"))
            elif isinstance(message.value, float):
                self.nav[message.var] = message.value

    def _find(self, name: str) -> Contact | None:
        return self.contacts.get(name.lower())

    def _handle_report(self, text: str, now: float) -> None:
        record = parse_node_report(text)
        if record is None:
            self.notify("CONTACT_MGR_WARNING", f"Unhandled node report: {text[:80]}")
            return
        if record.name.lower() == self.ownship.lower():
            return
        if record.x is not None and record.y is not None:
            x, y = record.x, record.y
        elif self.origin is not None and record.lat is not None and record.lon is not None:
            x, y = latlon_to_local(self.origin, record.lat, record.lon)
        else:
            self.notify("CONTACT_MGR_WARNING", f"node report without x/y and no origin: {record.name}")
            return
        contact = self.contacts.get(record.name.lower())
        if contact is None:
            self.contacts[record.name.lower()] = Contact(record, x, y, now)
        else:
            contact.record, contact.x, contact.y, contact.received = record, x, y, now
            contact.retired = False

    # --- per tick --------------------------------------------------------------------------------

    def range_to(self, contact: Contact) -> float | None:
        own_x, own_y = self.nav.get("NAV_X"), self.nav.get("NAV_Y")
        if own_x is None or own_y is None:
            return None
        return math.hypot(contact.x - own_x, contact.y - own_y)

    def _triggered(self, contact: Contact, alert: AlertSpec, distance: float) -> bool:
        alert_range = self.config.alert_range if alert.alert_range is None else alert.alert_range
        cpa_range = self.config.alert_cpa_range if alert.cpa_range is None else alert.cpa_range
        if distance < alert_range:
            return True
        if distance >= cpa_range:
            return False
        own = (self.nav.get("NAV_X", 0.0), self.nav.get("NAV_Y", 0.0), self.nav.get("NAV_HEADING", 0.0),
               self.nav.get("NAV_SPEED", 0.0))
        other = (contact.x, contact.y, contact.record.heading, contact.record.speed)
        return cpa_distance(own, other, self.config.alert_cpa_time) < alert_range

    def iterate(self) -> None:
        now = self.now()
        for contact in self.contacts.values():
            if not contact.retired and now - contact.received > self.config.contact_max_age:
                contact.retired = True
                contact.fired.clear()
        for contact in self.contacts.values():
            if contact.retired or len(contact.fired) == len(self.config.alerts):
                continue
            distance = self.range_to(contact)
            if distance is None:
                continue
            for index, alert in enumerate(self.config.alerts):
                if index in contact.fired or not self._triggered(contact, alert, distance):
                    continue
                contact.fired.add(index)
                for flag_var, flag_value in alert.flags:
                    var, value = self.render(flag_var, contact), self.render(flag_value, contact)
                    self.notify(var, value)
                    self.alert_log.append((now, f"{var}={value}"))
        self._post_lists(now)
        if self.config.display_radii:
            self._post_radii()

    def render(self, template: str, contact: Contact) -> str:
        record = contact.record
        lat, lon = record.lat, record.lon
        if (lat is None or lon is None) and self.origin is not None:
            lat, lon = local_to_latlon(self.origin, contact.x, contact.y)
        fields = {
            "VNAME": record.name, "X": format_value(round(contact.x, 2)), "Y": format_value(round(contact.y, 2)),
            "LAT": "" if lat is None else f"{lat:.6f}", "LON": "" if lon is None else f"{lon:.6f}",
            "HDG": format_value(round(record.heading, 2)), "SPD": format_value(round(record.speed, 2)),
            "DEP": format_value(round(record.depth, 2)), "VTYPE": record.type,
            "UTIME": "" if record.time is None else format_value(round(record.time, 2)),
        }
        return _MACRO.sub(lambda m: fields.get(m.group(1).upper(), m.group(0)), template)

    def _post_changed(self, var: str, value: str, key: str | None = None) -> None:
        """Post only when the content changed (`key` tells apart posts that share a variable)."""
        slot = key or var
        if self._posted.get(slot, "") != value:
            self._posted[slot] = value
            self.notify(var, value)

    def _post_lists(self, now: float) -> None:
        live = [c for c in self.contacts.values() if not c.retired]
        self._post_changed("CONTACTS_LIST", ",".join(c.record.name for c in live))
        self._post_changed("CONTACTS_ALERTED", ",".join(c.record.name for c in live if c.alerted))
        self._post_changed("CONTACTS_UNALERTED", ",".join(c.record.name for c in live if not c.alerted))
        self._post_changed("CONTACTS_RETIRED", ",".join(c.record.name for c in self.contacts.values() if c.retired))
        recap = []
        for contact in live:
            distance = self.range_to(contact)
            shown = "n/a" if distance is None else f"{distance:.1f}"
            recap.append(f"name={contact.record.name},age={now - contact.received:.1f},range={shown}")
        self._post_changed("CONTACTS_RECAP", " # ".join(recap))

    def _post_radii(self) -> None:
        own_x, own_y = self.nav.get("NAV_X"), self.nav.get("NAV_Y")
        if own_x is None or own_y is None:
            return
        for label, radius in (("alert_range", self.config.alert_range), ("cpa_range", self.config.alert_cpa_range)):
            if radius <= 0:
                continue
            polygon = XYPolygon(vertices=radial_vertices(own_x, own_y, radius, 36, 0.1),
                                properties=(("label", f"{self.ownship}_{label}"),))
            self._post_changed("VIEW_POLYGON", polygon.spec(), key=f"VIEW_POLYGON:{label}")


def build_contact_mgr(block: ProcessConfig, community: str, rng: random.Random, *,
                      origin: GeoOrigin | None = None) -> ContactMgr | list[ConfigProblem]:
    r = ConfigReader(block, CONTACT_MGR)
    # The alert lines merged by id, as the app merges them; their problems are warnings (R102).
    for found in r.reading.problems:
        if found.spec is CONTACT_MGR_ALERT and isinstance(found.line, Param):
            r.problem(found.line, f"ALERT: {found.message}", code=R102, hint=found.hint)
    alerts = r.reading.combined.get("ALERT", ())
    config = ContactMgrConfig(
        alerts=tuple(a for a in alerts if isinstance(a, AlertSpec)) if isinstance(alerts, tuple) else (),
        alert_range=r.number("ALERT_RANGE"),
        alert_cpa_range=r.number("ALERT_CPA_RANGE"),
        alert_cpa_time=r.number("ALERT_CPA_TIME"),
        contact_max_age=r.number("CONTACT_MAX_AGE"),
        display_radii=r.flag("DISPLAY_RADII"),
        app_tick=r.app_tick(),
    )
    app = ContactMgr(block.app, community, config, origin=origin)
    app.config_problems = r.problems
    return app
