"""BHV_OpRegionRecover: steer back into a region after leaving it.

Facts from today's source (`lib_behaviors-marine/BHV_OpRegionRecover.cpp`; read, not copied):
`polygon` must be convex; `buffer_dist` grows it; `trigger_entry_time` > 0 also turns on
"trigger on entry" (the region counts only after the vehicle has been inside that long);
`trigger_exit_time` is how long the vehicle may be outside before the behavior steers it back;
`visual_hints` ignores what it does not know; `reset_var` posting `true` restarts the entry state.
"""

from __future__ import annotations

from ivpc.schemas import Constraint, ParamSpec, Schema, Values
from ivpc.schemas.kinds import HelmCustom, PolygonKind, loose_hints
from ivpc.schemas.readers import nonneg, var

P = ParamSpec


def _polygon_needed(v: Values, configured: frozenset[str]) -> str | None:
    if configured & {"polygon", "updates", "dynamic_region_var"}:
        return None
    return "no `polygon`: the behavior never produces a function"


OP_REGION_RECOVER = Schema(
    "BHV_OpRegionRecover",
    (
        P("polygon", PolygonKind(), "The region (convex).", ""),
        P("buffer_dist", nonneg("m"), "The working region is the polygon grown by this much.", "", default="0"),
        P("trigger_entry_time", nonneg("s"), "Seconds inside that make an entry; > 0 also makes the region count "
          "only after an entry.", "", default="1"),
        P("trigger_exit_time", nonneg("s"), "Seconds outside before the behavior steers back in.", "",
          default="0.5"),
        P("reset_var", var(empty="ok"), "A variable whose post `true` restarts the entry state.", ""),
        P("dynamic_region_var", var(empty="ok"), "A variable whose posts replace the polygon.", ""),
        P("opregion_poly_var", var(), "Variable that receives the working polygon.", ""),
        P("visual_hints", HelmCustom(loose_hints({"vertex_color": "color", "edge_color": "color",
                                                  "label_color": "color", "edge_size": "nonneg",
                                                  "vertex_size": "nonneg"}), "`key=value, ...`",
                                     "always accepted; ignores unknown or bad hints (a warning)"),
          "Rendering hints.", "", repeatable=True),
    ),
    doc="Outside its region, steer back in (heading toward the nearest part of the region, slow).",
    constraints=(Constraint("missing", _polygon_needed, anchor="name", hint="set `polygon`",
                            doc="OpRegionRecover needs `polygon`"),),
)

SCHEMAS = (OP_REGION_RECOVER,)
