"""The objective functions of today's COLREGS behaviors (lib_behaviors-colregs AOF_CPA, AOF_R13,
AOF_R14, AOF_R16), as utilities over (course, speed) candidates for the Reflector.

Facts from today's source (read, not copied). Every one first takes the CPA over the leg
(`ivpc.runtime.behaviors.cpx.CPXEngine.eval_cpa`) and maps it to a utility between a collision
distance and an all-clear distance; each rule then rules out (utility 0) the manoeuvres it forbids:

* CPA (the catch-all): 0 below the collision distance, 100 above all-clear, 25..100 between.
* R13, overtaking: 0 below collision; 100 above all-clear; 15..85 between; then, passing to port
  (starboard), a leg that passes the contact on its starboard (port) side is 0 when it passes at
  less than the collision distance on the wanted side (today's code asks for the distance on the
  wanted side of a leg that passes on the other, which is -1: such a leg is always 0).
* R14, head-on: 0 when ownship is on the contact; 0 for legs that cross the contact's bow from its
  port side, 0 for legs that pass it starboard to starboard; otherwise the CPA utility plus a
  bearing-rate utility (0..100: how much of a hard starboard turn's bearing rate the leg achieves).
* R16, give-way: passing to the stern, 0 for legs that cross the bow, and (unless
  `pts_port_turns_ok = false`, which rules out every port turn and every leg that does not cross
  the stern) 0 for port turns that do not cross the stern; passing to the bow, 0 for starboard
  turns that do not cross the bow; then the CPA utility (0 when all-clear equals collision).
"""

from __future__ import annotations

import numpy as np

from ivpc.runtime.behaviors.cpx import CPXEngine, FloatArray, angle360, initial_max_bearing_rate


def cpa_metric(cpa: FloatArray, collision: float, all_clear: float) -> FloatArray:
    """0 below `collision`, 100 above `all_clear`, 25..100 linearly in between. Where the two
    distances are equal, a CPA exactly at them is 0 (R16; today's AOF_CPA and R14 divide by zero
    there)."""
    span = all_clear - collision
    if span == 0:
        between = np.zeros(cpa.shape)
    else:
        between = 25.0 + 75.0 * (cpa - collision) / span
    return np.asarray(np.where(cpa < collision, 0.0, np.where(cpa > all_clear, 100.0, between)))


def cpa_utility(engine: CPXEngine, crs: FloatArray, spd: FloatArray, tol: float, collision: float,
                all_clear: float) -> FloatArray:
    """AOF_CPA."""
    return cpa_metric(engine.eval_cpa(crs, spd, tol), collision, all_clear)


def r13_utility(engine: CPXEngine, crs: FloatArray, spd: FloatArray, tol: float, collision: float,
                all_clear: float, pass_to_port: bool) -> FloatArray:
    """AOF_R13 (overtaking), passing the contact to port or to starboard."""
    cpa = engine.eval_cpa(crs, spd, tol)
    span = all_clear - collision
    tween = np.zeros(cpa.shape) if span == 0 else 15.0 + 85.0 * (cpa - collision) / span
    utility = np.where(cpa < collision, 0.0, np.where(cpa > all_clear, 100.0, tween))
    if pass_to_port:
        wrong, dist = engine.passes_star(crs, spd), engine.passes_port_dist(crs, spd)
    else:
        wrong, dist = engine.passes_port(crs, spd), engine.passes_star_dist(crs, spd)
    ruled_out = (utility > 0) & (spd != 0) & wrong & (dist < collision)
    return np.asarray(np.where(ruled_out, 0.0, utility))


def r14_utility(engine: CPXEngine, crs: FloatArray, spd: FloatArray, tol: float, collision: float,
                all_clear: float) -> FloatArray:
    """AOF_R14 (head-on): CPA utility plus the bearing-rate utility; 0 for the forbidden legs."""
    if engine.on_contact:
        return np.zeros(np.broadcast(crs, spd).shape)
    initial = initial_max_bearing_rate(engine)
    forbidden = engine.passes_star(crs, spd)
    if engine.port:
        forbidden = forbidden | engine.crosses_bow(crs, spd)
    utility = cpa_metric(engine.eval_cpa(crs, spd, tol), collision, all_clear)
    if initial < 0:
        rate = engine.bearing_rate(crs, spd)
        third = np.where(rate >= 0, 0.0, np.where(rate <= initial, 100.0, -rate / -initial * 100.0))
        utility = utility + third
    return np.asarray(np.where(forbidden, 0.0, utility))


def r16_utility(engine: CPXEngine, crs: FloatArray, spd: FloatArray, tol: float, collision: float,
                all_clear: float, to_stern: bool, port_turns_ok: bool = True) -> FloatArray:
    """AOF_R16 (give-way), crossing the contact's stern or bow."""
    osh = angle360(engine.osh)
    delta = np.mod(crs - osh, 360.0)
    star_turn = (delta > 0) & (delta < 180)
    port_turn = delta > 180
    if to_stern:
        if port_turns_ok:
            forbidden = engine.crosses_bow(crs, spd) | (~star_turn & ~engine.crosses_stern(crs, spd))
        else:
            forbidden = ~engine.crosses_stern(crs, spd) | port_turn
    else:
        forbidden = star_turn & ~engine.crosses_bow(crs, spd)
    utility = cpa_metric(engine.eval_cpa(crs, spd, tol), collision, all_clear)
    return np.asarray(np.where(forbidden, 0.0, utility))
