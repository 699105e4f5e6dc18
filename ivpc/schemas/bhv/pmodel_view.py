"""BHV_PModelView: draw the turn ownship is about to make (no objective function).

Facts from today's source (`lib_behaviors-marine/BHV_PModelView`, read, not copied): `edge_color`
and `vertex_color` must be colours, `vertex_size` a plain number >= 0; all three are read and never
used (the drawing's colours are fixed). While running, when DESIRED_SPEED is not 0, it posts a
VIEW_SEGLR from ownship toward DESIRED_HEADING along the helm's platform model; leaving the running
state it posts the same line inactive.
"""

from __future__ import annotations

from ivpc.ir import condition
from ivpc.ir.colors import is_color
from ivpc.ir.values import Invalid, Parsed, ParseResult
from ivpc.schemas import ParamSpec, Schema
from ivpc.schemas.kinds import HelmCustom
from ivpc.schemas.readers import nonneg

P = ParamSpec


def parse_colour(text: str) -> ParseResult[object]:
    """`setColorOnString`: a colour today's helm knows."""
    raw = condition.helm_trim(text)
    if is_color(raw):
        return Parsed(raw.lower())
    return Invalid(f"`{raw}` is not a colour today's helm knows", "color", hint="write a colour name, e.g. `white`")


_COLOUR = HelmCustom(parse_colour, "colour", "refuses what is not a colour")

PMODEL_VIEW = Schema(
    "BHV_PModelView",
    (
        P("edge_color", _COLOUR, "Read, not used (the drawing's colours are fixed).", "", default="white"),
        P("vertex_color", _COLOUR, "Read, not used.", "", default="white"),
        P("vertex_size", nonneg(), "Read, not used.", "", default="3"),
    ),
    doc="Draw the turn ownship is about to make toward the helm's desired heading.",
)

SCHEMAS: tuple[Schema, ...] = (PMODEL_VIEW,)
