"""Steering back into a region: what BHV_OpRegionV24 and BHV_OpRegionRecover share.

Facts from today's source (`BHV_OpRegionV24::updateRangeCache`, `determineInitialTurn`,
`buildOF`, and the same procedures of `BHV_OpRegionRecover`; read, not copied): for every
course of the helm's domain, the distance along it to the region (-1 when the ray misses); the
headings that reach it are rated 100 for the nearest and 0 for the farthest, linearly between, the
others 0. Not yet heading for the region, the behavior commits to the turn (left or right) toward the
reaching heading nearest its own, and masks the other turn's headings out until it heads for the
region. The heading preference is a ZAIC_Vector through those ratings.
"""

from __future__ import annotations

from dataclasses import dataclass

from ivpc.runtime import polyops
from ivpc.runtime.ivpfunction import IvPDomain
from ivpc.runtime.zaic import BuildResult, grid_values, zaic_vector


@dataclass(frozen=True)
class RangeCache:
    """Per course of the domain: the distance to the region along it, and the three ratings."""

    headings: tuple[float, ...]
    ranges: tuple[float, ...]
    rating: tuple[float, ...]
    no_left: tuple[float, ...]
    no_right: tuple[float, ...]


def course_var_name(domain: IvPDomain) -> str | None:
    return "course" if domain.has("course") else "heading" if domain.has("heading") else None


def range_cache(region: polyops.Vertices, x: float, y: float, heading: float, domain: IvPDomain, *,
                straight_is_right: bool) -> RangeCache | None:
    """The cache for ownship at (x, y) on `heading`. `straight_is_right`: the current heading (and
    its reverse) count as a right turn (OpRegionV24's `!portTurn`), else as neither (OpRegionRecover)."""
    name = course_var_name(domain)
    if name is None or not region:
        return None
    headings = tuple(float(h) for h in grid_values(domain.vars[domain.index(name)]))
    ranges = tuple(polyops.ray_distance(region, x, y, h) for h in headings)
    reaching = [r for r in ranges if r != -1]
    rating = [0.0] * len(headings)
    if reaching and min(reaching) < max(reaching):
        near, far = min(reaching), max(reaching)
        rating = [0.0 if r == -1 else 100.0 * (far - r) / (far - near) for r in ranges]
    no_left, no_right = [], []
    for h, value in zip(headings, rating, strict=True):
        delta = polyops.angle360(h - heading)
        left = delta > 180.0
        right = (not left) if straight_is_right else 0.0 < delta < 180.0
        no_left.append(0.0 if left else value)
        no_right.append(0.0 if right else value)
    return RangeCache(headings, ranges, tuple(rating), tuple(no_left), tuple(no_right))


def initial_turn(cache: RangeCache, heading: float) -> str:
    """`left` or `right`: the turn toward the reaching heading nearest the current one."""
    best_gap, best = -1.0, 0.0
    for h, r in zip(cache.headings, cache.ranges, strict=True):
        if r == -1:
            continue
        gap = polyops.angle_gap(heading, h)
        if best_gap < 0 or gap < best_gap:
            best_gap, best = gap, h
    if heading < best:
        return "right" if best - heading < 180 else "left"
    return "left" if heading - best < 180 else "right"


def heading_preference(domain: IvPDomain, cache: RangeCache, committed: str, context: str) -> BuildResult:
    """The ZAIC_Vector over the course: the ratings, the committed turn's other side masked out."""
    name = course_var_name(domain) or "course"
    values = cache.no_right if committed == "left" else cache.no_left if committed == "right" else cache.rating
    return zaic_vector(domain, name, cache.headings, values, context=context)
