"""The runtime behaviors, one module each, and the registry the helm engine builds them from.

`BEHAVIORS` maps the behavior type as written after `Behavior =` in a .bhv file (case-sensitive,
as the helm's factory is) to its class. docs/behaviors-runtime.md documents every behavior.
"""

from __future__ import annotations

from ivpc.runtime.behavior import Behavior
from ivpc.runtime.behaviors.avoid_collision import AvoidCollision
from ivpc.runtime.behaviors.bearing_line import BearingLine
from ivpc.runtime.behaviors.constant import ConstantDepth, ConstantHeading, ConstantSpeed
from ivpc.runtime.behaviors.cut_range import CutRange
from ivpc.runtime.behaviors.goto_depth import GoToDepth
from ivpc.runtime.behaviors.loiter import Loiter
from ivpc.runtime.behaviors.memory_turn_limit import MemoryTurnLimit
from ivpc.runtime.behaviors.op_region import OpRegion
from ivpc.runtime.behaviors.periodic_speed import PeriodicSpeed
from ivpc.runtime.behaviors.periodic_surface import PeriodicSurface
from ivpc.runtime.behaviors.shadow import Shadow
from ivpc.runtime.behaviors.station_keep import StationKeep
from ivpc.runtime.behaviors.timer import Timer
from ivpc.runtime.behaviors.trail import Trail
from ivpc.runtime.behaviors.waypoint import Waypoint

_CLASSES: tuple[type[Behavior], ...] = (
    Waypoint, Loiter, ConstantSpeed, ConstantHeading, ConstantDepth, StationKeep, Timer, BearingLine,
    OpRegion, PeriodicSurface, PeriodicSpeed, AvoidCollision,
    CutRange, Shadow, Trail, GoToDepth, MemoryTurnLimit,
)

BEHAVIORS: dict[str, type[Behavior]] = {cls.KIND: cls for cls in _CLASSES}


def behavior_class(kind: str) -> type[Behavior] | None:
    """The class of a behavior type, or None if the runtime does not implement it."""
    return BEHAVIORS.get(kind)
