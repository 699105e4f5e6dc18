"""Closest point of approach (CPA) between ownship on a candidate leg and a contact.

Facts from shared/notes/seed-behaviors.md §11.2 (manual L5626-5700, formulas rebuilt from the
OCR) and upstream-runtime.md §4.6. Compass convention: heading 0 is north (+y), 90 is east (+x),
so a vehicle at speed v and heading h moves by (v sin h, v cos h) per second.

With d = ownship - contact at t = 0 and relative velocity w = v_os - v_cn, the squared range is
the quadratic `k2 t^2 + k1 t + k0` with k2 = |w|^2, k1 = 2 d.w, k0 = |d|^2. Its minimum on the
leg [0, leg_time] is at t* = clip(-k1 / (2 k2), 0, leg_time) (t* = 0 when k2 = 0, i.e. the two
move in step). The terms that depend only on the contact and the current positions are computed
once per iteration (`CPAProblem`), then every candidate (heading, speed) pair is one vectorised
evaluation, which is what the Reflector samples.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Track:
    """A position with a constant velocity (compass heading in degrees, speed in m/s)."""

    x: float
    y: float
    heading: float
    speed: float

    def velocity(self) -> tuple[float, float]:
        rad = math.radians(self.heading)
        return self.speed * math.sin(rad), self.speed * math.cos(rad)

    def at(self, seconds: float) -> tuple[float, float]:
        vx, vy = self.velocity()
        return self.x + vx * seconds, self.y + vy * seconds


@dataclass(frozen=True)
class CPAProblem:
    """Ownship position and a contact track, fixed for one helm iteration."""

    os_x: float
    os_y: float
    contact: Track

    @property
    def range(self) -> float:
        return math.hypot(self.os_x - self.contact.x, self.os_y - self.contact.y)

    def coefficients(self, headings: FloatArray, speeds: FloatArray) -> tuple[FloatArray, FloatArray, float]:
        """k2, k1 (arrays over the candidates) and k0 of the squared-range quadratic."""
        rad = np.radians(headings)
        cvx, cvy = self.contact.velocity()
        wx = speeds * np.sin(rad) - cvx
        wy = speeds * np.cos(rad) - cvy
        dx = self.os_x - self.contact.x
        dy = self.os_y - self.contact.y
        k2 = wx * wx + wy * wy
        k1 = 2.0 * (dx * wx + dy * wy)
        k0 = dx * dx + dy * dy
        return k2, k1, k0

    def time_of_cpa(self, headings: FloatArray, speeds: FloatArray, leg_time: float) -> FloatArray:
        """Seconds from now to the closest approach on a leg of `leg_time` seconds."""
        k2, k1, _ = self.coefficients(np.asarray(headings, dtype=np.float64), np.asarray(speeds, dtype=np.float64))
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(k2 > 0.0, -k1 / (2.0 * np.where(k2 > 0.0, k2, 1.0)), 0.0)
        return np.clip(t, 0.0, max(leg_time, 0.0))

    def cpa(self, headings: FloatArray | float, speeds: FloatArray | float, leg_time: float) -> FloatArray:
        """The closest range reached on the leg, for every candidate (heading, speed) pair."""
        h = np.asarray(headings, dtype=np.float64)
        v = np.asarray(speeds, dtype=np.float64)
        h, v = np.broadcast_arrays(h, v)
        k2, k1, k0 = self.coefficients(h, v)
        t = self.time_of_cpa(h, v, leg_time)
        squared = k2 * t * t + k1 * t + k0
        return np.sqrt(np.maximum(squared, 0.0))

    def cpa_point(self, heading: float, speed: float, leg_time: float) -> tuple[float, float]:
        """Where the *contact* is at ownship's closest approach (CutRange aims there)."""
        t = float(self.time_of_cpa(np.asarray([heading]), np.asarray([speed]), leg_time)[0])
        return self.contact.at(t)


def range_rate(os: Track, contact: Track) -> float:
    """d(range)/dt now: negative while closing. 0 when the two positions coincide."""
    dx, dy = os.x - contact.x, os.y - contact.y
    distance = math.hypot(dx, dy)
    if distance == 0.0:
        return 0.0
    ovx, ovy = os.velocity()
    cvx, cvy = contact.velocity()
    return (dx * (ovx - cvx) + dy * (ovy - cvy)) / distance


def closing_speed(os: Track, contact: Track) -> float:
    """How fast the range is shrinking now (m/s; negative when opening), as CLOSING_SPD_AVD."""
    return -range_rate(os, contact)
