"""BHV_AbortToPoint: head for a point at a set speed.

Facts from today's source (`lib_behaviors-marine/BHV_AbortToPoint`, read, not copied): `point` a
point today's `string2Point` reads; `speed` a plain number > 0; `radius` and `nm_radius` read with
C atof and refused unless > 0 (both read, neither used); `ipf-type` any text (`zaic`, `roc` or
`rate_of_closure`, any case, pick the function; other words keep it). The behavior never completes
by itself. Today's helm builds it into its behavior library but not into its factory: a mission
gets it only through a behavior directory (`ivp_behavior_dir` of the helm, or IVP_BEHAVIOR_DIRS).
"""

from __future__ import annotations

from ivpc.schemas import ParamSpec, Schema
from ivpc.schemas.constraints import needs
from ivpc.schemas.kinds import HelmEnum, PointKind
from ivpc.schemas.readers import POSITIVE, atof_num, positive

P = ParamSpec

ABORT_TO_POINT = Schema(
    "BHV_AbortToPoint",
    (
        P("point", PointKind(), "The point to head for.", ""),
        P("speed", positive("m/s"), "Transit speed (0, the vehicle stays, until set).", ""),
        P("radius", atof_num(POSITIVE, "m"), "Read, not used by today's helm.", "", default="25"),
        P("nm_radius", atof_num(POSITIVE, "m"), "Read, not used by today's helm.", "", default="200"),
        P("ipf-type", HelmEnum(("zaic", "roc", "rate_of_closure"), unknown="ignore"),
          "How the objective function is built.", "", default="zaic"),
    ),
    doc="Head for a point at a set speed (a behavior loaded from a behavior directory).",
    constraints=(needs("point", "the behavior heads for 0,0", anchor="name"),
                 needs("speed", "the speed is 0: the vehicle does not move", anchor="name")),
)

SCHEMAS: tuple[Schema, ...] = (ABORT_TO_POINT,)
