"""Value kinds of the parameter schemas: one object per kind of value, each with `parse` and `describe`.

A kind wraps the parsers of `ivpc.ir.values` and `ivpc.geometry` and knows how to describe itself
in the parameter reference (docs/behaviors.md). This module, like the schema tables, imports
nothing from the checker, so the runtime may use it to parse `updates` posts.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

from ivpc import geometry
from ivpc.ir import condition, values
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

    def helm(self) -> str:
        """What today's helm does with values of this kind: what it refuses (an error, MALCONFIG),
        what it clips or ignores (a warning); empty for kinds not read by the helm."""
        return ""


@dataclass(frozen=True)
class Text(Kind):
    what: str = "string"
    rule: str = ""

    def describe(self) -> str:
        return self.what

    def helm(self) -> str:
        return self.rule


@dataclass(frozen=True)
class ConditionText(Kind):
    """A logic condition; parsed and checked by the logic rules, not here."""

    def describe(self) -> str:
        return "logic condition"

    def helm(self) -> str:
        return "refuses a condition that does not parse (the P1xx rules); `,` is read as `=`"


@dataclass(frozen=True)
class Number(Kind):
    allowed: NumberRange | None = None
    # True when the tool clips an out-of-range value instead of rejecting it.
    clipped: bool = False
    unit: str = ""
    # The app reads the value with C's atof (`tool` names it): a text that is no number is read
    # as the number it starts with (0 when none), silently; a warning that says so.
    atof_by: str = ""

    def parse(self, text: str) -> ParseResult[object]:
        number = values.parse_number(text)
        if isinstance(number, Invalid) and self.atof_by and values.strip_quotes(text):
            read = values.atof(values.strip_quotes(text))
            if self.allowed is not None and self.clipped:
                low, high = self.allowed.low, self.allowed.high
                read = max(read, low) if low is not None else read
                read = min(read, high) if high is not None else read
            return Invalid(f"{number.message}: {self.atof_by} reads it as {read:g}", number.reason, hint=number.hint,
                           warning_only=True, value=read)
        if isinstance(number, Invalid) or self.allowed is None:
            return number
        problem = values.check_range(number.value, self.allowed, values.strip_quotes(text))
        if problem is None:
            return number
        if self.clipped:
            low, high = self.allowed.low, self.allowed.high
            clipped = max(number.value, low) if low is not None else number.value
            clipped = min(clipped, high) if high is not None else clipped
            return Invalid(problem.message + " (the value is clipped into range)", "range", hint=problem.hint,
                           warning_only=True, value=clipped)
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
class MoosBool(Kind):
    """A boolean read with MOOS's `GetConfigurationParam(name, bool&)`: true for `true` (any case)
    or a number > 0, false for anything else, silently. Anything but true/false or a number is
    read as false: a warning that says so."""

    app: str = "the app"

    def parse(self, text: str) -> ParseResult[object]:
        raw = values.strip_quotes(text)
        if raw.lower() == "true":
            return Parsed(True)
        if raw.lower() == "false":
            return Parsed(False)
        if raw and values.moos_is_numeric(raw):
            return Parsed(values.atof(raw) > 0)
        return Invalid(f"{self.app} reads `{raw}` as false: a MOOS boolean is true only for `true` or a number > 0",
                       "bool", hint="write true or false", warning_only=True, value=False)

    def describe(self) -> str:
        return "true/false (or a number: > 0 is true)"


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
    # What the tool does with any other value, when it runs anyway (a warning then, not an error).
    otherwise: str | None = None

    def parse(self, text: str) -> ParseResult[object]:
        raw = values.strip_quotes(text)
        for token in self.tokens:
            if raw.lower() == token.lower():
                return Parsed(token)
        parsed = self.number.parse(raw)
        if isinstance(parsed, Invalid) and not values.is_number_literal(raw):
            # Neither a number nor a token: name both; a number that fails (1.5 for an integer,
            # or out of range) keeps the number kind's own message.
            words = " or ".join(f"`{t}`" for t in self.tokens)
            then = f": {self.otherwise}" if self.otherwise else ""
            return Invalid(f"`{raw}` is not allowed: write {self.number.describe()}, or {words}{then}", parsed.reason,
                           hint=f"write a number or {words}", warning_only=self.otherwise is not None)
        if isinstance(parsed, Invalid) and self.otherwise:
            return Invalid(f"{parsed.message}: {self.otherwise}", parsed.reason, hint=parsed.hint, warning_only=True)
        return parsed

    def describe(self) -> str:
        return self.number.describe() + ", or " + " / ".join(f"`{t}`" for t in self.tokens)


@dataclass(frozen=True)
class VarName(Kind):
    """A MOOS variable name of an app parameter (behaviors use HelmText)."""

    def parse(self, text: str) -> ParseResult[object]:
        return values.parse_var_name(text)

    def describe(self) -> str:
        return "MOOS variable"


@dataclass(frozen=True)
class Duration(Kind):
    def parse(self, text: str) -> ParseResult[object]:
        return values.parse_duration(text)

    def describe(self) -> str:
        return "seconds >= 0, or `no-time-limit`"

    def helm(self) -> str:
        return ("refuses text that is not a plain number, and numbers < 0 other than exactly `-1` (no limit); "
                "`no-time-limit` is case-sensitive")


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


def _special_words(words: Sequence[str], text: str) -> bool:
    return values.strip_quotes(text).lower() in {w.lower() for w in words}


@dataclass(frozen=True)
class PointKind(Kind):
    """A point as lib_geometry's string2Point reads it; `specials` are keywords (any case)."""

    specials: tuple[str, ...] = ()

    def parse(self, text: str) -> ParseResult[object]:
        if _special_words(self.specials, text):
            return Parsed(values.strip_quotes(text).lower())
        return geometry.parse_point(text)

    def describe(self) -> str:
        extra = "".join(f", or `{s}`" for s in self.specials)
        return f"point `x,y` or `x=..,y=..`{extra}"

    def helm(self) -> str:
        return ("refuses a value that is not `x,y`, `x:y` or `x=..,y=..` (fields it does not know are ignored, "
                "with a warning)")


@dataclass(frozen=True)
class SegListKind(Kind):
    """Waypoints: a seglist, or (as BHV_Waypoint does) any polygon string, whose vertices become the
    waypoints; `specials` are keywords (any case)."""

    specials: tuple[str, ...] = ()

    def parse(self, text: str) -> ParseResult[object]:
        if _special_words(self.specials, text):
            return Parsed(values.strip_quotes(text).lower())
        seglist = geometry.parse_seglist(text)
        if not isinstance(seglist, Invalid) or seglist.warning_only:
            return seglist
        polygon = geometry.parse_polygon(text, require_convex=False)
        if isinstance(polygon, Invalid):
            return seglist
        return Parsed(geometry.XYSegList(vertices=polygon.value.vertices, properties=polygon.value.properties))

    def describe(self) -> str:
        extra = "".join(f", or `{s}`" for s in self.specials)
        return (f"seglist `x,y:x,y:...`, `pts={{...}}`, `format=lawnmower,...`, `format=bowtie,...`, `zigzag: ...` or "
                f"a polygon string{extra}")

    def helm(self) -> str:
        return "refuses a value that is neither a seglist nor a polygon with at least one vertex"


@dataclass(frozen=True)
class PolygonKind(Kind):
    convex: bool = True

    def parse(self, text: str) -> ParseResult[object]:
        return geometry.parse_polygon(text, require_convex=self.convex)

    def describe(self) -> str:
        return (("convex polygon" if self.convex else "polygon") + " `x,y:x,y:...`, `pts={...}`, `format=radial,...`, "
                "`format=ellipse,...`, `format=oval,...`, `format=wedge,...`, `format=rangewedge,...` or `pylon: ...`")

    def helm(self) -> str:
        return "refuses fewer than 3 vertices" + (" and a polygon that is not convex" if self.convex else "")


@dataclass(frozen=True)
class Templating(Kind):
    """`templating` (`ivpc.ir.values.parse_templating`, which the .bhv parser uses for every type)."""

    def parse(self, text: str) -> ParseResult[object]:
        return values.parse_templating(text)

    def describe(self) -> str:
        return "`clone` / `spawn` / `disallow`, case-sensitive"

    def helm(self) -> str:
        return "ignores any other value (templating stays off: a warning, P066)"


@dataclass(frozen=True)
class FileRef(Kind):
    """A file path, resolved against the mission's directory by the app rules."""

    def describe(self) -> str:
        return "file path"


# ---------------------------------------------------------------------------------------------
# Behavior parameters as today's helm reads them
#
# Each kind below follows one way the `setParam` code of today's behaviors (ivp/src/lib_behaviors*/,
# lib_helmivp) reads a value, as checked against the real pHelmIvP's verdicts in
# shared/helm-accept: `parse` refuses exactly what the helm refuses (an error: the helm goes
# MALCONFIG), returns `Parsed(value, note)` for what it accepts but not as written (a number it
# clips, a word it reads as 0, a keyword it ignores; `value` is what the helm then uses), and
# `helm()` says all of that in words for the parameter reference.


class _Ignored:
    """The value of a line today's helm accepts and then ignores (`ipf_type = bogus`)."""

    def __repr__(self) -> str:
        return "IGNORED"


IGNORED = _Ignored()


def _note(message: str, reason: str, hint: str | None = None, *, value: object) -> Invalid:
    """A line the helm accepts but not as written: a warning, with the value the helm uses."""
    return Invalid(message, reason, hint=hint, warning_only=True, value=value)


def _num_text(x: float) -> str:
    return str(int(x)) if float(x).is_integer() and abs(x) < 1e15 else repr(x)


def _outside(allowed: NumberRange) -> str:
    """The values outside `allowed`, in words: `< 0`, `<= 0`, `< 1 or > 99`."""
    parts = []
    if allowed.low is not None:
        parts.append(f"{'<' if allowed.low_inclusive else '<='} {_num_text(allowed.low)}")
    if allowed.high is not None:
        parts.append(f"{'>' if allowed.high_inclusive else '>='} {_num_text(allowed.high)}")
    return " or ".join(parts)


def _clamp(value: float, allowed: NumberRange) -> float:
    if allowed.low is not None and value < allowed.low:
        return allowed.low
    if allowed.high is not None and value > allowed.high:
        return allowed.high
    return value


def _not_a_number(raw: str, what: str = "a number") -> Invalid:
    if not raw:
        return Invalid(f"missing value: {what} is required", "number", hint="give a number, e.g. 10")
    elsewhere = values.parse_number(raw)  # a number to other readers: an exponent, or quotes
    if isinstance(elsewhere, Parsed):
        return Invalid(f"`{raw}` is not a number today's helm reads: it takes plain decimals only (no exponent, "
                       f"no quotes)", "number", hint=f"write {_num_text(elsewhere.value)}")
    return Invalid(f"`{raw}` is not a number", "number", hint="write a plain number such as 2.5 (no unit)")


@dataclass(frozen=True)
class HelmNumber(Kind):
    """A number read by a behavior's `setParam`.

    `reads`: "isnumber" (the helm's `isNumber`: plain decimals, no exponent; other text is
    refused) or "atof" (any text, read by C `atof`: `abc` is 0, `5m` is 5; a warning when it is
    not a number). `allowed`: values outside are refused. `clip`: values outside are clipped into
    it (a warning). `integer`: the helm keeps the whole part (`atoi`). `words`: keywords taken
    instead of a number, returned as written in `words` (case-insensitive unless `words_case`).
    """

    allowed: NumberRange | None = None
    clip: NumberRange | None = None
    reads: str = "isnumber"
    integer: bool = False
    words: tuple[str, ...] = ()
    words_case: bool = False
    unit: str = ""

    def _word(self, raw: str) -> str | None:
        for word in self.words:
            if raw == word or (not self.words_case and raw.lower() == word.lower()):
                return word
        return None

    def parse(self, text: str) -> ParseResult[object]:
        raw = condition.helm_trim(text)
        word = self._word(raw)
        if word is not None:
            return Parsed(word)
        plain = condition.is_number(raw)
        if self.reads == "isnumber" and not plain:
            return _not_a_number(raw, "an integer" if self.integer else "a number")
        value: float = condition.atof(raw)
        why = "" if plain else f"`{raw}` is not a number: today's helm reads it as {_num_text(value)}"
        reason = "number"
        if self.integer and value != values.c_atoi(raw):
            whole = values.c_atoi(raw)
            why = why or f"`{raw}` is not a whole number: today's helm uses {whole}"
            reason = "number" if not plain else "integer"
            value = float(whole)
        if self.allowed is not None and not self.allowed.contains(value):
            both = self.allowed.low is not None and self.allowed.high is not None
            hint = f"use a value {'in ' if both else ''}{self.allowed.describe()}"
            if not plain:
                return Invalid(f"`{raw}` is not a number: today's helm reads it as {_num_text(value)}, which is out "
                               f"of range (allowed {self.allowed.describe()})", "number", hint=hint)
            return Invalid(f"{raw} is out of range: allowed {self.allowed.describe()}", "range", hint=hint)
        used: float | int = int(value) if self.integer else value
        if self.clip is not None and not self.clip.contains(value):
            clipped = _clamp(value, self.clip)
            return _note(f"{raw} is outside {self.clip.describe()}: today's helm clips it to {_num_text(clipped)}",
                         "range", hint=f"write {_num_text(clipped)}", value=int(clipped) if self.integer else clipped)
        if why:
            return _note(why, reason, hint="write a plain number", value=used)
        return Parsed(used)

    def describe(self) -> str:
        base = "integer" if self.integer else "number"
        bounds = self.allowed or self.clip
        unit = f" ({self.unit})" if self.unit else ""
        words = "".join(f", or `{w}`" for w in self.words)
        return f"{base}{_range_words(bounds)}{unit}{words}"

    def helm(self) -> str:
        parts = []
        if self.reads == "isnumber":
            parts.append("refuses text that is not a plain number (no exponent)")
        else:
            parts.append("reads any text with C atof (`abc` is 0: a warning)")
        if self.integer:
            parts.append("uses the whole part")
        if self.allowed is not None:
            parts.append(f"refuses {_outside(self.allowed)}")
        if self.clip is not None:
            parts.append(f"clips {_outside(self.clip)} into {self.clip.describe()} (a warning)")
        if self.words:
            case = "case-sensitive" if self.words_case else "any case"
            parts.append(f"takes {' / '.join(f'`{w}`' for w in self.words)} ({case})")
        return "; ".join(parts)


@dataclass(frozen=True)
class HelmBool(Kind):
    """A boolean read by a behavior's `setParam`.

    `mode`: "setbool" (`setBooleanOnString`: true/false, on/off, yes/no, any case, and `toggle`,
    which flips the current value; anything else, `1` included, is refused), "truefalse" (only
    true/false, any case), "lenient" (`setBooleanOnString` whose answer the behavior ignores: a bad
    token is accepted and changes nothing) or "true-only" (`perpetual`: anything but `true` reads
    as false). `toggle` parses as the string "toggle".
    """

    mode: str = "setbool"

    def parse(self, text: str) -> ParseResult[object]:
        raw = condition.helm_trim(text)
        low = raw.lower()
        if self.mode == "true-only":
            if low in ("true", "false"):
                return Parsed(low == "true")
            return _note(f"`{raw}` is not true/false: today's helm reads anything but `true` as false",
                         "bool", hint="write true or false", value=False)
        if low in ("true", "false"):
            return Parsed(low == "true")
        if self.mode != "truefalse":
            if low in values.TRUE_TOKENS:
                return Parsed(True)
            if low in values.FALSE_TOKENS:
                return Parsed(False)
            if low == "toggle":
                return _note("`toggle` flips the current value: legal, but the file does not say "
                             "which value it means", "bool", hint="write true or false", value="toggle")
        allowed = "true/false" if self.mode == "truefalse" else "true/false (also on/off, yes/no)"
        suggestion = values.closest(low, ("true", "false"))
        hint = f"did you mean `{suggestion}`?" if suggestion else "write true or false"
        if self.mode == "lenient":
            return _note(f"`{raw}` is not a boolean: today's helm ignores the line and keeps the "
                         f"current value", "bool", hint=hint, value=IGNORED)
        return Invalid(f"`{raw}` is not a boolean: today's helm takes {allowed}", "bool", hint=hint)

    def describe(self) -> str:
        if self.mode in ("truefalse", "true-only"):
            return "true/false"
        return "boolean (true/false, on/off, yes/no, toggle)"

    def helm(self) -> str:
        return {
            "setbool": "refuses anything but true/false, on/off, yes/no, toggle (any case; `1` is refused)",
            "truefalse": "refuses anything but true/false (any case)",
            "lenient": "ignores a value that is not a boolean (a warning)",
            "true-only": "reads anything but `true` (any case) as false (a warning)",
        }[self.mode]


@dataclass(frozen=True)
class HelmText(Kind):
    """A string (a variable name, a suffix, a contact name) read by a behavior's `setParam`.

    `empty`: "refuse", "ok", "warn" (accepted, but `warn_why` says what it does) or "crash" (the
    helm aborts, `crash_why`). `white`: "refuse" (`strContainsWhite`), "ok" or "warn" (accepted,
    `white_why`). `words`: keywords with a meaning (`silent`), any case.
    """

    what: str = "string"
    empty: str = "refuse"
    white: str = "refuse"
    warn_why: str = ""
    white_why: str = "no MOOS app can name such a variable as written"
    crash_why: str = ""
    words: tuple[str, ...] = ()

    def parse(self, text: str) -> ParseResult[object]:
        raw = condition.helm_trim(text)
        if not raw:
            if self.empty == "refuse":
                return Invalid(f"missing value: today's helm refuses an empty {self.what}", "text",
                               hint=f"give a {self.what}")
            if self.empty == "crash":
                return Invalid(f"missing value: {self.crash_why}", "text", hint=f"give a {self.what} or drop the line")
            if self.empty == "warn":
                return _note(f"empty {self.what}: {self.warn_why}", "text", hint=f"give a {self.what}", value="")
            return Parsed("")
        for word in self.words:
            if raw.lower() == word.lower():
                return Parsed(word)
        if any(c in " \t" for c in raw):
            if self.white == "refuse":
                return Invalid(f"`{raw}` contains a space: today's helm refuses a {self.what} with white space", "var",
                               hint="write one word without spaces, e.g. " + raw.replace(" ", "_"))
            if self.white == "warn":
                return _note(f"`{raw}` contains a space: {self.white_why}", "var",
                             hint="write one word without spaces, e.g. " + raw.replace(" ", "_"), value=raw)
        return Parsed(raw)

    def describe(self) -> str:
        words = "".join(f", or `{w}`" for w in self.words)
        return f"{self.what}{words}"

    def helm(self) -> str:
        parts = []
        if self.empty == "refuse":
            parts.append("refuses an empty value")
        elif self.empty == "crash":
            parts.append(f"an empty value: {self.crash_why} (an error)")
        elif self.empty == "warn":
            parts.append(f"accepts an empty value ({self.warn_why}: a warning)")
        else:
            parts.append("accepts an empty value")
        if self.white == "refuse":
            parts.append("refuses white space")
        elif self.white == "warn":
            parts.append(f"accepts white space ({self.white_why}: a warning)")
        else:
            parts.append("accepts any text")
        return "; ".join(parts)


@dataclass(frozen=True)
class HelmEnum(Kind):
    """One of a few words. `unknown`: "refuse" (MALCONFIG) or "ignore" (the helm accepts the line
    and keeps its current value: a warning)."""

    choices: tuple[str, ...] = ()
    case_sensitive: bool = False
    unknown: str = "refuse"

    def parse(self, text: str) -> ParseResult[object]:
        raw = condition.helm_trim(text)
        parsed = values.parse_enum(raw, self.choices, case_sensitive=self.case_sensitive)
        if not isinstance(parsed, Invalid):
            return parsed
        if self.unknown == "ignore":
            return _note(f"`{raw}` is not one of {', '.join(self.choices)}: today's helm ignores "
                         f"the line and keeps the current value", "enum", hint=parsed.hint, value=IGNORED)
        return Invalid(f"`{raw}` is not one of: {', '.join(self.choices)}" + (" (case-sensitive)" if
                       self.case_sensitive else ""), "enum", hint=parsed.hint)

    def describe(self) -> str:
        case = ", case-sensitive" if self.case_sensitive else ""
        return "one of " + " / ".join(f"`{c}`" for c in self.choices) + case

    def helm(self) -> str:
        case = "case-sensitive" if self.case_sensitive else "any case"
        if self.unknown == "refuse":
            return f"refuses other words ({case})"
        return f"ignores other words ({case}; a warning)"


# The events a contact flag (`cnflag`) may be tagged with besides a range (IvPContactBehavior).
CONTACT_FLAG_EVENTS = ("@cpa", "@os_passed_cn_port", "@os_passed_cn_star", "@os_passed_cn", "@cn_passed_os_port",
                       "@cn_passed_os_star", "@cn_passed_os", "@os_crossed_cn", "@cn_crossed_os")


def condition_problem(text: str) -> str | None:
    """Why a logic condition does not parse as the helm's LogicCondition reads it, else None."""
    from ivpc.grammar.logic import parse_condition  # the grammar reads conditions; imported late

    parsed, diags = parse_condition(text)
    if parsed.root is not None:
        return None
    return next((d.message for d in diags if d.severity.name == "ERROR"), "it does not parse")


def _contact_tag_problem(raw: str) -> str | None:
    for prefix in ("@<", "@>", "<", ">"):
        if raw.startswith(prefix):
            rng = raw[len(prefix):].split(" ", 1)[0]
            if condition.is_number(rng) and condition.atof(rng) >= 0:
                return None
            return f"the range `{rng}` after `{prefix}` is not a number >= 0"
    if any(raw.startswith(event) for event in CONTACT_FLAG_EVENTS):
        return None
    return "a contact flag starts with a range tag (`<50`, `>50`, `@<50`, `@>50`) or an event (`@cpa`, ...)"


def parse_helm_flag(text: str, *, contact: bool = False) -> ParseResult[object]:
    """A flag value as `addFlagOnString` reads it (see HelmFlag); `clearall` parses as None."""
    raw = condition.helm_trim(text)
    if raw == "clearall":
        return Parsed(None)
    hint = "write the variable, `=`, then the value, e.g. `RETURN = true`"
    if contact:
        problem = _contact_tag_problem(raw)
        if problem is not None:
            return Invalid(f"`{raw}`: {problem}", "flag", hint="e.g. `cnflag = @cpa CPA_REACHED=true`")
    body = raw
    if "[if]" in body:
        body, _, clause = body.rpartition("[if]")
        if clause.strip():
            problem = condition_problem(clause.strip())
            if problem is not None:
                return Invalid(f"the `[if]` condition `{clause.strip()}` does not parse: {problem}", "flag",
                               hint="write a condition such as `[if] DEPLOY = true`")
    body = body.strip()
    if body[:1] in ("@", "<", ">"):
        body = body.partition(" ")[2].strip()
    if body[:1] == "#":
        body = body[1:].partition(" ")[2].strip()
    var, eq, value = body.partition("=")
    var, value = var.strip(), value.strip()
    if not eq:
        if "," in body:
            left, _, right = body.partition(",")
            return Invalid(f"`{raw}` is not `VAR=value`: today's helm refuses the comma form of the 2009 manual",
                           "flag", hint=f"write `{left.strip()} = {right.strip()}`")
        return Invalid(f"`{raw}` is not a `VAR=value` pair" if raw else "missing value: a `VAR=value` pair is required",
                       "flag", hint=hint)
    if not var or not value:
        side = "variable" if not var else "value"
        return Invalid(f"`{raw}` has an empty {side}", "flag", hint=hint)
    flag = values.Flag(var, values.strip_quotes(value))
    if any(c in " \t" for c in var):
        return _note(f"the flag variable `{var}` contains a space: the helm posts it, but no MOOS app "
                     f"can name it as written", "flag", hint="write one word, e.g. " + var.replace(" ", "_"), value=flag)
    return Parsed(flag)


@dataclass(frozen=True)
class HelmFlag(Kind):
    """A flag (`endflag = VAR=value`), as `addFlagOnString` reads it: `clearall`, or an optional post
    tag (`@cpa`, `<50`...) and `#dest` tag, then `VAR=value` with both sides non-empty, then an
    optional `[if] condition` that must parse. `contact`: the behavior's `cnflag`, whose tag is
    required (a range `<N`/`>N`/`@<N`/`@>N` or an event such as `@cpa`)."""

    contact: bool = False

    def parse(self, text: str) -> ParseResult[object]:
        return parse_helm_flag(text, contact=self.contact)

    def describe(self) -> str:
        if self.contact:
            return "`<tag> VAR=value` (tag `@cpa`, `<range`, `>range`, `@os_passed_cn`, ...)"
        return "`VAR=value` (macros such as `$[CONTACT]` allowed; `[if] condition` allowed)"

    def helm(self) -> str:
        extra = "refuses a missing or unknown tag; " if self.contact else ""
        return (f"{extra}refuses a missing `=`, an empty variable or value, and an `[if]` condition that does not "
                f"parse; `clearall` empties the list")


@dataclass(frozen=True)
class HelmCustom(Kind):
    """A value with its own parser (a list, a pair, a pattern); `rule` says what the helm does."""

    parser: Callable[[str], ParseResult[object]] = field(default=lambda text: Parsed(text))
    what: str = "string"
    rule: str = ""

    def parse(self, text: str) -> ParseResult[object]:
        return self.parser(text)

    def describe(self) -> str:
        return self.what

    def helm(self) -> str:
        return self.rule


# ---------------------------------------------------------------------------------------------
# Parsers of single behavior parameters (each the reading of one `setParam` branch)


def _words(text: str) -> str:
    return condition.helm_trim(text)


def parse_decay(text: str) -> ParseResult[object]:
    """Contact `decay = start,end`: two plain numbers with 0 <= start <= end (one number alone is
    refused: the helm needs the comma)."""
    raw = _words(text)
    start, comma, end = (p.strip() for p in raw.partition(","))
    if not comma or not (condition.is_number(start) and condition.is_number(end)):
        return Invalid(f"`{raw}` is not `start,end` with two numbers", "pair", hint="write e.g. `decay = 15,30`")
    a, b = condition.atof(start), condition.atof(end)
    if a < 0 or a > b:
        why = "the start is negative" if a < 0 else f"the start ({start}) is after the end ({end})"
        return Invalid(f"`{raw}`: {why}", "order", hint="write `start,end` with 0 <= start <= end")
    return Parsed((a, b))


def parse_duration_reset(text: str) -> ParseResult[object]:
    """`duration_reset = VAR=value`: the variable must not be empty; the value may be."""
    raw = _words(text)
    var, _, value = (p.strip() for p in raw.partition("="))
    if not var:
        return Invalid(f"`{raw}` has no variable before `=`" if raw else "missing value: `VAR=value` is required",
                       "flag", hint="write e.g. `duration_reset = RESTART=true`")
    return Parsed(values.Flag(var, value))


def parse_end_speed(text: str) -> ParseResult[object]:
    """Waypoint `end_spd = slow_dist=D1,stop_dist=D2`: both given, slow_dist > 0, 0 <= stop_dist <=
    slow_dist."""
    got: dict[str, float] = {}
    for part in values.helm_split(_words(text), ","):
        key, _, value = (p.strip() for p in part.partition("="))
        if key not in ("slow_dist", "stop_dist") or not condition.is_number(value):
            return Invalid(f"`{part.strip()}` in `{_words(text)}` is not `slow_dist=D` or `stop_dist=D`", "list",
                           hint="write `end_spd = slow_dist=20,stop_dist=5`")
        got[key] = condition.atof(value)
    slow, stop = got.get("slow_dist", -1.0), got.get("stop_dist", -1.0)
    if slow <= 0 or stop < 0 or stop > slow:
        return Invalid(f"`{_words(text)}` needs slow_dist > 0 and 0 <= stop_dist <= slow_dist", "list",
                       hint="write `end_spd = slow_dist=20,stop_dist=5`")
    return Parsed((slow, stop))


def parse_acomms_mark(text: str) -> ParseResult[object]:
    """PeriodicSurface `acomms_mark_variable = VAR,interval,max_time`: a one-word variable, then
    interval > 0 and max_time >= interval."""
    raw = _words(text)
    var, _, rest = (p.strip() for p in raw.partition(","))
    interval, _, max_time = (p.strip() for p in rest.partition(","))
    hint = "write e.g. `acomms_mark_variable = ACOMMS_RECEIVED, 300, 600`"
    if not var or any(c in " \t" for c in var):
        return Invalid(f"`{raw}` has no one-word variable first", "list", hint=hint)
    if not (condition.is_number(interval) and condition.is_number(max_time)):
        return Invalid(f"`{raw}` is not `VAR, interval, max_time` with numbers", "list", hint=hint)
    a, b = condition.atof(interval), condition.atof(max_time)
    if a <= 0 or b < a:
        return Invalid(f"`{raw}`: the interval must be > 0 and max_time at least the interval", "range", hint=hint)
    return Parsed((var, a, b))


def parse_hint_list(text: str) -> ParseResult[object]:
    """`visual_hints` read by a HintHolder (BHV_Waypoint): every `key=value` must be good: a key
    containing `color` takes a colour, any other key a plain number >= 0."""
    from ivpc.ir.colors import is_color

    pairs = []
    for part in values.helm_split(_words(text), ","):
        key, _, value = (p.strip() for p in part.partition("="))
        key = key.lower()
        good = is_color(value) if "color" in key else (condition.is_number(value) and condition.atof(value) >= 0)
        if not good:
            wanted = "a colour" if "color" in key else "a number >= 0"
            return Invalid(f"`{part.strip()}` in `{_words(text)}`: `{value}` is not {wanted}", "list",
                           hint="e.g. `visual_hints = vertex_color=yellow, vertex_size=3`")
        pairs.append((key, value))
    return Parsed(tuple(pairs))


def loose_hints(accepted: dict[str, str]) -> Callable[[str], ParseResult[object]]:
    """`visual_hints` read hint by hint, ignoring what the behavior does not know (Loiter, OpRegion,
    StationKeep): `accepted` maps each known key to "color", "number", "nonneg" or "any"."""
    from ivpc.ir.colors import is_color

    checks: dict[str, Callable[[str], bool]] = {
        "color": is_color,
        "number": condition.is_number,
        "nonneg": lambda v: condition.is_number(v) and condition.atof(v) >= 0,
        "any": lambda v: True,
    }

    def parse(text: str) -> ParseResult[object]:
        pairs: list[tuple[str, str]] = []
        ignored: list[str] = []
        for part in values.helm_split_quoted(_words(text), ","):
            key, _, value = (p.strip() for p in part.partition("="))
            check = checks.get(accepted.get(key.lower(), ""))
            if check is None or not check(value):
                ignored.append(part.strip())
            else:
                pairs.append((key.lower(), value))
        if ignored:
            return _note(f"today's helm ignores {', '.join(f'`{i}`' for i in ignored)}: known hints "
                         f"are {', '.join(sorted(accepted))}", "list",
                         hint="fix or drop the hints the behavior does not know", value=tuple(pairs))
        return Parsed(tuple(pairs))

    return parse


def parse_bearing_lines(text: str) -> ParseResult[object]:
    """Contact `bearing_lines = white:0, green:0.65, ...` (or `info:range` / `info:relevance`):
    always accepted; components that are not `colour:number` are ignored, and so is every colour
    after the first bad component."""
    from ivpc.ir.colors import is_color

    colours: list[tuple[str, float]] = []
    ignored: list[str] = []
    valid = True
    for part in values.helm_split(_words(text), ","):
        left, _, right = (p.strip() for p in part.partition(":"))
        if left.lower() == "info" and right in ("range", "relevance"):
            continue
        if is_color(left.lower()) and condition.is_number(right) and valid:
            colours.append((left.lower(), condition.atof(right)))
        else:
            valid = False
            ignored.append(part.strip())
    if ignored:
        return _note(f"today's helm ignores {', '.join(f'`{i}`' for i in ignored)} (and every "
                     f"colour after the first bad one)", "list",
                     hint="write `colour:threshold` pairs, e.g. `white:0, red:1.0`", value=tuple(colours))
    return Parsed(tuple(colours))


def parse_center_assign(text: str) -> ParseResult[object]:
    """Loiter `center_assign`: any text is accepted; the helm moves the centre for
    `present_position`, `x=..,y=..` (either part) or `x,y` with plain numbers, and ignores the rest."""
    raw = _words(text)
    low = raw.lower()
    if low == "present_position":
        return Parsed("present_position")
    if "=" in low:
        got = {}
        for part in values.helm_split(low, ","):
            key, _, value = (p.strip() for p in part.partition("="))
            if key in ("x", "y") and condition.is_number(value):
                got[key] = condition.atof(value)
        if got:
            return Parsed(got)
    else:
        parts = values.helm_split(low, ",")
        if len(parts) == 2 and all(condition.is_number(p) for p in parts):
            return Parsed({"x": condition.atof(parts[0]), "y": condition.atof(parts[1])})
    return _note(f"`{raw}` is not `x,y`, `x=..,y=..` or `present_position`: today's helm accepts "
                 f"the line and leaves the centre where it is", "point",
                 hint="write e.g. `center_assign = 20,-60`", value=IGNORED)


def axis_assign(axis: str) -> Callable[[str], ParseResult[object]]:
    """Loiter `xcenter_assign` / `ycenter_assign`: any text; a plain number moves that coordinate
    of the centre, anything else is ignored."""

    def parse(text: str) -> ParseResult[object]:
        raw = _words(text)
        if condition.is_number(raw):
            return Parsed({axis: condition.atof(raw)})
        return _note(f"`{raw}` is not a number: today's helm accepts the line and leaves the "
                     f"centre where it is", "number", hint="write a plain number", value=IGNORED)

    return parse
