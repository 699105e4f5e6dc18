"""Shortcuts for the ways today's helm reads behavior parameter values (lib_mbutil's `set*OnString`
readers and the `isNumber`/`atof` checks of the behaviors' `setParam` branches): the names say
which reader a parameter's branch uses. Shared by the schemas of `ivpc.schemas.behaviors` and
`ivpc.schemas.bhv`.
"""

from __future__ import annotations

from ivpc.ir.values import NumberRange
from ivpc.schemas.kinds import HelmBool, HelmNumber, HelmText

NONNEG = NumberRange(low=0.0)
POSITIVE = NumberRange(low=0.0, low_inclusive=False)


def nonneg(unit: str = "") -> HelmNumber:
    """`setNonNegDoubleOnString` (or `isNumber` and `>= 0`): refuses other text and < 0."""
    return HelmNumber(allowed=NONNEG, unit=unit)


def positive(unit: str = "") -> HelmNumber:
    """`setPosDoubleOnString` (or `isNumber` and `> 0`): refuses other text and <= 0."""
    return HelmNumber(allowed=POSITIVE, unit=unit)


def anynum(unit: str = "") -> HelmNumber:
    """`setDoubleOnString` (or `isNumber` alone): any plain number."""
    return HelmNumber(unit=unit)


def clip_min0(unit: str = "") -> HelmNumber:
    """`isNumber`, then `vclip_min(value, 0)`: a negative number is clipped to 0."""
    return HelmNumber(clip=NONNEG, unit=unit)


def strict_range(low: float, high: float, unit: str = "") -> HelmNumber:
    """`isNumber` and low <= value <= high (`setDoubleStrictRngOnString`): refuses the rest."""
    return HelmNumber(allowed=NumberRange(low, high), unit=unit)


def clip_range(low: float, high: float, unit: str = "") -> HelmNumber:
    """`isNumber`, then `vclip(value, low, high)`."""
    return HelmNumber(clip=NumberRange(low, high), unit=unit)


def atof_num(allowed: NumberRange | None = None, unit: str = "") -> HelmNumber:
    """`atof(value)` with no `isNumber` check: any text, `abc` read as 0 (then the range)."""
    return HelmNumber(allowed=allowed, reads="atof", unit=unit)


SETBOOL = HelmBool("setbool")
TRUEFALSE = HelmBool("truefalse")


def var(*, empty: str = "refuse", white: str = "refuse", words: tuple[str, ...] = (), warn_why: str = "",
        what: str = "MOOS variable") -> HelmText:
    """A variable name: `setNonWhiteVarOnString` by default (no empty value, no white space)."""
    return HelmText(what=what, empty=empty, white=white, words=words, warn_why=warn_why)


def anytext(what: str = "string") -> HelmText:
    """Any text, the empty one included."""
    return HelmText(what=what, empty="ok", white="ok")
