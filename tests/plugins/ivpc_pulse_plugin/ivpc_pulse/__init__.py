"""BHV_Pulse, an example behavior from elsewhere: hold a heading, pulsing the speed.

For `period` seconds it asks for `speed`, for the next `period` seconds for 0, and so on, always
at `heading`; it posts PULSE_STATE (`on` / `off`) when the pulse changes, and completes after
`pulses` pulses when that is set (> 0). It is declared to ivpc under the entry-point group
`ivpc.behaviors` (pyproject.toml): the schema is what `ivpc check` checks, the class what `ivpc run`
runs.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import ClassVar

from ivpc.ir.values import NumberRange
from ivpc.runtime.behavior import HelmServices
from ivpc.runtime.behaviors._common import ParamTableMixin, number_setter
from ivpc.runtime.coupler import couple
from ivpc.runtime.ivpfunction import IvPDomain, IvPFunction
from ivpc.runtime.zaic import PeakComponent, zaic_peak
from ivpc.schemas import Constraint, ParamSpec, Schema
from ivpc.schemas.kinds import HelmNumber
from ivpc.schemas.plugins import BehaviorPlugin

NONNEG = NumberRange(low=0.0)

SCHEMA = Schema(
    "BHV_Pulse",
    (
        ParamSpec("speed", HelmNumber(allowed=NONNEG, unit="m/s"), "Speed while the pulse is on.", default="1"),
        ParamSpec("heading", HelmNumber(unit="degrees"), "Heading held throughout.", default="0"),
        ParamSpec("period", HelmNumber(allowed=NumberRange(low=0.0, low_inclusive=False), unit="s"),
                  "Seconds on, then seconds off.", default="10"),
        ParamSpec("pulses", HelmNumber(allowed=NONNEG, integer=True), "Pulses before completing; 0 = never.",
                  default="0"),
    ),
    doc="Hold a heading, pulsing the speed between `speed` and 0 every `period` seconds.",
    constraints=(Constraint("missing", lambda _v, configured: None if "speed" in configured else
                            "no `speed` is set: the pulses run at the default 1 m/s", anchor="name",
                            hint="set `speed`"),),
)


class Pulse(ParamTableMixin):
    KIND: ClassVar[str] = "BHV_Pulse"
    DOMAIN_NEEDS: ClassVar[tuple[str, ...]] = ("course", "speed")

    def __init__(self, helm: HelmServices, domain: IvPDomain) -> None:
        super().__init__(helm, domain)
        self.speed, self.heading, self.period, self.pulses = 1.0, 0.0, 10.0, 0
        self.start: float | None = None
        self.state = ""
        self.accept("speed", number_setter("speed", self._set("speed")))
        self.accept("heading", number_setter("heading", self._set("heading")))
        self.accept("period", number_setter("period", self._set("period")))
        self.accept("pulses", number_setter("pulses", self._set("pulses")))

    def _set(self, name: str) -> Callable[[float], None]:
        def assign(value: float) -> None:
            setattr(self, name, int(value) if name == "pulses" else value)

        return assign

    def on_idle_to_run_state(self) -> None:
        self.start = self.now()

    def on_run_state(self) -> IvPFunction | None:
        start = self.now() if self.start is None else self.start
        pulse = int((self.now() - start) // self.period)
        if self.pulses and pulse >= 2 * self.pulses:
            self.set_complete()
            return None
        state = "on" if pulse % 2 == 0 else "off"
        if state != self.state:
            self.state = state
            self.post("PULSE_STATE", state)
        speed = self.speed if state == "on" else 0.0
        course = zaic_peak(self.domain, "course", (PeakComponent(self.heading, 0, 180, 0, 0, 100),), wrap=True)
        spd = zaic_peak(self.domain, "speed", (PeakComponent(speed, 0, 2, 0, 0, 100),))
        if not isinstance(course, IvPFunction) or not isinstance(spd, IvPFunction):
            return None
        result = couple(course, spd, 50, 50, context=self.name)
        if not isinstance(result, IvPFunction):
            return None
        result.pwt = self.pwt
        return result


PLUGIN = BehaviorPlugin(schema=SCHEMA, runtime=Pulse)
