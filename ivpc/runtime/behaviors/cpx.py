"""Ownship-contact relations as today's contact behaviors see them (lib_geometry CPXEngineOG).

Facts from today's source (moos-ivp: ivp/src/lib_geometry/CPXEngine.cpp, CPXEngineOG.cpp,
CPXEngineThin.cpp, AngleUtils.cpp; ivp/src/lib_behaviors/IvPContactBehavior.cpp,
ContactStateSet.cpp), written here from what they compute:

* The engine is made once per iteration from the contact (x, y, heading, speed) and ownship's
  position and heading. Its *static* answers describe now: whether ownship is fore/aft/port/
  starboard of the contact (relative bearing in [0, 90]u[270, 360) is fore, [90, 270] aft,
  [0, 180] starboard, [180, 360] port: both fore and aft exactly on the beam), the contact's speed
  toward ownship, the distance to the contact's bow-stern line (gamma) and to its beam (epsilon).
* Its *per-candidate* answers take a heading and a speed: CPA over a leg, rate of closure, bearing
  rate, and whether that leg crosses the contact's bow or stern (and at what distance), passes it
  on its port or starboard side (and at what distance). Today's engine keeps cosine tables by
  whole degree and indexes them with the heading truncated to an integer; so does this one, which
  matters only for headings that are not whole degrees (ownship's own heading, `NAV_HEADING`).
* Quirks kept: `crossesBow` answers true when ownship is on the contact's *stern* line (the bow
  line is tested nowhere), exact-equality tests of the bow-stern line, and pi = 3.14159265359 in
  the bearing rate.

Compass convention: heading 0 north (+y), 90 east (+x). All per-candidate methods take numpy
arrays (or scalars) of headings in degrees and speeds in m/s and return arrays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ivpc.runtime.behaviors._turns import angle180 as angle180  # AngleUtils' folding, one copy
from ivpc.runtime.behaviors._turns import angle360 as angle360

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
Numbers = FloatArray | float

MPI = 3.14159265359  # today's bearing-rate constant (CPXEngine.cpp)
_DEGREES = np.arange(360, dtype=np.float64)
_COS = np.cos(np.radians(_DEGREES))
_SIN = np.sin(np.radians(_DEGREES))


def rel_ang(xa: float, ya: float, xb: float, yb: float) -> float:
    """Compass bearing from a to b, [0, 360); 0 when the points coincide (AngleUtils relAng,
    which special-cases the axes so that they come out exact)."""
    if xa == xb and ya == yb:
        return 0.0
    if ya == yb:
        return 90.0 if xa < xb else 270.0
    if xa == xb:
        return 0.0 if ya < yb else 180.0
    return angle360(math.degrees(math.atan2(xb - xa, yb - ya)))


def rel_bearing(osx: float, osy: float, osh: float, cnx: float, cny: float) -> float:
    """Relative bearing of (cnx, cny) from a vehicle at (osx, osy) heading `osh`, [0, 360)."""
    return angle360(rel_ang(osx, osy, cnx, cny) - osh)


def abs_rel_bearing(osx: float, osy: float, osh: float, cnx: float, cny: float) -> float:
    """The relative bearing folded into [0, 180] (359 becomes 1)."""
    return abs(angle180(rel_bearing(osx, osy, osh, cnx, cny)))


def speed_in_heading(osh: float, osv: float, heading: float) -> float:
    """The component of a velocity (heading `osh`, speed `osv`) along `heading`."""
    if osv == 0:
        return 0.0
    delta = abs(angle180(osh - heading))
    if delta == 0:
        return osv
    if delta == 180:
        return -osv
    if delta == 90:
        return 0.0
    return math.cos(math.radians(delta)) * osv


def project_point(heading: float, dist: float, x: float, y: float) -> tuple[float, float]:
    """The point `dist` metres from (x, y) along compass `heading` (axes exact, as projectPoint)."""
    heading = angle360(heading)
    if heading == 0:
        return x, y + dist
    if heading == 90:
        return x + dist, y
    if heading == 180:
        return x, y - dist
    if heading == 270:
        return x - dist, y
    rad = math.radians(heading)
    return x + math.sin(rad) * dist, y + math.cos(rad) * dist


def turn_gap(osx: float, osy: float, osh: float, radius: float, line: tuple[float, float, float, float],
             turn_right: bool) -> float:
    """The gap between the circle ownship would sweep turning now (of `radius`, to the right or
    left) and the infinite line through `line` (x1, y1, x2, y2); 0 when the circle reaches it."""
    cx, cy = project_point(osh + 90.0 if turn_right else osh - 90.0, radius, osx, osy)
    x1, y1, x2, y2 = line
    dx, dy = x2 - x1, y2 - y1
    length2 = dx * dx + dy * dy
    if length2 == 0:
        ix, iy = x1, y1
    else:
        t = ((cx - x1) * dx + (cy - y1) * dy) / length2
        ix, iy = x1 + t * dx, y1 + t * dy
    dist = math.hypot(cx - ix, cy - iy)
    return dist - radius if dist > radius else 0.0


def _side(osx: float, osy: float, osh: float, px: float, py: float) -> tuple[bool, bool, bool, bool]:
    """(fore, aft, starboard, port) of the point relative to the vehicle (ptForeOfOwnship ...)."""
    if osx == px and osy == py:
        return False, False, False, False
    rel = rel_bearing(osx, osy, osh, px, py)
    return rel <= 90 or rel >= 270, 90 <= rel <= 270, 0 <= rel <= 180, 180 <= rel <= 360


def _cos_table(offset: float, *, zero_at: tuple[float, ...] = (90.0,)) -> FloatArray:
    """cos(|i - offset|) for whole degrees i, the difference folded once into [-180, 180] and its
    cosine exactly 0 at the given differences (today's special case of cos(90))."""
    delta = _DEGREES - offset
    delta = np.where(delta > 180, delta - 360, np.where(delta < -180, delta + 360, delta))
    delta = np.abs(delta)
    table = np.cos(np.radians(delta))
    for zero in zero_at:
        table = np.where(delta == zero, 0.0, table)
    return table


def _index(osh: Numbers) -> npt.NDArray[np.intp]:
    """Whole-degree index of headings in [0, 360) (truncation, as `(unsigned int)(osh)`)."""
    h = np.asarray(osh, dtype=np.float64)
    h = np.where((h >= 360) | (h < 0), np.mod(h, 360.0), h)
    return np.minimum(h.astype(np.intp), 359)


class CPXEngine:
    """Today's CPXEngineOG for one ownship/contact pair, fixed for one helm iteration.

    Made as `CPXEngine(cnx, cny, cnh, cnv, osx, osy, osh)`: the *contact* is the first vehicle,
    ownship the second (the reverse engine of a contact behavior swaps the two).
    """

    def __init__(self, cnx: float, cny: float, cnh: float, cnv: float, osx: float, osy: float,
                 osh: float = 0.0) -> None:
        self.cnx, self.cny, self.cnh, self.cnv = cnx, cny, angle360(cnh), max(cnv, 0.0)
        self.osx, self.osy, self.osh = osx, osy, angle360(osh)
        cnh = self.cnh
        cnv = self.cnv
        self.abs_bng_cn_os = rel_ang(cnx, cny, osx, osy)
        self.rel_bng_cn_os = rel_bearing(cnx, cny, cnh, osx, osy)
        self.abs_bng_os_cn = rel_ang(osx, osy, cnx, cny)
        self.rel_bng_os_cn = rel_bearing(osx, osy, self.osh, cnx, cny)
        self.on_contact = osx == cnx and osy == cny
        angle_cn_to_os = self.abs_bng_cn_os
        self.on_bowline = angle_cn_to_os == angle360(cnh)
        self.on_sternline = not self.on_bowline and angle_cn_to_os == angle360(cnh - 180)
        self.on_bowsternline = self.on_contact or self.on_bowline or self.on_sternline
        self.fore, self.aft, self.star, self.port = _side(cnx, cny, cnh, osx, osy)
        self.on_beam = self.on_contact or (self.fore and self.aft)
        self.cn_to_os_spd = 0.0 if self.rel_bng_cn_os == 90 else cnv * math.cos(math.radians(self.rel_bng_cn_os))
        self.closing = self.cn_to_os_spd > 0
        self.range = math.hypot(osx - cnx, osy - cny)
        # The distances to the contact's bow-stern line (gamma) and beam (epsilon).
        rel180 = abs(angle180(self.rel_bng_cn_os)) if self.rel_bng_cn_os != 180 else 180.0
        if rel180 in (0.0, 180.0):
            self.range_gam, self.range_eps = 0.0, self.range
        else:
            self.range_gam = self.range * math.cos(math.radians(90 - rel180))
            self.range_eps = math.sqrt(max(self.range * self.range - self.range_gam * self.range_gam, 0.0))
        # Terms of the squared range k2 t^2 + k1 t + k0 that do not depend on the candidate.
        cos_cnh, sin_cnh = math.cos(math.radians(cnh)), math.sin(math.radians(cnh))
        self.k2 = cnv * cnv
        self.k1 = 2.0 * cnv * ((cny - osy) * cos_cnh + (cnx - osx) * sin_cnh)
        self.k0 = osy * osy + osx * osx - 2 * osy * cny - 2 * osx * cnx + cny * cny + cnx * cnx
        theta_tn = angle360(self.abs_bng_os_cn + 90)
        cn_delta = abs(angle180(cnh - theta_tn))
        self.spd_cn_at_tangent = 0.0 if cn_delta == 90 else math.cos(math.radians(cn_delta)) * cnv
        self.tn_constant = math.inf if self.range == 0 else 360 / (2 * self.range * MPI)
        theta_os_gam = angle360(cnh + 90) if self.port else angle360(cnh - 90)
        # Tables over whole-degree ownship headings.
        self.k1_table = 2.0 * (_COS * osy + _SIN * osx - _COS * cny - _SIN * cnx)
        self.k2_table = _COS * (-2 * cos_cnh * cnv) + _SIN * (-2 * sin_cnh * cnv)
        relbng = self.abs_bng_os_cn - _DEGREES
        relbng = np.where(relbng < 0, relbng + 360, np.where(relbng >= 360, relbng - 360, relbng))
        self.relbng_cos = np.where((relbng == 90) | (relbng == 270), 0.0, np.cos(np.radians(relbng)))
        self.tn_cos = _cos_table(theta_tn)
        self.gam_cos = _cos_table(theta_os_gam)
        self.cnh_cos = _cos_table(cnh)
        self.vthresh = self._rate_table()

    def _rate_table(self) -> FloatArray:
        """Speeds at or above (closing contact) / at or below (opening) which the CPA is now."""
        if self.closing:
            delta = _DEGREES - rel_ang(self.cnx, self.cny, self.osx, self.osy)
            spd = self.cn_to_os_spd
        else:
            delta = _DEGREES - rel_ang(self.osx, self.osy, self.cnx, self.cny)
            spd = -self.cn_to_os_spd
        cos_delta = np.cos(np.radians(delta))
        with np.errstate(divide="ignore"):
            return np.where(cos_delta > 0.0001, spd / np.where(cos_delta > 0.0001, cos_delta, 1.0), 999.0)

    # --- per candidate --------------------------------------------------------------------------

    def eval_cpa(self, osh: Numbers, osv: Numbers, tol: float) -> FloatArray:
        """The closest range over a leg of `tol` seconds on each (heading, speed) (evalCPA)."""
        i = _index(osh)
        v = np.asarray(osv, dtype=np.float64)
        thresh = self.vthresh[i]
        if self.closing:
            now = (v > self.cn_to_os_spd) & (v >= thresh)
        else:
            now = v <= thresh
        k2 = self.k2 + (self.k2_table[i] + v) * v
        k1 = self.k1 + self.k1_table[i] * v
        with np.errstate(divide="ignore", invalid="ignore"):
            min_t = np.where(k2 != 0, k1 / (-2.0 * np.where(k2 != 0, k2, 1.0)), 0.0)
        now = now | (k2 < 0) | (min_t <= 0)
        min_t = np.minimum(min_t, tol)
        squared = min_t * (k2 * min_t + k1) + self.k0
        at_cpa = np.sqrt(np.maximum(squared, 0.0))
        return np.asarray(np.where(now, self.range, at_cpa), dtype=np.float64)

    def roc(self, osh: Numbers, osv: Numbers) -> FloatArray:
        """Rate of closure (m/s, positive while closing) (evalROC)."""
        return np.asarray(self.relbng_cos[_index(osh)] * np.asarray(osv, dtype=np.float64) + self.cn_to_os_spd)

    def bearing_rate(self, osh: Numbers, osv: Numbers) -> FloatArray:
        """Degrees per second at which the bearing from ownship to the contact turns."""
        v = np.asarray(osv, dtype=np.float64)
        return np.asarray((self.tn_cos[_index(osh)] * -v + self.spd_cn_at_tangent) * self.tn_constant)

    def _gam_speed(self, osh: Numbers, osv: Numbers) -> tuple[FloatArray, FloatArray]:
        i = _index(osh)
        v = np.asarray(osv, dtype=np.float64)
        return self.gam_cos[i] * v, self.cnh_cos[i] * v

    def crosses_stern(self, osh: Numbers, osv: Numbers) -> BoolArray:
        v = np.asarray(osv, dtype=np.float64)
        if self.on_sternline:
            return np.ones(np.broadcast(np.asarray(osh), v).shape, dtype=np.bool_)
        rate = self.bearing_rate(osh, v)
        side = rate <= 0 if self.port else rate >= 0
        return np.asarray((v > 0) & (self.gam_cos[_index(osh)] > 0) & side)

    def crosses_bow(self, osh: Numbers, osv: Numbers) -> BoolArray:
        v = np.asarray(osv, dtype=np.float64)
        if self.on_sternline:  # sic: today's crossesBow tests the stern line
            return np.ones(np.broadcast(np.asarray(osh), v).shape, dtype=np.bool_)
        rate = self.bearing_rate(osh, v)
        side = rate >= 0 if self.port else rate <= 0
        return np.asarray((v > 0) & (self.gam_cos[_index(osh)] > 0) & side)

    def crosses_bow_or_stern(self, osh: Numbers, osv: Numbers) -> BoolArray:
        v = np.asarray(osv, dtype=np.float64)
        if self.on_bowsternline:
            return np.ones(np.broadcast(np.asarray(osh), v).shape, dtype=np.bool_)
        return np.asarray((v > 0) & (self.gam_cos[_index(osh)] > 0.00001))

    def _crossing(self, osh: Numbers, osv: Numbers, bow: bool) -> FloatArray:
        """Distance from the contact at which the leg crosses its bow (or stern) line, -1 if not."""
        spd_gam, spd_cnh = self._gam_speed(osh, osv)
        with np.errstate(divide="ignore", invalid="ignore"):
            time_gam = self.range_gam / np.where(spd_gam > 0, spd_gam, 1.0)
        cn_travel = time_gam * self.cnv
        os_travel = time_gam * spd_cnh
        if bow:
            dist = os_travel - cn_travel + (self.range_eps if self.fore else -self.range_eps)
        else:
            dist = cn_travel + (-self.range_eps if self.fore else self.range_eps) - os_travel
        dist = np.where((spd_gam > 0) & (dist >= 0), dist, -1.0)
        line, other = (self.on_bowline, self.on_sternline) if bow else (self.on_sternline, self.on_bowline)
        if line:
            return np.full(dist.shape, self.range)
        if other or self.on_contact:
            return np.full(dist.shape, -1.0)
        return np.asarray(dist)

    def crosses_bow_dist(self, osh: Numbers, osv: Numbers) -> FloatArray:
        return self._crossing(osh, osv, bow=True)

    def crosses_stern_dist(self, osh: Numbers, osv: Numbers) -> FloatArray:
        return self._crossing(osh, osv, bow=False)

    def _eps_speed(self, osh: Numbers, osv: Numbers) -> FloatArray:
        v_cnh = self.cnh_cos[_index(osh)] * np.asarray(osv, dtype=np.float64)
        return np.asarray(v_cnh - self.cnv if self.aft else self.cnv - v_cnh)

    def passes(self, osh: Numbers, osv: Numbers) -> BoolArray:
        """The leg takes ownship across the contact's beam (passesPortOrStar)."""
        eps = self._eps_speed(osh, osv)
        if self.on_beam:
            return np.ones(eps.shape, dtype=np.bool_)
        return np.asarray(eps > 0)

    def passes_port(self, osh: Numbers, osv: Numbers) -> BoolArray:
        passes = self.passes(osh, osv)
        if self.on_contact:
            return np.zeros(passes.shape, dtype=np.bool_)
        if self.aft and self.fore:
            return np.asarray(passes & self.port)
        rate = self.bearing_rate(osh, osv)
        return np.asarray(passes & (rate > 0 if self.aft else rate < 0))

    def passes_star(self, osh: Numbers, osv: Numbers) -> BoolArray:
        passes = self.passes(osh, osv)
        if self.on_contact:
            return np.zeros(passes.shape, dtype=np.bool_)
        return np.asarray(passes & ~self.passes_port(osh, osv))

    def _passing(self, osh: Numbers, osv: Numbers, port: bool) -> FloatArray:
        """Distance from the contact at which the leg crosses its beam on that side, -1 if not."""
        mine, other = (self.port, self.star) if port else (self.star, self.port)
        eps = self._eps_speed(osh, osv)
        if self.on_contact or (self.on_beam and other):
            return np.full(eps.shape, -1.0)
        if self.on_beam and mine:
            return np.full(eps.shape, self.range)
        with np.errstate(divide="ignore", invalid="ignore"):
            time_eps = self.range_eps / np.where(eps > 0, eps, 1.0)
        gam_dist = time_eps * self.gam_cos[_index(osh)] * np.asarray(osv, dtype=np.float64)
        dist = np.full(eps.shape, -1.0)
        if mine:
            dist = np.where(gam_dist <= self.range_gam, self.range_gam - gam_dist, dist)
        if other:
            dist = np.where(gam_dist > self.range_gam, gam_dist - self.range_gam, dist)
        return np.asarray(np.where((eps > 0) & (dist >= 0), dist, -1.0))

    def passes_port_dist(self, osh: Numbers, osv: Numbers) -> FloatArray:
        return self._passing(osh, osv, port=True)

    def passes_star_dist(self, osh: Numbers, osv: Numbers) -> FloatArray:
        return self._passing(osh, osv, port=False)


def initial_max_bearing_rate(engine: CPXEngine) -> float:
    """The bearing rate of a head-on pair both turning hard right at the contact's speed (the
    reference of today's AOF_R14 third metric; CPXEngineThin, not truncated to whole degrees but
    read at the truncated heading, as today's)."""
    os_right = angle360(rel_ang(engine.osx, engine.osy, engine.cnx, engine.cny) + 90)
    cn_right = angle360(rel_ang(engine.cnx, engine.cny, engine.osx, engine.osy) + 90)
    thin = CPXEngine(engine.cnx, engine.cny, cn_right, engine.cnv, engine.osx, engine.osy)
    return float(thin.bearing_rate(float(int(os_right)), engine.cnv))


@dataclass(frozen=True)
class ContactRelations:
    """What a contact behavior knows about one contact after an update (today's ContactState):
    where each vessel is relative to the other, and where their present legs take them."""

    range: float
    os_fore_of_cn: bool
    os_aft_of_cn: bool
    os_port_of_cn: bool
    os_star_of_cn: bool
    cn_fore_of_os: bool
    cn_aft_of_os: bool
    cn_port_of_os: bool
    cn_star_of_os: bool
    cn_spd_in_os_pos: float
    os_cn_rel_bng: float
    cn_os_rel_bng: float
    os_cn_abs_bng: float
    rate_of_closure: float
    bearing_rate: float
    contact_rate: float
    range_gamma: float
    range_epsilon: float
    os_passes_cn: bool
    os_passes_cn_port: bool
    os_passes_cn_star: bool
    cn_passes_os: bool
    cn_passes_os_port: bool
    cn_passes_os_star: bool
    os_crosses_cn: bool
    os_crosses_cn_stern: bool
    os_crosses_cn_bow: bool
    os_crosses_cn_bow_dist: float
    cn_crosses_os: bool
    cn_crosses_os_stern: bool
    cn_crosses_os_bow: bool
    cn_crosses_os_bow_dist: float
    os_curr_cpa_dist: float


def relations(engine: CPXEngine, reverse: CPXEngine, osh: float, osv: float, cnh: float,
              cnv: float) -> ContactRelations:
    """The ContactState of today's IvPContactBehavior::updatePlatformInfo from the two engines
    (`engine` with the contact first, `reverse` with ownship first)."""

    def yes(values: BoolArray) -> bool:
        return bool(np.asarray(values).reshape(-1)[0])

    def num(values: FloatArray) -> float:
        return float(np.asarray(values).reshape(-1)[0])

    return ContactRelations(
        range=engine.range,
        os_fore_of_cn=engine.fore, os_aft_of_cn=engine.aft, os_port_of_cn=engine.port, os_star_of_cn=engine.star,
        cn_fore_of_os=reverse.fore, cn_aft_of_os=reverse.aft, cn_port_of_os=reverse.port, cn_star_of_os=reverse.star,
        cn_spd_in_os_pos=engine.cn_to_os_spd,
        os_cn_rel_bng=rel_bearing(engine.osx, engine.osy, osh, engine.cnx, engine.cny),
        cn_os_rel_bng=rel_bearing(engine.cnx, engine.cny, cnh, engine.osx, engine.osy),
        os_cn_abs_bng=engine.abs_bng_os_cn,
        rate_of_closure=num(engine.roc(osh, osv)),
        bearing_rate=num(engine.bearing_rate(osh, osv)),
        contact_rate=num(reverse.bearing_rate(cnh, cnv)),
        range_gamma=engine.range_gam, range_epsilon=engine.range_eps,
        os_passes_cn=yes(engine.passes(osh, osv)),
        os_passes_cn_port=yes(engine.passes_port(osh, osv)),
        os_passes_cn_star=yes(engine.passes_star(osh, osv)),
        cn_passes_os=yes(reverse.passes(cnh, cnv)),
        cn_passes_os_port=yes(reverse.passes_port(cnh, cnv)),
        cn_passes_os_star=yes(reverse.passes_star(cnh, cnv)),
        os_crosses_cn=yes(engine.crosses_bow_or_stern(osh, osv)),
        os_crosses_cn_stern=yes(engine.crosses_stern(osh, osv)),
        os_crosses_cn_bow=yes(engine.crosses_bow(osh, osv)),
        os_crosses_cn_bow_dist=num(engine.crosses_bow_dist(osh, osv)),
        cn_crosses_os=yes(reverse.crosses_bow_or_stern(cnh, cnv)),
        cn_crosses_os_stern=yes(reverse.crosses_stern(cnh, cnv)),
        cn_crosses_os_bow=yes(reverse.crosses_bow(cnh, cnv)),
        cn_crosses_os_bow_dist=num(reverse.crosses_bow_dist(cnh, cnv)),
        os_curr_cpa_dist=num(engine.eval_cpa(osh, osv, 120.0)),
    )
