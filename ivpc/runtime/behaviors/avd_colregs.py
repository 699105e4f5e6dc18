"""BHV_AvdColregsV17, BHV_AvdColregsV19, BHV_AvdColregsV22: avoid a contact as the COLREGS say.

Facts from today's source (lib_behaviors-colregs/BHV_AvdColregsV17/V19/V22.cpp and the AOFs,
read, not copied). One mode machine, shared by the three versions:

* Every running iteration the behavior updates the contact (`_contact.TodaysContactBehavior`),
  completes when the contact fails an `exit_on_filter_*` filter or its range reaches
  1.1 x `completed_dist` (V17: `completed_dist`), then re-decides its **mode**. A mode is kept
  until its own release test fires; from `none` (and from `cpa`) every rule is tried, in order:
  - *overtaking* (rule 13): the contact is within 67.5 degrees of dead astern of its own heading,
    the range is closing and ownship's leg passes the contact; submode `starboard` when the
    contact is on ownship's port side, else `port`. Released (to none) beyond `pwt_outer_dist` or
    when the range opens; re-entered as cpa when the contact bears less than 22.5 degrees from
    its own bow or stern line; the passing side follows the bearing, with 5 degrees of hysteresis.
  - *headon* (rule 14): within twice `pwt_outer_dist`, and each vessel within 12 degrees of the
    other's bow. Released when the range opens (beyond `min_util_cpa_dist`), when ownship is aft
    of the contact, or when the two are passing port to port (starboard of each other by more than
    5 degrees each, or 7.5 together).
  - *standon_ot* (rule 17, overtaken): the contact bears 112.5..247.5 degrees from ownship, its leg
    passes ownship, and ownship's present CPA is below `max_util_cpa_dist`; submode inextremis when
    within `max_util_cpa_dist` and the CPA is below `min_util_cpa_dist`, else the contact's side.
  - *giveway* (rule 16): the contact bears less than 112.5 degrees to starboard and sees ownship
    more than 247.5 degrees round its bow (on its port side); submode `stern`, or `bow` when ownship
    already crosses its bow by more than `giveway_bow_dist` (default (2 max + min) / 3) or cannot
    turn behind it (`turn_radius`), or when ownship moves alongside it. Released to cpa when the
    range opens or ownship gets to the contact's starboard side.
  - *standon* (rule 17): the mirror of giveway (the contact on ownship's port side, crossing
    ownship's bow or stern, range closing); the submode guesses whether the contact will pass ahead
    or astern (bow, stern, unsure_bow, unsure_stern, unsure) from where it crosses and how it
    turns, neither once ownship is on its port side, inextremis when the CPA is below
    `min_util_cpa_dist` inside `max_util_cpa_dist`.
  - *cpa* (catch-all) inside `pwt_outer_dist`.
  `headon_only` (V22) turns every mode but headon into cpa. The contact's crossing of ownship's
  bow line, a release test of standon, is compared against the update made earlier in the same
  iteration, so today it never fires; neither does it here.
* The **function** (only while the relevance is above 0): headon AOF_R14, overtaking AOF_R13,
  giveway AOF_R16, standon a course/speed preference for holding the course and speed it had on
  entering stand-on (ZAIC_HDG 20 degrees, ZAIC_SPD up to +0.4 m/s, coupled 50/50; inextremis:
  cpa), cpa AOF_CPA (`ivpc.runtime.behaviors.colregs_aof`), each built by the Reflector with
  pieces of 3 x 3 grid points, normalised to 0..100, weighted relevance x priority. Collision
  distance `min_util_cpa_dist` (half the range when closer), all-clear `max_util_cpa_dist`, both
  scaled by the V22 `velocity_filter`. V17 cannot build its give-way function (it passes its
  AOF a parameter the AOF refuses): it posts BHV_ERROR "Unable to init AOF_R16:bad param[osh]..."
  and the helm all-stops, as today's.
* **Relevance**: 0 at or beyond `pwt_outer_dist`, 1 inside `pwt_inner_dist`, graded between.
* **Posts**: with `post_per_contact_info`, per contact (suffix `_<CONTACT>`): CN_FORE_OF_OS,
  CN_PORT_OF_OS_ (sic), CN_CROSSED_OS_PORT_STAR, AVDCOL_RANGE, COLREGS_AVOID_MODE,
  COLREGS_SUMMARY, COLREGS_AVOID_IX, COLREGS_AVOID_PWT, COLREGS_CONTACT_HDG, XCN_BOW_DIST,
  XCN_BOW_TURN_GAP, HEADON_DEBUG_<OWNSHIP>, COL22_RELEVANCE, COL22_AVOID_MODE (V22); V17/V19 post
  COL17_/COL19_RELEVANCE, the XCN_ and HEADON_DEBUG posts always, and a VIEW_SEGLIST to the
  contact labelled with the mode; V19 also AVD_INFO. V22 posts the bearing line while active. At
  start a template with `updates` asks the contact manager for alerts (BCM_ALERT_REQUEST, unless
  `no_alert_request`). Macros: $[AVD_MODE], $[AVD_SMODE], $[APWT], $[MODE_ID], $[FULL_MODE] (V22).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from typing import ClassVar

import numpy as np

from ivpc.runtime.behavior import HelmServices
from ivpc.runtime.behaviors._common import (
    CpaRangePairs,
    Grade,
    bool_setter,
    enum_setter,
    graded,
    ignored_bool,
    ignored_number,
    number_setter,
    reflected,
    text_setter,
    typed_setter,
)
from ivpc.runtime.behaviors._contact import TodaysContactBehavior, expand, fmt_x
from ivpc.runtime.behaviors.colregs_aof import cpa_utility, r13_utility, r14_utility, r16_utility
from ivpc.runtime.behaviors.cpx import (
    CPXEngine,
    FloatArray,
    abs_rel_bearing,
    project_point,
    rel_bearing,
    speed_in_heading,
    turn_gap,
)
from ivpc.runtime.coupler import couple, normalize
from ivpc.runtime.ivpfunction import IvPDomain, IvPFunction
from ivpc.runtime.zaic import BuildError, zaic_hdg, zaic_spd
from ivpc.schemas.bhv.avd_colregs import MODES, SUBMODES

OVERTAKING_BNG_RANGE = 67.5
HEADON_ABS_RELBNG_THRESH = 12.0
MEMORY_TIME = 5.0
PIECE = {"course": 3, "speed": 3}
GRID = {"course": 9, "speed": 6}

# A rule's utility over candidate courses and speeds, given the collision distance.
Utility = Callable[[FloatArray, FloatArray, float], FloatArray]

# COLREGS_AVOID_IX per (mode, submode); a mode alone when every submode shares the index.
MODE_INDEX: dict[tuple[str, str], int] = {
    ("giveway", "stern"): 20, ("giveway", "bow"): 22, ("giveway", "bow_must"): 25,
    ("standon", "stern"): 30, ("standon", "inextremis"): 31, ("standon", "bow"): 32,
    ("standon", "unsure_stern"): 34, ("standon", "unsure_bow"): 36, ("standon", "unsure"): 38,
    ("standon", "neither"): 39, ("overtaking", "port"): 43,
}


def mode_index(mode: str, submode: str) -> int:
    """Today's setAvoidModeIndex: 3 complete, 10 headon, 2x giveway, 3x standon, 43/47 overtaking,
    50 cpa, 0 otherwise."""
    fixed = {"complete": 3, "headon": 10, "cpa": 50}
    if mode in fixed:
        return fixed[mode]
    if mode == "overtaking":
        return MODE_INDEX.get((mode, submode), 47)
    return MODE_INDEX.get((mode, submode), 0)


class AvdColregsV22(CpaRangePairs, TodaysContactBehavior):
    KIND: ClassVar[str] = "BHV_AvdColregsV22"
    DOMAIN_NEEDS: ClassVar[tuple[str, ...]] = ("course", "speed")
    WEIGHTS_ITS_FUNCTION: ClassVar[bool] = True
    VERSION: ClassVar[int] = 22

    def __init__(self, helm: HelmServices, domain: IvPDomain) -> None:
        super().__init__(helm, domain)
        self.init_todays_contact(time_on_leg=120.0)
        self.pwt_outer_dist, self.pwt_inner_dist = 100.0, 90.0
        self.min_util_cpa_dist, self.max_util_cpa_dist = 10.0, 75.0
        self.completed_dist = 100.0
        self.giveway_bow_dist = -1.0
        self.turn_radius = 0.0
        self.pwt_grade: Grade = "linear"
        self.no_alert_request = False
        self.headon_only = False
        self.post_status_info_on_idle = False
        self.pts_port_turns_ok = True
        self.velocity_filter: tuple[float, float, float] | None = None
        self.avoid_mode, self.avoid_submode = "none", "none"
        self.avoid_mode_ix = 0
        self.mode_start = self.submode_start = 0.0
        self.osh_orig_standon = self.spd_orig_standon = 0.0
        self.standon_set = False
        self.iterations = 0
        self.cn_crossed_os_port_star = False
        self.actual_pwt = 0.0
        self.cn_headings: deque[tuple[float, float]] = deque()
        self.cn_rel_bngs: deque[tuple[float, float]] = deque()
        self.bearing_segl: tuple[tuple[float, float], tuple[float, float]] | None = None
        self.bearing_msg = ""
        self._was_active = False
        self._declare_params()

    # --- parameters -----------------------------------------------------------------------------

    def _declare_params(self) -> None:
        self.accept("pwt_inner_dist", number_setter("pwt_inner_dist", self._set_inner))
        self.accept("pwt_outer_dist", number_setter("pwt_outer_dist", self._set_outer))
        self.accept("min_util_cpa_dist", number_setter("min_util_cpa_dist", self._set_min_util))
        self.accept("max_util_cpa_dist", number_setter("max_util_cpa_dist", self._set_max_util))
        self.accept("completed_dist", number_setter("completed_dist", self._set_completed))
        self.accept("turn_radius", number_setter("turn_radius", self._set_turn_radius))
        self.accept("avoid_mode", text_setter("avoid_mode", self._set_mode_text))
        self.accept("avoid_submode", typed_setter(self._set_submode))
        self.accept("no_alert_request", bool_setter("no_alert_request", self._set_no_alert,
                                                    lambda: self.no_alert_request))
        self.accept("contact_type_required", text_setter("contact_type_required", lambda _t: None))
        self.accept("pwt_grade", enum_setter("pwt_grade", ("linear", "quadratic", "quasi"), self._set_grade))
        if self.VERSION >= 19:
            self.accept("giveway_bow_dist", number_setter("giveway_bow_dist", self._set_bow_dist))
            # No effect here or in today's helm (check_validity, verbose), or only on how finely
            # the CPA function is approximated (use_refinery) and its self-checks.
            self.accept("check_validity", ignored_bool("check_validity"))
            self.accept("verbose", ignored_bool("verbose"))
            self.accept("pcheck_thresh", ignored_number("pcheck_thresh"))
            self.accept_unmodelled("use_refinery", "check_plateaus", "can_disable", check=ignored_bool)
        if self.VERSION >= 22:
            self.accept("headon_only", bool_setter("headon_only", self._set_headon_only, lambda: self.headon_only))
            self.accept("eval_tol", number_setter("eval_tol", self._set_time_on_leg))
            self.accept("velocity_filter", typed_setter(self._set_velocity_filter))
            self.accept("post_status_info_on_idle", bool_setter(
                "post_status_info_on_idle", self._set_status_on_idle, lambda: self.post_status_info_on_idle))
            self.accept("pts_port_turns_ok", bool_setter("pts_port_turns_ok", self._set_pts_port,
                                                         lambda: self.pts_port_turns_ok))

    def _safety(self) -> None:
        """After completed_dist, giveway_bow_dist or turn_radius: completed_dist >= pwt_outer_dist."""
        self.completed_dist = max(self.completed_dist, self.pwt_outer_dist)

    def _set_completed(self, value: float) -> None:
        self.completed_dist = value
        self.pwt_outer_dist = min(self.pwt_outer_dist, value)
        self.pwt_inner_dist = min(self.pwt_inner_dist, value)
        self._safety()

    def _set_bow_dist(self, value: float) -> None:
        factor = 2.0 if self.VERSION >= 22 else 1.0
        self.giveway_bow_dist = min(max(value, self.min_util_cpa_dist), self.max_util_cpa_dist * factor)
        self._safety()

    def _set_turn_radius(self, value: float) -> None:
        self.turn_radius = value
        self._safety()

    def _set_mode_text(self, text: str) -> None:
        self.reset_avoid_modes(text, "none")

    def _set_submode(self, typed: object) -> str | None:
        submode = str(typed)
        if not self.reset_avoid_modes(self.avoid_mode, submode):
            allowed = ", ".join(SUBMODES.get(self.avoid_mode, ()))
            return f"`avoid_submode`: `{submode}` is not a submode of avoid_mode {self.avoid_mode} ({allowed})"
        return None

    def _set_no_alert(self, flag: bool) -> None:
        self.no_alert_request = flag

    def _set_grade(self, grade: str) -> None:
        self.pwt_grade = "quadratic" if grade == "quadratic" else "quasi" if grade == "quasi" else "linear"

    def _set_headon_only(self, flag: bool) -> None:
        self.headon_only = flag

    def _set_velocity_filter(self, typed: object) -> str | None:
        if not isinstance(typed, tuple) or len(typed) != 3:
            return f"`velocity_filter`: {typed!r} is not a filter"
        self.velocity_filter = (float(typed[0]), float(typed[1]), float(typed[2]))
        return None

    def _set_status_on_idle(self, flag: bool) -> None:
        self.post_status_info_on_idle = flag

    def _set_pts_port(self, flag: bool) -> None:
        self.pts_port_turns_ok = flag

    def reset_avoid_modes(self, mode: str = "none", submode: str = "none") -> bool:
        """Today's resetAvoidModes: only known modes, and submodes of giveway/overtaking/standon."""
        if mode not in MODES:
            return False
        if mode in SUBMODES and submode not in SUBMODES[mode]:
            return False
        self.avoid_mode, self.avoid_submode = mode, submode
        return True

    # --- life cycle -----------------------------------------------------------------------------

    def on_helm_start(self) -> None:
        # Today's helm calls onHelmStart on the blocks it builds at startup (a template too), not
        # on the instances it spawns later: one request per template.
        if (self.spawned or self.no_alert_request or not self.updates_var
                or self.templating not in ("spawn", "clone")):
            return
        request = (f"id={self.name}, on_flag={self.updates_var}=name=$[VNAME] # contact=$[VNAME],"
                   f"alert_range={fmt_x(self.pwt_outer_dist, 1)}, cpa_range={fmt_x(self.completed_dist, 1)}")
        summary = self.filter_summary()
        self.post("BCM_ALERT_REQUEST", f"{request},{summary}" if summary else request)

    def completion_range(self) -> float:
        return self.completed_dist * (1.0 if self.VERSION == 17 else 1.1)

    def on_idle_state(self) -> None:
        if not self.update_platform():
            return
        if self.VERSION < 22 or self.post_status_info_on_idle:
            self.post_status_info()
        if not self.filter_check_holds() or self.contact_range >= self.completion_range():
            self.mark_complete()

    def on_run_to_idle_state(self) -> None:
        if self.VERSION >= 22:
            self.post_viewable_bearing_line(False)

    def on_complete_state(self) -> None:
        self.avoid_mode = "complete"
        self.post_status_info()

    def on_run_state(self) -> IvPFunction | None:
        self.iterations += 1
        if not self.update_platform():
            return None
        assert self.cnos is not None and self.engine is not None
        # The crossing test compares with the update onEveryState made this same iteration.
        self.cn_crossed_os_port_star = False
        if not self.filter_check_holds() or self.contact_range >= self.completion_range():
            self.mark_complete()
            return None
        now = self.now()
        self._remember(self.cn_headings, self.cnh, now)
        self._remember(self.cn_rel_bngs, rel_bearing(self.osx, self.osy, self.osh, self.cnx, self.cny), now)
        self.update_avoid_mode()
        relevance = self.get_relevance()
        suffix = self.contact_name.upper()
        if self.VERSION >= 22:
            if self.post_per_contact_info:
                self.post(f"COL22_RELEVANCE_{suffix}", relevance)
        else:
            self.post(f"COL{self.VERSION}_RELEVANCE", relevance)
        held = self.min_util_cpa_dist, self.max_util_cpa_dist
        if self.VERSION >= 22 and self.velocity_filter is not None:
            pct = filter_pct(self.velocity_filter, self.osv, self.cnv)
            self.min_util_cpa_dist *= pct
            self.max_util_cpa_dist *= pct
        try:
            ipf = self.build_function() if relevance > 0 else None
        finally:
            self.min_util_cpa_dist, self.max_util_cpa_dist = held
        if self.VERSION >= 22 and self.post_per_contact_info:
            self.post(f"COL22_AVOID_MODE_{suffix}", self.avoid_mode)
        if ipf is not None:
            self.actual_pwt = relevance * self.pwt
            ipf = normalize(ipf)
            ipf.pwt = self.actual_pwt
            ipf.context = self.name
        self.post_status_info()
        if ipf is not None and self.VERSION >= 22:
            self.post_viewable_bearing_line()
        if ipf is None and self._was_active and self.VERSION >= 19:
            self.post_viewable_bearing_line(False)  # onInactiveState
        self._was_active = ipf is not None
        return ipf

    def _remember(self, history: deque[tuple[float, float]], value: float, now: float) -> None:
        history.append((now, value))
        while history and now - history[0][0] >= MEMORY_TIME:
            history.popleft()

    def heading_rate(self, min_secs: float = 4.0) -> float | None:
        """The contact's average turn rate over the last MEMORY_TIME s (getHeadingRate)."""
        if len(self.cn_headings) <= 1:
            return None
        total_time = self.cn_headings[-1][0] - self.cn_headings[0][0]
        if total_time < min_secs:
            return None
        values = [h for _, h in self.cn_headings]
        turn = 0.0
        for before, after in zip(values, values[1:], strict=False):
            delta = after - before
            turn += delta + 360 if delta < -180 else delta - 360 if delta > 180 else delta
        return turn / total_time

    # --- modes ----------------------------------------------------------------------------------

    def update_avoid_mode(self) -> None:
        prev_mode, prev_submode = self.avoid_mode, self.avoid_submode
        for modes, check in ((("none", "overtaking", "cpa"), self.check_overtaking),
                             (("none", "headon", "cpa"), self.check_headon),
                             (("none", "standon_ot", "cpa"), self.check_standon_ot),
                             (("none", "giveway", "cpa"), self.check_giveway),
                             (("none", "standon", "cpa"), self.check_standon),
                             (("none", "cpa"), self.check_cpa)):
            if self.avoid_mode in modes:
                check()
        now = self.now()
        if prev_mode != self.avoid_mode:
            self.mode_start = now
        if prev_mode != self.avoid_mode or prev_submode != self.avoid_submode:
            self.submode_start = now
        entering_standon = (prev_mode not in ("standon", "standon_ot")
                            and self.avoid_mode in ("standon", "standon_ot"))
        if entering_standon:
            if not self.standon_set:
                self.osh_orig_standon, self.spd_orig_standon = self.osh, self.osv
                self.standon_set = True
        else:
            self.standon_set = False
        if self.VERSION >= 22:
            if self.headon_only and self.avoid_mode in ("overtaking", "giveway", "standon_ot", "standon"):
                self.avoid_mode, self.avoid_submode = "cpa", "none"
        elif self.VERSION == 19:
            self.post("AVD_INFO", f"V19 CN:{self.contact_name}  Mode:{self.avoid_mode}:{self.avoid_submode}")
        self.avoid_mode_ix = mode_index(self.avoid_mode, self.avoid_submode)

    def _reset(self, mode: str = "none", submode: str = "none") -> None:
        self.avoid_mode, self.avoid_submode = mode, submode

    def check_overtaking(self) -> None:
        c = self.cnos
        assert c is not None
        if self.avoid_mode not in ("overtaking", "none", "cpa"):
            return
        if self.contact_range >= self.pwt_outer_dist or c.rate_of_closure < 0:
            self._reset()
            return
        if self.avoid_mode == "overtaking":
            if c.cn_os_rel_bng > 337.5 or c.cn_os_rel_bng < 22.5:
                self._reset("cpa", "cpa")
            thrash = 5.0
            if self.avoid_submode == "port":
                if 180 < c.os_cn_rel_bng < 360 - thrash:
                    self.avoid_submode = "starboard"
            elif c.os_cn_rel_bng < thrash:
                self.avoid_submode = "port"
            return
        if not 180 - OVERTAKING_BNG_RANGE <= c.cn_os_rel_bng <= 180 + OVERTAKING_BNG_RANGE or not c.os_passes_cn:
            self._reset()
            return
        self.avoid_mode = "overtaking"
        self.avoid_submode = "starboard" if c.cn_port_of_os else "port"

    def _headon_debug(self, message: str) -> None:
        if self.VERSION < 22 or self.post_per_contact_info:
            self.post(f"HEADON_DEBUG_{self.vehicle_name().upper()}", f"contact={self.contact_name},{message}")

    def check_headon(self) -> None:
        c = self.cnos
        assert c is not None
        if self.avoid_mode not in ("headon", "none", "cpa"):
            return
        if self.avoid_mode == "headon":
            if self.contact_range > self.min_util_cpa_dist and c.rate_of_closure < 0:
                self._headon_debug("release due to opening range")
                self._reset()
            if c.os_aft_of_cn:
                self._headon_debug("release due to os aft of cn")
                self._reset()
            if c.os_star_of_cn and c.cn_star_of_os:
                os_extra = c.os_cn_rel_bng - HEADON_ABS_RELBNG_THRESH
                cn_extra = c.cn_os_rel_bng - HEADON_ABS_RELBNG_THRESH
                if os_extra > 5 or cn_extra > 5 or os_extra + cn_extra > 7.5:
                    self._reset()
                    self._headon_debug("release due to passing to port")
            return
        if self.contact_range >= self.pwt_outer_dist * 2:
            self._reset()
            self._headon_debug("not entered due to range")
            return
        os_cn = abs_rel_bearing(self.osx, self.osy, self.osh, self.cnx, self.cny)
        cn_os = abs_rel_bearing(self.cnx, self.cny, self.cnh, self.osx, self.osy)
        if os_cn > HEADON_ABS_RELBNG_THRESH or cn_os > HEADON_ABS_RELBNG_THRESH:
            self._headon_debug("not entered due to rel bearing")
            self._reset()
            return
        self._headon_debug("entered head-on mode")
        self._reset("headon", "none")

    def check_giveway(self) -> None:
        c = self.cnos
        assert c is not None
        if self.avoid_mode not in ("giveway", "none", "cpa"):
            return
        if self.contact_range >= self.pwt_outer_dist:
            self._reset()
            return
        if self.avoid_mode == "giveway":
            if self.contact_range > self.min_util_cpa_dist and c.rate_of_closure < 0:
                self._reset("cpa")
            if c.os_star_of_cn:
                self._reset("cpa")
            return
        if c.cn_os_rel_bng < 247.5 or c.os_cn_rel_bng > 112.5:
            self._reset()
            return
        self.avoid_mode, self.avoid_submode = "giveway", "stern"
        suffix = self.contact_name.upper()
        per_contact = self.VERSION < 22 or self.post_per_contact_info
        if per_contact:
            self.post(f"XCN_BOW_DIST_{suffix}", c.os_crosses_cn_bow_dist)
        if c.os_crosses_cn_bow:
            acceptable = (2 * self.max_util_cpa_dist + self.min_util_cpa_dist) / 3
            if self.VERSION >= 19 and self.giveway_bow_dist > 0:
                acceptable = self.giveway_bow_dist
            if c.os_crosses_cn_bow_dist > acceptable:
                self.avoid_submode = "bow"
            far = project_point(self.cnh, 100, self.cnx, self.cny)
            gap = turn_gap(self.osx, self.osy, self.osh, self.turn_radius, (self.cnx, self.cny, *far), True)
            if gap < acceptable:
                self.avoid_submode = "bow"
            if per_contact:
                self.post(f"XCN_BOW_TURN_GAP_{suffix}", gap)
        if not c.os_crosses_cn and speed_in_heading(self.osh, self.osv, self.cnh) > 0:
            self.avoid_submode = "bow"

    def check_standon(self) -> None:
        c = self.cnos
        assert c is not None
        if self.avoid_mode not in ("standon", "none", "cpa"):
            return
        if self.contact_range >= self.pwt_outer_dist:
            self._reset()
            return
        if self.avoid_mode == "standon":
            if self.cn_crossed_os_port_star or (self.contact_range > self.min_util_cpa_dist
                                                and c.rate_of_closure < 0):
                self._reset()
                return
        if c.os_cn_rel_bng < 247.5 or c.cn_os_rel_bng > 112.5 or not c.cn_crosses_os or c.rate_of_closure < 0:
            return
        self.avoid_mode, self.avoid_submode = "standon", "unsure"
        if self.contact_range <= self.max_util_cpa_dist and c.os_curr_cpa_dist <= self.min_util_cpa_dist:
            self.avoid_submode = "inextremis"
            return
        if c.os_port_of_cn:
            self.avoid_submode = "neither"
            return
        self.avoid_submode = self._standon_guess()

    def _standon_guess(self) -> str:
        """Where the contact will pass (bow, stern or unsure), from the relative bearing, where it
        crosses ownship's bow line and how it turns."""
        c = self.cnos
        assert c is not None
        rate = self.heading_rate()
        low, high = self.min_util_cpa_dist, self.max_util_cpa_dist
        half = (high + low) / 2
        bow_dist, rel = c.cn_crosses_os_bow_dist, c.os_cn_rel_bng

        def turning(below: float, yes: str, no: str) -> str:
            return yes if rate is not None and rate < below else no

        if rel > 350:
            if bow_dist >= low:
                return turning(0, "bow", "unsure_bow")
            if bow_dist > 0:
                return turning(0, "unsure_bow", "unsure")
            return "unsure_stern"
        if rel > 315:
            if bow_dist >= half:
                return turning(3, "bow", "unsure_bow")
            if bow_dist >= low:
                return turning(0.1, "bow", "unsure_bow")
            if bow_dist > 0:
                return turning(0, "unsure_bow", "unsure")
            return "stern"
        if rel >= 270:
            if bow_dist >= high:
                return "bow"
            if bow_dist >= half:
                return turning(0.1, "bow", "unsure_bow")
            if bow_dist > 0:
                return turning(0, "unsure_bow", "unsure")
            return "stern"
        if bow_dist >= half:
            return turning(0.1, "unsure_bow", "unsure")
        return "unsure" if bow_dist > 0 else "stern"

    def check_standon_ot(self) -> None:
        c = self.cnos
        assert c is not None
        if self.avoid_mode not in ("standon_ot", "none", "cpa"):
            return
        if self.contact_range >= self.pwt_outer_dist:
            self._reset()
            return
        if self.avoid_mode == "standon_ot":
            if self.cn_crossed_os_port_star or c.rate_of_closure < 0:
                self._reset()
                return
        else:
            if (c.os_cn_rel_bng < 112.5 or c.os_cn_rel_bng > 247.5 or not c.cn_passes_os
                    or c.os_curr_cpa_dist > self.max_util_cpa_dist):
                self._reset()
                return
        self.avoid_mode, self.avoid_submode = "standon_ot", "unsure"
        if self.contact_range <= self.max_util_cpa_dist and c.os_curr_cpa_dist <= self.min_util_cpa_dist:
            self.avoid_submode = "inextremis"
            return
        self.avoid_submode = "port" if c.cn_port_of_os else "starboard"

    def check_cpa(self) -> None:
        if self.avoid_mode not in ("cpa", "none"):
            return
        if self.contact_range > self.pwt_outer_dist:
            self._reset()
            return
        self.avoid_mode, self.avoid_submode = "cpa", "none"

    def get_relevance(self) -> float:
        if self.contact_range >= self.pwt_outer_dist:
            return 0.0
        if self.contact_range <= self.pwt_inner_dist:
            return 1.0
        pct = (self.pwt_outer_dist - self.contact_range) / (self.pwt_outer_dist - self.pwt_inner_dist)
        return min(max(graded(min(max(pct, 0.0), 1.0), self.pwt_grade), 0.0), 1.0)

    # --- functions ------------------------------------------------------------------------------

    def build_function(self) -> IvPFunction | None:
        mode = self.avoid_mode
        if mode == "headon":
            return self._reflect("AOF_R14", lambda crs, spd, near: r14_utility(
                self._engine(), crs, spd, self.time_on_leg if self.VERSION >= 19 else 120.0, near,
                self.max_util_cpa_dist))
        if mode == "overtaking":
            if self.avoid_submode not in ("port", "starboard"):
                self.error("Unable to init AOF_R13.")
                return None
            return self._reflect("AOF_R13", lambda crs, spd, near: r13_utility(
                self._engine(), crs, spd, self.time_on_leg, near, self.max_util_cpa_dist,
                self.avoid_submode == "port"))
        if mode == "giveway":
            return self._build_giveway()
        if mode in ("standon", "standon_ot"):
            return self._build_standon()
        if mode == "cpa":
            return self._build_cpa()
        return None

    def _engine(self) -> CPXEngine:
        assert self.engine is not None
        return self.engine

    def _collision(self) -> float:
        """The collision distance: min_util_cpa_dist, or half the range once closer."""
        if self.contact_range <= self.min_util_cpa_dist:
            return self.contact_range / 2
        return self.min_util_cpa_dist

    def _reflect(self, aof: str, utility: Utility) -> IvPFunction | None:
        collision = self._collision()
        if collision > self.max_util_cpa_dist:
            self.error(f"Unable to init {aof}.")
            return None
        course, speed = self.domain.index("course"), self.domain.index("speed")

        def fn(points: FloatArray) -> FloatArray:
            return np.asarray(utility(points[:, course], points[:, speed], collision))

        return reflected(self, fn, PIECE, GRID, self.pwt)

    def _build_giveway(self) -> IvPFunction | None:
        if self.VERSION == 17:
            self.error(f"Unable to init AOF_R16:bad param[osh], value[{fmt_x(self.osh, 5)}]")
            return None
        if self.avoid_submode not in ("stern", "bow"):
            self.error(f"Unable to init AOF_R16:bad param[passing_side], value[{self.avoid_submode}]")
            return None
        to_stern = self.avoid_submode == "stern"
        ports = self.pts_port_turns_ok
        return self._reflect("AOF_R16", lambda crs, spd, near: r16_utility(
            self._engine(), crs, spd, 120.0, near, self.max_util_cpa_dist, to_stern, ports))

    def _build_cpa(self) -> IvPFunction | None:
        return self._reflect("AOF_CPA", lambda crs, spd, near: cpa_utility(
            self._engine(), crs, spd, 120.0, near, self.max_util_cpa_dist))

    def _build_standon(self) -> IvPFunction | None:
        if self.avoid_submode == "inextremis":
            return self._build_cpa()
        speed = zaic_spd(self.domain, "speed", self.spd_orig_standon, 0.1, self.spd_orig_standon + 0.4, 50, 50,
                         context=self.name)
        if isinstance(speed, BuildError):
            self.warn("Failure on the SPD ZAIC")
        course = zaic_hdg(self.domain, "course", self.osh_orig_standon, 20, 20, 25, 25, context=self.name)
        if isinstance(course, BuildError):
            self.warn("Failure on the CRS ZAIC")
        if isinstance(speed, BuildError) or isinstance(course, BuildError):
            return None
        coupled = couple(course, speed, 50, 50, context=self.name)
        if isinstance(coupled, BuildError):
            self.warn("Failure on the CRS_SPD COUPLER")
            return None
        return coupled

    # --- posts ----------------------------------------------------------------------------------

    def post_status_info(self) -> None:
        full = self.avoid_mode if self.avoid_submode == "none" else f"{self.avoid_mode}:{self.avoid_submode}"
        if self.VERSION < 22:
            self._post_mode_seglist(full)
        if not self.post_per_contact_info or self.cnos is None:
            return
        c = self.cnos
        suffix = "_" + self.contact_name.upper()
        joint = "_" if self.VERSION == 17 else ""
        self.post(f"CN_FORE_OF_OS{joint}{suffix}", 1.0 if c.cn_fore_of_os else 0.0)
        self.post(f"CN_PORT_OF_OS_{suffix}", 1.0 if c.cn_port_of_os else 0.0)
        self.post(f"CN_CROSSED_OS_PORT_STAR{joint}{suffix}", 1.0 if self.cn_crossed_os_port_star else 0.0)
        self.post(f"AVDCOL_RANGE{suffix}", self.contact_range)
        self.post(f"COLREGS_AVOID_MODE{suffix}", full)
        self.post(f"COLREGS_SUMMARY{suffix}", f"mode={self.avoid_mode}:{self.avoid_submode}")
        index = self.avoid_mode_ix if self.VERSION >= 22 else mode_index(self.avoid_mode, self.avoid_submode)
        self.post(f"COLREGS_AVOID_IX{suffix}", float(index), repeatable=True)
        self.post(f"COLREGS_AVOID_PWT{suffix}", self.actual_pwt, repeatable=True)
        self.post(f"COLREGS_CONTACT_HDG{suffix}", self.cnh)

    def _post_mode_seglist(self, full_mode: str) -> None:
        """V17/V19: the VIEW_SEGLIST to the contact labelled with the mode (inactive when none)."""
        active = self.avoid_mode not in ("none", "complete")
        if active:
            self.bearing_segl = ((self.osx, self.osy), (self.cnx, self.cny))
            self.bearing_msg = full_mode
        label = f"label={self.vehicle_name()}{self.name},msg={self.bearing_msg}" if self.bearing_segl else ""
        pts = ""
        if self.bearing_segl is not None:
            (x1, y1), (x2, y2) = self.bearing_segl
            pts = f"pts={{{fmt_x(x1, 1)},{fmt_x(y1, 1)}:{fmt_x(x2, 1)},{fmt_x(y2, 1)}}},"
        state = "" if active else "active=false,"
        self.post("VIEW_SEGLIST", f"{pts}{state}{label}".rstrip(","))

    def expand_macros(self, text: str) -> str:
        text = super().expand_macros(text)
        if self.VERSION < 22 or "$" not in text:
            return text
        text = expand(text, "AVD_MODE", self.avoid_mode)
        text = expand(text, "AVD_SMODE", self.avoid_submode)
        text = expand(text, "APWT", fmt_x(self.actual_pwt, 3))
        text = expand(text, "MODE_ID", str(self.avoid_mode_ix))
        return expand(text, "FULL_MODE", f"{self.avoid_mode}:{self.avoid_submode}")


class AvdColregsV19(AvdColregsV22):
    KIND: ClassVar[str] = "BHV_AvdColregsV19"
    VERSION: ClassVar[int] = 19


class AvdColregsV17(AvdColregsV22):
    KIND: ClassVar[str] = "BHV_AvdColregsV17"
    VERSION: ClassVar[int] = 17


def filter_pct(spec: tuple[float, float, float], osv: float, cnv: float) -> float:
    """Today's VelocityFilter::getFilterPct (its quirks kept: 100, not 1, at or above max_spd, and
    the raw pct, not pct/100, at or below min_spd)."""
    min_spd, max_spd, min_pct = spec
    speed = max(osv, cnv)
    if speed >= max_spd:
        return 100.0
    if speed <= min_spd:
        return min_pct
    span = max_spd - min_spd
    if span <= 0:
        return 100.0
    pct = (min_pct + (speed - min_spd) / span * (100 - min_pct)) / 100
    return min(max(pct, 0.0), 1.0)
