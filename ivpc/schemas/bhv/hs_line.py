"""BHV_HSLine: no objective function; draws the helm's desired heading and speed as a line.

Facts from today's source (`BHV_HSLine`, read, not copied): its only parameter is `time_on_leg`,
a plain number > 0 (seconds; default 60), the line's length at the largest desired speed seen.
"""

from __future__ import annotations

from ivpc.schemas import ParamSpec, Schema
from ivpc.schemas.readers import positive

HS_LINE = Schema(
    "BHV_HSLine",
    (ParamSpec("time_on_leg", positive("s"), "Seconds of travel at the desired speed the line shows.", "",
               default="60"),),
    doc="No function: posts a VIEW_SEGLIST from the vehicle along DESIRED_HEADING, as long as DESIRED_SPEED "
        "(relative to the largest seen) times `time_on_leg`.",
)
