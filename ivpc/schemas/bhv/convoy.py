"""BHV_Convoy: follow a contact along the marks of its track.

Facts from today's source (`lib_behaviors-marine/BHV_Convoy::setParam` and `onSetParamComplete`,
read, not copied): the contact parameters (IvPContactBehavior); `radius` and `nm_radius` are plain
numbers >= 0; `max_mark_range`, `inter_mark_range`, `cruise_speed`, `spd_max`, `rng_estop`
(`range_estop`), `rng_tgating` (`range_tailgating`) and `rng_lagging` (`range_lagging`) plain numbers
> 0; `spd_slower` in (0, 1] and `spd_faster` in [1, 3]; `rng_safety` a boolean. With `rng_safety`
(the default) today's helm then raises `rng_estop` to 5, `rng_tgating` to `rng_estop` + 10 and
`rng_lagging` to `rng_tgating` + 10, and caps `cruise_speed` at `spd_max`, each with a BHV_WARNING.
"""

from __future__ import annotations

import dataclasses

from ivpc.ir.values import NumberRange
from ivpc.schemas import Constraint, ParamSpec, Schema, Values
from ivpc.schemas.constraints import contact_needed, num_value
from ivpc.schemas.contact import CONTACT
from ivpc.schemas.kinds import HelmNumber
from ivpc.schemas.readers import SETBOOL, nonneg, positive

P = ParamSpec

SAFETY_WARNING = "Safety ranges were auto-adusted bigger."
CRUISE_WARNING = "Cruise speed auto-capped at max speed."


def safety_ranges(estop: float, tgating: float, lagging: float) -> tuple[float, float, float, bool]:
    """The three ranges after today's safety adjustment, and whether any moved."""
    new_estop = max(estop, 5.0)
    new_tgating = max(tgating, new_estop + 10)
    new_lagging = max(lagging, new_tgating + 10)
    return new_estop, new_tgating, new_lagging, (new_estop, new_tgating, new_lagging) != (estop, tgating, lagging)


def _safety(v: Values, configured: frozenset[str]) -> str | None:
    if v.get("rng_safety") is False:
        return None
    estop, tgating, lagging = (num_value(v, n) for n in ("rng_estop", "rng_tgating", "rng_lagging"))
    if estop is None or tgating is None or lagging is None:
        return None
    new_estop, new_tgating, new_lagging, moved = safety_ranges(estop, tgating, lagging)
    if not moved:
        return None
    return (f"today's helm raises the ranges to rng_estop {new_estop:g}, rng_tgating {new_tgating:g}, rng_lagging "
            f"{new_lagging:g} (each at least 10 m above the one below) and posts \"{SAFETY_WARNING}\"")


def _cruise(v: Values, configured: frozenset[str]) -> str | None:
    cruise, top = num_value(v, "cruise_speed"), num_value(v, "spd_max")
    if v.get("rng_safety") is False or cruise is None or top is None or cruise <= top:
        return None
    return f"`cruise_speed` ({cruise:g}) is above `spd_max` ({top:g}): today's helm caps it at {top:g}"


def _contact_params() -> tuple[ParamSpec, ...]:
    return tuple(dataclasses.replace(p, default="15,30") if p.name == "decay" else p for p in CONTACT)


CONVOY = Schema(
    "BHV_Convoy",
    (
        *_contact_params(),
        P("radius", nonneg("m"), "A mark closer than this is reached and dropped.", "", default="5"),
        P("nm_radius", nonneg("m"), "Read, not used by today's helm.", "", default="20"),
        P("max_mark_range", positive("m"), "Longest trail of marks kept behind the contact.", "", default="150"),
        P("inter_mark_range", positive("m"), "Distance between two marks of the contact's track.", "",
          default="10"),
        P("cruise_speed", positive("m/s"), "Speed to keep (outside the stop range), instead of matching the "
          "contact's.", ""),
        P("spd_max", positive("m/s"), "Upper limit of cruise_speed (with rng_safety).", "", default="2"),
        P("spd_slower", HelmNumber(allowed=NumberRange(0, 1, low_inclusive=False)),
          "Factor of the contact's speed inside the tailgating range.", "", default="0.5"),
        P("spd_faster", HelmNumber(allowed=NumberRange(1, 3)), "Factor of the contact's speed beyond the lagging "
          "range.", "", default="1.5"),
        P("rng_estop", positive("m"), "Inside this range to the contact: speed 0.", "", aliases=("range_estop",),
          default="15"),
        P("rng_tgating", positive("m"), "Inside this range: spd_slower x the contact's speed.", "",
          aliases=("range_tailgating",), default="30"),
        P("rng_lagging", positive("m"), "Beyond this range: spd_faster x the contact's speed.", "",
          aliases=("range_lagging",), default="70"),
        P("rng_safety", SETBOOL, "Keep the ranges 10 m apart and cruise_speed at most spd_max.", "", default="true"),
    ),
    doc="Follow the contact through the marks it leaves, at a speed set by the range to it.",
    constraints=(
        Constraint("no-effect", _safety, anchor="rng_lagging", hint="space the ranges: estop >= 5, tgating >= estop + "
                   "10, lagging >= tgating + 10 (or set rng_safety = false)",
                   doc="With rng_safety the stop, tailgating and lagging ranges are at least 5, +10 and +10."),
        Constraint("no-effect", _cruise, anchor="cruise_speed", hint="make cruise_speed at most spd_max",
                   doc="With rng_safety, cruise_speed is capped at spd_max."),
        contact_needed(),
    ),
)

SCHEMAS: tuple[Schema, ...] = (CONVOY,)
