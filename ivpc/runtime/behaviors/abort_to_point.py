"""BHV_AbortToPoint: head for a point at a set speed.

Facts from today's source (lib_behaviors-marine/BHV_AbortToPoint.cpp, read, not copied): a
course ZAIC_PEAK toward the point (peak 0, base 180, summit delta 50, wrapping) coupled 50/50 with
a speed ZAIC_PEAK at `speed` (peak 0, base 2.6); with `ipf-type = roc` (or `rate_of_closure`)
today's AOF_Waypoint instead (0.8 x a rate-of-closure score, 100 at the set speed toward the point
and falling over twice the domain's top speed, half as fast above it, + 0.2 x a detour score,
100 minus the share of the worst detour rate), by the Reflector with 600 uniform pieces and 500
smart ones. It never completes by itself and
posts no status (its status variable is never named). Today's helm loads it only from a behavior
directory (`ivp_behavior_dir`): its factory does not build it (`ivpc.runtime.helm` refuses it the
same way unless the pHelmIvP block names one).
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from ivpc.runtime.behavior import HelmServices
from ivpc.runtime.behaviors._common import (
    ParamTableMixin,
    coupled,
    enum_setter,
    number_setter,
    peak,
    point_setter,
)
from ivpc.runtime.behaviors.cpx import FloatArray, rel_ang
from ivpc.runtime.ivpfunction import IvPDomain, IvPFunction
from ivpc.runtime.reflector import ReflectorSpec, reflect
from ivpc.runtime.zaic import BuildError


class AbortToPoint(ParamTableMixin):
    KIND: ClassVar[str] = "BHV_AbortToPoint"
    DOMAIN_NEEDS: ClassVar[tuple[str, ...]] = ("course", "speed")
    # Not in today's static behavior factory: loaded only from a behavior directory.
    FROM_BEHAVIOR_DIR: ClassVar[bool] = True

    def __init__(self, helm: HelmServices, domain: IvPDomain) -> None:
        super().__init__(helm, domain)
        self.point = (-1.0, -1.0)
        self.speed = 0.0
        self.ipf_type = "zaic"
        self.accept("point", point_setter("point", self._set_point))
        self.accept("speed", number_setter("speed", self._set_speed))
        self.accept("ipf-type", enum_setter("ipf-type", ("zaic", "roc", "rate_of_closure"), self._set_type))
        for name in ("radius", "nm_radius"):
            self.accept(name, number_setter(name, lambda _v: None))

    def _set_point(self, point: tuple[float, float]) -> None:
        self.point = point

    def _set_speed(self, value: float) -> None:
        self.speed = value

    def _set_type(self, value: str) -> None:
        self.ipf_type = value

    def info_vars(self) -> tuple[str, ...]:
        return ("NAV_X", "NAV_Y", "NAV_SPEED")

    def on_run_state(self) -> IvPFunction | None:
        pose = self.ownship()
        if not pose.has_position:
            self.error("No ownship X/Y info in info_buffer.")
            return None
        if "NAV_HEADING" in pose.missing:
            self.error("No ownship heading info in info_buffer.")
            return None
        px, py = self.point
        if self.ipf_type in ("roc", "rate_of_closure"):
            return self._roc_function(rel_ang(pose.x, pose.y, px, py))
        spd = peak(self.domain, "speed", self.speed, 0, 2.6, 0)
        crs = peak(self.domain, "course", rel_ang(pose.x, pose.y, px, py), 0, 180, 50, wrap=True)
        return coupled(self, crs, spd)

    def _roc_function(self, angle_to_point: float) -> IvPFunction | None:
        course, speed = self.domain.index("course"), self.domain.index("speed")
        top = self.domain.vars[speed].high
        wanted = self.speed

        def score(points: FloatArray) -> FloatArray:
            crs, spd = points[:, course], np.maximum(points[:, speed], 0.0)
            diff = np.mod(crs - angle_to_point, 360.0)
            closure = np.cos(np.radians(diff)) * spd
            roc_diff = wanted - closure
            roc_diff = np.minimum(np.where(roc_diff < 0, roc_diff * -0.5, roc_diff), 2 * top)
            detour = np.abs(np.where(diff > 180, diff - 360, diff)) * spd
            return np.asarray(0.8 * (1.0 - roc_diff / (2 * top)) * 100 + 0.2 * (1.0 - detour / (top * 180)) * 100)

        built = reflect(self.domain, score, ReflectorSpec(uniform_amount=600, smart_amount=500))
        if isinstance(built, BuildError):
            self.warn(str(built))
            return None
        built.pwt = self.pwt
        built.context = self.name
        return built
