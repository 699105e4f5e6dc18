"""BHV_OpRegionV24: the operation region as nested polygons, with a recovery function.

Facts from today's source (`lib_behaviors-marine/BHV_OpRegionV24.cpp`; read, not copied), held
against the real helm's verdicts in shared/helm-accept: `core_poly`, `save_poly` and `halt_poly`
are convex polygons (`setPolyOnString`: an empty or non-convex value is refused); `save_dist` /
`halt_dist` grow the core polygon into the save / halt polygons (and need it); a breach of the
halt polygon, of `max_depth`, `min_altitude` or `max_time` is an error (all-stop), while leaving
the save polygon makes the behavior steer back in at `recover_spd`. `reset` takes only `true`
(any case): it restarts the region's clocks through `updates`.
"""

from __future__ import annotations

from ivpc.schemas import Constraint, ParamSpec, Schema, Values
from ivpc.schemas.kinds import HelmCustom, HelmEnum, HelmFlag, PolygonKind, parse_hint_list
from ivpc.schemas.readers import SETBOOL, nonneg, positive, var

P = ParamSpec


def _region_needed(v: Values, configured: frozenset[str]) -> str | None:
    if configured & {"core_poly", "save_poly", "halt_poly", "max_depth", "min_altitude", "max_time", "updates",
                     "dynamic_region_var"}:
        return None
    return "no region polygon and no depth, altitude or time limit: the behavior checks nothing"


def _dists_need_core(v: Values, configured: frozenset[str]) -> str | None:
    used = [name for name in ("save_dist", "halt_dist") if name in configured]
    if not used or "core_poly" in configured or "dynamic_region_var" in configured or "updates" in configured:
        return None
    return f"{' and '.join(f'`{n}`' for n in used)} grow `core_poly`, which is not set: no polygon is made from them"


OP_REGION_V24 = Schema(
    "BHV_OpRegionV24",
    (
        P("core_poly", PolygonKind(), "The core region (convex); save_dist and halt_dist grow it.", ""),
        P("save_poly", PolygonKind(), "Leaving it (after having been inside) makes the behavior steer back in.", ""),
        P("halt_poly", PolygonKind(), "Leaving it (after entry, see trigger_on_poly_entry) is an error: all-stop.",
          ""),
        P("save_dist", nonneg("m"), "The save polygon is the core polygon grown by this much (0: the core itself).",
          ""),
        P("halt_dist", nonneg("m"), "The halt polygon is the core polygon grown by this much (0: the core itself).",
          ""),
        P("max_depth", nonneg("m"), "Deeper than this is an error (0: no limit).", "", default="0"),
        P("min_altitude", nonneg("m"), "Lower than this altitude is an error (0: no limit).", "", default="0"),
        P("max_time", nonneg("s"), "Running longer than this is an error (0: no limit).", "", default="0"),
        P("recover_spd", positive("m/s"), "Speed of the recovery function outside the save polygon.", "",
          aliases=("recover_speed",), default="0.8"),
        P("reset", HelmEnum(("true",)), "`reset = true` (usually through `updates`) restarts the clocks and the "
          "entry state.", ""),
        P("trigger_on_poly_entry", SETBOOL, "The halt polygon counts only once the vehicle has been inside it for "
          "trigger_entry_time.", "", default="true"),
        P("trigger_entry_time", nonneg("s"), "Seconds inside the halt polygon that make an entry.", "", default="1"),
        P("trigger_exit_time", nonneg("s"), "Seconds outside the halt polygon that make a breach.", "",
          default="0.5"),
        *(P(name, HelmFlag(), doc, "", repeatable=True) for name, doc in (
            ("breached_poly_flag", "Posted on a halt-polygon breach."),
            ("breached_time_flag", "Posted when max_time is exceeded."),
            ("breached_altitude_flag", "Posted when the altitude is below min_altitude."),
            ("breached_depth_flag", "Posted when the depth exceeds max_depth."),
            ("save_flag", "Posted once on leaving the save polygon."),
            ("savex_flag", "Posted every iteration outside the save polygon."),
        )),
        P("draw_save_status", SETBOOL, "Draw a marker while outside the save polygon.", "", default="true"),
        P("draw_halt_status", SETBOOL, "Draw a marker on a halt breach.", "", default="true"),
        P("visual_hints", HelmCustom(parse_hint_list, "`key=value, ...`",
                                     "refuses a hint whose key contains `color` and whose value is not a colour, or "
                                     "whose value is not a number >= 0"),
          "Rendering hints (core_, save_, halt_ prefixed colours and sizes).", "", repeatable=True),
        P("dynamic_region_var", var(), "A variable whose posts replace the core polygon.", ""),
    ),
    doc="Keep the vehicle in its region: all-stop on a halt breach, steer back in after leaving the save region.",
    constraints=(
        Constraint("missing", _region_needed, anchor="name", hint="set `core_poly` (with save_dist/halt_dist) or a "
                   "limit", doc="a region or a limit should be set, or the behavior checks nothing"),
        Constraint("no-effect", _dists_need_core, anchor="save_dist", hint="set `core_poly`",
                   doc="`save_dist` / `halt_dist` grow `core_poly` and do nothing without it"),
    ),
)

SCHEMAS = (OP_REGION_V24,)
