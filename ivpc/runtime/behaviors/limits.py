"""BHV_MaxDepth, BHV_MaxSpeed and BHV_MinAltitudeX: a ZAIC_LEQ over one decision variable.

Facts from today's source (`lib_behaviors-marine/BHV_MaxDepth.cpp`, `BHV_MaxSpeed.cpp`,
`BHV_MinAltitudeX.cpp`; read, not copied):

* MaxDepth / MaxSpeed: utility 100 at and below `max_depth` / `max_speed`, falling to 0 over
  `basewidth` above it (ZAIC_LEQ), at the behavior's priority, every running iteration; the
  slack (the limit minus NAV_DEPTH / NAV_SPEED) is posted to `depth_slack_var` / `speed_slack_var`
  when set; a limit outside the domain draws the ZAIC's warning "given summit value out of domain
  range (suspicious):"; a missing NAV value is a warning ("No ownship DEPTH info in info_buffer.").
  Defaults: max_depth 0 with basewidth 100; max_speed 1 with basewidth 0.5.
* MinAltitudeX: with NAV_ALTITUDE > 0, the deepest allowed depth is the water depth (NAV_DEPTH +
  NAV_ALTITUDE) minus `min_altitude` (at least 0), a ZAIC_LEQ with no base width; with NAV_ALTITUDE
  0 no function. A missing NAV_DEPTH or NAV_ALTITUDE is an error (all-stop) whatever
  `missing_altitude_critical` says (today's code posts the error in both branches), with
  MIN_ALT_STATUS = "Missing NAV_ALTITUDE info".
"""

from __future__ import annotations

from typing import ClassVar

from ivpc.runtime.behavior import HelmServices
from ivpc.runtime.behaviors._common import (
    ParamTableMixin,
    bool_setter,
    number_setter,
    single,
    text_setter,
)
from ivpc.runtime.ivpfunction import IvPDomain, IvPFunction
from ivpc.runtime.zaic import zaic_leq

SUMMIT_WARNING = "given summit value out of domain range (suspicious):"


class _Limit(ParamTableMixin):
    """MaxDepth and MaxSpeed: `VAR` is the decision variable, `NAV` its NAV_ variable."""

    VAR: ClassVar[str] = ""
    NAV: ClassVar[str] = ""
    WORD: ClassVar[str] = ""
    DEFAULTS: ClassVar[tuple[float, float]] = (0.0, 0.0)

    def __init__(self, helm: HelmServices, domain: IvPDomain) -> None:
        super().__init__(helm, domain)
        self.limit, self.basewidth = self.DEFAULTS
        self.slack_var = ""
        self.accept(f"max_{self.VAR}", number_setter(f"max_{self.VAR}", self._set_limit))
        self.accept("basewidth", number_setter("basewidth", self._set_basewidth), "tolerance")
        self.accept(f"{self.VAR}_slack_var", text_setter(f"{self.VAR}_slack_var", self._set_slack_var))

    def _set_limit(self, value: float) -> None:
        self.limit = value

    def _set_basewidth(self, value: float) -> None:
        self.basewidth = value

    def _set_slack_var(self, name: str) -> None:
        self.slack_var = name

    def info_vars(self) -> tuple[str, ...]:
        return (self.NAV,)

    def on_run_state(self) -> IvPFunction | None:
        current = self.get_double(self.NAV)
        if current is None:
            self.warn(f"No ownship {self.WORD} info in info_buffer.")
        elif self.slack_var:
            self.post(self.slack_var, self.limit - current)
        var = self.domain.vars[self.domain.index(self.VAR)]
        if not var.low <= self.limit <= var.high:
            self.warn(SUMMIT_WARNING)
        return single(self, zaic_leq(self.domain, self.VAR, self.limit, self.basewidth, context=self.name))


class MaxDepth(_Limit):
    KIND: ClassVar[str] = "BHV_MaxDepth"
    DOMAIN_NEEDS: ClassVar[tuple[str, ...]] = ("depth",)
    VAR: ClassVar[str] = "depth"
    NAV: ClassVar[str] = "NAV_DEPTH"
    WORD: ClassVar[str] = "DEPTH"
    DEFAULTS: ClassVar[tuple[float, float]] = (0.0, 100.0)

    def __init__(self, helm: HelmServices, domain: IvPDomain) -> None:
        super().__init__(helm, domain)
        self.name = "maxdepth"


class MaxSpeed(_Limit):
    KIND: ClassVar[str] = "BHV_MaxSpeed"
    DOMAIN_NEEDS: ClassVar[tuple[str, ...]] = ("speed",)
    VAR: ClassVar[str] = "speed"
    NAV: ClassVar[str] = "NAV_SPEED"
    WORD: ClassVar[str] = "SPEED"
    DEFAULTS: ClassVar[tuple[float, float]] = (1.0, 0.5)

    def __init__(self, helm: HelmServices, domain: IvPDomain) -> None:
        super().__init__(helm, domain)
        self.name = "maxspd"


class MinAltitudeX(ParamTableMixin):
    KIND: ClassVar[str] = "BHV_MinAltitudeX"
    DOMAIN_NEEDS: ClassVar[tuple[str, ...]] = ("depth",)

    def __init__(self, helm: HelmServices, domain: IvPDomain) -> None:
        super().__init__(helm, domain)
        self.name = "min_altitude"
        self.min_altitude = 0.0
        self.missing_altitude_critical = True
        self.accept("min_altitude", number_setter("min_altitude", self._set_min_altitude))
        self.accept("missing_altitude_critical", bool_setter("missing_altitude_critical", self._set_critical,
                                                             lambda: self.missing_altitude_critical))

    def _set_min_altitude(self, value: float) -> None:
        self.min_altitude = value

    def _set_critical(self, flag: bool) -> None:
        self.missing_altitude_critical = flag

    def info_vars(self) -> tuple[str, ...]:
        return ("NAV_DEPTH", "NAV_ALTITUDE")

    def on_run_state(self) -> IvPFunction | None:
        depth = self.get_double("NAV_DEPTH")
        altitude = self.get_double("NAV_ALTITUDE")
        if depth is None:
            self.error("No ownship NAV_DEPTH info in the helm info_buffer")
            self.post("MIN_ALT_STATUS", "Missing NAV_DEPTH info")
            return None
        if altitude is None:
            self.error("No ownship NAV_ALTITUDE info in the helm info_buffer")
            self.post("MIN_ALT_STATUS", "Missing NAV_ALTITUDE info")
            return None
        if altitude <= 0:
            return None
        deepest = max(depth + altitude - self.min_altitude, 0.0)
        return single(self, zaic_leq(self.domain, "depth", deepest, 0.0, context=self.name))
