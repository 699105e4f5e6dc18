"""Geometry strings: the manual's formats, its generated patterns (test vectors from
shared/notes/seed-platform.md §14), convexity against an independent hull oracle, and parsers that
never raise."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from ivpc.geometry import (
    XYPoint,
    XYPolygon,
    XYSegList,
    convexity_problem,
    lawnmower_vertices,
    parse_point,
    parse_polygon,
    parse_seglist,
)
from ivpc.ir.values import Invalid, Parsed


def _ok(result: object) -> object:
    assert isinstance(result, Parsed), result
    return result.value


def _rounded(vertices: tuple[tuple[float, float], ...], digits: int = 1) -> list[tuple[float, float]]:
    return [(round(x, digits) + 0.0, round(y, digits) + 0.0) for x, y in vertices]


# ---------------------------------------------------------------------------------------------
# Manual formats and test vectors


def test_radial_test_vectors_from_the_manual_figure() -> None:
    poly = _ok(parse_polygon("format=radial, x=0, y=-75, radius=40, pts=6, snap=1"))
    assert isinstance(poly, XYPolygon)
    assert _rounded(poly.vertices) == [(20, -40), (40, -75), (20, -110), (-20, -110), (-40, -75), (-20, -40)]
    poly2 = _ok(parse_polygon("format=radial, label=foxtrot, x=0, y=40, radius=60, pts=6, snap=1"))
    assert isinstance(poly2, XYPolygon)
    assert _rounded(poly2.vertices) == [(30, 92), (60, 40), (30, -12), (-30, -12), (-60, 40), (-30, 92)]
    assert poly2.label == "foxtrot"


@pytest.mark.parametrize("text", [
    "radial:: x=0, y=-75, radius=40, pts=6, snap=1",
    "radial: x=0, y=-75, radius=40, pts=6, snap=1",
    "radial: 0, -75, 40, 6, 1",
    "format,radial:0,-75:radius,40:pts,6:snap,1:label,home",
])
def test_radial_spellings_agree(text: str) -> None:
    poly = _ok(parse_polygon(text))
    assert isinstance(poly, XYPolygon)
    assert _rounded(poly.vertices)[0] == (20, -40)
    assert len(poly.vertices) == 6


def test_ellipse_test_vector() -> None:
    poly = _ok(parse_polygon("label=golf, format=ellipse, x=110, y=-75, degs=150, pts=14, major=80, minor=20"))
    assert isinstance(poly, XYPolygon)
    assert len(poly.vertices) == 14
    assert _rounded(poly.vertices, 2)[:3] == [(144.64, -95.0), (143.38, -89.26), (135.51, -80.7)]
    assert _rounded(poly.vertices, 2)[-1] == (139.04, -96.78)


def test_ellipse_rads_wins_over_degs() -> None:
    by_rads = _ok(parse_polygon(f"format=ellipse, x=0, y=0, degs=10, rads={math.radians(150)}, pts=8, major=80, minor=20"))
    by_degs = _ok(parse_polygon("format=ellipse, x=0, y=0, degs=150, pts=8, major=80, minor=20"))
    assert isinstance(by_rads, XYPolygon) and isinstance(by_degs, XYPolygon)
    assert _rounded(by_rads.vertices, 6) == _rounded(by_degs.vertices, 6)


def test_lawnmower_delta_test_vector() -> None:
    seglist = _ok(parse_seglist(
        "format=lawnmower, label=foxtrot, x=80, y=-80, width=70, height=30, lane_width=8, rows=north-south, degs=30"))
    vertices = seglist.vertices  # type: ignore[attr-defined]
    assert len(vertices) == 20
    assert _rounded(vertices[:4]) == [(57.2, -49.5), (42.2, -75.5), (49.1, -79.5), (64.1, -53.5)]
    assert _rounded(vertices[-1:]) == [(119.5, -85.5)]


def test_lawnmower_rows_east_west_swaps_extent_and_turns_90() -> None:
    ew = _ok(parse_seglist("format=lawnmower, x=0, y=0, width=70, height=30, lane_width=8, rows=east-west, degs=0"))
    ns = lawnmower_vertices(0, 0, 30, 70, 8, 90.0)
    assert _rounded(ew.vertices, 6) == _rounded(ns, 6)  # type: ignore[attr-defined]
    # East-west lanes: consecutive vertices of one lane share their y coordinate.
    first, second = ew.vertices[0], ew.vertices[1]  # type: ignore[attr-defined]
    assert first[1] == pytest.approx(second[1])


def test_lawnmower_prefix_and_swath_synonym() -> None:
    a = _ok(parse_seglist("lawnmower: x=0, y=0, height=20, width=50, swath=5"))
    b = _ok(parse_seglist("format=lawnmower, x=0, y=0, height=20, width=50, lane_width=5, degs=0"))
    assert a == b


def test_lawnmower_missing_field_is_reported() -> None:
    result = parse_seglist("format=lawnmower, x=0, y=0, height=20, lane_width=5")
    assert isinstance(result, Invalid)
    assert "width" in result.message


@pytest.mark.parametrize("text", [
    "60,-40:60,-160:150,-160:180,-100:150,-40:label,foxtrot",
    "label,foxtrot:60,-40:60,-160:150,-160:180,-100:150,-40",
    "pts={60,-40:60,-160:150,-160:180,-100:150,-40},label=foxtrot,type=one",
    "pts={60,-40,4:60,-160,4:150,-160,4:180,-100,4:150,-40,4},label=foxtrot, type=one",
    'label=foxtrot, pts="60,-40:60,-160:150,-160:180,-100:150,-40"',
    "60,-40 : 60,-160 : 150,-160 : 180,-100 : 150,-40 : label,foxtrot",
])
def test_polygon_formats_give_the_same_polygon(text: str) -> None:
    poly = _ok(parse_polygon(text))
    assert isinstance(poly, XYPolygon)
    assert poly.vertices == ((60, -40), (60, -160), (150, -160), (180, -100), (150, -40))
    assert poly.label == "foxtrot"


def test_seglist_standard_and_plain_forms() -> None:
    standard = _ok(parse_seglist("pts={60,-40:60,-160:150,-160:180,-100:150,-40},label=foxtrot,type=top"))
    plain = _ok(parse_seglist("60,-40 : 60,-160 : 150,-160 : 180,-100 : 150,-40"))
    assert standard.vertices == plain.vertices  # type: ignore[attr-defined]
    assert standard.label == "foxtrot"  # type: ignore[attr-defined]


def test_a_seglist_need_not_be_convex() -> None:
    assert isinstance(parse_seglist("0,0:100,0:50,50:100,100:0,100"), Parsed)


@pytest.mark.parametrize("text,x,y,z", [
    ("60,-40", 60, -40, 0),
    ("60,-40,12", 60, -40, 12),
    ("x=60, y=-40", 60, -40, 0),
    ("z=19, y=5, x=23", 23, 5, 19),
    ("60,-40:label,home:source,bravo", 60, -40, 0),
])
def test_point_forms(text: str, x: float, y: float, z: float) -> None:
    point = _ok(parse_point(text))
    assert (point.x, point.y, point.z) == (x, y, z)  # type: ignore[attr-defined]


def test_point_full_example_keeps_properties() -> None:
    point = _ok(parse_point("x=60, y=-40, label=home, label_color=red, source=henry, type=waypoint, time=30, "
                            "active=false, vertex_color=white, vertex_size=5, msg=bingo"))
    assert dict(point.properties)["msg"] == "bingo"  # type: ignore[attr-defined]


@pytest.mark.parametrize("text,needle", [
    ("60", "x,y"),
    ("x=60", "`y=`"),
    ("60;-40", "not a number"),
    ("10,-20,heading=90", "mixes `x,y` with `key=value`"),
])
def test_bad_points_say_why(text: str, needle: str) -> None:
    result = parse_point(text)
    assert isinstance(result, Invalid)
    assert needle in result.message


def test_standard_points_read_like_todays_string2point() -> None:
    """x and y are read with C atof (a warning when they are not numbers), `heading` is read and
    ignored, `shiftx`/`shifty` move the point, unknown fields are ignored with a warning."""
    odd = parse_point("x=60, y=abc")
    assert isinstance(odd, Invalid) and odd.warning_only and "not a number" in odd.message
    assert odd.value == XYPoint(x=60.0, y=0.0)
    start = parse_point("x=0,y=0,heading=180")
    assert start == Parsed(XYPoint(x=0.0, y=0.0))
    shifted = parse_point("x=10, y=5, shiftx=2, shifty=-1, foo=3")
    assert isinstance(shifted, Invalid) and shifted.warning_only and "`foo`" in shifted.message
    assert shifted.value == XYPoint(x=12.0, y=4.0)


@pytest.mark.parametrize("text,reason,needle", [
    ("pts={0,0:100,0}", "polygon", "at least 3"),
    ("pts={0,0:abc,0:100,100}", "polygon", "`abc` is not a number"),
    ("pts={0,0:100,0:50,50:100,100:0,100}", "nonconvex", "not convex"),
    ("pts={0,0:100,100:0,100:100,0}", "nonconvex", "not convex"),
    ("0,0:50,50:100,100", "nonconvex", "no area"),
    ("format=radial, x=0, y=0, radius=-5, pts=6", "polygon", "radius"),
    ("format=radial, x=0, y=0, radius=5, pts=2", "polygon", "pts"),
    ("format=ellipse, x=0, y=0, major=10, minor=5, pts=3", "polygon", "pts"),
    ("format=hexagon, x=0, y=0", "polygon", "hexagon"),
])
def test_bad_polygons_say_why(text: str, reason: str, needle: str) -> None:
    result = parse_polygon(text)
    assert isinstance(result, Invalid), result
    assert result.reason == reason
    assert needle in result.message


def test_non_convex_polygon_is_accepted_when_convexity_is_not_required() -> None:
    assert isinstance(parse_polygon("0,0:100,0:50,50:100,100:0,100", require_convex=False), Parsed)


def test_closing_vertex_and_repeats_are_ignored() -> None:
    poly = _ok(parse_polygon("0,0:10,0:10,0:10,10:0,10:0,0"))
    assert poly.vertices == ((0, 0), (10, 0), (10, 10), (0, 10))  # type: ignore[attr-defined]


# ---------------------------------------------------------------------------------------------
# Properties


def _hull(points: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """Andrew's monotone chain, counter-clockwise, no collinear points: the oracle for convexity."""
    pts = sorted(set(points))

    def cross(o: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list[tuple[float, float]] = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list[tuple[float, float]] = []
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return lower[:-1] + upper[:-1]


def _is_rotation(a: list[tuple[float, float]], b: list[tuple[float, float]]) -> bool:
    if len(a) != len(b):
        return False
    doubled = b + b
    return any(doubled[i:i + len(a)] == a for i in range(len(b)))


def _no_three_collinear(points: list[tuple[int, int]]) -> bool:
    n = len(points)
    for i in range(n):
        for j in range(i + 1, n):
            for k in range(j + 1, n):
                (ax, ay), (bx, by), (cx, cy) = points[i], points[j], points[k]
                if (bx - ax) * (cy - ay) - (by - ay) * (cx - ax) == 0:
                    return False
    return True


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(st.integers(-50, 50), st.integers(-50, 50)), min_size=3, max_size=7, unique=True))
def test_convexity_matches_the_hull_oracle(points: list[tuple[int, int]]) -> None:
    assume(_no_three_collinear(points))
    vertices = [(float(x), float(y)) for x, y in points]
    hull = _hull(vertices)
    expected = _is_rotation(vertices, hull) or _is_rotation(vertices, list(reversed(hull)))
    assert (convexity_problem(tuple(vertices)) is None) == expected


@settings(max_examples=200, deadline=None)
@given(st.floats(-1000, 1000), st.floats(-1000, 1000), st.floats(1, 500), st.integers(3, 40))
def test_radial_polygons_are_convex_and_round_trip(x: float, y: float, radius: float, pts: int) -> None:
    # Plain decimals: the helm's radial reader takes no exponent (isNumber).
    x, y, radius = (float(f"{v:.9f}") for v in (x, y, radius))
    poly = _ok(parse_polygon(f"format=radial, x={x:.9f}, y={y:.9f}, radius={radius:.9f}, pts={pts}"))
    assert isinstance(poly, XYPolygon)
    assert len(poly.vertices) == pts
    for vx, vy in poly.vertices:
        assert math.hypot(vx - x, vy - y) == pytest.approx(radius, rel=1e-9, abs=1e-9)
    again = _ok(parse_polygon(poly.spec()))
    assert isinstance(again, XYPolygon)
    # spec() writes 6 decimals, so the round trip is exact to 1e-6.
    for (ax, ay), (bx, by) in zip(again.vertices, poly.vertices, strict=True):
        assert ax == pytest.approx(bx, abs=1e-6) and ay == pytest.approx(by, abs=1e-6)


@settings(max_examples=300, deadline=None)
@given(st.text(alphabet=st.sampled_from(list("0123456789-.,:={}xyptsformatradial \"")), max_size=40))
def test_parsers_never_raise(text: str) -> None:
    for parse in (parse_point, parse_seglist, parse_polygon):
        result = parse(text)
        assert isinstance(result, Parsed | Invalid)


def test_polygon_measures() -> None:
    square = _ok(parse_polygon("0,0:10,0:10,10:0,10"))
    assert isinstance(square, XYPolygon)
    assert square.area() == 100 and square.centroid() == (5, 5)
    assert square.contains(5, 5) and square.contains(10, 5) and not square.contains(11, 5)
    assert square.dist_to_boundary(5, 5) == 5 and square.dist_to_boundary(13, 14) == 5
    clockwise = _ok(parse_polygon("format=radial, x=0, y=0, radius=10, pts=6"))
    assert isinstance(clockwise, XYPolygon) and clockwise.area() < 0  # radial vertices run clockwise
    path = _ok(parse_seglist("0,0:3,4:3,10"))
    assert path.length() == 11  # type: ignore[attr-defined]


@settings(max_examples=200, deadline=None)
@given(st.floats(-100, 100), st.floats(-100, 100), st.floats(1, 50), st.integers(3, 12))
def test_containment_agrees_with_boundary_distance(px: float, py: float, radius: float, pts: int) -> None:
    poly = _ok(parse_polygon(f"format=radial, x=0, y=0, radius={radius!r}, pts={pts}"))
    assert isinstance(poly, XYPolygon)
    inscribed = radius * math.cos(math.pi / pts)  # distance from centre to each edge
    centre_dist = math.hypot(px, py)
    if centre_dist < inscribed - 1e-6:
        assert poly.contains(px, py)
        assert poly.dist_to_boundary(px, py) >= inscribed - centre_dist - 1e-6
    if centre_dist > radius + 1e-6:
        assert not poly.contains(px, py)
        assert poly.dist_to_boundary(px, py) >= centre_dist - radius - 1e-6


# ---------------------------------------------------------------------------------------------
# Today's patterns, against today's parser (tests/data/geometry_formats.json: the vertices
# string2SegList / string2Poly of today's MOOS-IvP give for each string, [] where it gives none)

FORMATS = json.loads((Path(__file__).resolve().parent / "data" / "geometry_formats.json").read_text())


def _distinct(vertices: list[list[float]] | tuple[tuple[float, float], ...]) -> list[tuple[float, float]]:
    """Consecutive repeats dropped (ivpc keeps a polygon's vertices once)."""
    out: list[tuple[float, float]] = []
    for x, y in vertices:
        if not out or max(abs(x - out[-1][0]), abs(y - out[-1][1])) > 1e-9:
            out.append((x, y))
    return out


@pytest.mark.parametrize("case", FORMATS["seglists"] + FORMATS["polygons"], ids=lambda c: str(c["spec"])[:60])
def test_patterns_give_todays_vertices(case: dict[str, object]) -> None:
    spec, expected = str(case["spec"]), case["vertices"]
    assert isinstance(expected, list)
    polygon = case in FORMATS["polygons"]
    result = parse_polygon(spec) if polygon else parse_seglist(spec)
    if not expected:
        assert isinstance(result, Invalid) and not result.warning_only, result
        return
    assert isinstance(result, Parsed), result
    got = _distinct(result.value.vertices) if polygon else list(result.value.vertices)
    want = _distinct(expected) if polygon else [(x, y) for x, y in expected]
    assert len(got) == len(want)
    for (x, y), (wx, wy) in zip(got, want, strict=True):
        assert x == pytest.approx(wx, abs=1e-6) and y == pytest.approx(wy, abs=1e-6)


def test_bowtie_seglist_test_vector_from_a_distribution_mission() -> None:
    # s4_delta's survey: `points = format=bowtie, label=dudley_bowtie, x=80, y=-80, wid1=10, ...`.
    segl = _ok(parse_seglist("format=bowtie, label=dudley_bowtie, x=80, y=-80, wid1=10, wid2=25, wid3=30, height=20"))
    assert segl.vertices == ((70, -90), (55, -90), (50, -80), (55, -70), (70, -70),  # type: ignore[attr-defined]
                             (90, -90), (105, -90), (110, -80), (105, -70), (90, -70))
    assert dict(segl.properties)["label"] == "dudley_bowtie"  # type: ignore[attr-defined]
    missing = parse_seglist("format=bowtie, x=80, y=-80, wid1=10, wid2=25, height=20")
    assert isinstance(missing, Invalid) and "wid3" in missing.message


@pytest.mark.parametrize("startx,starty,first", [(200, 0, (70, -90)), (200, -200, (70, -70)),
                                                  (-200, -200, (90, -70)), (-200, 0, (90, -90))])
def test_bowtie_starts_in_the_start_points_quadrant_order(startx: int, starty: int, first: tuple[int, int]) -> None:
    # Same ten vertices in every case; the order depends on where the vehicle comes from.
    text = f"format=bowtie, x=80, y=-80, wid1=10, wid2=25, wid3=30, height=20, startx={startx}, starty={starty}"
    segl = _ok(parse_seglist(text))
    assert segl.vertices[0] == first  # type: ignore[attr-defined]
    base = _ok(parse_seglist("format=bowtie, x=80, y=-80, wid1=10, wid2=25, wid3=30, height=20"))
    assert sorted(segl.vertices) == sorted(base.vertices)  # type: ignore[attr-defined]


def test_delta_bowtie_survey_of_todays_distribution() -> None:
    """ivp/missions/s4_delta: a bow tie with a label and, in its updates, an unknown `vname=` field."""
    seglist = _ok(parse_seglist("vname=abe, x=80, y=-80, format=bowtie, label=delta, wid1=10, wid2=25, wid3=30, "
                                "height=20"))
    assert isinstance(seglist, XYSegList)
    assert len(seglist.vertices) == 10 and seglist.label == "delta"
    assert seglist.vertices[0] == (70.0, -90.0)  # no start point: the north-east order, from x - wid1


@pytest.mark.parametrize(("text", "needle"), [
    ("format=zigzag, x=0, y=0, angle=90, length=100, period=20, amplitude=5", "zigzag:"),
    ("format=pylon, x1=0, y1=0, x2=50, y2=0, axis_pad=5, perp_pad=5", "pylon:"),
    ("format=bowtie, x=0, y=0, height=20, wid1=10, wid2=25", "wid3"),
    ("format=rangewedge, x=0, y=0, lang=0, rang=90, range_max=50", "range_min"),
])
def test_pattern_forms_todays_helm_never_reads_say_what_to_write(text: str, needle: str) -> None:
    result = parse_polygon(text) if "wedge" in text or "pylon" in text else parse_seglist(text)
    assert isinstance(result, Invalid) and not result.warning_only and needle in result.message + (result.hint or "")
