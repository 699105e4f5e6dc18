"""Typed parsers for the values of behavior and app parameters, shared by the checker and the runtime.

Every parser takes the raw value string (already trimmed of the `name =` part) and returns
`Parsed(value)` or `Invalid(message, hint, reason)`; none raises. The checker turns an `Invalid`
into a diagnostic whose code depends on `reason`; the runtime's helm posts the same `message` in a
BHV_WARNING when an `updates` post carries a bad value, so both say the same thing.

Facts implemented (see shared/notes/seed-behaviors.md §2 and upstream-parsing.md §3.5):
- `parse_number` takes plain decimal/scientific literals (app parameters); a missing or
  non-numeric value is rejected, not read as 0 (seed L3608-3647). Behavior parameters are read as
  today's helm reads them (`isNumber`: no exponent; C `atof`) by the kinds of ivpc.schemas.kinds;
- booleans are the helm's `setBooleanOnString` tokens: true/on/yes and false/off/no, any case;
- `duration`, `nostarve`, `post_mapping` and GoToDepth's depth list follow today's IvPBehavior
  and BHV_GoToDepth (`duration` is a plain number >= 0, exactly `-1` or `no-time-limit`).
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Generic, TypeVar

T = TypeVar("T")
T_co = TypeVar("T_co", covariant=True)


@dataclass(frozen=True)
class Parsed(Generic[T_co]):
    """A value that parsed and passed its checks (covariant: a `Parsed[int]` is a `Parsed[object]`)."""

    value: T_co


@dataclass(frozen=True)
class Invalid:
    """Why a value was rejected.

    `reason` is a stable tag ("number", "range", "enum", "nonconvex", ...) that the checker maps to
    a diagnostic code; `message` says what is wrong and what is allowed; `hint` says how to fix it.
    `warning_only` marks values today's tools accept but read differently from what the user
    probably meant (for example `perpetual = yes`, which the helm reads as false).
    """

    message: str
    reason: str
    hint: str | None = None
    warning_only: bool = False
    # With `warning_only`: the value the tool uses instead (a clipped number, a boolean read as
    # false); None when it keeps its default or uses the text as written.
    value: object = None


ParseResult = Parsed[T] | Invalid


# ---------------------------------------------------------------------------------------------
# Numbers and ranges

_NUMBER_RE = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")


def strip_quotes(text: str) -> str:
    """Drop one pair of enclosing double quotes ("..."), which MOOS values may carry."""
    text = text.strip()
    if len(text) >= 2 and text[0] == text[-1] == '"':
        return text[1:-1].strip()
    return text


# The number tests, one each, named by whose rule they follow (tests/test_architecture.py fails if
# another module defines one):
#
# * `is_number_literal`: a whole decimal or scientific literal (`-2.5`, `1e3`), the form the
#   schemas require of a numeric parameter;
# * `helm_is_number`: MOOS-IvP's `isNumber` (MBUtils), used by the helm and the IvP apps: after
#   trimming blanks, an optional `+`, any number of `-`, then digits with at most one `.` (no
#   exponent); what makes a condition literal, an initialize value or a flag value a double;
# * `moos_is_numeric`: MOOS core's `MOOSIsNumeric`: every character, once trimmed, is a digit or
#   one of `.eE-+` (so `1e` and `+-` pass), used by `GetConfigurationParam`'s booleans;
# * `atof`: C's `atof`, the number the text starts with (0 when none).

HELM_BLANKS = " \t\r\n"
_HELM_NUMBER_RE = re.compile(r"\+?-*(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)")
# The exponent matters only where a text is not `helm_is_number` (every condition use checks that first).
_ATOF_RE = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
_MOOS_NUMERIC = frozenset("1234567890.eE-+")


def is_number_literal(text: str) -> bool:
    """A whole decimal or scientific literal, surrounding whitespace aside."""
    return bool(_NUMBER_RE.match(text.strip()))


def helm_is_number(text: str) -> bool:
    """MOOS-IvP's `isNumber`, as the helm applies it (trimming blanks first)."""
    return _HELM_NUMBER_RE.fullmatch(text.strip(HELM_BLANKS)) is not None


def moos_is_numeric(text: str) -> bool:
    """MOOS's `MOOSIsNumeric`: every character, once trimmed, a digit or one of `.eE-+`."""
    return all(ch in _MOOS_NUMERIC for ch in text.strip())


def atof(text: str) -> float:
    """C `atof`: the longest numeric prefix after leading blanks, else 0.0 (so `--5` reads as 0)."""
    match = _ATOF_RE.match(text.lstrip(HELM_BLANKS + "\v\f"))
    return float(match.group(0)) if match else 0.0


def parse_number(text: str) -> ParseResult[float]:
    raw = strip_quotes(text)
    if not raw:
        return Invalid("missing value: a number is required", "number", hint="give a number, e.g. 10")
    if not _NUMBER_RE.match(raw):
        return Invalid(f"`{raw}` is not a number", "number", hint="write a plain number such as 2.5 or -40")
    value = float(raw)
    if not math.isfinite(value):
        return Invalid(f"`{raw}` is not a finite number", "number")
    return Parsed(value)


def parse_integer(text: str) -> ParseResult[int]:
    raw = strip_quotes(text)
    number = parse_number(raw)
    if isinstance(number, Invalid):
        return Invalid(number.message.replace("a number", "an integer"), "integer", hint="give a whole number, e.g. 3")
    if not float(number.value).is_integer():
        return Invalid(f"`{raw}` is not a whole number", "integer", hint=f"use {math.floor(number.value)} or {math.ceil(number.value)}")
    return Parsed(int(number.value))


# ---------------------------------------------------------------------------------------------
# Numbers as today's helm reads them: `isNumber` and C `atof` (ivpc.ir.condition, shared with the
# condition evaluator), `atoi` here.


def helm_split(text: str, sep: str) -> list[str]:
    """The helm's `parseString`: split on `sep`; an empty text gives no parts and a trailing
    separator no empty last part (`a:` is one part, `a::b` three)."""
    parts = text.split(sep)
    if parts[-1] == "":
        parts.pop()
    return parts


def helm_split_quoted(text: str, sep: str) -> list[str]:
    """The helm's `parseStringQ`: as `helm_split`, but `sep` inside double quotes does not split."""
    parts = split_quoted(text, sep)
    if parts[-1] == "":
        parts.pop()
    return parts


def c_atoi(text: str) -> int:
    """C `atoi`: the leading integer after white space, 0 when there is none (`2.7` is 2)."""
    match = re.match(r"[+-]?[0-9]+", text.lstrip(" \t\r\n\v\f"))
    return int(match.group(0)) if match else 0


@dataclass(frozen=True)
class NumberRange:
    """An interval a number must lie in; `None` bounds are open-ended."""

    low: float | None = None
    high: float | None = None
    low_inclusive: bool = True
    high_inclusive: bool = True

    def contains(self, value: float) -> bool:
        if self.low is not None and (value < self.low or (value == self.low and not self.low_inclusive)):
            return False
        return not (self.high is not None and (value > self.high or (value == self.high and not self.high_inclusive)))

    def describe(self) -> str:
        if self.low is not None and self.high is not None:
            left = "[" if self.low_inclusive else "("
            right = "]" if self.high_inclusive else ")"
            return f"{left}{_fmt(self.low)}, {_fmt(self.high)}{right}"
        if self.low is not None:
            return f"{'>=' if self.low_inclusive else '>'} {_fmt(self.low)}"
        if self.high is not None:
            return f"{'<=' if self.high_inclusive else '<'} {_fmt(self.high)}"
        return "any number"


def _fmt(x: float) -> str:
    return str(int(x)) if float(x).is_integer() else repr(x)


def check_range(value: float, allowed: NumberRange, shown: str) -> Invalid | None:
    if allowed.contains(value):
        return None
    return Invalid(
        f"{shown} is out of range: allowed {allowed.describe()}",
        "range",
        hint=f"use a value {'in ' if allowed.low is not None and allowed.high is not None else ''}{allowed.describe()}",
    )


def parse_number_in(text: str, allowed: NumberRange) -> ParseResult[float]:
    number = parse_number(text)
    if isinstance(number, Invalid):
        return number
    problem = check_range(number.value, allowed, strip_quotes(text))
    return problem or number


# ---------------------------------------------------------------------------------------------
# Booleans and enums

TRUE_TOKENS = ("true", "on", "yes")
FALSE_TOKENS = ("false", "off", "no")


def parse_bool(text: str) -> ParseResult[bool]:
    """The helm's boolean tokens (`setBooleanOnString`), case-insensitive."""
    raw = strip_quotes(text).lower()
    if raw in TRUE_TOKENS:
        return Parsed(True)
    if raw in FALSE_TOKENS:
        return Parsed(False)
    if raw == "toggle":
        # setBooleanOnString accepts it and flips the current value: legal, but it says nothing
        # about the value the reader of the file should expect.
        return Invalid(
            "`toggle` flips the default value: legal, but the file does not say which value it means",
            "bool",
            hint="write true or false",
            warning_only=True,
        )
    suggestion = closest(raw, ("true", "false"))
    return Invalid(
        f"`{strip_quotes(text)}` is not a boolean: allowed true/false (also on/off, yes/no)",
        "bool",
        hint=f"did you mean `{suggestion}`?" if suggestion else "write true or false",
    )


def parse_enum(text: str, choices: Sequence[str], *, case_sensitive: bool = False) -> ParseResult[str]:
    raw = strip_quotes(text)
    if case_sensitive:
        if raw in choices:
            return Parsed(raw)
    else:
        for choice in choices:
            if raw.lower() == choice.lower():
                return Parsed(choice)
    allowed = ", ".join(choices)
    suggestion = closest(raw, choices, case_sensitive=case_sensitive)
    if case_sensitive and suggestion is None:
        for choice in choices:
            if choice.lower() == raw.lower():
                suggestion = choice
    hint = f"did you mean `{suggestion}`?" if suggestion else f"use one of: {allowed}"
    return Invalid(f"`{raw}` is not one of: {allowed}", "enum", hint=hint)


def closest(word: str, candidates: Sequence[str], *, case_sensitive: bool = False) -> str | None:
    """The most similar candidate (difflib), or None when nothing is close."""
    import difflib

    if not case_sensitive:
        lowered = {c.lower(): c for c in candidates}
        match = difflib.get_close_matches(word.lower(), list(lowered), n=1, cutoff=0.6)
        return lowered[match[0]] if match else None
    match = difflib.get_close_matches(word, list(candidates), n=1, cutoff=0.6)
    return match[0] if match else None


# ---------------------------------------------------------------------------------------------
# MOOS variables, flags and lists

# MOOS variable names are case-sensitive and may be any run of non-blank characters; the helm
# macros `$[NAME]` may appear in them (expanded at post time). We reject the characters that
# would split the value elsewhere: whitespace, `=`, `,`, `#`, `"` and `//`.
_VAR_RE = re.compile(r'^[^\s=,#"]+$')
HELM_MACRO_RE = re.compile(r"\$\[[A-Za-z0-9_]+\]")


def parse_var_name(text: str) -> ParseResult[str]:
    raw = strip_quotes(text)
    if not raw:
        return Invalid("missing MOOS variable name", "var", hint="give a variable name, e.g. RETURN")
    if not _VAR_RE.match(raw) or "//" in raw:
        bad = next((c for c in raw if c.isspace() or c in '=,#"'), "/")
        shown = "a space" if bad.isspace() else f"`{bad}`"
        return Invalid(
            f"`{raw}` is not a MOOS variable name: it contains {shown}",
            "var",
            hint="MOOS variable names are one word without spaces, `=`, `,` or `#`",
        )
    return Parsed(raw)


@dataclass(frozen=True)
class Flag:
    """A `VAR=value` pair posted by a behavior (runflag, endflag, ...) or matched (duration_reset);
    ivpc.schemas.kinds.parse_helm_flag reads flags as today's helm does."""

    var: str
    value: str


def parse_duration(text: str) -> ParseResult[float | None]:
    """`duration` as today's helm reads it: a plain number >= 0 (`isNumber`: no exponent), or
    exactly `no-time-limit` or `-1` for no limit (None). `-1.0` and `NO-TIME-LIMIT` are refused."""
    raw = text.strip(" \t\r\n")
    if raw in ("no-time-limit", "-1"):
        return Parsed(None)
    if not helm_is_number(raw):
        return Invalid(
            f"`{raw}` is not a duration: allowed seconds >= 0 or `no-time-limit`",
            "duration",
            hint="write a number of seconds, or `no-time-limit`",
        )
    seconds = atof(raw)
    if seconds < 0:
        return Invalid(f"duration {raw} is negative: allowed seconds >= 0, `no-time-limit` or `-1`", "range",
                       hint="write a number of seconds >= 0, or `no-time-limit`")
    return Parsed(seconds)


def split_list(text: str, sep: str = ",") -> list[str]:
    return [part.strip() for part in strip_quotes(text).split(sep)]


def split_quoted(text: str, sep: str = ",", *, braces: bool = False) -> list[str]:
    """Split at `sep` except inside double quotes (MOOS-IvP's `parseStringQ`) and, with `braces`,
    inside `{...}`: `a=1, b="x,y"` -> [`a=1`, ` b="x,y"`]. The parts are not trimmed."""
    if '"' not in text and not (braces and "{" in text):
        return text.split(sep)  # nothing quoted (the usual case): the same parts, without the walk
    return [part for _, part in split_quoted_at(text, sep, braces=braces)]


def split_quoted_at(text: str, sep: str = ",", *, braces: bool = False) -> list[tuple[int, str]]:
    """`split_quoted`, each part with its offset in `text`."""
    out: list[tuple[int, str]] = []
    depth = 0
    quoted = False
    start = 0
    for i, ch in enumerate(text):
        if ch == '"':
            quoted = not quoted
        elif braces and not quoted and ch == "{":
            depth += 1
        elif braces and not quoted and ch == "}":
            depth = max(depth - 1, 0)
        elif ch == sep and not quoted and depth == 0:
            out.append((start, text[start:i]))
            start = i + 1
    out.append((start, text[start:]))
    return out


def key_value_fields(text: str) -> dict[str, str]:
    """`a=1, b="x,y"` -> {"a": "1", "b": "\\"x,y\\""}: comma-separated `key=value` parts (commas
    inside quotes kept), keys lower-cased, values trimmed, parts without `=` left out, the last of a
    key set twice winning."""
    fields: dict[str, str] = {}
    for part in split_quoted(text):
        if "=" in part:
            key, value = split_key_value(part)
            fields[key] = value
    return fields


def split_key_value(part: str) -> tuple[str, str]:
    """`key=value` at the first `=`: (key trimmed and lower-cased, value trimmed); no `=`: the
    trimmed, lower-cased part and an empty value (MOOS-IvP's `biteStringX(s, '=')` + `tolower`)."""
    key, _, value = part.partition("=")
    return key.strip().lower(), value.strip()


@dataclass(frozen=True)
class NoStarve:
    variables: tuple[str, ...]
    seconds: float


def parse_nostarve(text: str) -> ParseResult[NoStarve]:
    """`VAR1, ..., VARn, seconds` as today's helm reads it: at least two items, the last read with
    C `atof` and > 0 (seed L3594-3606); the variable names are taken as written."""
    parts = split_list(text)
    if len(parts) < 2:
        return Invalid(f"`{text.strip()}` is not `VAR, ..., seconds`", "list",
                       hint="list the variables, then the allowed staleness in seconds, e.g. `NAV_X, NAV_Y, 5`")
    seconds = atof(parts[-1])
    if seconds <= 0:
        shown = parts[-1] if helm_is_number(parts[-1]) else f"`{parts[-1]}` (read as {_fmt(seconds)})"
        return Invalid(f"staleness {shown} must be > 0 seconds", "range",
                       hint="end the list with a positive number of seconds, e.g. `NAV_X, 5`")
    result = NoStarve(tuple(parts[:-1]), seconds)
    if not helm_is_number(parts[-1]):
        return Invalid(f"`{parts[-1]}` is not a number: today's helm reads it as {_fmt(seconds)}", "list",
                       hint="end the list with a plain number of seconds", warning_only=True, value=result)
    return Parsed(result)


def parse_number_pair(text: str, *, ordered: bool = False, allowed: NumberRange | None = None,
                      what: str = "min,max") -> ParseResult[tuple[float, float]]:
    """Two comma-separated numbers, e.g. `decay = 15,30`. With `ordered`, the first must not
    exceed the second."""
    parts = split_list(text)
    if len(parts) != 2:
        return Invalid(f"`{text.strip()}` is not a pair `{what}`", "pair", hint=f"write two numbers separated by a comma: `{what}`")
    values: list[float] = []
    for part in parts:
        number = parse_number(part)
        if isinstance(number, Invalid):
            return Invalid(f"`{part}` in `{text.strip()}` is not a number", "pair", hint=f"write `{what}` with numbers")
        if allowed is not None:
            problem = check_range(number.value, allowed, part)
            if problem:
                return problem
        values.append(number.value)
    first, second = values
    if ordered and first > second:
        return Invalid(
            f"`{text.strip()}`: the first value ({parts[0]}) is larger than the second ({parts[1]})",
            "order",
            hint=f"write `{parts[1]},{parts[0]}`",
        )
    return Parsed((first, second))


def parse_post_mapping(text: str) -> ParseResult[tuple[str, str]]:
    """`VAR,NEWVAR` (or `VAR,SILENT`): split at the first comma; today's helm refuses white space in
    either part and accepts anything else, an empty mapping included (which maps nothing)."""
    left, _, right = text.strip().partition(",")
    left, right = left.strip(), right.strip()
    if any(c in " \t" for c in left + right):
        return Invalid(f"`{text.strip()}` is not `VAR,NEWVAR`: a variable name contains a space", "list",
                       hint="write the posted variable and its new name: `WPT_STAT,WPT_STAT_A`")
    if not left or not right:
        return Invalid(f"`{text.strip()}` maps nothing: today's helm accepts it and renames no variable", "list",
                       hint="write `VAR,NEWVAR`", warning_only=True, value=(left, right))
    return Parsed((left, right))


@dataclass(frozen=True)
class DepthLevel:
    depth: float
    hold_seconds: float


def parse_depth_levels(text: str) -> ParseResult[tuple[DepthLevel, ...]]:
    """GoToDepth `depth = d,t:d,t:...` as today's helm reads it: every level is `depth` or
    `depth,seconds` with plain numbers >= 0 (a missing hold time means 0; seed L5191-5237). An
    empty value is refused here although the helm accepts it: it then crashes when the behavior
    runs (shared/helm-accept)."""
    raw = text.strip()
    if not raw:
        return Invalid("empty depth list: today's helm accepts it, then crashes when the behavior runs", "list",
                       hint="write `depth,seconds:depth,seconds`, e.g. `15,30:30,30`")
    levels: list[DepthLevel] = []
    for part in helm_split(raw, ":"):
        fields = helm_split(part, ",")
        if not fields:
            return Invalid(f"`{raw}` has an empty depth level", "list", hint="write `depth,seconds:depth,seconds`")
        if len(fields) > 2:
            return Invalid(f"`{part}` is not `depth,seconds`", "list", hint="write `depth,seconds:depth,seconds`")
        if not all(helm_is_number(f) for f in fields):
            return Invalid(f"`{part}` is not `depth,seconds` with numbers", "list",
                           hint="write `depth,seconds:depth,seconds`")
        depth = atof(fields[0])
        hold = atof(fields[1]) if len(fields) == 2 else 0.0
        if depth < 0 or hold < 0:
            return Invalid(f"`{part}`: depth and hold time must be >= 0", "range", hint="use non-negative numbers")
        levels.append(DepthLevel(depth, hold))
    if not levels:
        return Invalid(f"`{raw}` has no depth level: today's helm accepts it, then crashes when the behavior runs",
                       "list", hint="write `depth,seconds:depth,seconds`, e.g. `15,30:30,30`")
    return Parsed(tuple(levels))


def parse_behavior_name(text: str) -> ParseResult[str]:
    """A behavior name: non-empty, made of letters, digits and `_-[]()#@+` (upstream-parsing.md §3.5)."""
    raw = text.strip()
    if not raw:
        return Invalid("missing behavior name", "name", hint="give the behavior a unique name, e.g. waypt_survey")
    bad = [c for c in raw if not (c.isascii() and (c.isalnum() or c in "_-[]()#@+"))]
    if bad:
        shown = "a space" if bad[0].isspace() else f"`{bad[0]}`"
        return Invalid(f"behavior name `{raw}` contains {shown}", "name",
                       hint="use letters, digits and _ - [ ] ( ) # @ + only")
    return Parsed(raw)


def split_updates(text: str) -> ParseResult[tuple[tuple[str, str], ...]]:
    """An `updates` post `param = value # param = value ...` as (name, value) pairs (seed L3495-3545).

    `#` separates pairs (outside double quotes); whitespace around names and values is ignored.
    A component without `=` is an error, since the helm cannot apply it.
    """
    pairs: list[tuple[str, str]] = []
    current: list[str] = []
    quoted = False
    parts: list[str] = []
    for ch in text:
        if ch == '"':
            quoted = not quoted
        if ch == "#" and not quoted:
            parts.append("".join(current))
            current = []
        else:
            current.append(ch)
    parts.append("".join(current))
    for part in parts:
        if not part.strip():
            continue
        name, eq, value = part.partition("=")
        if not eq or not name.strip():
            return Invalid(f"`{part.strip()}` in the update `{text.strip()}` is not `param = value`", "list",
                           hint="separate `param = value` pairs with `#`")
        pairs.append((name.strip(), value.strip()))
    return Parsed(tuple(pairs))


def parse_templating(text: str) -> ParseResult[str]:
    """`templating`: today's helm takes exactly `clone`, `spawn` or `disallow` (case-sensitive) and
    silently ignores anything else, leaving templating off (upstream-parsing.md §3.6); the manual
    spells the default `disallowed`."""
    raw = strip_quotes(text)
    if raw in ("clone", "spawn", "disallow", "disallowed"):
        return Parsed(raw)
    lowered = raw.lower()
    if lowered in ("clone", "spawn"):
        return Invalid(f"`templating = {raw}`: the value is case-sensitive, today's helm ignores `{raw}` and "
                       f"templating stays off", "templating", hint=f"write `{lowered}`", warning_only=True)
    suggestion = closest(raw, ("clone", "spawn", "disallow"))
    return Invalid(f"`templating = {raw}` is ignored by the helm (templating stays off): allowed clone, spawn, "
                   f"disallow", "templating",
                   hint=f"did you mean `{suggestion}`?" if suggestion else "write clone, spawn or disallow",
                   warning_only=True)


@dataclass(frozen=True)
class ShareRoute:
    """One route of a pShare `output` line: `src` is sent as `dest` to `route` (`host:port` or
    `multicast_N`)."""

    src: str
    dest: str
    route: str


def parse_pshare_output(text: str) -> ParseResult[tuple[ShareRoute, ...]]:
    """A pShare `output` value, in either of today's forms (pShare's Share.cpp): a value that
    mentions `route` is the long form `src_name=X, dest_name=Y, route=h:p&h:p` (dest defaults to
    src); any other is the short form `X->Y:h:p & Z:multicast_8 & h:p@freq`, where each `&` part
    is `[dest:]host:port` or `[dest:]multicast_N` (dest defaults to X), optionally `@frequency`.
    A short form without `->` has no route."""
    raw = text.strip()
    if "route" in raw or "Route" in raw:
        fields = key_value_fields(raw)
        src = strip_quotes(fields.get("src_name", ""))
        if not src:
            return Invalid(f"`{raw}` has no `src_name=`", "list", hint="write `src_name=X, dest_name=Y, route=host:port`")
        dest = strip_quotes(fields.get("dest_name", "")) or src
        routes = [r for r in fields.get("route", "").split("&") if r]
        if not routes:
            return Invalid(f"`{raw}` has no `route=`", "list", hint="write `route=host:port` (several joined by `&`)")
        return Parsed(tuple(ShareRoute(src, dest, r) for r in routes))
    src, arrow, rest = raw.partition("->")
    if not src:
        return Invalid(f"`{raw}` does not name the variable to share", "list", hint="write `X->Y:host:port`")
    found: list[ShareRoute] = []
    for whole in (part.strip() for part in rest.split("&")) if arrow else ():
        description = whole.partition("@")[0]
        parts = description.split(":")
        if parts[-1].startswith("multicast_"):
            if len(parts) > 2:
                return Invalid(f"`{whole}` in `{raw}` has too many parts", "list", hint="write `Y:multicast_8`")
            found.append(ShareRoute(src, parts[0] if len(parts) == 2 else src, parts[-1]))
            continue
        if len(parts) not in (2, 3):
            return Invalid(f"`{whole}` in `{raw}` is not `[dest:]host:port`", "list", hint="write `Y:localhost:9301`")
        dest = parts[0] if len(parts) == 3 else src
        found.append(ShareRoute(src, dest, ":".join(parts[-2:])))
    return Parsed(tuple(found))
