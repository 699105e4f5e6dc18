"""Compass geometry as today's lib_geometry computes it, and the turn paths of BHV_LegRun.

The helpers follow the numerics of today's `AngleUtils`/`GeomUtils` (read, not copied): the
compass angle from A to B is built from `atan` of the coordinate differences with the axis cases
special-cased, a projection along 0/90/180/270 degrees moves one coordinate only, and angles are
folded into [0, 360) by adding or subtracting 360. Using the same arithmetic keeps the turn
points equal to the real helm's to the last digits (tests/runtime/behaviors/test_leg_run.py).

`williamson_turn` is the turn of today's `TurnGenWilliamson` (lib_turngeo) for a lane switch of
zero width, the only one LegRun asks for: from a start pose, a short turn away from the turn's
side, a loop of 360 - w degrees round a far circle, and a short turn back, ending on the start
point heading the other way. A non-zero bias moves the far circle sideways (a lopsided loop) and,
with it, stretches the turn along the heading; an extension starts the turn further out and ends
it back at the leg's end.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

Point = tuple[float, float]


def angle360(degrees: float) -> float:
    while degrees >= 360.0:
        degrees -= 360.0
    while degrees < 0.0:
        degrees += 360.0
    return degrees


def angle180(degrees: float) -> float:
    degrees = angle360(degrees)
    return degrees - 360.0 if degrees > 180.0 else degrees


def angle_diff(a: float, b: float) -> float:
    """The unsigned difference of two headings, in [0, 180]."""
    a, b = angle360(a), angle360(b)
    diff = b - a if b > a else a - b
    return 360.0 - diff if diff >= 180.0 else diff


def contains_angle(a: float, b: float, q: float) -> bool:
    """Whether heading `q` lies on the shorter arc between headings `a` and `b`."""
    a, b = angle360(a), angle360(b)
    if a == b:
        return q == b
    if abs(b - a) == 180.0:
        return True
    if a > b:
        a, b = b, a
    if b - a > 180.0:
        return q >= b or q <= a
    return a <= q <= b


def rel_ang(xa: float, ya: float, xb: float, yb: float) -> float:
    """The compass angle of B seen from A, in [0, 360); 0 when they coincide."""
    if xa == xb and ya == yb:
        return 0.0
    w = 0.0
    sop = 0.0
    if xa < xb:
        if ya == yb:
            return 90.0
        w = 90.0
    elif xa > xb:
        if ya == yb:
            return 270.0
        w = 270.0
    if ya < yb:
        if xa == xb:
            return 0.0
        sop = -1.0 if xb > xa else 1.0
    elif yb < ya:
        if xa == xb:
            return 180.0
        sop = 1.0 if xb > xa else -1.0
    degrees = (math.atan(abs(yb - ya) / abs(xb - xa)) / math.pi) * 180
    return angle360(degrees * sop + w)


def project_point(degrees: float, dist: float, cx: float, cy: float) -> Point:
    """The point `dist` from (cx, cy) along compass `degrees`."""
    if degrees < 0 or degrees >= 360:
        degrees = angle360(degrees)
    if degrees == 0:
        return cx, cy + dist
    if degrees == 90:
        return cx + dist, cy
    if degrees == 180:
        return cx, cy - dist
    if degrees == 270:
        return cx - dist, cy
    rad = (degrees / 180.0) * math.pi
    return cx + math.sin(rad) * dist, cy + math.cos(rad) * dist


def _line(x1: float, y1: float, x2: float, y2: float, qx: float, qy: float) -> Point:
    """The foot of the perpendicular from (qx, qy) to the line through two points not on one axis."""
    seg_m = (y2 - y1) / (x2 - x1)
    seg_b = y1 - seg_m * x1
    oth_m = -1.0 / seg_m
    oth_b = qy - oth_m * qx
    rx = (oth_b - seg_b) / (seg_m - oth_m)
    return rx, oth_m * rx + oth_b


def perp_line_point(x1: float, y1: float, x2: float, y2: float, qx: float, qy: float) -> Point:
    """The foot of the perpendicular from (qx, qy) to the line through the two points."""
    if abs(x1 - x2) < 0.0001:
        return x1, qy
    if abs(y1 - y2) < 0.0001:
        return qx, y1
    return _line(x1, y1, x2, y2, qx, qy)


def dist_point_to_line(px: float, py: float, x1: float, y1: float, x2: float, y2: float) -> float:
    ix, iy = perp_line_point(x1, y1, x2, y2, px, py)
    return math.hypot(px - ix, py - iy)


def perp_segment_point(x1: float, y1: float, x2: float, y2: float, qx: float, qy: float) -> Point:
    """The point of the segment nearest to (qx, qy)."""
    if abs(x2 - x1) < 1e-7:
        low, high = min(y1, y2), max(y1, y2)
        return x1, min(max(qy, low), high)
    if abs(y2 - y1) < 1e-7:
        low, high = min(x1, x2), max(x1, x2)
        return min(max(qx, low), high), y1
    ix, iy = _line(x1, y1, x2, y2, qx, qy)
    # Each coordinate clamped into the segment's extent (as today's perpSegIntPt does).
    return min(max(ix, min(x1, x2)), max(x1, x2)), min(max(iy, min(y1, y2)), max(y1, y2))


def angle_from_three_points(x1: float, y1: float, x2: float, y2: float, x3: float, y3: float) -> float:
    """The angle at (x1, y1) between the rays to (x2, y2) and (x3, y3), in degrees."""
    a = math.hypot(x2 - x3, y2 - y3)
    b = math.hypot(x1 - x3, y1 - y3)
    c = math.hypot(x1 - x2, y1 - y2)
    denominator = 2 * b * c
    if denominator == 0:
        return 0.0
    ratio = ((b * b) + (c * c) - (a * a)) / denominator
    return (math.acos(max(-1.0, min(1.0, ratio))) / math.pi) * 180


def seglist_length(points: Sequence[Point]) -> float:
    return sum(math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(points, points[1:], strict=False))


def dist_point(points: Sequence[Point], dist: float) -> Point:
    """The point `dist` along the polyline from its first vertex (its last vertex past the end)."""
    if not points:
        return 0.0, 0.0
    for a, b in zip(points, points[1:], strict=False):
        length = math.hypot(b[0] - a[0], b[1] - a[1])
        if dist <= length and length > 0:
            share = dist / length
            return a[0] + share * (b[0] - a[0]), a[1] + share * (b[1] - a[1])
        dist -= length
    return points[-1]


# ---------------------------------------------------------------------------------------------
# The Williamson turn (TurnGenWilliamson, lane switch of width 0)


@dataclass(frozen=True)
class TurnRequest:
    """A turn from (x, y) heading `heading`, back to (end_x, end_y) heading the other way."""

    x: float
    y: float
    heading: float
    end_x: float
    end_y: float
    radius: float
    point_gap: float  # degrees between path points
    bias_pct: float = 0.0  # [-100, 100]
    port: bool = True
    set_lane_gap: float = 0.1  # the lane gap the caller sets (it only bounds the bias)


def _arc(center: Point, radius: float, start: float, limit: float, step: float, sign: float) -> list[Point]:
    out: list[Point] = []
    delta = 0.0
    while delta <= limit:
        out.append(project_point(angle360(start + sign * delta), radius, *center))
        delta += step
    return out


def williamson_turn(req: TurnRequest) -> list[Point]:
    """The turn's path points (generate() of TurnGenWilliamson, for the lane switch of width 0)."""
    heading = angle360(req.heading)
    r = req.radius
    max_bias = r - req.set_lane_gap / 2
    bias = max(-max_bias, min(max_bias, (max(-100.0, min(100.0, req.bias_pct)) / 100) * max_bias))
    osang = rel_ang(req.x, req.y, req.end_x, req.end_y)
    angle_diff_end = angle180(osang - heading)
    ahead = project_point(heading, 20, req.x, req.y)
    d = dist_point_to_line(req.end_x, req.end_y, req.x, req.y, *ahead)  # the lane gap
    side = project_point(angle360(heading + 90), 20, req.x, req.y)
    natural = dist_point_to_line(req.end_x, req.end_y, req.x, req.y, *side)
    if not -90 < angle_diff_end < 90:
        natural = -natural
    if r * 2 <= d:
        raise ValueError("a lane switch wider than the turn's diameter is not a LegRun turn")
    port_angle, star_angle = angle360(heading - 90), angle360(heading + 90)
    theta = math.acos((r + d / 2) / (2 * r))
    theta_deg = (theta / math.pi) * 180
    ang_w = (90 - theta_deg) * 2
    dist_b = math.sin(theta) * (2 * r)
    be = dist_b
    k1, k2 = r + d / 2 - bias, r + d / 2 + bias
    if bias != 0:
        for k in (k1, k2):
            min_extent = math.sqrt(4 * r * r - k * k) if 4 * r * r >= k * k else math.nan
            if be < min_extent:
                be = min_extent + 1
    if req.port:
        c0 = project_point(port_angle, d / 2 - bias, req.x, req.y)
        c1 = project_point(star_angle, r, req.x, req.y)
        c2 = project_point(port_angle, r + d, req.x, req.y)
    else:
        c0 = project_point(star_angle, d / 2 - bias, req.x, req.y)
        c1 = project_point(star_angle, r + d, req.x, req.y)
        c2 = project_point(port_angle, r, req.x, req.y)
    c3 = project_point(heading, be, *c0)
    points: list[Point] = []
    if natural > 0:
        c0, c1, c2, c3 = (project_point(heading, natural, *c) for c in (c0, c1, c2, c3))
        points.append((req.x, req.y))
    theta1 = theta_deg
    theta2 = (180 - ang_w) / 2
    if be > dist_b:
        h1 = math.sqrt(be * be + k1 * k1) / 2
        h2 = math.sqrt(be * be + k2 * k2) / 2
        theta1 = (math.atan(be / k1) / math.pi) * 180 - (math.acos(r / h1) / math.pi) * 180
        theta2 = (math.atan(be / k2) / math.pi) * 180 - (math.acos(r / h2) / math.pi) * 180
        ang_w = 180 - (theta1 + theta2)
    gap = req.point_gap
    if req.port:
        points += _arc(c1, r, port_angle, theta1, gap, 1.0)
        points += _arc(c3, r, angle360(heading + 90 + theta1), 360 - ang_w, gap, -1.0)
        points += _arc(c2, r, angle360(star_angle - theta2), theta2, gap, 1.0)
    else:
        points += _arc(c2, r, star_angle, theta1, gap, -1.0)
        points += _arc(c3, r, angle360(heading - 90 - theta1), 360 - ang_w, gap, 1.0)
        points += _arc(c1, r, angle360(port_angle + theta2), theta2, gap, -1.0)
    if natural < 0:
        points.append((req.end_x, req.end_y))
    return points
