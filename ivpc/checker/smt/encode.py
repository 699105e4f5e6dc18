"""The Z3 encoding of logic conditions and mode sets: the checker's copy of the evaluator's meaning.

It must agree with ivpc.ir.evaluate (the runtime's meaning) on every assignment inside the
model space described below; tests/checker/test_z3_encoding.py holds the two equal with
hypothesis. This module imports z3 at its top; only ivpc.checker.smt imports it.

The model of a MOOS variable
----------------------------
Each variable X is a symbolic value with four Z3 constants: a type tag `X#t` (0 unset, 1 double,
2 string), a double `X#d` (never NaN or infinite for an input variable), and the string as the
helm compares it: `X#u`, the string with one enclosing pair of `"` removed, and `X#q`, whether
there was such a pair. The raw string is the term `X#q ? "\"" ++ X#u ++ "\"" : X#u`; a side
constraint (`X#q` false implies `X#u` is not itself enclosed in quotes) makes the pair unique
for every raw string, so the model space is unchanged. Every relation reads only `X#u`: no
`ite` over substrings, which is most of what Z3's string solver spent its time on.
Only the part the tag selects means anything.

Literals are typed as today's helm types them: a `NumLit` is the double `atof(text)` (exactly the
helm's double, so `X = 0.1` compares the same binary value), a `StrLit` is a string constant
(already unquoted), `$(Y)` is Y's symbolic value.

Relations, exactly as the evaluator (upstream-parsing.md §4.2):
* any unset side, or a nested relation, gives false for every operator, `!=` included;
* string/string: both sides unquoted (one enclosing pair of `"`, that is `X#u`); `=`,
  `!=` are string (dis)equality; `< <= > >=` are Z3's lexicographic `str.<`/`str.<=`; `==` is the
  component match below;
* string/double: the unquoted string must be in the regular language of the helm's `isNumber`,
  and its numeric value is what `atof` reads: the string is split into blanks, sign, integer
  digits, `.`, fraction digits and blanks, the digits become integers with `str.to_int`; a second
  sign character makes the value 0, as `atof("--5")` is 0;
* double/double: numeric comparison.

Numbers are exact rationals, not IEEE doubles. This is exact inside the model space: every double
in it is the double nearest to a decimal with at most `max_fraction_digits` fraction digits and
magnitude below `max_magnitude` (a double variable is `k / 10**max_fraction_digits` for an integer
k). With the default bounds (6 digits, 1e9) two different such decimals never round to the same
double and rounding preserves order, so comparing the decimals gives the same answer as comparing
the doubles the helm holds; `0.1` posted as a double and the literal `0.1` are equal, as in C.
Decoding a model, k / 10**digits becomes the nearest Python float. (An earlier version used
Z3's floating-point theory with `fp.to_fp` of the decimal; it was exact too but timed out on
simple queries, so rounding is handled by the bound instead.)

The component match `==` (`strFieldMatch`, upstream-parsing.md §4.3) is encoded with its index
bug: both strings are split on `:` with an `str.indexof` chain, every part is trimmed through a
fresh string constrained to be the part without leading/trailing blanks, and for every pair of
part counts the helm's loop (`j = j + i` inside the inner loop, resume from the advanced j) is
unrolled into an if-then-else tree over part equalities.

Bounds of the model space (both configurable in `Bounds`): a string that is `==`-matched has at
most `max_parts` `:`-parts, and a number (a double, or the reading of a numeric string) has at most
`max_fraction_digits` digits after the point and magnitude below `max_magnitude`. Outside these bounds the encoding says nothing (its side constraints exclude such
values), so "unreachable" means "unreachable by values within the bounds".

Mode sets (`ModeSet::evaluate`, upstream-parsing.md §5.2), exactly as the evaluator: the entries
run in declaration order over a *single-assignment* chain of symbolic values per mode variable;
the first version is the free previous value (any type, any string), each entry's conditions are
encoded over the current versions, and an entry that fires (all conditions, or else value gated by
its modevar conditions) creates a new version holding its constant full value. The final version
is the value after the iteration; it is stale (the previous value) when no entry fires.

Inputs restricted by what writes them: an encoder built with `values` (ivpc.checker.writers)
constrains each input variable, when it is created, to the values its writers can post (unset only
where that is possible); a closed set's strings make relations with literals a case split.

Solving is ivpc.checker.smt.decide's (one `decide` function, bounded by Z3's resource limit).
Models become witness assignments (`dict[str, str | float | None]`, `Encoder.witness`), made
small with the evaluator by ivpc.checker.smt.witness.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from typing import TYPE_CHECKING, Any

import z3

from ivpc.ir.condition import (
    BLANKS,
    And,
    NestedRelation,
    Node,
    Not,
    NumLit,
    Or,
    Relation,
    RelOp,
    StrLit,
    VarOperand,
    atof,
    helm_trim,
    is_number,
    unquote,
)
from ivpc.ir.evaluate import compare as evaluate_compare
from ivpc.ir.modes import ModeEntry

if TYPE_CHECKING:
    from ivpc.checker.writers import ValueSet

UNSET, DOUBLE, STRING = 0, 1, 2

Witness = dict[str, str | float | None]


@dataclass(frozen=True)
class Bounds:
    """Limits of the model space (see the module doc)."""

    max_parts: int = 6
    max_fraction_digits: int = 6
    max_magnitude: int = 10**9
    # Blanks at either end of one `:`-part, for `==` between two variables only.
    max_pad: int = 3


# ---------------------------------------------------------------------------------------------
# Regular languages of the helm's reading functions
# ---------------------------------------------------------------------------------------------


def _char_class(chars: str) -> Any:
    return z3.Union(*[z3.Re(c) for c in chars]) if len(chars) > 1 else z3.Re(chars)


_BLANK = _char_class(BLANKS)
_BLANKS = z3.Star(_BLANK)
_DIGIT = z3.Range("0", "9")
_DIGITS = z3.Star(_DIGIT)
_SIGNS = z3.Concat(z3.Option(z3.Re("+")), z3.Star(z3.Re("-")))
_UNSIGNED = z3.Union(
    z3.Concat(z3.Plus(_DIGIT), z3.Option(z3.Concat(z3.Re("."), _DIGITS))),
    z3.Concat(z3.Re("."), z3.Plus(_DIGIT)),
)
_IS_NUMBER = z3.Concat(_BLANKS, _SIGNS, _UNSIGNED, _BLANKS)
# One raw `:`-part: any string without a colon.
_PART = z3.Star(z3.Intersect(z3.AllChar(z3.ReSort(z3.StringSort())), z3.Complement(z3.Re(":"))))


def _starts_blank(text: Any) -> Any:
    return z3.InRe(z3.SubString(text, 0, 1), _BLANK)


def _ends_blank(text: Any) -> Any:
    return z3.InRe(z3.SubString(text, z3.Length(text) - 1, 1), _BLANK)


def decimal_of(value: float) -> Fraction:
    """The short decimal a double stands for: its shortest repr (0.1 -> 1/10), exactly."""
    if value != value or value in (float("inf"), float("-inf")):
        raise ValueError(f"{value} is outside the model space")
    return Fraction(repr(value)) if "e" not in repr(value) else Fraction(value)


def _num_const(value: float) -> Any:
    q = decimal_of(value)
    return z3.RealVal(q.numerator) / z3.RealVal(q.denominator) if q.denominator != 1 else z3.RealVal(q.numerator)


# ---------------------------------------------------------------------------------------------
# Symbolic values
# ---------------------------------------------------------------------------------------------


@dataclass
class SymValue:
    """A MOOS variable's value at one point: type tag, double and string (see the module doc)."""

    label: str
    tag: Any
    dbl: Any
    # The unquoted string and whether the raw string had an enclosing pair of quotes.
    u: Any
    quoted: Any
    # When set, the string value (if the value is a string) is one of these constants; relations
    # with a literal are then a case split over them, which the solver decides at once.
    finite: tuple[str, ...] | None = None
    # Lazily built views, cached: numeric view, parts.
    _numeric: tuple[Any, Any] | None = None
    _parts: tuple[Any, list[Any]] | None = None
    _raw: dict[str, Any] = field(default_factory=dict)

    @property
    def s(self) -> Any:
        """The raw string, as a term (a witness shows it; relations read `u`)."""
        return z3.If(self.quoted, z3.Concat(_QUOTE, self.u, _QUOTE), self.u)


_QUOTE = z3.StringVal('"')


# Two or more characters, the first and the last `"`. As a regular language, not prefix/suffix
# predicates: Z3's string solver takes a hundred times longer on those next to a finite restriction.
_ENCLOSED = z3.Concat(z3.Re(_QUOTE), z3.Star(z3.AllChar(z3.ReSort(z3.StringSort()))), z3.Re(_QUOTE))


def _enclosed(u: Any) -> Any:
    """`u` has at least two characters and starts and ends with `"` (the helm would unquote it)."""
    return z3.InRe(u, _ENCLOSED)


def _canonical(raw: str) -> tuple[Any, Any]:
    """(quoted, u) of a raw string constant."""
    inner = unquote(raw)
    return z3.BoolVal(inner != raw), z3.StringVal(inner)


def raw_equals(v: SymValue, raw: str) -> Any:
    """`v`'s raw string is `raw` (whatever its tag); built once per value and constant."""
    term = v._raw.get(raw)
    if term is None:
        quoted, inner = _canonical(raw)
        term = v._raw[raw] = z3.And(v.quoted == quoted, v.u == inner)
    return term


@dataclass(frozen=True)
class Const:
    value: str | float


def _side_key(side: SymValue | Const) -> tuple[str, str]:
    """A side as a cache key: a value by its (unique) label, a constant by type and value."""
    if isinstance(side, Const):
        return ("str" if isinstance(side.value, str) else "num", repr(side.value))
    return ("sym", side.label)


Side = SymValue | Const


@dataclass
class EntryTrace:
    """What one mode entry does, as formulas: `fires_value` / `fires_else` (never both)."""

    entry: ModeEntry
    index: int
    conditions: list[Any]
    fires_value: Any
    fires_else: Any
    before: SymValue
    after: SymValue
    # How `after` follows from `before` (in the encoder's constraints unless tracked).
    definition: Any = None


@dataclass
class ModeEncoding:
    final: dict[str, SymValue]
    # Whether the mode variable has a string value after the iteration (assigned or stale string).
    present: dict[str, Any]
    traces: list[EntryTrace] = field(default_factory=list)


class Encoder:
    """Builds formulas plus the side constraints that define the auxiliary constants.

    Every formula returned is meaningful only together with `self.all_constraints`.
    """

    def __init__(
        self,
        bounds: Bounds | None = None,
        *,
        unparsed_is_free: bool = False,
        values: Mapping[str, ValueSet] | None = None,
    ) -> None:
        self.bounds = bounds or Bounds()
        # What each input variable can hold (ivpc.checker.writers); a variable not listed is free.
        self.values: Mapping[str, ValueSet] = values or {}
        # A condition that failed to parse is false for the evaluator (the helm would not start);
        # a checker that must not draw conclusions from it makes it a free Boolean instead.
        self.unparsed_is_free = unparsed_is_free
        self.constraints: list[Any] = []
        # What a numeric string's value is (`_numeric`): kept apart, because Z3's string solver is
        # slow on it even when no value is numeric, and most queries never need it (see `solve`).
        self.numeric_definitions: list[Any] = []
        # The "this string is a number" formula of every numeric view, for `solve`'s first try.
        self.numeric_views: list[Any] = []
        self.inputs: dict[str, SymValue] = {}
        self._fresh = 0
        self._trim_cache: dict[str, Any] = {}
        self._compare_cache: dict[tuple[str, tuple[str, str], tuple[str, str]], Any] = {}
        # One incremental solver per configuration holds the side constraints asserted so far;
        # each query is a push/pop scope on it, so Z3 keeps what it learnt about them
        # (ivpc.checker.smt.decide owns them).
        self.solvers: dict[tuple[int, int, int, bool], tuple[Any, list[int]]] = {}

    @property
    def all_constraints(self) -> list[Any]:
        """Every side constraint: a formula means exactly what the evaluator says together with these."""
        return [*self.constraints, *self.numeric_definitions]

    # -- values --

    def _new(self, label: str) -> SymValue:
        return SymValue(
            label=label,
            tag=z3.Int(f"{label}#t"),
            dbl=z3.Real(f"{label}#d"),
            u=z3.String(f"{label}#u"),
            quoted=z3.Bool(f"{label}#q"),
        )

    def var(self, name: str) -> SymValue:
        """The free input value of MOOS variable `name` (what the helm knows at iteration start)."""
        value = self.inputs.get(name)
        if value is None:
            value = self._new(name)
            self.constraints += [
                value.tag >= UNSET,
                value.tag <= STRING,
                *self._short_decimal(value.dbl, f"{name}#k"),
                z3.Implies(z3.Not(value.quoted), z3.Not(_enclosed(value.u))),
            ]
            self.inputs[name] = value
            allowed = self.values.get(name)
            if allowed is not None:
                self.restrict(value, allowed)
        return value

    def env(self, names: Sequence[str]) -> dict[str, SymValue]:
        return {name: self.var(name) for name in names}

    def _fresh_name(self, hint: str) -> str:
        self._fresh += 1
        return f"{hint}@{self._fresh}"

    def _short_decimal(self, real: Any, label: str) -> list[Any]:
        """`real` is k / 10**digits with |real| < max_magnitude (the model space of doubles)."""
        k = z3.Int(label)
        scale = 10**self.bounds.max_fraction_digits
        bound = self.bounds.max_magnitude * scale
        return [real == z3.ToReal(k) / z3.RealVal(scale), k < bound, k > -bound]

    # -- views of a side --

    def _numeric(self, v: SymValue) -> tuple[Any, Any]:
        """(is a number, its double) for the unquoted string of `v`."""
        if v._numeric is None:
            u = v.u
            base = self._fresh_name(v.label)
            lead, sign, whole, dot, frac, trail = (
                z3.String(f"{base}#num{k}") for k in ("lead", "sign", "int", "dot", "frac", "trail")
            )
            ok = z3.InRe(u, _IS_NUMBER)
            definitions = self.numeric_definitions
            definitions.append(
                z3.Implies(
                    ok,
                    z3.And(
                        u == z3.Concat(lead, sign, whole, dot, frac, trail),
                        z3.InRe(lead, _BLANKS),
                        z3.InRe(sign, _SIGNS),
                        z3.InRe(whole, _DIGITS),
                        z3.Or(dot == z3.StringVal(""), dot == z3.StringVal(".")),
                        z3.InRe(frac, _DIGITS),
                        z3.InRe(trail, _BLANKS),
                        z3.Implies(dot == z3.StringVal(""), frac == z3.StringVal("")),
                        z3.Or(z3.Length(whole) > 0, z3.Length(frac) > 0),
                        z3.Length(frac) <= self.bounds.max_fraction_digits,
                    ),
                )
            )
            whole_value = z3.If(z3.Length(whole) == 0, z3.IntVal(0), z3.StrToInt(whole))
            frac_value = z3.If(z3.Length(frac) == 0, z3.IntVal(0), z3.StrToInt(frac))
            magnitude = z3.ToReal(whole_value)
            for k in range(1, self.bounds.max_fraction_digits + 1):
                magnitude = magnitude + z3.If(
                    z3.Length(frac) == k, z3.ToReal(frac_value) / z3.RealVal(10**k), z3.RealVal(0)
                )
            definitions.append(z3.Implies(ok, magnitude < self.bounds.max_magnitude))
            # C atof: one optional sign; a second sign character stops the conversion at 0.
            value = z3.If(
                z3.Length(sign) >= 2,
                z3.RealVal(0),
                z3.If(sign == z3.StringVal("-"), -magnitude, magnitude),
            )
            number = z3.Real(f"{base}#num")
            definitions.append(z3.Implies(ok, number == value))
            self.numeric_views.append(ok)
            v._numeric = (ok, number)
        return v._numeric

    def _parts(self, v: SymValue) -> tuple[Any, list[Any]]:
        """(number of `:` parts, raw untrimmed parts) of the unquoted string of `v`, as terms.

        An `str.indexof` chain finds the colons, so a concrete string simplifies to constants.
        At most `max_parts` parts (a side constraint, only when `v` is a string).
        """
        if v._parts is None:
            u = v.u
            k_max = self.bounds.max_parts
            colon = z3.StringVal(":")
            # q[i] is the index of the i-th colon (q[0] = -1 stands for "before the start").
            q: list[Any] = [z3.IntVal(-1), z3.IndexOf(u, colon, 0)]
            for i in range(1, k_max):
                q.append(z3.If(q[i] >= 0, z3.IndexOf(u, colon, q[i] + 1), z3.IntVal(-1)))
            self.constraints.append(z3.Implies(v.tag == STRING, q[k_max] < 0))
            count = z3.IntVal(1)
            for i in range(1, k_max):
                count = count + z3.If(q[i] >= 0, 1, 0)
            raw: list[Any] = []
            for i in range(k_max):
                end = z3.If(q[i + 1] >= 0, q[i + 1], z3.Length(u))
                raw.append(z3.SubString(u, q[i] + 1, end - q[i] - 1))
            v._parts = (count, raw)
        return v._parts

    def _trimmed(self, v: SymValue, i: int) -> Any:
        """Raw part i of `v` without its blank ends, as a term (only var-vs-var `==` needs it).

        Blanks are stripped one at a time, at most `max_pad` at each end; a side constraint
        keeps the model inside that bound. A term, not a fresh constant, so that a concrete
        string simplifies to a constant.
        """
        count, raw = self._parts(v)
        term = raw[i]
        for _ in range(self.bounds.max_pad):
            term = z3.If(_starts_blank(term), z3.SubString(term, 1, z3.Length(term) - 1), term)
        for _ in range(self.bounds.max_pad):
            n = z3.Length(term)
            term = z3.If(_ends_blank(term), z3.SubString(term, 0, n - 1), term)
        key = f"{v.label}#trim{i}"
        if key not in self._trim_cache:
            self._trim_cache[key] = term
            self.constraints.append(
                z3.Implies(
                    z3.And(v.tag == STRING, count > i),
                    z3.And(z3.Not(_starts_blank(term)), z3.Not(_ends_blank(term))),
                )
            )
        return term

    # -- relations --

    def _compare_numbers(self, op: RelOp, a: Any, b: Any) -> Any:
        if op in ("=", "=="):
            return a == b
        if op == "!=":
            return a != b
        if op == "<":
            return a < b
        if op == "<=":
            return a <= b
        if op == ">":
            return a > b
        return a >= b

    def _string_term(self, side: Side) -> Any:
        if isinstance(side, Const):
            assert isinstance(side.value, str)
            return z3.StringVal(unquote(side.value))
        return side.u

    def _compare_strings(self, op: RelOp, a: Side, b: Side) -> Any:
        if op == "==":
            return self._component_match(a, b)
        ua, ub = self._string_term(a), self._string_term(b)
        if op == "=":
            return ua == ub
        if op == "!=":
            return ua != ub
        if op == "<":
            return ua < ub
        if op == "<=":
            return ua <= ub
        if op == ">":
            return ub < ua
        return ub <= ua

    def _numeric_of(self, side: Side) -> tuple[Any, Any]:
        """(string side is a number, its double)."""
        if isinstance(side, Const):
            assert isinstance(side.value, str)
            text = unquote(side.value)
            if not is_number(text):
                return z3.BoolVal(False), z3.RealVal(0)
            return z3.BoolVal(True), _num_const(atof(text))
        return self._numeric(side)

    def _double_of(self, side: Side) -> Any:
        if isinstance(side, Const):
            assert isinstance(side.value, float)
            return _num_const(side.value)
        return side.dbl

    @staticmethod
    def _is(side: Side, tag: int) -> Any:
        if isinstance(side, Const):
            is_tag = (tag == STRING) if isinstance(side.value, str) else (tag == DOUBLE)
            return z3.BoolVal(is_tag)
        return side.tag == tag

    def restrict(self, v: SymValue, allowed: ValueSet) -> None:
        """Constrain `v` to the values its variable can hold (see ivpc.checker.writers): unset
        only where that is possible, a string or a double of the start-up type, and one of the
        known constants unless the set is free. A closed set's strings are remembered for case
        splits (`finite`).

        Written as the allowed tags plus, per tag, "this tag implies one of the constants": Z3
        decides that form several times faster than one disjunction of (tag, value) pairs."""
        tags: list[Any] = [v.tag == UNSET] if allowed.unset else []
        for tag, kind in ((STRING, "string"), (DOUBLE, "number")):
            if allowed.kind not in (None, kind):
                continue
            if allowed.free:
                tags.append(v.tag == tag)
            elif tag == STRING and allowed.strings:
                tags.append(v.tag == STRING)
                strings = [raw_equals(v, c) for c in sorted(allowed.strings)]
                self.constraints.append(z3.Implies(v.tag == STRING, z3.Or(*strings)))
            elif tag == DOUBLE and allowed.numbers:
                tags.append(v.tag == DOUBLE)
                if all(self.in_model_space(n) for n in allowed.numbers):
                    numbers = [v.dbl == _num_const(n) for n in sorted(allowed.numbers)]
                    self.constraints.append(z3.Implies(v.tag == DOUBLE, z3.Or(*numbers)))
                # else a constant the encoding cannot hold: any double
        self.constraints.append(z3.Or(*tags) if tags else z3.BoolVal(False))
        if not allowed.free:
            v.finite = tuple(sorted(allowed.strings)) if allowed.kind != "number" else ()

    def in_model_space(self, value: float) -> bool:
        """Whether a double is one the encoding represents exactly (see `Bounds`)."""
        if value != value or value in (float("inf"), float("-inf")):
            return False
        q = decimal_of(value)
        return abs(q) < self.bounds.max_magnitude and (q * 10**self.bounds.max_fraction_digits).denominator == 1

    def restrict_strings(self, v: SymValue, values: Sequence[str]) -> None:
        """Constrain `v`, when it is a string, to one of `values` (and remember it for case splits)."""
        self.constraints.append(z3.Implies(v.tag == STRING, z3.Or(*[raw_equals(v, c) for c in values])))
        v.finite = tuple(dict.fromkeys(values))

    def _finite_compare(self, op: RelOp, a: Side, b: Side) -> Any | None:
        """`a op b` by cases when one side is a finite-valued string and the other a literal.

        Each case is this same encoding applied to two constants and simplified, so the meaning
        is unchanged; only the solver's work is.
        """
        if isinstance(a, SymValue) and a.finite is not None and isinstance(b, Const):
            sym, swap = a, False
        elif isinstance(b, SymValue) and b.finite is not None and isinstance(a, Const):
            sym, swap = b, True
        else:
            return None
        other = a if swap else b
        assert isinstance(other, Const)
        # Two constants: the evaluator's answer is the formula's value (the soundness tests hold
        # both to it), so each case is the constant or nothing.
        string_cases = [
            raw_equals(sym, c)
            for c in sym.finite or ()
            if evaluate_compare(op, *((other.value, c) if swap else (c, other.value)))
        ]
        as_string = z3.And(sym.tag == STRING, z3.Or(*string_cases)) if string_cases else z3.BoolVal(False)
        as_double = z3.And(sym.tag == DOUBLE, self._typed_compare(op, a, b, only_a=DOUBLE if not swap else None,
                                                                 only_b=DOUBLE if swap else None))
        return z3.Or(as_string, as_double)

    def compare(self, op: RelOp, a: Side, b: Side) -> Any:
        """The relation `a op b` over two typed sides, exactly as `ivpc.ir.evaluate.compare`.

        Built once per pair of sides and operator: behaviors and set blocks repeat relations."""
        if isinstance(a, Const) and isinstance(b, Const):
            # Two constants (the cases of a finite-valued variable): the evaluator's answer is the
            # formula's value, and costs nothing to build. The soundness tests hold both to it.
            return z3.BoolVal(evaluate_compare(op, a.value, b.value))
        key = (op, _side_key(a), _side_key(b))
        term = self._compare_cache.get(key)
        if term is None:
            term = self._finite_compare(op, a, b)
            if term is None:
                term = self._typed_compare(op, a, b)
            self._compare_cache[key] = term
        return term

    def _typed_compare(self, op: RelOp, a: Side, b: Side, only_a: int | None = None, only_b: int | None = None) -> Any:
        cases: list[Any] = []
        for tag_a in (STRING, DOUBLE) if only_a is None else (only_a,):
            for tag_b in (STRING, DOUBLE) if only_b is None else (only_b,):
                typed = z3.And(self._is(a, tag_a), self._is(b, tag_b))
                if z3.is_false(z3.simplify(typed)):
                    continue  # a literal's type rules this combination out
                if tag_a == STRING and tag_b == STRING:
                    holds = self._compare_strings(op, a, b)
                elif tag_a == STRING:
                    ok, number = self._numeric_of(a)
                    holds = z3.And(ok, self._compare_numbers(op, number, self._double_of(b)))
                elif tag_b == STRING:
                    ok, number = self._numeric_of(b)
                    holds = z3.And(ok, self._compare_numbers(op, self._double_of(a), number))
                else:
                    holds = self._compare_numbers(op, self._double_of(a), self._double_of(b))
                cases.append(z3.And(typed, holds))
        return z3.Or(*cases) if cases else z3.BoolVal(False)

    def _component_match(self, a: Side, b: Side) -> Any:
        ua, ub = self._string_term(a), self._string_term(b)
        pre = z3.Or(z3.Contains(ua, ub), z3.Contains(ub, ua))
        k_max = self.bounds.max_parts

        # Per side: (part count, "has that count", part i -> ("const", text) | ("sym", value, raw i)).
        def options(side: Side) -> list[tuple[int, Any, list[tuple[str, Any, Any]]]]:
            if isinstance(side, Const):
                assert isinstance(side.value, str)
                parts = [helm_trim(p) for p in unquote(side.value).split(":")]
                return [(len(parts), z3.BoolVal(True), [("const", p, None) for p in parts])]
            count, raw = self._parts(side)
            return [(n, count == n, [("sym", side, raw[i]) for i in range(n)]) for n in range(1, k_max + 1)]

        def equal(x: tuple[str, Any, Any], y: tuple[str, Any, Any], ix: int, iy: int) -> Any:
            """trim(x) == trim(y) for two parts."""
            if x[0] == "const" and y[0] == "const":
                return z3.BoolVal(x[1] == y[1])
            if x[0] == "const" or y[0] == "const":
                text, (_, _, raw) = (x[1], y) if x[0] == "const" else (y[1], x)
                # A trimmed constant: the raw part is blanks ++ text ++ blanks.
                return z3.InRe(raw, z3.Concat(_BLANKS, z3.Re(text), _BLANKS) if text else _BLANKS)
            return self._trimmed(x[1], ix) == self._trimmed(y[1], iy)

        if isinstance(a, Const) != isinstance(b, Const):
            return z3.And(pre, self._match_literal(a, b))
        cases: list[Any] = []
        for na, has_a, parts_a in options(a):
            for nb, has_b, parts_b in options(b):
                short, long = (parts_a, parts_b) if na < nb else (parts_b, parts_a)

                def eq(j: int, i: int, long: list[Any] = long, short: list[Any] = short) -> Any:
                    return equal(long[j], short[i], j, i)

                cases.append(z3.And(has_a, has_b, _quirk_match(len(long), len(short), eq)))
        return z3.And(pre, z3.Or(*cases))

    def _match_literal(self, a: Side, b: Side) -> Any:
        """The part-matching of `==` between a variable and a literal, as one regex membership.

        For every part count n of the variable, each path of the helm's loop that ends in a match
        fixes, for some parts of the variable, "equals literal part c" or "differs from it"; the
        strings with n parts satisfying one path form a regular language. No auxiliary constants.
        """
        var_side, literal = (a, b) if isinstance(b, Const) else (b, a)
        assert isinstance(var_side, SymValue) and isinstance(literal, Const)
        assert isinstance(literal.value, str)
        lit_parts = [helm_trim(p) for p in unquote(literal.value).split(":")]
        var_is_left = var_side is a
        alternatives: list[Any] = []
        for n in range(1, self.bounds.max_parts + 1):
            n_left, n_right = (n, len(lit_parts)) if var_is_left else (len(lit_parts), n)
            var_is_short = (n_left < n_right) == var_is_left  # ties: the right side is short
            if n_left < n_right:
                n_long, n_short = n_right, n_left
            else:
                n_long, n_short = n_left, n_right
            for path in _match_paths(n_long, n_short):
                # part index of the variable -> (must equal, must differ)
                must_equal: dict[int, set[str]] = {}
                must_differ: dict[int, set[str]] = {}
                for j, i, outcome in path:
                    var_index, text = (i, lit_parts[j]) if var_is_short else (j, lit_parts[i])
                    (must_equal if outcome else must_differ).setdefault(var_index, set()).add(text)
                feasible = all(
                    len(eqs) == 1 and not (eqs & must_differ.get(k, set())) for k, eqs in must_equal.items()
                )
                if not feasible:
                    continue
                pieces: list[Any] = []
                for k in range(n):
                    if k > 0:
                        pieces.append(z3.Re(":"))
                    if k in must_equal:
                        pieces.append(_part_equal(next(iter(must_equal[k]))))
                    elif k in must_differ:
                        pieces.append(z3.Intersect(_PART, *[z3.Complement(_part_equal(t)) for t in must_differ[k]]))
                    else:
                        pieces.append(_PART)
                alternatives.append(z3.Concat(*pieces) if len(pieces) > 1 else pieces[0])
        if not alternatives:
            return z3.BoolVal(False)
        language = z3.Union(*alternatives) if len(alternatives) > 1 else alternatives[0]
        return z3.InRe(var_side.u, language)

    # -- conditions --

    def _side(self, name: str, env: Mapping[str, SymValue]) -> SymValue:
        return env[name] if name in env else self.var(name)

    def condition(self, node: Node, env: Mapping[str, SymValue] | None = None) -> Any:
        """The formula of a condition over `env` (variables missing from env are inputs)."""
        env = env or {}
        if isinstance(node, Relation):
            if node.nested_left is not None or isinstance(node.right, NestedRelation):
                return z3.BoolVal(False)
            left = self._side(node.var, env)
            right: Side
            if isinstance(node.right, StrLit):
                right = Const(node.right.value)
            elif isinstance(node.right, NumLit):
                right = Const(float(node.right.value))
            else:
                assert isinstance(node.right, VarOperand)
                right = self._side(node.right.name, env)
            return z3.And(left.tag != UNSET, self._defined(right), self.compare(node.op, left, right))
        if isinstance(node, Not):
            return z3.Not(self.condition(node.child, env))
        if isinstance(node, And):
            return z3.And(self.condition(node.left, env), self.condition(node.right, env))
        assert isinstance(node, Or)
        return z3.Or(self.condition(node.left, env), self.condition(node.right, env))

    @staticmethod
    def _defined(side: Side) -> Any:
        return z3.BoolVal(True) if isinstance(side, Const) else side.tag != UNSET

    def conditions(self, roots: Sequence[Node | None], env: Mapping[str, SymValue] | None = None) -> Any:
        """Several conditions, ANDed; a condition that failed to parse (None) is false."""
        return z3.And(*[self._unparsed() if r is None else self.condition(r, env) for r in roots])

    def _unparsed(self) -> Any:
        return z3.Bool(self._fresh_name("unparsed")) if self.unparsed_is_free else z3.BoolVal(False)

    # -- mode sets --

    def modes(
        self,
        entries: Sequence[ModeEntry],
        env: Mapping[str, SymValue] | None = None,
        *,
        track: bool = False,
    ) -> ModeEncoding:
        """One `ModeSet::evaluate` iteration over the inputs (or `env`), as formulas.

        With `track`, each entry's defining constraint is left out of `self.constraints` and kept
        in its trace (`definition`), so a caller can pass it as a tracked assumption and get the
        entries responsible for an unsat answer.

        A mode variable's previous value is its input, restricted like any input (`values`): when
        that set is closed, every version ranges over finitely many constants, which lets
        relations with literals be decided by cases.
        """
        for var in dict.fromkeys(e.var for e in entries):
            if var in self.values and var not in (env or {}):
                self.var(var)  # the restricted previous values first, before any entry reads them
        current: dict[str, SymValue] = dict(env or {})
        start: dict[str, SymValue] = {}
        fired: dict[str, list[Any]] = {}
        traces: list[EntryTrace] = []
        for index, entry in enumerate(entries):
            before = current.get(entry.var) or self.var(entry.var)
            start.setdefault(entry.var, before)
            current[entry.var] = before
            conds = [self.conditions([c.root], current) for c in entry.conditions]
            all_hold = z3.And(*conds)
            gate = z3.And(*[conds[k] for k in entry.modevar_conditions])
            fires_value = all_hold if entry.full_value else z3.BoolVal(False)
            else_value = entry.full_else_value
            fires_else = z3.And(z3.Not(all_hold), gate) if else_value else z3.BoolVal(False)
            after = self._new(self._fresh_name(entry.var))
            if before.finite is not None:
                produced = [v for v in (entry.full_value, else_value) if v]
                self.restrict_strings(after, [*before.finite, *produced])
            value_q, value_u = _canonical(entry.full_value)
            else_q, else_u = _canonical(else_value or "")
            definition = [
                after.tag == z3.If(z3.Or(fires_value, fires_else), STRING, before.tag),
                after.u == z3.If(fires_value, value_u, z3.If(fires_else, else_u, before.u)),
                after.quoted == z3.If(fires_value, value_q, z3.If(fires_else, else_q, before.quoted)),
                after.dbl == before.dbl,
            ]
            if not track:
                self.constraints += definition
            current[entry.var] = after
            fired.setdefault(entry.var, []).extend([fires_value, fires_else])
            traces.append(
                EntryTrace(entry, index, conds, fires_value, fires_else, before, after, z3.And(*definition))
            )
        final = {var: current[var] for var in start}
        present = {var: z3.Or(*fired[var], start[var].tag == STRING) for var in start}
        return ModeEncoding(final=final, present=present, traces=traces)

    def substitution(self, values: Mapping[str, str | float]) -> list[tuple[Any, Any]]:
        """Pairs for `z3.substitute` that put a concrete assignment in place of the inputs.

        Substituting (rather than asserting equalities) lets Z3's simplifier evaluate the string
        functions on constants, which is how a formula is evaluated under an assignment.
        """
        pairs: list[tuple[Any, Any]] = []
        for name, sym in self.inputs.items():
            value = values.get(name)
            if value is None:
                pairs.append((sym.tag, z3.IntVal(UNSET)))
            elif isinstance(value, str):
                quoted, inner = _canonical(value)
                pairs += [(sym.tag, z3.IntVal(STRING)), (sym.quoted, quoted), (sym.u, inner)]
            else:
                pairs += [(sym.tag, z3.IntVal(DOUBLE)), (sym.dbl, _num_const(float(value)))]
        return pairs

    def assignment(self, values: Mapping[str, str | float]) -> Any:
        """Pin every input variable known to the encoder to `values` (absent = unset)."""
        pins: list[Any] = []
        for name, sym in self.inputs.items():
            value = values.get(name)
            if value is None:
                pins.append(sym.tag == UNSET)
            elif isinstance(value, str):
                pins += [sym.tag == STRING, raw_equals(sym, value)]
            else:
                pins += [sym.tag == DOUBLE, sym.dbl == _num_const(float(value))]
        return z3.And(*pins)

    def witness(self, model: Any) -> Witness:
        """The input assignment of a model: None unset, float, or str."""
        out: Witness = {}
        for name, sym in self.inputs.items():
            tag = model.eval(sym.tag, model_completion=True).as_long()
            if tag == DOUBLE:
                real = model.eval(sym.dbl, model_completion=True)
                out[name] = float(Fraction(real.numerator_as_long(), real.denominator_as_long()))
            elif tag == STRING:
                out[name] = decode_string(model, sym.s)
            else:
                out[name] = None
        return out


def decode_string(model: Any, term: Any) -> str:
    """A string term's value in a model, character by character (Z3's printed form is ambiguous:
    it escapes control characters as `\\u{..}` but not the backslash)."""
    length = model.eval(z3.Length(term), model_completion=True).as_long()
    codes = [
        model.eval(z3.StrToCode(z3.SubString(term, i, 1)), model_completion=True).as_long() for i in range(length)
    ]
    return "".join(chr(c) for c in codes)


def _match_paths(n: int, m: int) -> list[list[tuple[int, int, bool]]]:
    """Every run of the helm's loop (long side n parts, short side m) that ends in a match, as
    the list of comparisons (long index j, short index i, outcome) it makes."""
    found: list[list[tuple[int, int, bool]]] = []

    def outer(j: int, path: list[tuple[int, int, bool]]) -> None:
        if j < n:
            inner(j, 0, path)

    def inner(j: int, i: int, path: list[tuple[int, int, bool]]) -> None:
        j2 = j + i
        if j2 >= n:
            outer(j2 + 1, path)
            return
        if i == m - 1:
            found.append([*path, (j2, i, True)])
        else:
            inner(j2, i + 1, [*path, (j2, i, True)])
        outer(j2 + 1, [*path, (j2, i, False)])

    outer(0, [])
    return found


def _part_equal(text: str) -> Any:
    """The raw parts (no `:`) whose trimmed form is `text` (itself trimmed)."""
    return z3.Concat(_BLANKS, z3.Re(text), _BLANKS) if text else _BLANKS


def _quirk_match(n: int, m: int, eq: Callable[[int, int], Any]) -> Any:
    """The helm's component-match loop for a long side of n parts and a short side of m parts,
    unrolled into an if-then-else tree over `eq(j, i)` = "long part j equals short part i"
    (see ivpc.ir.evaluate.component_match for the loop and its index bug)."""
    memo: dict[tuple[int, int], Any] = {}

    def outer(j: int) -> Any:
        return z3.BoolVal(False) if j >= n else inner(j, 0)

    def inner(j: int, i: int) -> Any:
        key = (j, i)
        if key not in memo:
            j2 = j + i
            if j2 >= n:
                memo[key] = outer(j2 + 1)
            else:
                success = z3.BoolVal(True) if i == m - 1 else inner(j2, i + 1)
                memo[key] = z3.If(eq(j2, i), success, outer(j2 + 1))
        return memo[key]

    return outer(0)
