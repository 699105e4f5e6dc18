"""BHV_ZigZag: zig-zag about a stem heading, a fixed number of legs.

Facts from today's source (`BHV_ZigZag::setParam`, read, not copied): `zig_angle` and
`delta_heading` (its other name `zig_angle_fierce`) must be plain numbers in [1, 75];
`max_zig_zags` (>= 1) sets `max_zig_legs` to twice its whole part; `zig_first` takes port, star,
starboard, left, right (any case); `visual_hints` takes only `draw_set_hdg`, `draw_req_hdg`
(booleans), `set_hdg_color` and `req_hdg_color` (colours), and refuses any other hint.
"""

from __future__ import annotations

from ivpc.ir import condition
from ivpc.ir.colors import is_color
from ivpc.ir.values import (
    FALSE_TOKENS,
    TRUE_TOKENS,
    Invalid,
    NumberRange,
    Parsed,
    ParseResult,
    helm_split_quoted,
)
from ivpc.schemas import Constraint, ParamSpec, Schema, Values
from ivpc.schemas.kinds import HelmCustom, HelmEnum, HelmFlag, HelmNumber
from ivpc.schemas.readers import NONNEG, SETBOOL, anynum, nonneg, positive, strict_range

P = ParamSpec

_HINTS = {"draw_set_hdg": "bool", "draw_req_hdg": "bool", "set_hdg_color": "color", "req_hdg_color": "color"}


def parse_zig_hints(text: str) -> ParseResult[object]:
    """ZigZag `visual_hints`: each `key=value` must be one of its four hints with a good value."""
    pairs: list[tuple[str, str]] = []
    hint = "e.g. `visual_hints = draw_set_hdg=true, set_hdg_color=white`"
    for part in helm_split_quoted(condition.helm_trim(text), ","):
        key, _, value = (p.strip() for p in part.partition("="))
        kind = _HINTS.get(key.lower())
        if kind is None:
            return Invalid(f"`{key}` is not a ZigZag hint: today's helm takes {', '.join(_HINTS)}", "list", hint=hint)
        good = is_color(value) if kind == "color" else value.lower() in (*TRUE_TOKENS, *FALSE_TOKENS, "toggle")
        if not good:
            wanted = "a colour" if kind == "color" else "a boolean"
            return Invalid(f"`{part.strip()}`: `{value}` is not {wanted}", "list", hint=hint)
        pairs.append((key.lower(), value))
    return Parsed(tuple(pairs))


def _flag(name: str, doc: str) -> ParamSpec:
    return P(name, HelmFlag(), doc, "", repeatable=True)


def _no_angle(_v: Values, configured: frozenset[str]) -> str | None:
    if "zig_angle" in configured or "updates" in configured:
        return None
    return "no `zig_angle` is set: it defaults to 0, so every leg runs along the stem heading"


def _no_speed(_v: Values, configured: frozenset[str]) -> str | None:
    if configured & {"speed", "spd_on_active", "mod_speed", "updates"}:
        return None
    return "no `speed` is set: the speed defaults to 0 and the vehicle does not move"


ZIG_ZAG = Schema(
    "BHV_ZigZag",
    (
        P("speed", nonneg("m/s"), "Speed on the legs.", "", default="0"),
        P("mod_speed", HelmNumber(words=("reset",)), "Add to the speed, or `reset` it to the configured one.", "",
          helm="the result is clipped into the helm's `speed` domain"),
        P("spd_on_active", SETBOOL, "Take the speed the vehicle has when the behavior starts.", "",
          aliases=("speed_on_active",), default="false"),
        P("stem_hdg", anynum("degrees"), "Heading of the stem the legs zig-zag about.", "", default="0",
          helm="folded into [0, 360)"),
        P("stem_on_active", SETBOOL, "Take the heading the vehicle has when the behavior starts as the stem.", "",
          default="false"),
        P("zig_angle", strict_range(1, 75, "degrees"), "Angle of each leg off the stem (default 0).", ""),
        P("zig_first", HelmEnum(("port", "star", "starboard", "right", "left")), "Side of the first leg.", "",
          default="port", helm="`left` is port, `right` and `starboard` are star"),
        P("hdg_thresh", nonneg("degrees"), "A leg's turn is done within this of its heading.", "", default="0"),
        P("fierce_zigging", SETBOOL, "Ask for `delta_heading` past the current heading instead of the leg's "
          "heading, turning harder.", "", default="false"),
        P("delta_heading", strict_range(1, 75, "degrees"), "Heading change asked for while zigging fiercely "
          "(default: zig_angle).", "", aliases=("zig_angle_fierce",)),
        P("max_zig_legs", HelmNumber(allowed=NONNEG, integer=True), "Legs before the behavior completes.", "",
          default="2"),
        P("max_zig_zags", HelmNumber(allowed=NumberRange(low=1.0), integer=True), "Zig-zags (pairs of legs) before "
          "the behavior completes: sets max_zig_legs to twice the whole part.", ""),
        P("max_stem_odo", positive("m"), "Distance along the stem after which the behavior completes.", ""),
        _flag("zigflag", "Posted at the end of every leg."),
        _flag("zagflag", "Posted at the end of every second leg."),
        _flag("portflag", "Posted when a port leg starts."),
        _flag("starflag", "Posted when a starboard leg starts."),
        _flag("portflagx", "Posted when a port leg ends."),
        _flag("starflagx", "Posted when a starboard leg ends."),
        P("visual_hints", HelmCustom(parse_zig_hints, "`draw_set_hdg=bool, draw_req_hdg=bool, set_hdg_color=C, "
                                     "req_hdg_color=C`", "refuses any other hint, and bad booleans and colours"),
          "Rendering of the set-heading and requested-heading lines.", "", repeatable=True),
    ),
    doc="Zig-zag about a stem heading: legs alternately `zig_angle` to port and starboard, then complete.",
    constraints=(
        Constraint("missing", _no_angle, anchor="name", hint="set `zig_angle` (1 to 75 degrees)",
                   doc="Without `zig_angle` the legs are not off the stem."),
        Constraint("missing", _no_speed, anchor="name", hint="set `speed`",
                   doc="Without `speed` the vehicle does not move."),
    ),
)
