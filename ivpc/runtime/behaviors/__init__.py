"""The runtime behaviors, one module each, and the registry the helm engine builds them from.

`BEHAVIORS` maps the behavior type as written after `Behavior =` in a .bhv file (case-sensitive,
as the helm's factory is) to its class. docs/behaviors-runtime.md documents every behavior.
"""

from __future__ import annotations

from ivpc.runtime.behavior import Behavior
from ivpc.runtime.behaviors.abort_to_point import AbortToPoint
from ivpc.runtime.behaviors.avd_colregs import AvdColregsV17, AvdColregsV19, AvdColregsV22
from ivpc.runtime.behaviors.avoid_collision import AvoidCollision
from ivpc.runtime.behaviors.avoid_obstacle import AvoidObstacleV24
from ivpc.runtime.behaviors.bearing_line import BearingLine
from ivpc.runtime.behaviors.constant import ConstantDepth, ConstantHeading, ConstantSpeed
from ivpc.runtime.behaviors.convoy import Convoy
from ivpc.runtime.behaviors.cut_range import CutRange
from ivpc.runtime.behaviors.fixed_turn import FixedTurn
from ivpc.runtime.behaviors.goto_depth import GoToDepth
from ivpc.runtime.behaviors.hs_line import HSLine
from ivpc.runtime.behaviors.leg_run import LegRun
from ivpc.runtime.behaviors.limits import MaxDepth, MaxSpeed, MinAltitudeX
from ivpc.runtime.behaviors.loiter import Loiter
from ivpc.runtime.behaviors.memory_turn_limit import MemoryTurnLimit
from ivpc.runtime.behaviors.op_region import OpRegion
from ivpc.runtime.behaviors.op_region_recover import OpRegionRecover
from ivpc.runtime.behaviors.op_region_v24 import OpRegionV24
from ivpc.runtime.behaviors.periodic_speed import PeriodicSpeed
from ivpc.runtime.behaviors.periodic_surface import PeriodicSurface
from ivpc.runtime.behaviors.pmodel_view import PModelView
from ivpc.runtime.behaviors.shadow import Shadow
from ivpc.runtime.behaviors.station_keep import StationKeep
from ivpc.runtime.behaviors.test_failure import TestFailure
from ivpc.runtime.behaviors.timer import Timer
from ivpc.runtime.behaviors.trail import Trail
from ivpc.runtime.behaviors.waypoint import Waypoint
from ivpc.runtime.behaviors.zig_zag import ZigZag
from ivpc.schemas.behaviors import installed_plugins

_CLASSES: tuple[type[Behavior], ...] = (
    Waypoint, Loiter, ConstantSpeed, ConstantHeading, ConstantDepth, StationKeep, Timer, BearingLine,
    OpRegion, PeriodicSurface, PeriodicSpeed, AvoidCollision,
    CutRange, Shadow, Trail, GoToDepth, MemoryTurnLimit,
    # Today's behaviors outside the manual (one entry each).
    LegRun,
    ZigZag,
    FixedTurn,
    HSLine,
    AvoidObstacleV24,
    OpRegionV24,
    OpRegionRecover,
    MaxDepth,
    MaxSpeed,
    MinAltitudeX,
    AvdColregsV17,
    AvdColregsV19,
    AvdColregsV22,
    Convoy,
    PModelView,
    AbortToPoint,
    TestFailure,
)

BEHAVIORS: dict[str, type[Behavior]] = {cls.KIND: cls for cls in _CLASSES}


def plugin_classes() -> tuple[dict[str, type[Behavior]], dict[str, str]]:
    """The runtime classes of the installed behavior plugins (ivpc.schemas.plugins), and why the
    plugins without a usable one do not run: no class, or not a Behavior of that KIND."""
    classes: dict[str, type[Behavior]] = {}
    problems = dict(installed_plugins().problems)
    for kind, found in installed_plugins().loaded.items():
        cls = found.plugin.runtime
        if cls is None:
            problems[kind] = (f"the plugin `{found.source}` declares {kind} without a runtime class: ivpc check "
                              f"checks it, ivpc run cannot run it")
        elif not (isinstance(cls, type) and issubclass(cls, Behavior)) or cls.KIND != kind:
            problems[kind] = (f"the plugin `{found.source}` gives {kind} a runtime that is not an "
                              f"ivpc.runtime.behavior.Behavior subclass with KIND = {kind!r}")
        else:
            classes[kind] = cls
    return classes, problems


def all_behaviors() -> dict[str, type[Behavior]]:
    """The runtime's behaviors and those of the installed plugins, by type."""
    return {**plugin_classes()[0], **BEHAVIORS}


def behavior_class(kind: str) -> type[Behavior] | None:
    """The class of a behavior type (a plugin's included), or None if the runtime has none."""
    return BEHAVIORS.get(kind) or plugin_classes()[0].get(kind)
