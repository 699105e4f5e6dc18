"""What today's contact behaviors share (IvPContactBehavior as today's helm runs it).

Facts from today's source (ivp/src/lib_behaviors/IvPContactBehavior.cpp, IvPBehavior.cpp,
ivp/src/lib_geodaid/ContactLedger.cpp, pHelmIvP/HelmIvP.cpp; read, not copied):

* The contact is read from the helm's contact ledger, which today's helm never asks to
  extrapolate: a behavior sees the contact's *last reported* position, heading and speed. The
  behavior's own `extrapolate` and `decay` parameters are accepted and have no effect (the code that
  used them is compiled out).
* An update (`update_platform`) reads ownship (NAV_X/Y/HEADING/SPEED; no X/Y or heading is an
  error) and the contact: no contact name is fine (nothing to do) unless `on_no_contact_ok =
  false`; a contact without x/y/heading/speed is "<contact> x/y/heading/speed info not found", a
  warning (an error with `on_no_contact_ok = false`). It then makes the relations of the two
  vessels (`ivpc.runtime.behaviors.cpx`).
* `exit_on_filter_group` / `_vtype` / `_region`: the behavior completes when the contact no longer
  passes its match/ignore filters on that attribute.
* The bearing line (`bearing_lines = colour:threshold, ...`, `bearing_line_show`): a VIEW_SEGLIST
  from ownship to the contact, coloured by the first entry whose threshold the behavior's
  relevance (or the range, with `info:range`) does not exceed; labelled `<vehicle>_<behavior>`.
* Macros in flags: today's IvPBehavior ones ($[OWNSHIP], $[BHVNAME], $[BHVTYPE], $[PWT],
  $[CONTACT], $[UTC], $[OSX], $[OSY], $[OSH], $[OSV]) and the contact's ($[CNX], $[CNY], $[CNH],
  $[CNV], $[CN_NAME], $[CN_VTYPE], $[CN_GROUP], $[CN_RANGE], $[RANGE], $[ROC], $[OS_CN_REL_BNG],
  $[CN_OS_REL_BNG], $[BNG_RATE], $[CN_SPD_IN_OS_POS], $[OS_FORE_OF_CN] ... $[CN_STAR_OF_OS]), in
  both $[X] and $(X) forms; numbers as today's doubleToStringX writes them.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from ivpc.geometry import XYPolygon, parse_polygon
from ivpc.ir.colors import is_color
from ivpc.ir.condition import atof, is_number
from ivpc.ir.values import helm_split
from ivpc.runtime.behavior import HelmServices
from ivpc.runtime.behaviors._common import ContactBehavior, bool_setter, fmt, parsed_setter, text_setter
from ivpc.runtime.behaviors.cpx import ContactRelations, CPXEngine, angle360, rel_ang, relations
from ivpc.runtime.ivpfunction import IvPDomain


def fmt_x(value: float, digits: int) -> str:
    """A number as today's doubleToStringX writes it: `digits` decimals, trailing zeros dropped."""
    if not math.isfinite(value):
        return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf")
    return fmt(value, digits)


def expand(text: str, macro: str, value: str) -> str:
    """Today's macroExpand: both `$(MACRO)` and `$[MACRO]`."""
    return text.replace(f"$({macro})", value).replace(f"$[{macro}]", value)


class TodaysContactBehavior(ContactBehavior):
    """Base of today's contact behaviors (AvdColregs, Convoy): the contact as today's helm gives
    it, the relations of the two vessels, filters, the bearing line and the macros."""

    def __init__(self, helm: HelmServices, domain: IvPDomain) -> None:
        super().__init__(helm, domain)
        self.osx = self.osy = self.osh = self.osv = 0.0
        self.cnx = self.cny = self.cnh = self.cnv = 0.0
        self.contact_range = 0.0
        self.cn_group = ""
        self.cn_vtype = ""
        self.cnos: ContactRelations | None = None
        self.engine: CPXEngine | None = None
        # m_relevance of today's IvPContactBehavior: the bearing line's colour index (behaviors that
        # keep their relevance elsewhere leave it at 0).
        self.relevance = 0.0
        self.completed = False
        self.post_per_contact_info = False
        self.exit_on_filter = {"group": False, "vtype": False, "region": False}
        self.filters: dict[str, list[str]] = {}
        self.regions: dict[str, list[XYPolygon]] = {"match": [], "ignore": []}
        self.bearing_show = False
        self.bearing_label_show = False
        self.bearing_info = "relevance"
        self.bearing_colors: list[tuple[str, float]] = []

    def init_todays_contact(self, *, time_on_leg: float) -> None:
        """Declare the contact parameters (after `init_contact_params`'s table) as today's reads them."""
        self.init_contact_params(time_on_leg=time_on_leg)
        self.decay_start, self.decay_end = 15.0, 30.0
        self.accept("post_per_contact_info", bool_setter("post_per_contact_info", self._set_per_contact,
                                                         lambda: self.post_per_contact_info))
        for what in ("group", "vtype", "region"):
            self.accept(f"exit_on_filter_{what}", bool_setter(f"exit_on_filter_{what}", self._exit_setter(what),
                                                              self._exit_getter(what)))
        for side in ("match", "ignore"):
            for what in ("name", "group", "type"):
                self.accept(f"{side}_{what}", text_setter(f"{side}_{what}", self._filter_setter(side, what)))
            self.accept(f"{side}_region", parsed_setter(f"{side}_region", parse_polygon, self._region_setter(side)))
        self.accept("bearing_lines", text_setter("bearing_lines", self._set_bearing_lines), "bearing_line_config")
        self.accept("bearing_line_show", bool_setter("bearing_line_show", self._set_bearing_show,
                                                     lambda: self.bearing_show))
        self.accept("bearing_line_label_show", bool_setter("bearing_line_label_show", self._set_bearing_label,
                                                           lambda: self.bearing_label_show))

    # --- setters --------------------------------------------------------------------------------

    def _set_per_contact(self, flag: bool) -> None:
        self.post_per_contact_info = flag

    def _exit_setter(self, what: str) -> Callable[[bool], None]:
        def assign(flag: bool) -> None:
            self.exit_on_filter[what] = flag
        return assign

    def _exit_getter(self, what: str) -> Callable[[], bool]:
        return lambda: self.exit_on_filter[what]

    def _filter_setter(self, side: str, what: str) -> Callable[[str], None]:
        def assign(text: str) -> None:
            names = [n.strip().lower() for n in text.split(",") if n.strip()]
            self.filters.setdefault(f"{side}_{what}", []).extend(names)
        return assign

    def _region_setter(self, side: str) -> Callable[[XYPolygon], None]:
        def assign(polygon: XYPolygon) -> None:
            self.regions[side].append(polygon)
        return assign

    def _set_bearing_lines(self, text: str) -> None:
        self.bearing_show = False
        valid = True
        for part in helm_split(text, ","):
            left, _, right = (p.strip() for p in part.partition(":"))
            if left.lower() == "info" and right in ("range", "relevance"):
                self.bearing_info = right
                continue
            number = atof(right) if is_number(right) else None
            if is_color(left.lower()) and number is not None and valid:
                self.bearing_colors.append((left.lower(), number))
                self.bearing_show = True
            else:
                valid = False

    def _set_bearing_show(self, flag: bool) -> None:
        self.bearing_show = flag

    def _set_bearing_label(self, flag: bool) -> None:
        self.bearing_label_show = flag

    # --- the update -----------------------------------------------------------------------------

    def mark_complete(self) -> None:
        """setComplete: the engine posts the endflags; the behavior stops updating its contact."""
        self.completed = True
        self.set_complete()

    def update_platform(self) -> bool:
        """Today's updatePlatformInfo: ownship, then the contact and the relations of the two.
        False when there is nothing to act on this iteration."""
        pose = self.ownship()
        if not pose.has_position:
            self.error("No ownship X/Y info in info_buffer.")
            return False
        if "NAV_HEADING" in pose.missing:
            self.error("No ownship heading info in info_buffer.")
            return False
        self.osx, self.osy, self.osh, self.osv = pose.x, pose.y, angle360(pose.heading), pose.speed
        if self.completed:
            return True
        if not self.contact_name:
            if not self.on_no_contact_ok:
                self.error("contact IDX not set.")
            return False
        if self.contact_name.lower() == "unset_ok":
            return False
        if getattr(self, "registered_contact", "") != self.contact_name:
            self.add_info_vars(*self.contact_info_vars())
            self.registered_contact = self.contact_name
        state = self.contact(self.contact_name)
        prefix = self.contact_name.upper() + "_NAV_"
        if state is None or f"{prefix}HEADING" in state.missing or f"{prefix}SPEED" in state.missing:
            message = f"{self.contact_name} x/y/heading/speed info not found"
            if self.on_no_contact_ok:
                self.warn(message)
            else:
                self.error(message)
            return False
        self.cnx, self.cny, self.cnh, self.cnv = state.x, state.y, angle360(state.heading), state.speed
        self.cn_group = self.get_string(prefix + "GROUP") or ""
        self.cn_vtype = self.get_string(prefix + "TYPE") or ""
        self.engine = CPXEngine(self.cnx, self.cny, self.cnh, self.cnv, self.osx, self.osy, self.osh)
        reverse = CPXEngine(self.osx, self.osy, self.osh, max(self.osv, 0.0), self.cnx, self.cny, self.cnh)
        self.contact_range = math.hypot(self.osx - self.cnx, self.osy - self.cny)
        self.cnos = relations(self.engine, reverse, self.osh, self.osv, self.cnh, self.cnv)
        return True

    def filter_summary(self) -> str:
        """The contact filters as today's ExFilterSet::getSummary lists them (sent with an alert
        request so the contact manager applies them too)."""
        parts: list[str] = []
        for what in ("group", "name", "type"):
            for side in ("ignore", "match"):
                parts.extend(f"{side}_{what}={n}" for n in sorted(set(self.filters.get(f"{side}_{what}", []))))
        for side in ("ignore", "match"):
            parts.extend(f"{side}_region=" + "pts={" + ":".join(f"{fmt_x(x, 1)},{fmt_x(y, 1)}" for x, y in p.vertices)
                         + "}" for p in self.regions[side])
        if self.filters.get("ignore_type") or self.filters.get("ignore_group"):
            parts.append("strict_ignore=false")
        return ", ".join(parts)

    def filter_check_holds(self) -> bool:
        """False when an `exit_on_filter_*` attribute of the contact fails its filters."""
        checks = (("vtype", "type", self.cn_vtype), ("group", "group", self.cn_group))
        for exit_key, what, value in checks:
            if not self.exit_on_filter[exit_key]:
                continue
            match, ignore = self.filters.get(f"match_{what}", []), self.filters.get(f"ignore_{what}", [])
            if (match and value.lower() not in match) or value.lower() in ignore:
                return False
        if self.exit_on_filter["region"]:
            inside = [p.contains(self.cnx, self.cny) for p in self.regions["match"]]
            if (inside and not any(inside)) or any(p.contains(self.cnx, self.cny) for p in self.regions["ignore"]):
                return False
        return True

    # --- posts ----------------------------------------------------------------------------------

    def post_viewable_bearing_line(self, active: bool = True) -> None:
        """postViewableBearingLine: the VIEW_SEGLIST from ownship to the contact."""
        if not self.bearing_show:
            return
        label = f"{self.vehicle_name()}_{self.name}"
        if not active:
            self.post("VIEW_SEGLIST", f"pts={{0,0:9,0:0,9}},active=false,label={label}")
            return
        index = self.contact_range if self.bearing_info == "range" else self.relevance
        color = next((c for c, threshold in self.bearing_colors if index <= threshold), "blank")
        label_color = "white" if self.bearing_label_show else "off"
        self.post("VIEW_SEGLIST",
                  f"pts={{{fmt_x(self.osx, 1)},{fmt_x(self.osy, 1)}:{fmt_x(self.cnx, 1)},{fmt_x(self.cny, 1)}}},"
                  f"label={label},label_color={label_color},edge_color={color},time={fmt_x(self.now(), 2)},"
                  f"duration=100")

    def relative_bearing_text(self) -> str:
        """The bearing from ownship to the contact (setComplete's post mortem)."""
        return fmt_x(rel_ang(self.osx, self.osy, self.cnx, self.cny), 1)

    def expand_macros(self, text: str) -> str:
        if "$" not in text:
            return text
        number = {"PWT": self.pwt, "UTC": self.now(), "OSX": self.osx, "OSY": self.osy, "OSH": self.osh,
                  "OSV": self.osv, "CNX": self.cnx, "CNY": self.cny, "CNH": self.cnh, "CNV": self.cnv}
        words = {"OWNSHIP": self.vehicle_name(), "BHVNAME": self.name, "BHVTYPE": self.KIND,
                 "CONTACT": self.contact_name, "CN_NAME": self.contact_name, "CN_VTYPE": self.cn_vtype,
                 "CN_GROUP": self.cn_group, "CN_RANGE": fmt_x(self.contact_range, 1),
                 "RANGE": fmt_x(self.contact_range, 1)}
        for macro in ("OWNSHIP", "BHVNAME", "BHVTYPE"):
            text = expand(text, macro, words[macro])
        text = expand(text, "PWT", fmt_x(number["PWT"], 3))
        text = expand(text, "CONTACT", words["CONTACT"])
        for macro in ("UTC", "OSX", "OSY", "OSH", "OSV", "CNX", "CNY", "CNH", "CNV"):
            text = expand(text, macro, fmt_x(number[macro], 3))
        for macro in ("CN_NAME", "CN_VTYPE", "CN_GROUP", "CN_RANGE", "RANGE"):
            text = expand(text, macro, words[macro])
        cnos = self.cnos
        if cnos is not None:
            for macro, value in (("ROC", cnos.rate_of_closure), ("OS_CN_REL_BNG", cnos.os_cn_rel_bng),
                                 ("CN_OS_REL_BNG", cnos.cn_os_rel_bng), ("BNG_RATE", cnos.bearing_rate),
                                 ("CN_SPD_IN_OS_POS", cnos.cn_spd_in_os_pos)):
                text = expand(text, macro, fmt_x(value, 1))
            for macro in ("OS_FORE_OF_CN", "OS_AFT_OF_CN", "OS_PORT_OF_CN", "OS_STAR_OF_CN", "CN_FORE_OF_OS",
                          "CN_AFT_OF_OS", "CN_PORT_OF_OS", "CN_STAR_OF_OS"):
                text = expand(text, macro, "true" if getattr(cnos, macro.lower()) else "false")
        return text

