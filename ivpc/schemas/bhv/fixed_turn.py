"""BHV_FixedTurn: turn through a fixed change of heading, then complete.

Facts from today's source (`BHV_FixedTurn::setParam`, `lib_bhvutil/FixedTurn.cpp`,
`FixedTurnSet.cpp`; read, not copied): `speed = auto` (exactly) keeps the speed the vehicle had
when the turn started; `turn_spec` adds a turn to a schedule (`spd=`, `mhdg=`, `fhdg=`/`fix=`,
`tdir=`/`turn=`, `timeout=`, `key=`, `flag=VAR=value`), each field checked, an unknown field
refused; `clear,` first empties the schedule. A scheduled turn's values win over the defaults
for that turn.
"""

from __future__ import annotations

from ivpc.ir import condition
from ivpc.ir.values import Flag, Invalid, Parsed, ParseResult, helm_split_quoted
from ivpc.schemas import Constraint, ParamSpec, Schema, Values
from ivpc.schemas.kinds import HelmCustom, HelmEnum, HelmNumber, parse_helm_flag, parse_hint_list
from ivpc.schemas.readers import NONNEG, SETBOOL, anynum, nonneg, positive, var

P = ParamSpec

_TURN_FIELDS = {"spd": "spd", "mhdg": "mhdg", "fhdg": "fhdg", "fix": "fhdg", "tdir": "tdir", "turn": "tdir",
                "key": "key", "timeout": "timeout", "flag": "flag"}


def parse_turn_spec(text: str) -> ParseResult[object]:
    """`turn_spec = [clear,] spd=2, mhdg=45, fhdg=180, tdir=port, timeout=60, key=a, flag=V=x`.

    Parsed as (clear, fields, flags): `fields` maps spd/mhdg/fhdg/tdir/timeout/key to their
    values (numbers as floats, `spd=auto` as -1), `flags` the (var, value) pairs. `clear` alone
    (or `clearall`) empties the schedule and adds nothing (fields None).
    """
    raw = condition.helm_trim(text)
    low = raw.lower()
    if low in ("clear", "clearall"):
        return Parsed((True, None, ()))
    clear = low.startswith(("clear,", "clearall,"))
    if clear:
        raw = raw.partition(",")[2]
    hint = "e.g. `turn_spec = spd=2, mhdg=45, fhdg=180, tdir=port`"
    fields: dict[str, object] = {}
    flags: list[tuple[str, str]] = []
    for part in helm_split_quoted(raw, ","):
        key, _, value = part.partition("=")
        key, value = condition.helm_trim(key), condition.helm_trim(value)
        field = _TURN_FIELDS.get(key)
        if field is None:
            return Invalid(f"`{key}` is not a turn field: today's helm takes {', '.join(sorted(_TURN_FIELDS))}",
                           "list", hint=hint)
        if field == "flag":
            pair = parse_helm_flag(value)
            if isinstance(pair, Invalid) or not isinstance(pair.value, Flag):
                return Invalid(f"`flag={value}` is not `flag=VAR=value`", "list", hint=hint)
            flags.append((pair.value.var, pair.value.value))
        elif field == "key":
            fields["key"] = value
        elif field == "tdir":
            direction = value.lower()
            if direction not in ("port", "star", "starboard", "auto", "rand", ""):
                return Invalid(f"`tdir={value}` is not port, star, starboard, auto or rand", "list", hint=hint)
            fields["tdir"] = "star" if direction == "starboard" else direction
        elif field == "spd" and value == "auto":
            fields["spd"] = -1.0
        elif not condition.is_number(value):
            return Invalid(f"`{key}={value}`: `{value}` is not a number", "list", hint=hint)
        else:
            fields[field] = condition.atof(value)
    return Parsed((clear, fields, tuple(flags)))


def _no_turn(v: Values, configured: frozenset[str]) -> str | None:
    if configured & {"fix_turn", "turn_spec", "updates", "timeout"}:
        return None
    return "no `fix_turn` is set: it defaults to 0, so the turn is done on the behavior's first iteration"


FIXED_TURN = Schema(
    "BHV_FixedTurn",
    (
        P("fix_turn", nonneg("degrees"), "Total change of heading that completes the turn.", "", default="0"),
        P("mod_hdg", anynum("degrees"), "Heading asked for, past the current heading, while turning.", "",
          default="20"),
        P("turn_dir", HelmEnum(("port", "star", "starboard", "toggle")), "Direction of the turn.", "",
          default="port"),
        P("speed", HelmNumber(allowed=NONNEG, words=("auto",), words_case=True), "Speed in the turn; `auto` keeps "
          "the speed the vehicle had when the turn started.", "", default="1"),
        P("timeout", anynum("s"), "Seconds after which the turn completes anyway; <= 0 for none.", "", default="-1"),
        P("turn_delay", anynum("s"), "Seconds to hold the heading before turning; <= 0 for none.", "",
          default="-1"),
        P("turn_spec", HelmCustom(parse_turn_spec, "`[clear,] spd=.., mhdg=.., fhdg=.., tdir=.., timeout=.., key=.., "
                                  "flag=VAR=value`", "refuses an unknown field, a field that is not a number, a "
                                  "direction other than port/star/starboard/auto/rand and a flag without `=`"),
          "A turn of the schedule: its values win over the defaults for that turn.", "", repeatable=True),
        P("schedule_repeat", SETBOOL, "Start the schedule over after its last turn.", "", default="false"),
        P("stale_nav_thresh", positive("s"), "Seconds after which NAV_* values are too old (an error).", "",
          default="5"),
        P("radius_rep_var", var(), "Variable for the measured turn radius (today's helm keeps it unused).", ""),
        P("visual_hints", HelmCustom(parse_hint_list, "`key=value, ...`",
                                     "refuses a hint whose key contains `color` and whose value is not a colour, "
                                     "or whose value is not a number >= 0"),
          "Rendering hints.", "", repeatable=True),
    ),
    doc="Turn through `fix_turn` degrees (or a schedule of turns), then complete and post FT_REPORT.",
    constraints=(Constraint("missing", _no_turn, anchor="name", hint="set `fix_turn` (degrees)",
                            doc="Without `fix_turn` the turn is done at once."),),
)
