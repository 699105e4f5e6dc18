"""BHV_ConstantSpeed, BHV_ConstantHeading, BHV_ConstantDepth: a ZAIC_PEAK preference for one value.

Facts from shared/notes/seed-behaviors.md §10.6-§10.8 (manual §8.6-§8.8, L5068-5190) and
upstream-runtime.md §4.3. Their `duration` defaults to 0 in today's helm, so they complete on the
first running iteration unless a duration (or `no-time-limit`) is configured; the engine owns
`duration` and reads `DEFAULT_DURATION`. The heading is snapped to the nearest course grid point.
"""

from __future__ import annotations

from typing import ClassVar

from ivpc.runtime.behavior import HelmServices
from ivpc.runtime.behaviors._common import (
    ParamTableMixin,
    angle360,
    number_setter,
    peak,
    single,
    var_setter,
)
from ivpc.runtime.ivpfunction import IvPDomain, IvPFunction


class _ConstantValue(ParamTableMixin):
    VARIABLE: ClassVar[str] = ""
    PARAM: ClassVar[str] = ""
    WRAP: ClassVar[bool] = False
    DEFAULTS: ClassVar[tuple[float, float, float]] = (0.0, 0.0, 0.0)  # peakwidth, basewidth, summitdelta
    # Today's helm: duration 0 unless configured (seed-behaviors.md §4, upstream quirk 8).
    DEFAULT_DURATION: ClassVar[float | None] = 0.0

    def __init__(self, helm: HelmServices, domain: IvPDomain) -> None:
        super().__init__(helm, domain)
        self.summit = 0.0
        self.peakwidth, self.basewidth, self.summitdelta = self.DEFAULTS
        self.accept(self.PARAM, number_setter(self.PARAM, self._set_summit))
        self.accept("peakwidth", number_setter("peakwidth", self._set_peakwidth))
        self.accept("basewidth", number_setter("basewidth", self._set_basewidth))
        self.accept("summitdelta", number_setter("summitdelta", self._set_summitdelta))
        self.mismatch_var = ""
        self.accept(f"{self.PARAM}_mismatch_var", var_setter(f"{self.PARAM}_mismatch_var", self._set_mismatch_var))

    def _set_mismatch_var(self, name: str) -> None:
        self.mismatch_var = name

    def mismatch(self) -> float | None:
        """How far the vehicle is from the summit now (NAV_<VAR>), or None if unknown."""
        current = self.get_double("NAV_" + self.PARAM.upper())
        return None if current is None else abs(current - self.desired())

    def post_mismatch(self) -> None:
        if self.mismatch_var:
            gap = self.mismatch()
            if gap is not None:
                self.post(self.mismatch_var, round(gap, 2))

    def _set_summit(self, value: float) -> None:
        self.summit = value

    def _set_peakwidth(self, value: float) -> None:
        self.peakwidth = value

    def _set_basewidth(self, value: float) -> None:
        self.basewidth = value

    def _set_summitdelta(self, value: float) -> None:
        self.summitdelta = value

    def desired(self) -> float:
        return self.summit

    def on_run_state(self) -> IvPFunction | None:
        self.post_mismatch()
        built = peak(self.domain, self.VARIABLE, self.desired(), self.peakwidth, self.basewidth, self.summitdelta,
                     wrap=self.WRAP)
        return single(self, built)


class ConstantSpeed(_ConstantValue):
    KIND: ClassVar[str] = "BHV_ConstantSpeed"
    DOMAIN_NEEDS: ClassVar[tuple[str, ...]] = ("speed",)
    VARIABLE: ClassVar[str] = "speed"
    PARAM: ClassVar[str] = "speed"
    DEFAULTS: ClassVar[tuple[float, float, float]] = (0.0, 0.2, 0.0)


class ConstantDepth(_ConstantValue):
    KIND: ClassVar[str] = "BHV_ConstantDepth"
    DOMAIN_NEEDS: ClassVar[tuple[str, ...]] = ("depth",)
    VARIABLE: ClassVar[str] = "depth"
    PARAM: ClassVar[str] = "depth"
    DEFAULTS: ClassVar[tuple[float, float, float]] = (3.0, 100.0, 50.0)


class ConstantHeading(_ConstantValue):
    KIND: ClassVar[str] = "BHV_ConstantHeading"
    DOMAIN_NEEDS: ClassVar[tuple[str, ...]] = ("course",)
    VARIABLE: ClassVar[str] = "course"
    PARAM: ClassVar[str] = "heading"
    WRAP: ClassVar[bool] = True
    DEFAULTS: ClassVar[tuple[float, float, float]] = (10.0, 170.0, 25.0)

    def __init__(self, helm: HelmServices, domain: IvPDomain) -> None:
        super().__init__(helm, domain)
        self.complete_thresh = -1.0
        self.accept("complete_thresh", number_setter("complete_thresh", self._set_thresh))

    def _set_thresh(self, value: float) -> None:
        self.complete_thresh = value

    def desired(self) -> float:
        course = self.domain.vars[self.domain.index("course")]
        heading = angle360(self.summit)
        return course.value(course.index_of(heading)) if heading <= course.high else course.low

    def mismatch(self) -> float | None:
        current = self.get_double("NAV_HEADING")
        return None if current is None else abs((current - self.desired() + 180.0) % 360.0 - 180.0)

    def on_run_state(self) -> IvPFunction | None:
        if self.complete_thresh >= 0:
            pose = self.ownship()
            if "NAV_HEADING" not in pose.missing:
                gap = abs((pose.heading - self.desired() + 180.0) % 360.0 - 180.0)
                if gap < self.complete_thresh:
                    self.set_complete()
                    return None
        return super().on_run_state()
