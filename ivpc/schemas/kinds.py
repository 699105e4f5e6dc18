"""Value kinds of the parameter schemas: one object per kind of value, each with `parse` and `describe`.

A kind wraps the parsers of `ivpc.ir.values` and `ivpc.geometry` and knows how to describe itself
in the parameter reference (docs/behaviors.md). This module, like the schema tables, imports
nothing from the checker, so the runtime may use it to parse `updates` posts.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

from ivpc import geometry
from ivpc.ir import values
from ivpc.ir.values import Invalid, NumberRange, Parsed, ParseResult


@dataclass(frozen=True)
class Kind:
    """Base: accepts any non-empty text."""

    def parse(self, text: str) -> ParseResult[object]:
        raw = text.strip()
        if not raw:
            return Invalid("missing value", "text", hint="give a value after `=`")
        return Parsed(raw)

    def describe(self) -> str:
        return "string"


@dataclass(frozen=True)
class Text(Kind):
    what: str = "string"

    def describe(self) -> str:
        return self.what


@dataclass(frozen=True)
class ConditionText(Kind):
    """A logic condition; parsed and checked by the logic rules, not here."""

    def describe(self) -> str:
        return "logic condition"


@dataclass(frozen=True)
class Number(Kind):
    allowed: NumberRange | None = None
    # True when the tool clips an out-of-range value instead of rejecting it.
    clipped: bool = False
    unit: str = ""

    def parse(self, text: str) -> ParseResult[object]:
        number = values.parse_number(text)
        if isinstance(number, Invalid) or self.allowed is None:
            return number
        problem = values.check_range(number.value, self.allowed, values.strip_quotes(text))
        if problem is None:
            return number
        if self.clipped:
            return Invalid(problem.message + " (the value is clipped into range)", "range", hint=problem.hint,
                           warning_only=True)
        return problem

    def describe(self) -> str:
        unit = f" ({self.unit})" if self.unit else ""
        return f"number{_range_words(self.allowed)}{unit}"


def _range_words(allowed: NumberRange | None) -> str:
    if allowed is None:
        return ""
    both = allowed.low is not None and allowed.high is not None
    return f" in {allowed.describe()}" if both else f" {allowed.describe()}"


def nonneg(unit: str = "") -> Number:
    return Number(NumberRange(low=0.0), unit=unit)


def positive(unit: str = "") -> Number:
    return Number(NumberRange(low=0.0, low_inclusive=False), unit=unit)


def between(low: float, high: float, unit: str = "", *, clipped: bool = False) -> Number:
    return Number(NumberRange(low=low, high=high), clipped=clipped, unit=unit)


@dataclass(frozen=True)
class Integer(Kind):
    allowed: NumberRange | None = None

    def parse(self, text: str) -> ParseResult[object]:
        number = values.parse_integer(text)
        if isinstance(number, Invalid) or self.allowed is None:
            return number
        return values.check_range(number.value, self.allowed, values.strip_quotes(text)) or number

    def describe(self) -> str:
        return f"integer{_range_words(self.allowed)}"


@dataclass(frozen=True)
class Bool(Kind):
    def parse(self, text: str) -> ParseResult[object]:
        return values.parse_bool(text)

    def describe(self) -> str:
        return "boolean (true/false, on/off, yes/no)"


@dataclass(frozen=True)
class StrictBool(Kind):
    def parse(self, text: str) -> ParseResult[object]:
        return values.parse_strict_bool(text)

    def describe(self) -> str:
        return "true/false"


@dataclass(frozen=True)
class Enum(Kind):
    choices: tuple[str, ...] = ()
    case_sensitive: bool = False

    def parse(self, text: str) -> ParseResult[object]:
        return values.parse_enum(text, self.choices, case_sensitive=self.case_sensitive)

    def describe(self) -> str:
        case = ", case-sensitive" if self.case_sensitive else ""
        return "one of " + " / ".join(f"`{c}`" for c in self.choices) + case


@dataclass(frozen=True)
class NumberOrToken(Kind):
    """A number, or one of a few words (`repeat = forever`, `OK_SKEW = ANY`)."""

    tokens: tuple[str, ...] = ()
    number: Kind = field(default_factory=Number)

    def parse(self, text: str) -> ParseResult[object]:
        raw = values.strip_quotes(text)
        for token in self.tokens:
            if raw.lower() == token.lower():
                return Parsed(token)
        parsed = self.number.parse(raw)
        if isinstance(parsed, Invalid) and not values.is_number(raw):
            # Neither a number nor a token: name both; a number that fails (1.5 for an integer,
            # or out of range) keeps the number kind's own message.
            words = " or ".join(f"`{t}`" for t in self.tokens)
            return Invalid(f"`{raw}` is not allowed: write {self.number.describe()}, or {words}", parsed.reason,
                           hint=f"write a number or {words}")
        return parsed

    def describe(self) -> str:
        return self.number.describe() + ", or " + " / ".join(f"`{t}`" for t in self.tokens)


@dataclass(frozen=True)
class VarName(Kind):
    # Today's helm accepts any `updates` value; whitespace only disables spawning, so it warns.
    lenient: bool = False

    def parse(self, text: str) -> ParseResult[object]:
        parsed = values.parse_var_name(text)
        if isinstance(parsed, Invalid) and self.lenient:
            return Invalid(parsed.message, parsed.reason, hint=parsed.hint, warning_only=True)
        return parsed

    def describe(self) -> str:
        return "MOOS variable"


@dataclass(frozen=True)
class FlagKind(Kind):
    def parse(self, text: str) -> ParseResult[object]:
        return values.parse_flag_param(text)

    def describe(self) -> str:
        return "`VAR=value` (macros such as `$[CONTACT]` allowed)"


@dataclass(frozen=True)
class Duration(Kind):
    def parse(self, text: str) -> ParseResult[object]:
        return values.parse_duration(text)

    def describe(self) -> str:
        return "seconds >= 0, or `no-time-limit`"


@dataclass(frozen=True)
class Pair(Kind):
    ordered: bool = False
    allowed: NumberRange | None = None
    what: str = "min,max"

    def parse(self, text: str) -> ParseResult[object]:
        return values.parse_number_pair(text, ordered=self.ordered, allowed=self.allowed, what=self.what)

    def describe(self) -> str:
        order = " (first <= second)" if self.ordered else ""
        return f"`{self.what}`{order}"


@dataclass(frozen=True)
class Custom(Kind):
    parser: Callable[[str], ParseResult[object]] = field(default=lambda text: Parsed(text))
    what: str = "string"

    def parse(self, text: str) -> ParseResult[object]:
        return self.parser(text)

    def describe(self) -> str:
        return self.what


@dataclass(frozen=True)
class OneOf(Kind):
    """The first alternative that parses; the error of the first alternative otherwise."""

    options: tuple[Kind, ...] = ()

    def parse(self, text: str) -> ParseResult[object]:
        first: Invalid | None = None
        for option in self.options:
            parsed = option.parse(text)
            if not isinstance(parsed, Invalid):
                return parsed
            first = first or parsed
        return first or Invalid("missing value", "text")

    def describe(self) -> str:
        return ", or ".join(option.describe() for option in self.options)


def _special_words(words: Sequence[str], text: str) -> bool:
    return values.strip_quotes(text).lower() in {w.lower() for w in words}


@dataclass(frozen=True)
class PointKind(Kind):
    specials: tuple[str, ...] = ()

    def parse(self, text: str) -> ParseResult[object]:
        if _special_words(self.specials, text):
            return Parsed(values.strip_quotes(text).lower())
        return geometry.parse_point(text)

    def describe(self) -> str:
        extra = "".join(f", or `{s}`" for s in self.specials)
        return f"point `x,y` or `x=..,y=..`{extra}"


@dataclass(frozen=True)
class SegListKind(Kind):
    specials: tuple[str, ...] = ()

    def parse(self, text: str) -> ParseResult[object]:
        if _special_words(self.specials, text):
            return Parsed(values.strip_quotes(text).lower())
        return geometry.parse_seglist(text)

    def describe(self) -> str:
        return "seglist `x,y:x,y:...`, `pts={...}` or `format=lawnmower,...`"


@dataclass(frozen=True)
class PolygonKind(Kind):
    convex: bool = True

    def parse(self, text: str) -> ParseResult[object]:
        return geometry.parse_polygon(text, require_convex=self.convex)

    def describe(self) -> str:
        return ("convex polygon" if self.convex else "polygon") + " `x,y:x,y:...`, `pts={...}`, `format=radial,...` or `format=ellipse,...`"


@dataclass(frozen=True)
class Templating(Kind):
    """`templating` (`ivpc.ir.values.parse_templating`, which the .bhv parser uses for every type)."""

    def parse(self, text: str) -> ParseResult[object]:
        return values.parse_templating(text)

    def describe(self) -> str:
        return "`clone` / `spawn` / `disallow`, case-sensitive"


@dataclass(frozen=True)
class FileRef(Kind):
    """A file path, resolved against the mission's directory by the app rules."""

    def describe(self) -> str:
        return "file path"
