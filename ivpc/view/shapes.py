"""The geometry a log draws: VIEW_POLYGON, VIEW_SEGLIST, VIEW_POINT, VIEW_CIRCLE posts.

Behaviors and apps post their geometry for pMarineViewer in three spellings, all read here:
the standard `pts={x,y:x,y},label=foo,edge_color=red`, the older colon form
`x,y:x,y:label,foo:edge_color,red`, and key-value objects `x=1,y=2,radius=5,label=foo`.
`active=false` (or `active,false`) removes the object of that label from the picture, as the
viewer does. Reading never fails: a post that holds no usable shape gives None.
"""

from __future__ import annotations

from dataclasses import dataclass

KINDS = {"VIEW_POLYGON": "polygon", "VIEW_SEGLIST": "seglist", "VIEW_POINT": "point", "VIEW_CIRCLE": "circle"}


@dataclass(frozen=True)
class Shape:
    kind: str  # polygon | seglist | point | circle
    label: str
    active: bool
    points: tuple[tuple[float, float], ...]
    radius: float = 0.0
    color: str = ""


def _number(text: str) -> float | None:
    try:
        value = float(text)
    except ValueError:
        return None
    return value if value == value and abs(value) != float("inf") else None


def _split_fields(text: str) -> list[str]:
    """Split on commas outside `{...}` and quotes."""
    parts: list[str] = []
    depth = 0
    quoted = False
    start = 0
    for i, ch in enumerate(text):
        if ch == '"':
            quoted = not quoted
        elif ch == "{" and not quoted:
            depth += 1
        elif ch == "}" and not quoted:
            depth = max(0, depth - 1)
        elif ch == "," and depth == 0 and not quoted:
            parts.append(text[start:i])
            start = i + 1
    parts.append(text[start:])
    return [p.strip() for p in parts if p.strip()]


def _vertices(text: str) -> tuple[list[tuple[float, float]], dict[str, str]]:
    points: list[tuple[float, float]] = []
    props: dict[str, str] = {}
    for component in text.split(":"):
        fields = [f.strip() for f in component.split(",")]
        if len(fields) >= 2:
            x, y = _number(fields[0]), _number(fields[1])
            if x is not None and y is not None:
                points.append((x, y))
                continue
            if fields[0] and x is None:
                props[fields[0].lower()] = ",".join(fields[1:])
    return points, props


def parse_view(var: str, value: str) -> Shape | None:
    kind = KINDS.get(var)
    if kind is None:
        return None
    text = value.strip()
    props: dict[str, str] = {}
    points: list[tuple[float, float]] = []
    if "=" in text:
        for field in _split_fields(text):
            key, eq, val = field.partition("=")
            if not eq:
                continue
            key = key.strip().lower()
            val = val.strip().strip('"')
            if key == "pts":
                points, extra = _vertices(val.strip("{}"))
                props.update(extra)
            else:
                props[key] = val
        if not points:
            x, y = _number(props.get("x", "")), _number(props.get("y", ""))
            if x is not None and y is not None:
                points = [(x, y)]
    else:
        points, props = _vertices(text)
    active = props.get("active", "true").strip().lower() != "false"
    label = props.get("label", "")
    radius = _number(props.get("radius", "")) or 0.0
    if kind == "circle" and not radius and active:
        return None
    if not points and active:
        return None
    color = props.get("edge_color", "") if kind != "point" else props.get("vertex_color", "")
    return Shape(kind=kind, label=label, active=active, points=tuple(points), radius=radius, color=color)
