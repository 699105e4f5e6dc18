"""Geometry of MOOS-IvP, shared by checker and runtime: the local x/y <-> lat/lon projection about
the mission's datum (`GeoOrigin`), and the geometry strings: points, seglists and (convex) polygons,
read as today's string2Point / string2SegList / string2Poly (lib_geometry; read, not copied) read
them, and checked against them (tests/data/geometry_formats.json).

Formats (shared/notes/seed-platform.md §14, seed-behaviors.md §13; manual §12, L7917-8260; today's
source):

- point:   `x=60, y=-40[, z=..][, label=..]`, or `60,-40[,z]`, or `60,-40:label,home`;
- seglist: `60,-40:60,-160:...` (plain; `label,foo` components allowed), `pts={60,-40:...},label=..`
           (standard), and the patterns (fields read loosely, unknown ones ignored):
           `format=lawnmower, x=, y=, width=, height=, lane_width=|swath=, rows=, degs=, startx=,
           starty=, snap=` (or the `lawnmower:` prefix), `format=bowtie, x=, y=, height=, wid1=,
           wid2=, wid3=[, startx=, starty=]`, `zigzag: x, y, angle, length, period, amplitude[, snap]`
           (`format=zigzag` is never read by today's helm);
- polygon: the plain and standard forms above, `label=.., pts="60,-40:..."` (quoted pts),
           `format=radial, x=, y=, radius=, pts=, snap=` (also `radial:`/`radial::` prefixes and the
           positional `radial: x, y, radius, pts[, snap[, label]]`), `format=ellipse, x=, y=,
           major=, minor=, pts=, degs=|rads=, snap=` (also `ellipse:`), `format=oval, x=, y=, rad=,
           len=, ang=`, `format=wedge|piewedge, x=, y=, lang=, rang=, range=, pts=`,
           `format=rangewedge, ..., range_min=, range_max=`, `pylon: x1=, y1=, x2=, y2=, axis_pad=,
           perp_pad=` (`format=pylon` is never read by today's helm), and the legacy
           `format,radial:60,-40:radius,60:pts,8:snap,1:label,home`.

A polygon must have at least 3 distinct vertices and be convex: for every edge, all other vertices
lie on one side of it (this also rejects self-crossing vertex orders). Every parser returns the
object or an `Invalid` with a message; none raises. Vertex z values are accepted and dropped: the
helm's geometry is planar.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import NamedTuple

from pydantic import BaseModel, ConfigDict

from ivpc.ir.condition import atof, is_number
from ivpc.ir.values import (
    Invalid,
    Parsed,
    ParseResult,
    split_key_value,
    split_quoted,
    strip_quotes,
)

Vertex = tuple[float, float]


# ------------------------------------------------------------------------------------ geo projection


class GeoOrigin(NamedTuple):
    """`LatOrigin` / `LongOrigin` of the mission, in degrees."""

    lat: float
    lon: float


# Metres per degree of latitude on the WGS-84 mean sphere; local x/y <-> lat/lon uses a local
# equirectangular projection about the origin (accurate to centimetres over a few km, which is
# the scale of every mission; today's tools use UTM, which differs by far less than a GPS fix).
_EARTH_RADIUS = 6371008.8


def local_to_latlon(origin: GeoOrigin, x: float, y: float) -> tuple[float, float]:
    lat = origin.lat + math.degrees(y / _EARTH_RADIUS)
    lon = origin.lon + math.degrees(x / (_EARTH_RADIUS * math.cos(math.radians(origin.lat))))
    return lat, lon


def latlon_to_local(origin: GeoOrigin, lat: float, lon: float) -> tuple[float, float]:
    y = math.radians(lat - origin.lat) * _EARTH_RADIUS
    x = math.radians(lon - origin.lon) * _EARTH_RADIUS * math.cos(math.radians(origin.lat))
    return x, y


# ------------------------------------------------------------------------------------ shapes

# Properties every geometry object may carry (XYObject, seed-platform.md §14.1).
PROPERTY_KEYS = frozenset({
    "label", "label_color", "msg", "type", "source", "time", "active", "vertex_color", "vertex_size",
    "edge_color", "edge_size", "fill_color", "fill_transparency", "transparency", "duration", "id",
    "vertex_shape",
})


class XYPoint(BaseModel):
    model_config = ConfigDict(frozen=True)

    x: float
    y: float
    z: float = 0.0
    properties: tuple[tuple[str, str], ...] = ()

    def spec(self) -> str:
        z_part = f",z={_num(self.z)}" if self.z else ""
        return f"x={_num(self.x)},y={_num(self.y)}{z_part}" + _props_spec(self.properties)


class XYSegList(BaseModel):
    model_config = ConfigDict(frozen=True)

    vertices: tuple[Vertex, ...]
    properties: tuple[tuple[str, str], ...] = ()

    def spec(self) -> str:
        return "pts={" + ":".join(f"{_num(x)},{_num(y)}" for x, y in self.vertices) + "}" + _props_spec(self.properties)

    @property
    def label(self) -> str | None:
        return dict(self.properties).get("label")

    def length(self) -> float:
        return sum(math.dist(a, b) for a, b in zip(self.vertices, self.vertices[1:], strict=False))


def dist_to_segment(x: float, y: float, a: Vertex, b: Vertex) -> float:
    """Distance from (x, y) to the segment a-b."""
    dx, dy = b[0] - a[0], b[1] - a[1]
    length2 = dx * dx + dy * dy
    t = 0.0 if length2 == 0 else max(0.0, min(1.0, ((x - a[0]) * dx + (y - a[1]) * dy) / length2))
    return math.hypot(x - (a[0] + t * dx), y - (a[1] + t * dy))


class XYPolygon(BaseModel):
    """A convex polygon (vertices in the order given; either winding)."""

    model_config = ConfigDict(frozen=True)

    vertices: tuple[Vertex, ...]
    properties: tuple[tuple[str, str], ...] = ()

    def spec(self) -> str:
        return "pts={" + ":".join(f"{_num(x)},{_num(y)}" for x, y in self.vertices) + "}" + _props_spec(self.properties)

    @property
    def label(self) -> str | None:
        return dict(self.properties).get("label")

    def contains(self, x: float, y: float) -> bool:
        """Inside or on the edge (valid for convex polygons only)."""
        return _point_in_convex(self.vertices, x, y)

    def centroid(self) -> Vertex:
        n = len(self.vertices)
        return (sum(v[0] for v in self.vertices) / n, sum(v[1] for v in self.vertices) / n)

    def area(self) -> float:
        """Signed area (shoelace): positive when the vertices run counter-clockwise."""
        n = len(self.vertices)
        return sum(self.vertices[i][0] * self.vertices[(i + 1) % n][1] - self.vertices[(i + 1) % n][0] * self.vertices[i][1]
                   for i in range(n)) / 2.0

    def dist_to_boundary(self, x: float, y: float) -> float:
        """Distance from (x, y) to the nearest edge, inside or outside."""
        n = len(self.vertices)
        return min(dist_to_segment(x, y, self.vertices[i], self.vertices[(i + 1) % n]) for i in range(n))


def _num(value: float) -> str:
    if float(value).is_integer():
        return str(int(value))
    return f"{value:.6f}".rstrip("0").rstrip(".")


def _props_spec(properties: Iterable[tuple[str, str]]) -> str:
    return "".join(f",{key}={value}" for key, value in properties)


# ---------------------------------------------------------------------------------------------
# Convexity


def _cross(o: Vertex, a: Vertex, b: Vertex) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def convexity_problem(vertices: tuple[Vertex, ...]) -> str | None:
    """None if `vertices` form a convex polygon, else why not."""
    if len(vertices) < 3:
        return f"a polygon needs at least 3 distinct vertices, got {len(vertices)}"
    scale = max(1.0, max(abs(c) for v in vertices for c in v))
    eps = 1e-9 * scale * scale
    n = len(vertices)
    any_area = False
    for i in range(n):
        a, b = vertices[i], vertices[(i + 1) % n]
        sides = set()
        for j in range(n):
            if j in (i, (i + 1) % n):
                continue
            c = _cross(a, b, vertices[j])
            if c > eps:
                sides.add(1)
            elif c < -eps:
                sides.add(-1)
        if len(sides) > 1:
            return (f"the polygon is not convex: vertices lie on both sides of the edge "
                    f"{_num(a[0])},{_num(a[1])} -> {_num(b[0])},{_num(b[1])}")
        any_area = any_area or bool(sides)
    if not any_area:
        return "the polygon has no area: all its vertices lie on one line"
    return None


def is_convex(vertices: tuple[Vertex, ...]) -> bool:
    return convexity_problem(vertices) is None


def _point_in_convex(vertices: tuple[Vertex, ...], x: float, y: float) -> bool:
    sign = 0
    n = len(vertices)
    for i in range(n):
        c = _cross(vertices[i], vertices[(i + 1) % n], (x, y))
        if abs(c) < 1e-12:
            continue
        s = 1 if c > 0 else -1
        if sign == 0:
            sign = s
        elif s != sign:
            return False
    return True


# ---------------------------------------------------------------------------------------------
# Tokenizing


def _fields_of(text: str, what: str) -> ParseResult[dict[str, str]]:
    """The `key=value` fields of a geometry spec (outside quotes and braces); every part must be one."""
    fields: dict[str, str] = {}
    for part in (p.strip() for p in split_quoted(text, braces=True)):
        if not part:
            continue
        if "=" not in part:
            return Invalid(f"`{part}` in the {what} `{text}` is not `key=value`", what,
                           hint="write every field as key=value, separated by commas")
        key, value = split_key_value(part)
        fields[key] = strip_quotes(value)
    return Parsed(fields)


def _number_field(fields: dict[str, str], key: str, what: str, *, required: bool = True,
                  default: float | None = None) -> ParseResult[float | None]:
    if key not in fields:
        if required:
            return Invalid(f"the {what} needs `{key}=`", what, hint=f"add `{key}=<number>`")
        return Parsed(default)
    raw = fields[key]
    if not is_number(raw):
        return Invalid(f"`{key}={raw}` in the {what}: `{raw}` is not a number", what, hint=f"write `{key}=<number>`")
    return Parsed(atof(raw))


def _vertex_list(text: str, what: str) -> ParseResult[tuple[tuple[Vertex, ...], tuple[tuple[str, str], ...]]]:
    """`x,y[,z]:x,y:...` with optional `key,value` property components (known keys only)."""
    vertices: list[Vertex] = []
    properties: list[tuple[str, str]] = []
    body = text.strip()
    lowered = body.lower()
    for prefix in ("pts:", "points:"):
        if lowered.startswith(prefix):
            body = body[len(prefix):]
            break
    for component in body.split(":"):
        component = component.strip()
        if not component:
            continue
        fields = [f.strip() for f in component.split(",")]
        key = fields[0].lower()
        if key in PROPERTY_KEYS and not is_number(key):
            properties.append((key, ",".join(fields[1:])))
            continue
        if len(fields) < 2 or len(fields) > 4 or not (is_number(fields[0]) and is_number(fields[1])):
            bad = next((f for f in fields[:2] if not is_number(f)), None)
            detail = f"`{bad}` is not a number" if bad is not None else "a vertex needs `x,y`"
            hint = ("write the point as `x,y`, e.g. `60,-40`" if what == "point"
                    else "write vertices as x,y pairs separated by `:`, e.g. `0,0:100,0:100,-50`")
            return Invalid(f"`{component}` in the {what} is not a vertex `x,y`: {detail}", what, hint=hint)
        if len(fields) >= 3 and not is_number(fields[2]):
            return Invalid(f"`{component}` in the {what}: the z value `{fields[2]}` is not a number", what,
                           hint="write vertices as x,y or x,y,z")
        vertices.append((atof(fields[0]), atof(fields[1])))
    return Parsed((tuple(vertices), tuple(properties)))


def _properties_of(fields: dict[str, str], skip: Iterable[str]) -> tuple[tuple[str, str], ...]:
    skipped = set(skip)
    return tuple((k, v) for k, v in fields.items() if k in PROPERTY_KEYS and k not in skipped)


def _unknown_field(fields: dict[str, str], allowed: Iterable[str], what: str) -> Invalid | None:
    known = set(allowed) | PROPERTY_KEYS
    for key in fields:
        if key not in known:
            return Invalid(f"`{key}` is not a field of the {what}", what,
                           hint="allowed fields: " + ", ".join(sorted(set(allowed))))
    return None


def _snap(value: float, snap: float | None) -> float:
    """snapToStep: round half away from zero to a multiple of `snap` (no change without one)."""
    if not snap or snap <= 0:
        return value
    scaled = value / snap
    return float(int(scaled - 0.5) if scaled < 0 else int(scaled + 0.5)) * snap


def _strip_braces(text: str) -> str:
    text = strip_quotes(text.strip())
    if text.startswith("{") and text.endswith("}"):
        return text[1:-1]
    return text


# ---------------------------------------------------------------------------------------------
# Points


def parse_point(text: str) -> ParseResult[XYPoint]:
    raw = strip_quotes(text)
    if not raw:
        return Invalid("missing point: write `x,y`", "point", hint="e.g. `60,-40` or `x=60, y=-40`")
    if "=" in raw and not (is_number(raw.split(",", 1)[0]) and "," in raw and "=" not in raw.split(",", 1)[0]
                           and is_number(raw.split(",", 1)[1])):
        return _standard_point(raw)
    listing = _vertex_list(raw, "point")
    if isinstance(listing, Invalid):
        return listing
    vertices, properties = listing.value
    if len(vertices) != 1:
        return Invalid(f"`{raw}` is not one point `x,y`", "point", hint="e.g. `60,-40`")
    first = raw.split(":")[0].split(",")
    z = atof(first[2]) if len(first) >= 3 and is_number(first[2]) else 0.0
    return Parsed(XYPoint(x=vertices[0][0], y=vertices[0][1], z=z, properties=properties))


# The fields of the standard point form besides the XYObject properties: `heading`/`hdg` is read
# and ignored, `shiftx/y/z` are added when they are plain numbers (lib_geometry string2Point).
_POINT_FIELDS = frozenset({"x", "y", "z", "heading", "hdg", "shiftx", "shifty", "shiftz", "trans"})


def _standard_point(raw: str) -> ParseResult[XYPoint]:
    """`x=60, y=-40[, z=..][, heading=..][, shiftx=..][, label=..]` as today's string2Point reads it:
    x and y must be given (read with C atof), anything else unknown is ignored."""
    fields: dict[str, str] = {}
    for part in raw.split(","):
        key, _, value = part.partition("=")
        fields[key.strip().lower()] = value.strip()
    if not fields.get("x") or not fields.get("y"):
        mixed = is_number(raw.split(",", 1)[0])
        why = "mixes `x,y` with `key=value` fields" if mixed else "has no `x=` and `y=`"
        return Invalid(f"`{raw}` {why}: today's helm refuses it", "point", hint="write `x=60, y=-40` or `60,-40`")
    coords = {axis: atof(fields.get(axis, "")) for axis in ("x", "y", "z")}
    for axis in ("x", "y", "z"):
        shift = fields.get("shift" + axis, "")
        if shift and is_number(shift):
            coords[axis] += atof(shift)
    notes = [f"`{axis}={fields[axis]}` is not a number (read as {_num(coords[axis])})"
             for axis in ("x", "y", "z") if fields.get(axis) and not is_number(fields[axis])]
    unknown = sorted(k for k in fields if k not in _POINT_FIELDS and k not in PROPERTY_KEYS)
    if unknown:
        notes.append("ignored: " + ", ".join(f"`{k}`" for k in unknown))
    point = XYPoint(x=coords["x"], y=coords["y"], z=coords["z"],
                    properties=tuple((k, v) for k, v in fields.items() if k in PROPERTY_KEYS))
    if notes:
        return Invalid(f"in the point `{raw}`: " + "; ".join(notes), "point", hint="write `x=60, y=-40`",
                       warning_only=True, value=point)
    return Parsed(point)


# ---------------------------------------------------------------------------------------------
# Seglists


def parse_seglist(text: str) -> ParseResult[XYSegList]:
    raw = strip_quotes(text)
    if not raw:
        return Invalid("missing point list", "seglist", hint="write `x,y:x,y:...`")
    lowered = raw.lower()
    if lowered.startswith("lawnmower:"):
        return _lawnmower(raw.split(":", 1)[1])
    if lowered.startswith("zigzag:"):
        return _zigzag(raw.split(":", 1)[1])
    pattern = _seglist_pattern(raw)
    if pattern is not None:
        return pattern
    if "=" in raw:
        fields = _fields_of(raw, "seglist")
        if isinstance(fields, Invalid):
            return fields
        kind = fields.value.get("format", "").lower()
        if kind:
            return Invalid(f"`format={kind}` is not a seglist format", "seglist",
                           hint="seglist formats: pts={...}, format=lawnmower, format=bowtie, or zigzag: x,y,ang,len,"
                                "period,amplitude")
        if "pts" not in fields.value:
            return Invalid(f"`{raw}` has no `pts={{...}}` field", "seglist", hint="write `pts={x,y:x,y:...}` or plain `x,y:x,y`")
        listing = _vertex_list(_strip_braces(fields.value["pts"]), "seglist")
        if isinstance(listing, Invalid):
            return listing
        unknown = _unknown_field(fields.value, ("pts", "snap"), "seglist")
        if unknown:
            return unknown
        vertices = listing.value[0]
        properties = _properties_of(fields.value, ("pts",))
    else:
        listing = _vertex_list(raw, "seglist")
        if isinstance(listing, Invalid):
            return listing
        vertices, properties = listing.value
    if not vertices:
        return Invalid(f"`{raw}` has no points", "seglist", hint="write `x,y:x,y:...`")
    return Parsed(XYSegList(vertices=vertices, properties=properties))


# ---------------------------------------------------------------------------------------------
# Seglist patterns (today's string2SegList, lib_geometry/XYFormatUtilsSegl.cpp; read, not copied)
#
# Today's parser tries the standard form, then (when the text, white space removed, contains
# `format=zigzag`, `format=lawnmower` or `format=bowtie`) that pattern, then the `zigzag:` and
# `lawnmower:` prefixes, then the plain form. The patterns read their fields loosely: a field they
# do not know is ignored (a `vname=` in Delta's survey updates), a field that is not a number
# where one is wanted is as good as missing. `format=zigzag` never parses (its reader wants six
# numbers and meets the `format=zigzag` field): only `zigzag: x, y, ang, len, period, amp[, snap]`.


def _loose_fields(text: str) -> dict[str, str]:
    """`key=value` parts split at top-level commas, keys lower-cased, the last one winning; a part
    without `=` is a key with an empty value."""
    fields: dict[str, str] = {}
    for part in split_quoted(text, braces=True):
        key, _, value = part.partition("=")
        fields[key.strip().lower()] = strip_quotes(value.strip())
    return fields


def _numbers(fields: dict[str, str], keys: Iterable[str]) -> dict[str, float]:
    """The given fields that are plain numbers (the others are as good as missing)."""
    return {k: float(fields[k]) for k in keys if k in fields and is_number(fields[k])}


def _snap_all(vertices: Iterable[Vertex], step: float) -> tuple[Vertex, ...]:
    return tuple((_snap(x, step), _snap(y, step)) for x, y in vertices)


def _seglist_pattern(raw: str) -> ParseResult[XYSegList] | None:
    """A `format=` pattern of today's seglist parser, or None when the text names none."""
    squeezed = "".join(raw.split()).lower()
    if "format=" not in squeezed:
        return None
    if "format=zigzag" in squeezed:
        return Invalid("`format=zigzag` is never read by today's helm: write `zigzag: x, y, angle, length, period, "
                       "amplitude`", "seglist", hint="e.g. `zigzag: 0, 0, 90, 200, 40, 20`")
    if "format=lawnmower" in squeezed:
        return _lawnmower(raw)
    if "format=bowtie" in squeezed:
        return _bowtie(raw)
    return None


def _lawnmower(text: str) -> ParseResult[XYSegList]:
    """`format=lawnmower, x, y, width, height, lane_width|swath[, degs, rows, startx, starty, snap]`.

    As today's reader: x, y, width, height and the lane width must be plain numbers; `rows` is
    `ew`/`east-west` (the default) or `ns`/`north-south`, anything else meaning ew; ew swaps width
    and height and turns the pattern 90 degrees; an angle below 1 degree (0, or negative) is not
    applied; a size <= 0 keeps the pattern block's default (width 40, length 80, lane 10); the
    vertices are snapped to `snap` (default 0.00001).
    """
    what = "lawnmower pattern"
    fields = _loose_fields(text)
    if "swath" in fields and "lane_width" not in fields:
        fields["lane_width"] = fields["swath"]
    got = _numbers(fields, ("x", "y", "width", "height", "lane_width", "degs", "startx", "starty", "snap"))
    missing = [k for k in ("x", "y", "width", "height", "lane_width") if k not in got]
    if missing:
        return Invalid(f"the {what} needs {', '.join(f'`{k}=`' for k in missing)} (a plain number)", what,
                       hint="e.g. `format=lawnmower, x=0, y=-80, width=100, height=60, lane_width=15`")
    rows = fields.get("rows", "ew")
    rows = {"east-west": "ew", "north-south": "ns"}.get(rows, rows)
    angle = got.get("degs", 0.0)
    width, length = got["width"], got["height"]
    if rows != "ns":
        width, length = length, width
        angle += 90.0
    width = width if width > 0 else 40.0
    length = length if length > 0 else 80.0
    lane = got["lane_width"] if got["lane_width"] > 0 else 10.0
    vertices = lawnmower_vertices(got["x"], got["y"], width, length, lane, angle if angle >= 1 else 0.0,
                                  start=(got.get("startx", 0.0), got.get("starty", 0.0)))
    snap = got.get("snap", 0.00001)
    if snap > 0:
        vertices = _snap_all(vertices, snap)
    return Parsed(XYSegList(vertices=vertices, properties=_properties_of(fields, ())))


def _bowtie(text: str) -> ParseResult[XYSegList]:
    """`format=bowtie, x, y, height, wid1, wid2, wid3[, startx, starty]`: ten vertices round a
    bow tie centred on (x, y); the start corner is the quadrant of (startx, starty) seen from the
    centre (north-east without one)."""
    what = "bowtie pattern"
    fields = _loose_fields(text)
    got = _numbers(fields, ("x", "y", "height", "wid1", "wid2", "wid3", "startx", "starty"))
    missing = [k for k in ("x", "y", "height", "wid1", "wid2", "wid3") if k not in got]
    if missing:
        return Invalid(f"the {what} needs {', '.join(f'`{k}=`' for k in missing)} (a plain number)", "seglist",
                       hint="e.g. `format=bowtie, x=80, y=-80, height=20, wid1=10, wid2=25, wid3=30`")
    x, y, half = got["x"], got["y"], got["height"] / 2
    w1, w2, w3 = got["wid1"], got["wid2"], got["wid3"]
    corner = {1: (x - w2, y + half), 2: (x - w1, y + half), 3: (x + w1, y + half), 4: (x + w2, y + half),
              5: (x - w3, y), 6: (x + w3, y), 7: (x - w2, y - half), 8: (x - w1, y - half), 9: (x + w1, y - half),
              10: (x + w2, y - half)}
    quadrant = "ne"
    if "startx" in got and "starty" in got:
        bearing = _rel_ang(x, y, got["startx"], got["starty"])
        quadrant = "ne" if bearing < 90 else "se" if bearing < 180 else "sw" if bearing < 270 else "nw"
    order = {"ne": (8, 7, 5, 1, 2, 9, 10, 6, 4, 3), "nw": (9, 10, 6, 4, 3, 8, 7, 5, 1, 2),
             "se": (2, 1, 5, 7, 8, 3, 4, 6, 10, 9), "sw": (3, 4, 6, 10, 9, 2, 1, 5, 7, 8)}[quadrant]
    return Parsed(XYSegList(vertices=tuple(corner[i] for i in order), properties=_properties_of(fields, ())))


def _zigzag(body: str) -> ParseResult[XYSegList]:
    """`zigzag: x, y, angle, length, period, amplitude[, snap]`: from (x, y) along `angle`, a vertex
    `amplitude` to port then starboard every half period, the first a quarter period in."""
    parts = [p.strip() for p in body.split(",")]
    hint = "write `zigzag: x, y, angle, length, period, amplitude[, snap]`, e.g. `zigzag: 0, 0, 90, 200, 40, 20`"
    if not 6 <= len(parts) <= 7 or not all(is_number(p) for p in parts):
        return Invalid(f"`zigzag:{body}` is not six (or seven) numbers", "seglist", hint=hint)
    x, y, angle, length, period, amplitude = (float(p) for p in parts[:6])
    snap = float(parts[6]) if len(parts) == 7 else 0.0001
    if period <= 0 or amplitude <= 0 or length <= 0 or snap < 0:
        return Invalid(f"`zigzag:{body}`: period, amplitude and length must be > 0", "seglist", hint=hint)
    vertices: list[Vertex] = [(x, y)]
    side, along = -90.0, period / 4
    while along < length:
        ax, ay = _project(x, y, angle, along)
        vertices.append(_project(ax, ay, angle + side, amplitude))
        side, along = -side, along + period / 2
    return Parsed(XYSegList(vertices=_snap_all(vertices, snap) if snap > 0 else tuple(vertices)))


def _rel_ang(xa: float, ya: float, xb: float, yb: float) -> float:
    """The compass bearing of B from A in [0, 360); 0 when they coincide."""
    if xa == xb and ya == yb:
        return 0.0
    return math.degrees(math.atan2(xb - xa, yb - ya)) % 360.0


def _project(x: float, y: float, bearing_degs: float, dist: float) -> Vertex:
    """The point `dist` from (x, y) along a compass bearing; along 0/90/180/270 degrees only one
    coordinate moves (as today's projectPoint, so snapped patterns land on the same grid points)."""
    bearing = bearing_degs % 360.0
    exact = {0.0: (x, y + dist), 90.0: (x + dist, y), 180.0: (x, y - dist), 270.0: (x - dist, y)}
    if bearing in exact:
        return exact[bearing]
    rad = math.radians(bearing)
    return (x + dist * math.sin(rad), y + dist * math.cos(rad))


def lawnmower_vertices(cx: float, cy: float, width: float, length: float, lane: float, angle: float,
                       *, start: Vertex = (0.0, 0.0)) -> tuple[Vertex, ...]:
    """Lanes of `length` along compass `angle`, spaced `lane` apart across `width`, centred on (cx, cy)."""
    count = int(width / lane + 1 + 0.99999)
    lanes: list[tuple[Vertex, Vertex]] = []
    for i in range(count):
        offset = width / 2 - i * lane
        mx, my = _project(cx, cy, angle - 90.0, offset)
        lanes.append((_project(mx, my, angle, length / 2), _project(mx, my, angle - 180.0, length / 2)))
    ends = [(lanes[0][0], 0, False), (lanes[0][1], 0, True), (lanes[-1][0], 1, False), (lanes[-1][1], 1, True)]
    _, on_last, flipped = min(ends, key=lambda e: math.hypot(e[0][0] - start[0], e[0][1] - start[1]))
    if on_last:
        lanes.reverse()
    vertices: list[Vertex] = []
    for i, (a, b) in enumerate(lanes):
        forward = (i % 2 == 0) != flipped
        vertices.extend((a, b) if forward else (b, a))
    return tuple(vertices)


# ---------------------------------------------------------------------------------------------
# Polygons


def parse_polygon(text: str, *, require_convex: bool = True) -> ParseResult[XYPolygon]:
    """A polygon string in any of the module's formats; convex unless `require_convex` is False."""
    raw = strip_quotes(text)
    if not raw:
        return Invalid("missing polygon", "polygon", hint="write `x,y:x,y:x,y` or `format=radial, x=0, y=0, radius=50, pts=8`")
    shape = _polygon_shape(raw)
    if isinstance(shape, Invalid):
        return shape
    vertices, properties = shape.value
    deduped: list[Vertex] = []
    for vertex in vertices:
        if not deduped or deduped[-1] != vertex:
            deduped.append(vertex)
    if len(deduped) > 1 and deduped[0] == deduped[-1]:
        deduped.pop()
    final = tuple(deduped)
    if len(final) < 3:
        return Invalid(f"a polygon needs at least 3 distinct vertices, `{raw}` has {len(final)}", "polygon",
                       hint="list at least three x,y vertices")
    if require_convex:
        problem = convexity_problem(final)
        if problem:
            return Invalid(f"{problem} (in `{raw}`)", "nonconvex",
                           hint="the helm accepts convex polygons only: reorder the vertices or split the region")
    return Parsed(XYPolygon(vertices=final, properties=properties))


_Shape = tuple[tuple[Vertex, ...], tuple[tuple[str, str], ...]]

def _polygon_shape(raw: str) -> ParseResult[_Shape]:
    lowered = raw.lower()
    if lowered.startswith("format,"):
        return _legacy_polygon(raw)
    for prefix, maker in (("radial::", _radial), ("radial:", _radial), ("ellipse::", _ellipse), ("ellipse:", _ellipse),
                          ("oval:", _oval), ("wedge:", _wedge), ("piewedge:", _wedge), ("rangewedge:", _rangewedge),
                          ("pylon:", _pylon)):
        if lowered.startswith(prefix):
            body = raw[len(prefix):]
            if "=" not in body and maker is _radial:
                return _radial_positional(body)
            fields = _fields_of(body, "polygon")
            return fields if isinstance(fields, Invalid) else maker(fields.value)
    if "=" in raw:
        fields = _fields_of(raw, "polygon")
        if isinstance(fields, Invalid):
            return fields
        kind = fields.value.get("format", "").lower()
        if kind == "radial":
            return _radial(fields.value)
        if kind == "ellipse":
            return _ellipse(fields.value)
        if kind == "oval":
            return _oval(fields.value)
        if kind in ("wedge", "piewedge"):
            return _wedge(fields.value)
        if kind == "rangewedge":
            return _rangewedge(fields.value)
        if kind == "pylon":
            return Invalid("`format=pylon` is never read by today's helm (its reader does not know the `format` "
                           "field): write `pylon: x1=.., y1=.., x2=.., y2=.., axis_pad=.., perp_pad=..`", "polygon",
                           hint="start the value with `pylon:` instead of `format=pylon,`")
        if kind:
            return Invalid(f"`format={kind}` is not a polygon format ivpc knows", "polygon",
                           hint="polygon formats: pts={...}, format=radial, ellipse, oval, wedge, rangewedge, pylon")
        if "pts" not in fields.value:
            return Invalid(f"`{raw}` has no `pts={{...}}` field", "polygon", hint="write `pts={x,y:x,y:x,y}` or plain `x,y:x,y:x,y`")
        unknown = _unknown_field(fields.value, ("pts", "snap"), "polygon")
        if unknown:
            return unknown
        listing = _vertex_list(_strip_braces(fields.value["pts"]), "polygon")
        if isinstance(listing, Invalid):
            return listing
        return Parsed((listing.value[0], _properties_of(fields.value, ("pts",))))
    listing = _vertex_list(raw, "polygon")
    return listing


def radial_vertices(cx: float, cy: float, radius: float, count: int, snap: float | None = None) -> tuple[Vertex, ...]:
    """Vertex k at compass bearing (k + 1/2) * 360 / count from the centre, clockwise (seed L8157-8174)."""
    out: list[Vertex] = []
    for k in range(count):
        x, y = _project(cx, cy, (k + 0.5) * 360.0 / count, radius)
        out.append((_snap(x, snap), _snap(y, snap)))
    return tuple(out)


def _radial(fields: dict[str, str]) -> ParseResult[_Shape]:
    what = "radial polygon"
    got: dict[str, float | None] = {}
    for key, required in (("x", True), ("y", True), ("radius", True), ("pts", True), ("snap", False)):
        value = _number_field(fields, key, what, required=required)
        if isinstance(value, Invalid):
            return Invalid(value.message, "polygon", hint=value.hint)
        got[key] = value.value
    unknown = _unknown_field(fields, ("format", "x", "y", "z", "radius", "pts", "snap"), what)
    if unknown:
        return Invalid(unknown.message, "polygon", hint=unknown.hint)
    return _radial_checked(got["x"] or 0.0, got["y"] or 0.0, got["radius"] or 0.0, got["pts"] or 0.0, got["snap"],
                           _properties_of(fields, ()))


def _radial_checked(x: float, y: float, radius: float, pts: float, snap: float | None,
                    properties: tuple[tuple[str, str], ...]) -> ParseResult[_Shape]:
    if radius <= 0:
        return Invalid(f"radial polygon radius {_num(radius)} must be > 0", "polygon", hint="use a positive radius")
    if pts < 3 or not float(pts).is_integer():
        return Invalid(f"radial polygon `pts={_num(pts)}` must be a whole number >= 3", "polygon", hint="use pts=3 or more")
    return Parsed((radial_vertices(x, y, radius, int(pts), snap), properties))


def _radial_positional(body: str) -> ParseResult[_Shape]:
    parts = [p.strip() for p in body.split(",")]
    if len(parts) < 4 or not all(is_number(p) for p in parts[:4]) or (len(parts) >= 5 and not is_number(parts[4])):
        return Invalid(f"`radial:{body}` is not `radial: x, y, radius, pts[, snap[, label]]`", "polygon",
                       hint="e.g. `radial: 0, -75, 40, 6`")
    snap = atof(parts[4]) if len(parts) >= 5 else None
    properties = (("label", parts[5]),) if len(parts) >= 6 else ()
    return _radial_checked(atof(parts[0]), atof(parts[1]), atof(parts[2]), atof(parts[3]), snap, properties)


def ellipse_vertices(cx: float, cy: float, major: float, minor: float, count: int, rotation_degs: float,
                     snap: float | None = None) -> tuple[Vertex, ...]:
    """`major`/`minor` are full axis lengths; rotation counter-clockwise from +x (seed-platform §14.4)."""
    rot = math.radians(rotation_degs)
    out: list[Vertex] = []
    for i in range(count):
        a = -math.pi + i * 2 * math.pi / count
        x = cx + (major / 2) * math.cos(a) * math.cos(rot) - (minor / 2) * math.sin(a) * math.sin(rot)
        y = cy + (minor / 2) * math.sin(a) * math.cos(rot) + (major / 2) * math.cos(a) * math.sin(rot)
        out.append((_snap(x, snap), _snap(y, snap)))
    return tuple(out)


def _ellipse(fields: dict[str, str]) -> ParseResult[_Shape]:
    what = "ellipse polygon"
    f = dict(fields)
    if "snap_value" in f and "snap" not in f:
        f["snap"] = f["snap_value"]
    got: dict[str, float | None] = {}
    for key, required in (("x", True), ("y", True), ("major", True), ("minor", True), ("pts", True),
                          ("degs", False), ("rads", False), ("snap", False)):
        value = _number_field(f, key, what, required=required)
        if isinstance(value, Invalid):
            return Invalid(value.message, "polygon", hint=value.hint)
        got[key] = value.value
    unknown = _unknown_field(f, ("format", "x", "y", "z", "major", "minor", "pts", "degs", "rads", "snap", "snap_value"), what)
    if unknown:
        return Invalid(unknown.message, "polygon", hint=unknown.hint)
    major, minor, pts = got["major"] or 0.0, got["minor"] or 0.0, got["pts"] or 0.0
    if major <= 0 or minor <= 0:
        return Invalid("ellipse major and minor must be > 0", "polygon", hint="use positive axis lengths")
    if pts < 4 or not float(pts).is_integer():
        return Invalid(f"ellipse `pts={_num(pts)}` must be a whole number >= 4", "polygon", hint="use pts=4 or more")
    rotation = math.degrees(got["rads"]) if got["rads"] is not None else (got["degs"] or 0.0)
    vertices = ellipse_vertices(got["x"] or 0.0, got["y"] or 0.0, major, minor, int(pts), rotation, got["snap"])
    return Parsed((vertices, _properties_of(f, ())))


def oval_vertices(cx: float, cy: float, rad: float, length: float, ang: float, step: float = 15.0) -> tuple[Vertex, ...]:
    """A stadium of total `length` along compass `ang` with end radius `rad`: the half circle round
    the far end centre, then the one round the near end centre, a vertex every `step` degrees."""
    half = (length - 2 * rad) / 2
    ends = (_project(cx, cy, ang, half), _project(cx, cy, ang - 180.0, half))
    count = int(180.0 / step) + 1
    out: list[Vertex] = []
    for (ex, ey), base in zip(ends, (ang, ang + 180.0), strict=True):
        out.extend(_project(ex, ey, base - 90.0 + k * step, rad) for k in range(count))
    return tuple(out)


def _oval(fields: dict[str, str]) -> ParseResult[_Shape]:
    """`format=oval, x=, y=, rad=, len=, ang=` (or `oval: x=..`): numbers read with C atof; `rad`
    must be > 0 and `len` more than twice `rad` (today's XYOval)."""
    got = {key: atof(fields.get(key, "0")) for key in ("x", "y", "rad", "len", "ang")}
    rad, length = got["rad"], got["len"]
    if rad <= 0 or length <= 2 * rad:
        return Invalid(f"oval `rad={_num(rad)}, len={_num(length)}`: needs rad > 0 and len > 2 x rad", "polygon",
                       hint="e.g. `format=oval, x=0, y=-50, rad=20, len=100, ang=90`")
    return Parsed((oval_vertices(got["x"], got["y"], rad, length, got["ang"]), _properties_of(fields, ())))


def _shape_numbers(fields: dict[str, str], what: str, required: tuple[str, ...], optional: tuple[str, ...]
                   ) -> ParseResult[dict[str, float]]:
    """The numeric fields of a polygon pattern: `required` ones must be plain numbers, no other field
    than these, `format` and the object properties is allowed (today's readers refuse the rest)."""
    fields = dict(fields)
    if "snap_value" in fields and "snap" not in fields:
        fields["snap"] = fields.pop("snap_value")
    unknown = _unknown_field(fields, ("format", *required, *optional, "snap"), what)
    if unknown:
        return Invalid(unknown.message, "polygon", hint=unknown.hint)
    got = _numbers(fields, (*required, *optional, "snap"))
    missing = [k for k in required if k not in got]
    if missing:
        return Invalid(f"the {what} needs {', '.join(f'`{k}=`' for k in missing)} (a plain number)", "polygon",
                       hint=f"give {', '.join(required)}")
    return Parsed(got)


def _arc(x: float, y: float, radius: float, start: float, end: float, count: float, *, down: bool = False) -> list[Vertex]:
    """Vertices on an arc of compass angles from `start` to `end`, in `count` equal steps (the
    last step shortened to land on the end), as today's wedge readers walk it."""
    delta = (end - start) / count if end > start and count > 0 else math.inf if end > start else 0.0
    out: list[Vertex] = []
    angle = end if down else start
    if down:
        while angle > start:
            angle = max(angle - delta, start)
            out.append(_project(x, y, angle, radius))
        return out
    while angle < end:
        angle = min(angle + delta, end)
        out.append(_project(x, y, angle, radius))
    return out


def _snap_convex(vertices: list[Vertex], snap: float) -> tuple[Vertex, ...]:
    """The vertices snapped to `snap`, unless snapping makes a convex polygon non-convex (then, as
    today's XYPolygon::apply_snap does, they are kept as they were)."""
    snapped = _snap_all(vertices, snap)
    distinct = tuple(v for i, v in enumerate(snapped) if i == 0 or v != snapped[i - 1])
    # Today's convexity test also fails a polygon with a vertex repeated (snapping can merge two).
    repeated = len(distinct) < len(snapped) or distinct[0] == distinct[-1]
    if is_convex(tuple(vertices)) and (repeated or not is_convex(distinct)):
        return tuple(vertices)
    return snapped


def _wedge_angles(got: dict[str, float]) -> tuple[float, float]:
    left, right = got["lang"] % 360.0, got["rang"] % 360.0
    return left, right + 360.0 if right < left else right


def _wedge(fields: dict[str, str]) -> ParseResult[_Shape]:
    """`format=wedge` (or `piewedge`): the centre, then the arc of radius `range` from compass
    angle `lang` clockwise to `rang` in `pts` steps."""
    got = _shape_numbers(fields, "wedge polygon", ("x", "y", "lang", "rang", "range"), ("pts",))
    if isinstance(got, Invalid):
        return got
    g = got.value
    left, right = _wedge_angles(g)
    vertices = [(g["x"], g["y"]), _project(g["x"], g["y"], left, g["range"])]
    vertices += _arc(g["x"], g["y"], g["range"], left, right, max(float(int(g.get("pts", 0))), 0.0))
    return Parsed((_snap_convex(vertices, g.get("snap", 0.0)), _properties_of(fields, ())))


def _rangewedge(fields: dict[str, str]) -> ParseResult[_Shape]:
    """`format=rangewedge`: the arc of radius `range_max` from `lang` to `rang`, then back along the
    arc of radius `range_min` (default 0), which must be smaller."""
    got = _shape_numbers(fields, "rangewedge polygon", ("x", "y", "lang", "rang", "range_max"), ("range_min", "pts"))
    if isinstance(got, Invalid):
        return got
    g = got.value
    low, high = g.get("range_min", 0.0), g["range_max"]
    if low >= high:
        return Invalid(f"rangewedge `range_min={_num(low)}` must be below `range_max={_num(high)}`", "polygon",
                       hint="make range_min < range_max")
    if low <= 0:
        return Invalid("rangewedge with `range_min` 0 (the default): its inner arc is the centre, repeated, which "
                       "today's helm finds not convex", "polygon", hint="give range_min > 0, or use format=wedge")
    left, right = _wedge_angles(g)
    count = max(float(int(g.get("pts", 0))), 0.0)
    vertices = [_project(g["x"], g["y"], left, high), *_arc(g["x"], g["y"], high, left, right, count)]
    vertices += [_project(g["x"], g["y"], right, low), *_arc(g["x"], g["y"], low, left, right, count, down=True)]
    return Parsed((_snap_convex(vertices, g.get("snap", 0.0)), _properties_of(fields, ())))


def _pylon(fields: dict[str, str]) -> ParseResult[_Shape]:
    """`format=pylon, x1, y1, x2, y2, axis_pad, perp_pad`: the rectangle round the segment from
    (x1, y1) to (x2, y2), padded `axis_pad` past each end and `perp_pad` to each side."""
    got = _shape_numbers(fields, "pylon polygon", ("x1", "y1", "x2", "y2", "axis_pad", "perp_pad"), ("z",))
    # (Only the `pylon:` prefix reaches here: `format=pylon` is refused above.)
    if isinstance(got, Invalid):
        return got
    g = got.value
    if g["axis_pad"] < 0 or g["perp_pad"] < 0:
        return Invalid("pylon `axis_pad` and `perp_pad` must be >= 0", "polygon", hint="use pads >= 0")
    angle = _rel_ang(g["x1"], g["y1"], g["x2"], g["y2"])
    back = _project(g["x1"], g["y1"], angle - 180, g["axis_pad"])
    ahead = _project(g["x2"], g["y2"], angle, g["axis_pad"])
    vertices = [_project(*back, angle - 90, g["perp_pad"]), _project(*back, angle + 90, g["perp_pad"]),
                _project(*ahead, angle + 90, g["perp_pad"]), _project(*ahead, angle - 90, g["perp_pad"])]
    return Parsed((_snap_convex(vertices, g.get("snap", 0.0)), _properties_of(fields, ())))


def _legacy_polygon(raw: str) -> ParseResult[_Shape]:
    """`format,radial:60,-40:radius,60:pts,8:snap,1:label,home` (the manual's internal form)."""
    components = [c.strip() for c in raw.split(":") if c.strip()]
    head = components[0].split(",", 1)
    kind = head[1].strip().lower() if len(head) == 2 else ""
    fields: dict[str, str] = {}
    for component in components[1:]:
        key, _, value = component.partition(",")
        if is_number(key.strip()) and "x" not in fields:
            fields["x"], fields["y"] = key.strip(), value.strip()
        else:
            fields[key.strip().lower()] = value.strip()
    if kind == "radial":
        return _radial(fields)
    if kind == "ellipse":
        return _ellipse(fields)
    return Invalid(f"`{components[0]}` is not a polygon format ivpc knows", "polygon", hint="use format,radial or format,ellipse")
