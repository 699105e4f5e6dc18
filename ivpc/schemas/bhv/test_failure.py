"""BHV_TestFailure: a behavior that breaks the helm on purpose, to test what watches it.

Facts from today's source (`lib_behaviors-marine/BHV_TestFailure`, read, not copied):
`failure_type` (any case) is `crash` (the default: when the behavior completes, the helm aborts on
an assertion), or a word starting with `burn` or `hang`, optionally `,N`: on completion the helm
spins for N seconds of wall time (default 3) and does nothing else. Any other value is accepted
and changes nothing. The behavior completes only through `duration` (or an update); it builds no
objective function.
"""

from __future__ import annotations

from ivpc.ir import condition
from ivpc.ir.values import Invalid, Parsed, ParseResult
from ivpc.schemas import Constraint, ParamSpec, Schema, Values
from ivpc.schemas.kinds import IGNORED, HelmCustom

P = ParamSpec


def parse_failure_type(text: str) -> ParseResult[object]:
    """("crash", 0) or ("burn", seconds); another word is accepted and ignored (a warning)."""
    raw = condition.helm_trim(text).lower()
    if raw == "crash":
        return Parsed(("crash", 0.0))
    if raw.startswith(("burn", "hang")):
        _, _, seconds = raw.partition(",")
        return Parsed(("burn", condition.atof(seconds) if condition.is_number(seconds) else 3.0))
    return Invalid(f"`{raw}` is not crash, burn[,N] or hang[,N]: today's helm accepts it and keeps the failure it had "
                   f"(crash by default)", "enum", hint="write `failure_type = crash` or `failure_type = burn,3`",
                   warning_only=True, value=IGNORED)


def _breaks(v: Values, configured: frozenset[str]) -> str | None:
    kind = v.get("failure_type")
    if "duration" not in configured and "updates" not in configured:
        return None
    if isinstance(kind, tuple) and kind[0] == "burn":
        return (f"when the behavior completes, today's helm stops for {kind[1]:g} s of wall time: no decisions, "
                f"no posts (what a watchdog should notice)")
    return "when the behavior completes, today's helm aborts (an assertion fails): the vehicle loses its helm"


TEST_FAILURE = Schema(
    "BHV_TestFailure",
    (
        P("failure_type", HelmCustom(parse_failure_type, "`crash`, `burn[,seconds]` or `hang[,seconds]`",
                                     "accepts any text; only crash, burn... and hang... (any case) have an effect"),
          "What goes wrong when the behavior completes.", "", default="crash"),
    ),
    doc="Break the helm on purpose when the behavior completes: abort it, or make it hang.",
    constraints=(Constraint("no-effect", _breaks, anchor="failure_type", hint="use it only to test failure handling",
                            doc="A TestFailure that can complete breaks the helm when it does."),),
)

SCHEMAS: tuple[Schema, ...] = (TEST_FAILURE,)
