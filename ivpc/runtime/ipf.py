"""The IvP function string the helm posts as `BHV_IPF`, its packets, and the `.ipp` problem file.

Facts from shared/notes/ipf-format.md (§ numbers below refer to it). The string is

    H,<ctxlen>,<context>,<dim>,<pcs>,<deg>,<pwt>,D,<domain>,G,<g_1>..<g_dim>,F,<pieces...>

A piece is `lo_1,hi_1,...,lo_dim,hi_dim` (an `X` prefix marks an exclusive end) followed by
`deg*dim+1` coefficients: the slopes per index step, then the intercept (§2).

Decoding returns diagnostics instead of raising. Numbers are read digit by digit the way the
upstream decoder accumulates them (§3.3), so a decoded problem reproduces upstream's optimum to
the last bit; `exact_numbers=True` reads them correctly rounded instead.
"""

from __future__ import annotations

import math
import operator
import re
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import numpy.typing as npt

from ivpc.diagnostics import Code, Diagnostic, Related, Severity
from ivpc.ioutil import write_atomic
from ivpc.ir.span import Span
from ivpc.runtime.ivpfunction import DomainVar, IvPDomain, IvPFunction

IPF_MALFORMED = Code(
    "R801",
    Severity.ERROR,
    "malformed IvP function string",
    doc="""\
## What it detects
An IvP function string (`BHV_IPF`, or an `ipf = ` line of a `.ipp` file) that does not follow the
encoding `H,<ctxlen>,<context>,<dim>,<pcs>,<deg>,<pwt>,D,<domain>,G,<grid>,F,<pieces>`: a missing
marker, a field that is not a number, the wrong number of piece fields, or a piece outside the
domain.

## Why it matters
The upstream decoder does not validate: it reads any character as a digit and silently builds a
wrong function, which then steers the vehicle. ivpc refuses the string instead.

## Example
`H,0,,1,2,1,100,D,speed;0;4;21,G,20,F,0,4,0,100.` (two pieces announced, one given).

## Fix
Regenerate the string with the encoder (`ivpc.runtime.ipf.encode_ipf`), or correct the piece
count and fields by hand.
""",
)

IPP_BAD_LINE = Code(
    "R802",
    Severity.ERROR,
    "unreadable line in an IvP problem file",
    doc="""\
## What it detects
A line of a `.ipp` problem file that is not `domain = ...`, `ipf = ...` or `ipfs = ...`, or whose
`domain` does not parse (each variable is `name,low,high,points`, variables separated by `:`).

## Why it matters
Upstream's problem reader discards the whole problem when one line fails; solving the rest would
answer a different question than the file asks.

## Example
`domian = course,0,359,360`

## Fix
Spell the keyword `domain`, `ipf` or `ipfs`; give every domain variable four fields with
low <= high and points >= 1 (points == 1 only when low == high).
""",
)

IPP_SHAPE_MISMATCH = Code(
    "R803",
    Severity.ERROR,
    "IvP function not over the problem domain",
    doc="""\
## What it detects
An `ipf` line of a `.ipp` file whose function domain has another number of variables or other grid
sizes than the file's `domain` line (an error), or the same grid under other variable names (a
warning: the variables are matched by position, as upstream does), or a file with no `domain`
line.

## Why it matters
The problem reader never aligns functions: the solver searches the first function's grid and the
`domain` line only turns indices into values. Functions over different grids give meaningless
sums.

## Example
`domain = course,0,359,360:speed,0,4,21` with `ipf = H,...,D,course;0;359;360,...`

## Fix
Expand every function to the full problem domain before writing it (as the helm's `transDomain`
does), in the same variable order.
""",
)

IPF_EXCLUSIVE_EMPTY = Code(
    "R804",
    Severity.WARNING,
    "IvP piece empty after its exclusive bounds",
    doc="""\
## What it detects
A piece whose interval, after applying its `X` (exclusive) markers, contains no index, such as
`X4,X5` (the open interval (4,5)).

## Why it matters
The piece can never be part of a solution; it usually means the bounds were written by hand with
the marker on the wrong end.

## Example
`...,F,X4,X5,1.,0`

## Fix
Remove the piece or move the `X` marker to the end it was meant for.
""",
)

PACKET_BAD = Code(
    "R805",
    Severity.ERROR,
    "malformed BHV_IPF packet",
    doc="""\
## What it detects
A `BHV_IPF` packet that is not `P,<id>,<total>,<n>,<chunk>` with `1 <= n <= total`.

## Why it matters
A reader cannot tell where the piece of the string belongs; reassembly would produce a corrupt
function.

## Example
`P,waypt^17,2,3,H,0,...` (packet 3 of 2)

## Fix
Post packets made by `ivpc.runtime.ipf.ipf_to_packets` (or the helm); do not edit them.
""",
)

PACKET_BODY_LIMIT = 2000
PACKET_ID_RESERVE = 50


# --------------------------------------------------------------------------------------- numbers


def format_compact(value: float) -> str:
    """`%.5f`, then trailing zeros and a trailing point dropped (pwt and domain bounds, §3.1)."""
    text = f"{value:.5f}"
    if "." in text:
        text = text.rstrip("0").rstrip(".")
    if text in ("-0", ""):
        text = "0"
    return text


def format_coefficient(value: float) -> str:
    """The encoder's own coefficient format (§3.2): 4 decimals rounded half up, `12.` for integers,
    `0.0000` for values that round to zero but are not zero, `0` for zero."""
    sign = ""
    if value < 0:
        sign = "-"
        value = -value
    if value == 0:
        return "0"
    scaled = int(value * 10000 + 0.5)
    digits = str(scaled).rjust(5, "0")
    whole, fraction = digits[:-4], digits[-4:]
    if scaled != 0:
        fraction = fraction.rstrip("0")
    return f"{sign}{whole}.{fraction}"


def accumulate_decimal(text: str) -> float:
    """Read `[-]digits[.digits]` digit by digit like the upstream decoder (§3.3): not correctly
    rounded (`0.3` -> 0.30000000000000004), which is what upstream's optimum was computed with."""
    negative = text.startswith("-")
    body = text[1:] if negative else text
    value = 0.0
    whole, _, fraction = body.partition(".")
    for ch in whole:
        value = 10.0 * value + (ord(ch) - 48)
    factor = 0.1
    for ch in fraction:
        value += (ord(ch) - 48) * factor
        factor /= 10.0
    return -value if negative else value


_DECIMAL = re.compile(r"-?[0-9]+(\.[0-9]*)?|-?\.[0-9]+")
_INTEGER = re.compile(r"[0-9]+")


# --------------------------------------------------------------------------------------- domains


def parse_domain(text: str, *, var_sep: str = ":", field_sep: str = ",") -> IvPDomain | str:
    """`name,low,high,points:...` (or the `;` form of the D field). Returns the domain or an error
    message. Rules of `IvPDomain::addDomain`: unique names, low <= high, points >= 1, and a
    single point only when low == high."""
    variables: list[DomainVar] = []
    for entry in text.split(var_sep):
        fields = [f.strip() for f in entry.split(field_sep)]
        if len(fields) != 4:
            return f"domain variable '{entry}' needs 4 fields (name{field_sep}low{field_sep}high{field_sep}points)"
        name, low_text, high_text, points_text = fields
        try:
            low, high, points = float(low_text), float(high_text), int(points_text)
        except ValueError:
            return f"domain variable '{entry}': low and high must be numbers and points an integer"
        if not name:
            return f"domain variable '{entry}' has no name"
        if any(v.name == name for v in variables):
            return f"domain variable '{name}' appears twice"
        if not (math.isfinite(low) and math.isfinite(high)) or low > high:
            return f"domain variable '{name}': low {low_text} is above high {high_text}"
        if points < 1 or (points == 1 and low != high):
            return f"domain variable '{name}': {points} points (need >= 2, or 1 with low == high)"
        variables.append(DomainVar(name, low, high, points))
    if not variables:
        return "the domain has no variables"
    return IvPDomain(tuple(variables))


def format_domain(domain: IvPDomain, *, var_sep: str = ":", field_sep: str = ",") -> str:
    return var_sep.join(
        field_sep.join((v.name, format_compact(v.low), format_compact(v.high), str(v.points))) for v in domain.vars
    )


# --------------------------------------------------------------------------------------- encode


# The fraction digits of `format_coefficient` for every value of the last four decimals, trailing
# zeros dropped ("12." for an integer): a table lookup instead of string work per coefficient.
_FRACTIONS: tuple[str, ...] = tuple(f"{k:04d}".rstrip("0") for k in range(10000))
# Below this magnitude `value * 10000 + 0.5` fits an int64 exactly as Python's int() reads it.
_VECTOR_LIMIT = 1e14


def format_coefficients(values: npt.NDArray[np.float64]) -> list[str]:
    """`format_coefficient` of every value (flattened, C order), computed for the whole array at
    once: the helm encodes a function every iteration and most of a BHV_IPF string is numbers.
    The rounding is the same float arithmetic, so the texts are the scalar function's. When most
    values repeat (an obstacle function's pieces share their course fits along the speed), each
    distinct value is formatted once."""
    flat = np.asarray(values, dtype=np.float64).ravel()
    if flat.size >= 64:
        numbers = flat.tolist()
        distinct = dict.fromkeys(numbers)  # NaN never repeats as a key: at worst formatted again
        if 2 * len(distinct) <= len(numbers):
            keys = list(distinct)
            text_of = dict(zip(keys, _format_each(np.asarray(keys, dtype=np.float64)), strict=True))
            return [text_of[v] for v in numbers]
    return _format_each(flat)


def _format_each(flat: npt.NDArray[np.float64]) -> list[str]:
    magnitude = np.abs(flat)
    if flat.size == 0 or not bool(np.all(magnitude < _VECTOR_LIMIT)):  # also false for NaN
        return [format_coefficient(v) for v in flat.tolist()]
    scaled = (magnitude * 10000 + 0.5).astype(np.int64)  # truncation toward zero, as int()
    wholes = (scaled // 10000).tolist()
    fractions = (scaled % 10000).tolist()
    table = _FRACTIONS
    texts = [f"{whole}.{table[fraction]}" for whole, fraction in zip(wholes, fractions, strict=True)]
    # The rare cases, fixed up afterwards: a sign, an exact zero, a value that rounds to zero.
    for k in np.flatnonzero(flat < 0).tolist():
        texts[k] = "-" + texts[k]
    for k in np.flatnonzero(scaled == 0).tolist():
        texts[k] = "0" if flat[k] == 0 else ("-0.0000" if flat[k] < 0 else "0.0000")
    return texts


_INTS: list[str] = [str(i) for i in range(1024)]


def _int_texts(numbers: npt.NDArray[np.int64]) -> list[str]:
    """`str` of every (grid index) number, from a table of the small ones."""
    flat = numbers.ravel()
    if flat.size < 2 or int(flat.min()) < 0:
        return list(map(str, flat.tolist()))
    top = int(flat.max())
    if top >= len(_INTS):
        _INTS.extend(str(i) for i in range(len(_INTS), top + 1))
    return list(operator.itemgetter(*flat.tolist())(_INTS))


def encode_ipf(function: IvPFunction, *, context: str | None = None) -> str:
    """The `BHV_IPF` string of a function (§2). The priority weight goes in the header only;
    coefficients are written unweighted, as the helm does."""
    ctx = function.context if context is None else context
    dim = function.domain.size
    grid = function.grid if function.grid is not None else tuple(v.points - 1 for v in function.domain.vars)
    header = [
        "H",
        str(len(ctx.encode("utf-8"))),
        ctx,
        str(dim),
        str(function.pieces),
        str(function.degree),
        format_compact(function.pwt),
        "D",
        format_domain(function.domain, field_sep=";"),
        "G",
        *(str(g) for g in grid),
        "F",
    ]
    pieces = function.pieces
    if pieces == 0:
        return ",".join(header)
    # One row per piece: lo_1,hi_1,...,lo_dim,hi_dim, then the coefficients; joined in one go.
    coefficients = function.coef if function.degree == 1 else function.coef[:, -1:]
    per_piece = coefficients.shape[1]
    bounds = np.empty((pieces, 2 * dim), dtype=np.int64)
    bounds[:, 0::2] = function.lo
    bounds[:, 1::2] = function.hi
    width = 2 * dim + per_piece
    fields: list[str] = [""] * (pieces * width)
    bound_texts = _int_texts(bounds)
    coefficient_texts = format_coefficients(coefficients)
    for j in range(2 * dim):
        fields[j::width] = bound_texts[j :: 2 * dim]
    for j in range(per_piece):
        fields[2 * dim + j :: width] = coefficient_texts[j::per_piece]
    return ",".join(header) + "," + ",".join(fields)


# --------------------------------------------------------------------------------------- decode


@dataclass(frozen=True)
class Decoded:
    function: IvPFunction | None
    diagnostics: list[Diagnostic] = field(default_factory=list)


def decode_ipf(text: str, *, span: Span | None = None, exact_numbers: bool = False) -> Decoded:
    """Decode an IvP function string. `span` locates the string (diagnostics point at it)."""
    diagnostics: list[Diagnostic] = []

    def fail(message: str, hint: str) -> Decoded:
        diagnostics.append(IPF_MALFORMED(message, span, hint=hint))
        return Decoded(None, diagnostics)

    read = (lambda s: float(s)) if exact_numbers else accumulate_decimal
    fields = text.strip().split(",")
    if len(fields) < 7 or fields[0] != "H":
        return fail("an IvP function string starts 'H,<ctxlen>,<context>,<dim>,<pcs>,<deg>,<pwt>'",
                    "check that the whole string was copied (BHV_IPF packets must be reassembled)")
    # The context runs to the next comma (ctxlen is informational, §3.3).
    _, _ctxlen, context, dim_text, pcs_text, deg_text, pwt_text = fields[:7]
    for label, value in (("dimension", dim_text), ("piece count", pcs_text), ("degree", deg_text)):
        if not _INTEGER.fullmatch(value):
            return fail(f"the header's {label} '{value}' is not a non-negative integer",
                        "a context containing a comma breaks the header; remove the comma")
    dim, pieces, degree = int(dim_text), int(pcs_text), int(deg_text)
    if not _DECIMAL.fullmatch(pwt_text) or pwt_text.startswith("-"):
        return fail(f"the priority weight '{pwt_text}' is not a non-negative decimal", "write it like 100 or 12.5")
    pwt = read(pwt_text)
    if degree not in (0, 1):
        return fail(f"degree {degree} is not supported (0 or 1)", "every IvP builder produces degree 1")
    if dim < 1:
        return fail("the function has no dimensions", "dim must equal the number of domain variables")
    rest = fields[7:]
    if len(rest) < 2 or rest[0] != "D":
        return fail("missing 'D,<domain>' after the header", "the domain follows the priority weight")
    domain = parse_domain(rest[1], var_sep=":", field_sep=";")
    if isinstance(domain, str):
        return fail(f"bad domain field '{rest[1]}': {domain}", "write variables as name;low;high;points")
    if domain.size != dim:
        return fail(f"the header says {dim} dimension(s) but the domain has {domain.size}",
                    "dim must equal the number of domain variables")
    rest = rest[2:]
    if len(rest) < dim + 2 or rest[0] != "G" or rest[dim + 1] != "F":
        return fail(f"expected 'G' with {dim} grid value(s) then 'F'", "the grid hints are one integer per dimension")
    grid_fields = rest[1 : dim + 1]
    if not all(_INTEGER.fullmatch(g) for g in grid_fields):
        return fail(f"grid hints {grid_fields} are not integers", "write one non-negative integer per dimension")
    grid = tuple(int(g) for g in grid_fields)
    piece_fields = rest[dim + 2 :]
    if piece_fields == [""]:
        piece_fields = []
    weights_per_piece = degree * dim + 1
    per_piece = 2 * dim + weights_per_piece
    if len(piece_fields) != pieces * per_piece:
        return fail(
            f"{pieces} piece(s) of {per_piece} fields need {pieces * per_piece} fields after 'F', found {len(piece_fields)}",
            "the piece count in the header must match the pieces written",
        )
    lo = np.zeros((pieces, dim), dtype=np.int32)
    hi = np.zeros((pieces, dim), dtype=np.int32)
    raw_lo = np.zeros((pieces, dim), dtype=np.int32)
    raw_hi = np.zeros((pieces, dim), dtype=np.int32)
    coef = np.zeros((pieces, dim + 1), dtype=np.float64)
    keep = np.ones(pieces, dtype=bool)
    had_exclusive = False
    for p in range(pieces):
        chunk = piece_fields[p * per_piece : (p + 1) * per_piece]
        for d in range(dim):
            bounds: list[int] = []
            for which, raw in (("low", chunk[2 * d]), ("high", chunk[2 * d + 1])):
                exclusive = raw.startswith("X")
                digits = raw[1:] if exclusive else raw
                if not _INTEGER.fullmatch(digits):
                    return fail(f"piece {p + 1}: {which} bound '{raw}' of '{domain.vars[d].name}' is not an index",
                                "bounds are grid indices, optionally prefixed by X (exclusive)")
                index = int(digits)
                bounds.append(index)
                if exclusive:
                    had_exclusive = True
                    index = index + 1 if which == "low" else index - 1
                if which == "low":
                    lo[p, d] = index
                else:
                    hi[p, d] = index
            raw_lo[p, d], raw_hi[p, d] = bounds
            points = domain.vars[d].points
            if not (0 <= bounds[0] < points and 0 <= bounds[1] < points):
                return fail(f"piece {p + 1}: interval [{bounds[0]},{bounds[1]}] of '{domain.vars[d].name}' "
                            f"is outside 0..{points - 1}", "indices run from 0 to points-1")
            if lo[p, d] > hi[p, d]:
                keep[p] = False
        numbers = chunk[2 * dim :]
        for raw in numbers:
            if not _DECIMAL.fullmatch(raw):
                return fail(f"piece {p + 1}: coefficient '{raw}' is not a decimal number",
                            "coefficients are written like -2.1235, 12. or 0")
        values = [read(raw) for raw in numbers]
        if degree == 1:
            coef[p, :] = values
        else:
            coef[p, dim] = values[0]
    extra: dict[str, object] = {}
    if not keep.all():
        for dropped in np.flatnonzero(~keep):
            diagnostics.append(IPF_EXCLUSIVE_EMPTY(f"piece {int(dropped) + 1} contains no index after its exclusive bounds",
                                                   span, hint="remove the piece or fix its X markers"))
    if had_exclusive:
        # Upstream's min/max (used to normalize) read the written ends as if inclusive (§4).
        extra["written_lo"] = raw_lo[keep]
        extra["written_hi"] = raw_hi[keep]
    function = IvPFunction(
        domain=domain,
        lo=lo[keep],
        hi=hi[keep],
        coef=coef[keep],
        degree=degree,
        pwt=pwt,
        context=context,
        grid=grid,
        extra=extra,
    )
    return Decoded(function, diagnostics)


# --------------------------------------------------------------------------------------- packets


def ipf_to_packets(ipf: str, packet_id: str) -> list[str]:
    """Cut a string into `BHV_IPF` packets `P,<id>,<total>,<n>,<chunk>` (§1). The body size is
    2000 - (len(id) + 50); the count is len // body + 1, so an exact multiple gets an empty
    last packet, as upstream does."""
    body = PACKET_BODY_LIMIT - (len(packet_id) + PACKET_ID_RESERVE)
    if body < 1:
        raise ValueError(f"packet id of {len(packet_id)} characters leaves no room for a body")
    total = len(ipf) // body + 1
    return [f"P,{packet_id},{total},{n + 1},{ipf[n * body : (n + 1) * body]}" for n in range(total)]


def helm_packet_id(descriptor: str, iteration: int) -> str:
    return f"{descriptor}^{iteration}"


@dataclass
class Demuxer:
    """Reassembles `BHV_IPF` packets by id; packets may arrive in any order and interleaved."""

    _partial: dict[str, dict[int, str]] = field(default_factory=dict)
    _totals: dict[str, int] = field(default_factory=dict)

    def add(self, packet: str, span: Span | None = None) -> tuple[tuple[str, str] | None, list[Diagnostic]]:
        """Add one packet. Returns ((id, string), []) when it completes a string."""
        match = re.match(r"P,([^,]*),([0-9]+),([0-9]+),", packet)
        if match is None:
            return None, [PACKET_BAD(f"'{packet[:40]}' is not 'P,<id>,<total>,<n>,<chunk>'", span,
                                     hint="post packets made by the encoder, unmodified")]
        packet_id, total, number = match.group(1), int(match.group(2)), int(match.group(3))
        if not 1 <= number <= total:
            return None, [PACKET_BAD(f"packet {number} of {total} for '{packet_id}'", span,
                                     hint="packet numbers run from 1 to the total")]
        if self._totals.setdefault(packet_id, total) != total:
            return None, [PACKET_BAD(f"packets of '{packet_id}' disagree on the total ({self._totals[packet_id]} "
                                     f"and {total})", span, hint="do not mix packets of different strings")]
        parts = self._partial.setdefault(packet_id, {})
        parts[number] = packet[match.end() :]
        if len(parts) < total:
            return None, []
        text = "".join(parts[n] for n in range(1, total + 1))
        del self._partial[packet_id]
        del self._totals[packet_id]
        return (packet_id, text), []

    def pending(self) -> list[str]:
        return sorted(self._partial)


def packets_to_ipfs(packets: Iterable[str]) -> tuple[list[tuple[str, str]], list[Diagnostic]]:
    demuxer = Demuxer()
    done: list[tuple[str, str]] = []
    diagnostics: list[Diagnostic] = []
    for packet in packets:
        result, found = demuxer.add(packet)
        diagnostics.extend(found)
        if result is not None:
            done.append(result)
    return done, diagnostics


# --------------------------------------------------------------------------------------- .ipp


@dataclass(frozen=True)
class IppProblem:
    """A problem file: the value domain and the functions in file order (not yet weighted)."""

    domain: IvPDomain
    functions: list[IvPFunction]
    spans: list[Span]  # the `ipf` line of each function


@dataclass(frozen=True)
class IppRead:
    problem: IppProblem | None
    diagnostics: list[Diagnostic]


def parse_ipp(text: str, file: str = "<ipp>", *, exact_numbers: bool = False) -> IppRead:
    """Read a `.ipp` problem (§4). Any failing line fails the problem, as upstream does."""
    diagnostics: list[Diagnostic] = []
    domain: IvPDomain | None = None
    domain_span: Span | None = None
    functions: list[IvPFunction] = []
    spans: list[Span] = []
    for number, raw_line in enumerate(text.split("\n"), start=1):
        line = raw_line.strip()
        if not line or line.startswith("#"):
            continue
        cut = line.split("//", 1)[0].split("#", 1)[0].strip()
        if not cut:
            continue
        col = raw_line.find(line[:1]) + 1
        span = Span(file=file, line=number, col=col, end_line=number, end_col=col + len(cut))
        left, eq, right = cut.partition("=")
        key, value = left.strip(), right.strip()
        if not eq:
            diagnostics.append(IPP_BAD_LINE(f"line is not 'key = value': '{cut[:60]}'", span,
                                            hint="use 'domain = ...' or 'ipf = ...'"))
            continue
        if key == "domain":
            parsed = parse_domain(value)
            if isinstance(parsed, str):
                diagnostics.append(IPP_BAD_LINE(f"bad domain: {parsed}", span,
                                                hint="write variables as name,low,high,points separated by ':'"))
            else:
                domain, domain_span = parsed, span
        elif key == "ipf":
            if not value:
                diagnostics.append(IPP_BAD_LINE("empty 'ipf' line", span, hint="give an IvP function string"))
                continue
            decoded = decode_ipf(value, span=span, exact_numbers=exact_numbers)
            diagnostics.extend(decoded.diagnostics)
            if decoded.function is not None:
                functions.append(decoded.function)
                spans.append(span)
        elif key == "ipfs":
            continue  # accepted and ignored upstream
        else:
            from difflib import get_close_matches

            near = get_close_matches(key, ["domain", "ipf", "ipfs"], n=1)
            hint = f"did you mean '{near[0]}'?" if near else "the keywords are domain, ipf and ipfs"
            diagnostics.append(IPP_BAD_LINE(f"unknown keyword '{key}'", span, hint=hint))
    if domain is None:
        diagnostics.append(IPP_SHAPE_MISMATCH("the problem has no 'domain' line", Span(file=file, line=1),
                                              hint="add e.g. 'domain = course,0,359,360:speed,0,4,21'"))
    else:
        for fn, span in zip(functions, spans, strict=True):
            related = () if domain_span is None else (Related(span=domain_span, message="the problem domain"),)
            same_grid = fn.domain.size == domain.size and all(
                a.points == b.points for a, b in zip(fn.domain.vars, domain.vars, strict=True)
            )
            shape = ", ".join(f"{v.name}[{v.points}]" for v in fn.domain.vars)
            want = ", ".join(f"{v.name}[{v.points}]" for v in domain.vars)
            if not same_grid:
                diagnostics.append(IPP_SHAPE_MISMATCH(
                    f"function over ({shape}) in a problem over ({want})", span,
                    hint="expand every function to the full problem domain, in the domain's variable order",
                    related=related,
                ))
            elif fn.domain.names != domain.names:
                # Upstream solves by position (the domain line only names and scales the result).
                diagnostics.append(IPP_SHAPE_MISMATCH(
                    f"function variables ({shape}) are named differently from the problem domain ({want}); "
                    "they are matched by position", span, severity=Severity.WARNING,
                    hint="use the domain's variable names, in its order", related=related,
                ))
    if any(d.severity is Severity.ERROR for d in diagnostics) or domain is None:
        return IppRead(None, diagnostics)
    return IppRead(IppProblem(domain, functions, spans), diagnostics)


def read_ipp(path: str | Path, *, exact_numbers: bool = False) -> IppRead:
    """Read a `.ipp` file; an unreadable file is a diagnostic too."""
    try:
        text = Path(path).read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        return IppRead(None, [IPP_BAD_LINE(f"cannot read the problem file: {exc.strerror or exc}",
                                           Span(file=str(path), line=1), hint="check the path")])
    return parse_ipp(text, str(path), exact_numbers=exact_numbers)


def format_ipp(domain: IvPDomain, functions: Iterable[IvPFunction], *, comment: str | None = None) -> str:
    lines = [f"# {line}" for line in (comment.splitlines() if comment else [])]
    lines.append(f"domain = {format_domain(domain)}")
    lines.extend(f"ipf = {encode_ipf(fn)}" for fn in functions)
    return "\n".join(lines) + "\n"


def write_ipp(path: str | Path, domain: IvPDomain, functions: Iterable[IvPFunction], *,
              comment: str | None = None) -> None:
    write_atomic(str(path), format_ipp(domain, functions, comment=comment))
