"""Convex-polygon geometry the obstacle and region behaviors and apps share.

Compass convention throughout: x east, y north, bearings in degrees clockwise from north. The
operations are those today's lib_geometry offers and the obstacle code uses (facts from
`XYPolygon::dist_to_poly`, `polyRayCPA`, `bearingMinMaxToPoly`, `polyAft`, `XYPolyExpander`,
`ConvexHullGenerator`; written from their documented meaning, not their code):

* `dist_to_poly`: distance from a point to the nearest edge (also from inside);
* `ray_distance`: distance along a bearing to the first edge the ray meets, or -1;
* `ray_cpas`: for many bearings at once, the closest approach of a ray to the polygon (0 when the
  ray meets it), which is what a holonomic platform model's turn reduces to;
* `bearing_span`: the two tangent bearings from an outside point, and whether the span crosses
  north (the helm's "wrap-around" case);
* `is_aft`: every vertex abaft the beam by at least a given angle;
* `buffer_polygon`: the polygon grown by a distance, corners rounded in steps of a given angle;
* `convex_hull`: the hull of a point cloud (pObstacleMgr), counter-clockwise.

A polygon is a tuple of (x, y) vertices, convex, in either winding.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

Vertex = tuple[float, float]
Vertices = tuple[Vertex, ...]
FloatArray = npt.NDArray[np.float64]


def angle360(degrees: float) -> float:
    folded = math.fmod(degrees, 360.0)
    if folded < 0:
        folded += 360.0
    return 0.0 if folded >= 360.0 else folded


def angle_gap(a: float, b: float) -> float:
    """The unsigned difference of two bearings, in [0, 180]."""
    d = abs(angle360(a) - angle360(b))
    return 360.0 - d if d > 180.0 else d


def bearing(x0: float, y0: float, x1: float, y1: float) -> float:
    """Compass bearing from (x0, y0) to (x1, y1) in [0, 360); 0 when the points coincide."""
    if x0 == x1 and y0 == y1:
        return 0.0
    return angle360(math.degrees(math.atan2(x1 - x0, y1 - y0)))


def relative_bearing(x: float, y: float, heading: float, px: float, py: float) -> float:
    """The bearing of (px, py) seen from (x, y) relative to `heading`, in [0, 360)."""
    return angle360(bearing(x, y, px, py) - heading)


def project(x: float, y: float, heading: float, distance: float) -> Vertex:
    rad = math.radians(heading)
    return x + distance * math.sin(rad), y + distance * math.cos(rad)


def is_port_turn(heading: float, new_heading: float) -> bool:
    """A change of heading is a port (left) turn when it is more than 180 degrees clockwise."""
    return angle360(new_heading - heading) > 180.0


def center(vertices: Vertices) -> Vertex:
    """The middle of the bounding box (today's `get_center_x/y`, not the centroid)."""
    xs = [v[0] for v in vertices]
    ys = [v[1] for v in vertices]
    return (max(xs) + min(xs)) / 2.0, (max(ys) + min(ys)) / 2.0


def _edges(vertices: Vertices) -> list[tuple[Vertex, Vertex]]:
    n = len(vertices)
    return [(vertices[i], vertices[(i + 1) % n]) for i in range(n)]


def _seg_distance(x: float, y: float, a: Vertex, b: Vertex) -> float:
    dx, dy = b[0] - a[0], b[1] - a[1]
    length2 = dx * dx + dy * dy
    t = 0.0 if length2 == 0 else max(0.0, min(1.0, ((x - a[0]) * dx + (y - a[1]) * dy) / length2))
    return math.hypot(x - (a[0] + t * dx), y - (a[1] + t * dy))


def contains(vertices: Vertices, x: float, y: float) -> bool:
    """Inside or on the boundary of a convex polygon."""
    sign = 0
    for a, b in _edges(vertices):
        cross = (b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0])
        if abs(cross) < 1e-12:
            continue
        s = 1 if cross > 0 else -1
        if sign == 0:
            sign = s
        elif s != sign:
            return False
    return True


def dist_to_poly(vertices: Vertices, x: float, y: float) -> float:
    """Distance from (x, y) to the nearest edge (the distance to the boundary, also from inside)."""
    return min(_seg_distance(x, y, a, b) for a, b in _edges(vertices))


def range_to(vertices: Vertices, x: float, y: float) -> float:
    """0 inside the polygon, else the distance to it."""
    return 0.0 if contains(vertices, x, y) else dist_to_poly(vertices, x, y)


def ray_distance(vertices: Vertices, x: float, y: float, heading: float) -> float:
    """Distance from (x, y) along `heading` to the nearest edge the ray meets; -1 if none."""
    dx, dy = math.sin(math.radians(heading)), math.cos(math.radians(heading))
    best = -1.0
    for a, b in _edges(vertices):
        ex, ey = b[0] - a[0], b[1] - a[1]
        denominator = dx * ey - dy * ex
        wx, wy = a[0] - x, a[1] - y
        if abs(denominator) < 1e-12:
            continue
        along = (wx * ey - wy * ex) / denominator
        on_edge = (wx * dy - wy * dx) / denominator
        if along >= 0 and -1e-9 <= on_edge <= 1 + 1e-9 and (best < 0 or along < best):
            best = along
    return best


def bearing_span(x: float, y: float, vertices: Vertices) -> tuple[float, float, bool] | None:
    """The tangent bearings (low, high) of the polygon seen from outside point (x, y), clockwise
    from low to high, and whether that span crosses north (low > high then); None from inside."""
    if contains(vertices, x, y):
        return None
    bearings = [bearing(x, y, vx, vy) for vx, vy in vertices]
    # The span of a convex polygon seen from outside is under 180 degrees: the largest gap
    # between consecutive bearings (sorted around the compass) is the part it does not cover.
    ordered = sorted(bearings)
    gaps = [(ordered[(i + 1) % len(ordered)] - ordered[i]) % 360.0 for i in range(len(ordered))]
    widest = max(range(len(gaps)), key=lambda i: gaps[i])
    low = ordered[(widest + 1) % len(ordered)]
    high = ordered[widest]
    return low, high, low > high


def is_aft(x: float, y: float, heading: float, vertices: Vertices, margin: float) -> bool:
    """Every vertex is abaft the beam by more than `margin` degrees (margin clipped to [-90, 90])."""
    margin = max(-90.0, min(90.0, margin))
    for vx, vy in vertices:
        rel = relative_bearing(x, y, heading, vx, vy)
        if rel <= 90.0 + margin or rel >= 270.0 - margin:
            return False
    return True


def ray_cpas(vertices: Vertices, x: float, y: float, headings: FloatArray) -> FloatArray:
    """For each bearing, the closest approach of the ray from (x, y) to the polygon: 0 when the
    ray meets it (or (x, y) is inside), else the least distance from the ray to a vertex or from
    (x, y) to the polygon (the nearest points of a ray and a convex polygon that it misses)."""
    if contains(vertices, x, y):
        return np.zeros_like(headings, dtype=np.float64)
    rad = np.radians(headings)
    dx, dy = np.sin(rad)[:, None], np.cos(rad)[:, None]
    rel = np.asarray(vertices, dtype=np.float64) - np.asarray((x, y), dtype=np.float64)
    rx, ry = rel[:, 0][None, :], rel[:, 1][None, :]
    along = rx * dx + ry * dy
    across = np.abs(rx * dy - ry * dx)
    to_vertex = np.where(along <= 0.0, np.hypot(rx, ry), across)
    cpa = np.minimum(to_vertex.min(axis=1), dist_to_poly(vertices, x, y))
    span = bearing_span(x, y, vertices)
    if span is not None:
        low, high, wraps = span
        folded = np.mod(headings, 360.0)
        hits = (folded >= low) | (folded <= high) if wraps else (folded >= low) & (folded <= high)
        cpa = np.where(hits, 0.0, cpa)
    result: FloatArray = cpa.astype(np.float64)
    return result


def _winding(vertices: Vertices) -> float:
    n = len(vertices)
    return sum(vertices[i][0] * vertices[(i + 1) % n][1] - vertices[(i + 1) % n][0] * vertices[i][1]
               for i in range(n))


def buffer_polygon(vertices: Vertices, distance: float, step_degrees: float) -> Vertices:
    """The polygon grown outward by `distance`: every edge moved out along its normal, each corner
    filled with points on the circle of that radius every `step_degrees` (clipped to [0.2, 45]).
    A distance <= 0 gives the polygon itself."""
    if distance <= 0 or len(vertices) < 3:
        return vertices
    step = max(0.2, min(45.0, step_degrees))
    counter_clockwise = _winding(vertices) > 0
    normals: list[float] = []
    for a, b in _edges(vertices):
        along = bearing(a[0], a[1], b[0], b[1])
        # Outward is to the right of travel round a counter-clockwise polygon (x east, y north).
        normals.append(angle360(along + 90.0) if counter_clockwise else angle360(along - 90.0))
    out: list[Vertex] = []
    for i, vertex in enumerate(vertices):
        before, after = normals[i - 1], normals[i]
        out.append(project(vertex[0], vertex[1], before, distance))
        # Going counter-clockwise round the polygon the compass bearings of the normals decrease.
        turn = angle360(before - after) if counter_clockwise else angle360(after - before)
        steps = int(turn / step)
        for j in range(1, steps):
            offset = j * step
            angle = before - offset if counter_clockwise else before + offset
            out.append(project(vertex[0], vertex[1], angle360(angle), distance))
        nxt = project(vertex[0], vertex[1], after, distance)
        if math.dist(nxt, out[-1]) > 1e-9:
            out.append(nxt)
    return tuple(out)


def convex_hull(points: Sequence[Vertex]) -> Vertices:
    """The convex hull, counter-clockwise, without collinear points (Andrew's monotone chain)."""
    unique = sorted(set(points))
    if len(unique) <= 2:
        return tuple(unique)

    def cross(o: Vertex, a: Vertex, b: Vertex) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list[Vertex] = []
    for p in unique:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list[Vertex] = []
    for p in reversed(unique):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return tuple(lower[:-1] + upper[:-1])


def radial(cx: float, cy: float, radius: float, count: int) -> Vertices:
    """`count` points on a circle, the first at bearing 180/count (today's radial polygons)."""
    return tuple(project(cx, cy, (k + 0.5) * 360.0 / count, radius) for k in range(count))
