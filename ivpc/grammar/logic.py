"""Parse logic conditions exactly as today's helm does (shared/notes/upstream-parsing.md §4.1).

The helm does not use a grammar with precedence: it scans the (normalised) text left to right at
parenthesis depth 0 and splits at the *first* position where an operator matches, trying at each
position ` OR `, ` AND`, `==`, `=`, `!=`, `>=`, `<=`, `>`, `<`. That is why `A = B = C` splits at
the first `=` and the right side `B = C` becomes a nested relation, and why `A = 1 || B = 2` is
accepted: `1 || B` is a legal "variable". A Lark grammar cannot express "split at the leftmost
operator, then re-parse each side" without re-implementing the scanner inside a transformer, so
this module is a small hand-written scanner instead (there is no `logic.lark`); it follows the
steps of the notes one by one, and every step is named after the one it models.

Stages, as the helm runs them:
1. normalise (tabs to spaces, blanks around parentheses, `$ (` back to `$(`, trim);
2. parse: recursively split nodes; an `and`/`or` whose operands are not `( … )` or `!( … )`, or a
   root `==` in a set block, is a "Bad Condition" (only the root's failure counts: a child that
   fails stays a leaf, and the failure surfaces in the syntax check);
3. syntax check: leaves are classified as variables, `$(VAR)`, numbers or literals; failures are
   "Bad Condition Syntax".

Every character of the normalised text remembers its column in the original, so diagnostics and
node spans point at the user's text.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ivpc.diagnostics import Code, Diagnostic, Severity
from ivpc.ir.condition import (
    And,
    Condition,
    NestedRelation,
    Node,
    NumLit,
    Operand,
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
from ivpc.ir.condition import (
    Not as NotNode,
)
from ivpc.ir.span import Span

# ----------------------------------------------------------------------------------------------
# Diagnostic codes (P100-P149: logic conditions)
# ----------------------------------------------------------------------------------------------

P100_UNPARENTHESISED_OPERAND = Code(
    "P100",
    Severity.ERROR,
    "and/or operand not in parentheses",
    doc="""## What it detects
An `and` / `or` whose left or right operand is not wrapped in parentheses, e.g.
`(A = 1) and B = 2` or `(A=1) and (B<2) and (C!=4)`.

## Why it matters
Today's helm prints `Bad Condition` and refuses the behavior or set block: it splits at the first
`and`/`or` and requires both sides to be `( … )` or `!( … )`. There is no precedence.

## Example
`condition = (A=1) and (B<2) and (C!=4)`

## Fix
Parenthesise every operand: `((A=1) and (B<2)) and (C!=4)`.
""",
)

P101_ROOT_DOUBLE_EQUALS = Code(
    "P101",
    Severity.ERROR,
    "`==` at the top of a set-block condition",
    doc="""## What it detects
A set-block condition line whose top-level operator is `==`, e.g. `MODE == ACTIVE` inside
`set MODE = SURVEYING { … }`.

## Why it matters
The helm parses set-block lines with `==` disallowed at the root and aborts with `Bad Condition`
(`Problem with line …`). A nested `==`, as in `(MODE == A) or (X = 1)`, is accepted.

## Example
```
set MODE = SURVEYING {
  MODE == ACTIVE
}
```

## Fix
Use `MODE = ACTIVE` (the parent condition is an exact match of the full parent mode string).
""",
)

P102_NOT_A_RELATION = Code(
    "P102",
    Severity.ERROR,
    "condition is not a relation",
    doc="""## What it detects
A condition (or an operand of `and`/`or`/`!( )`) that contains no relational operator at
parenthesis depth 0: an empty condition, a lone name such as `DEPLOY`, `(A=1) && (B=2)`.

## Why it matters
The helm prints `Bad Condition Syntax` and refuses the condition. `&&`, `||` and `!X` are not
part of the language.

## Example
`condition = (DEPLOY = true) && (RETURN = false)`

## Fix
Write a relation `VAR op VALUE`; combine with `and` / `or` between parenthesised operands:
`(DEPLOY = true) and (RETURN = false)`.
""",
)

P103_BAD_VARIABLE = Code(
    "P103",
    Severity.ERROR,
    "invalid variable name on the left of a relation",
    doc="""## What it detects
A left side that is not a legal variable name: empty, containing one of `" > < = ! ( )`, or the
word `and` / `or`. Typical causes: `!DEPLOY = true`, `A = 1 and B = 2` read wrongly.

## Why it matters
The helm prints `Bad Condition Syntax` and refuses the condition.

## Example
`condition = !DEPLOY = true`

## Fix
Negate with `!( … )`: `!(DEPLOY = true)`, or use `!=`.
""",
)

P104_BAD_VALUE = Code(
    "P104",
    Severity.ERROR,
    "invalid value on the right of a relation",
    doc="""## What it detects
A right side that is neither `$(VAR)`, a number nor a literal: empty, containing one of
`" > < = ! ( )` other than one enclosing pair of quotes, or a bare `and` / `or`.

## Why it matters
The helm prints `Bad Condition Syntax` and refuses the condition. Quotes do not protect `=`:
`NAME = "x=y"` is rejected.

## Example
`condition = A = 1 and B = 2` (the right side `1 and B = 2` contains `=`)

## Fix
Parenthesise relations joined by `and`/`or`: `(A = 1) and (B = 2)`; avoid the reserved characters
in values.
""",
)

P105_UNBALANCED_PARENS = Code(
    "P105",
    Severity.ERROR,
    "unbalanced parentheses",
    doc="""## What it detects
A condition whose `(` and `)` do not balance.

## Why it matters
The helm treats such text as a single leaf and rejects it with `Bad Condition Syntax`.

## Example
`condition = ((DEPLOY = true) and (RETURN = false)`

## Fix
Balance the parentheses.
""",
)

P120_NESTED_RIGHT = Code(
    "P120",
    Severity.WARNING,
    "relation on the right side: always false",
    doc="""## What it detects
A relation whose right side is itself a relation, which today's helm accepts: `A = B = C`,
`A = 1 || B = 2`, `A = 1 && B = 2`, and a behavior `condition = A = 1, B = 2` (the helm turns the
comma into `=`).

## Why it matters
The helm splits at the first `=`; the right side then has no value, so the condition is false on
every iteration. A behavior with such a condition never runs; a mode never applies.

## Example
`condition = DEPLOY = true || RETURN = true`

## Fix
Use `(DEPLOY = true) or (RETURN = true)`, or separate `condition =` lines (they are ANDed).
""",
)

P121_NESTED_LEFT = Code(
    "P121",
    Severity.WARNING,
    "relation on the left side: always false",
    doc="""## What it detects
A relation whose left side is itself a condition, such as `(A = 1) = true`.

## Why it matters
The helm accepts it, but the left side has no value, so the relation is always false.

## Example
`condition = (DEPLOY = true) = true`

## Fix
Write the inner condition on its own: `DEPLOY = true`.
""",
)

P122_NUMERIC_VARIABLE = Code(
    "P122",
    Severity.WARNING,
    "number on the left side is read as a variable name",
    doc="""## What it detects
A relation whose left side is a number, e.g. `5 < SPEED`.

## Why it matters
The left side of a relation is always a variable name. `5 < SPEED` compares a variable called `5`
(which nobody posts) with the literal `SPEED`: always false.

## Example
`condition = 5 < NAV_SPEED`

## Fix
Put the variable on the left: `NAV_SPEED > 5`.
""",
)

P123_THREE_PART_MATCH = Code(
    "P123",
    Severity.WARNING,
    "`==` against a value with three or more `:` parts",
    doc="""## What it detects
A `==` (component match) whose literal has three or more `:`-separated parts, e.g.
`MODE == ALPHA:ECHO:SIERRA`.

## Why it matters
Today's helm has an index bug in the component match: when the shorter side has three or more
parts, the third part is compared with the wrong component. `A:B:C == A:B:C` is false. The manual
promises a contiguous-run match, so the condition does not do what the manual says.

## Example
`condition = MODE == ALPHA:ECHO:SIERRA`

## Fix
Match on fewer parts (`MODE == SIERRA`, or `MODE == ECHO:SIERRA`), or use exact equality
`MODE = ALPHA:ECHO:SIERRA`.
""",
)

# ----------------------------------------------------------------------------------------------
# Text with origins
# ----------------------------------------------------------------------------------------------

_FORBIDDEN = set('"><=!()')


@dataclass(frozen=True)
class _Text:
    """A string whose every character remembers its index in the original condition text."""

    chars: str
    origin: tuple[int, ...]

    def __getitem__(self, item: slice) -> _Text:
        return _Text(self.chars[item], self.origin[item])

    def trim(self) -> _Text:
        start, end = 0, len(self.chars)
        while start < end and self.chars[start] in " \t\r\n":
            start += 1
        while end > start and self.chars[end - 1] in " \t\r\n":
            end -= 1
        return self[start:end]

    def start(self, fallback: int) -> int:
        return self.origin[0] if self.origin else fallback

    def end(self, fallback: int) -> int:
        return self.origin[-1] + 1 if self.origin else fallback


def _normalise(text: str) -> _Text:
    """Step 1: tabs become spaces, `(` becomes ` (`, `)` becomes `) `, `$ (` becomes `$(`, trim."""
    chars: list[str] = []
    origin: list[int] = []
    for index, ch in enumerate(text):
        if ch == "\t":
            chars.append(" ")
            origin.append(index)
        elif ch == "(":
            chars += [" ", "("]
            origin += [index, index]
        elif ch == ")":
            chars += [")", " "]
            origin += [index, index]
        else:
            chars.append(ch)
            origin.append(index)
    # `$ (` back to `$(`: drop the space between, left to right, non-overlapping.
    out_chars: list[str] = []
    out_origin: list[int] = []
    k = 0
    while k < len(chars):
        if chars[k] == "$" and k + 2 < len(chars) and chars[k + 1] == " " and chars[k + 2] == "(":
            out_chars += ["$", "("]
            out_origin += [origin[k], origin[k + 2]]
            k += 3
            continue
        out_chars.append(chars[k])
        out_origin.append(origin[k])
        k += 1
    return _Text("".join(out_chars), tuple(out_origin)).trim()


def _balanced(text: str) -> bool:
    depth = 0
    for ch in text:
        if ch == "(":
            depth += 1
        elif ch == ")":
            depth -= 1
            if depth < 0:
                return False
    return depth == 0


def _globally_parenthesised(text: str) -> bool:
    """The first `(` is at index 0 and its matching `)` is the last character."""
    if not text.startswith("("):
        return False
    depth = 0
    for index, ch in enumerate(text):
        if ch == "(":
            depth += 1
        elif ch == ")":
            depth -= 1
            if depth == 0:
                return index == len(text) - 1
    return False


def _prune(text: _Text) -> _Text:
    while _globally_parenthesised(text.chars):
        text = text[1:-1].trim()
    return text


def _is_operand(text: _Text) -> bool:
    """An `and`/`or` operand must be `( … )` or `!( … )`."""
    chars = text.trim().chars
    if _globally_parenthesised(chars):
        return True
    return chars.startswith("!") and _globally_parenthesised(helm_trim(chars[1:]))


_REL_OPS: tuple[RelOp, ...] = ("==", "=", "!=", ">=", "<=", ">", "<")
_REL_OP_BY_TEXT: dict[str, RelOp] = {op: op for op in _REL_OPS}


@dataclass
class _Raw:
    """A node of the helm's parse tree before classification. `op` None means a leaf."""

    text: _Text
    op: str | None = None
    children: list[_Raw] = field(default_factory=list)
    op_at: _Text | None = None
    # Why this node stayed a leaf although it looked like an and/or (surfaces in the syntax check).
    failure: str | None = None
    failure_at: _Text | None = None


@dataclass
class _Split:
    op: str
    left: _Text
    right: _Text
    op_at: _Text


def _split(text: _Text) -> _Split | None:
    """Step 5: the first depth-0 position where an operator matches, in the helm's order."""
    s = text.chars
    lower = s.lower()
    depth = 0
    for i, ch in enumerate(s):
        if ch == "(":
            depth += 1
        elif ch == ")":
            depth -= 1
        if depth != 0:
            continue
        if i > 0 and lower[i - 1 : i + 3] == " or ":
            return _Split("or", text[: i - 1].trim(), text[i + 2 :].trim(), text[i : i + 2])
        if i > 0 and lower[i - 1 : i + 3] == " and":
            return _Split("and", text[: i - 1].trim(), text[i + 3 :].trim(), text[i : i + 3])
        for op in _REL_OPS:
            if s.startswith(op, i):
                return _Split(op, text[:i].trim(), text[i + len(op) :].trim(), text[i : i + len(op)])
    return None


def _parse(text: _Text, allow_double_equals: bool) -> tuple[_Raw, bool]:
    """Steps 2-6 for one node. Returns the node and whether its own parse succeeded."""
    if not _balanced(text.chars):
        return _Raw(text, failure="unbalanced parentheses", failure_at=text), True
    body = _prune(text)
    if body.chars.startswith("!"):
        rest = body[1:].trim()
        if _globally_parenthesised(rest.chars):
            child, _ = _parse(rest, True)
            return _Raw(text, "not", [child], op_at=body[:1]), True
    split = _split(body)
    if split is None:
        return _Raw(text), True
    if split.op in ("and", "or"):
        for side in (split.left, split.right):
            if not _is_operand(side):
                why = f"the operand `{{}}` of `{split.op}` must be in parentheses"
                return _Raw(text, failure=why, failure_at=side if side.chars else split.op_at), False
    if split.op == "==" and not allow_double_equals:
        why = "`==` is not allowed at the top of a set-block condition"
        return _Raw(text, failure=why, failure_at=split.op_at), False
    # Children always allow `==`, and their own failures are ignored here (they stay leaves).
    left, _ = _parse(split.left, True)
    right, _ = _parse(split.right, True)
    return _Raw(text, split.op, [left, right], op_at=split.op_at), True


# ----------------------------------------------------------------------------------------------
# Leaf classification and the syntax check
# ----------------------------------------------------------------------------------------------


def _valid_variable(text: str) -> bool:
    name = helm_trim(text)
    return bool(name) and not (_FORBIDDEN & set(name)) and name.lower() not in ("and", "or")


def _right_variable(text: str) -> str | None:
    if text.startswith("$(") and text.endswith(")") and _valid_variable(text[2:-1]):
        return helm_trim(text[2:-1])
    return None


def _valid_literal(text: str) -> bool:
    if not text or text.lower() in ("and", "or"):
        return False
    inner = text[1:-1] if len(text) >= 2 and text[0] == '"' and text[-1] == '"' else text
    return not (_FORBIDDEN & set(inner))


class _Context:
    def __init__(self, source: str, span: Span | None) -> None:
        self.source = source
        self.span = span
        self.diagnostics: list[Diagnostic] = []

    def span_of(self, text: _Text | None) -> Span | None:
        if self.span is None:
            return None
        if text is None or not text.origin:
            start, end = 0, len(self.source)
        else:
            start, end = text.start(0), text.end(0)
        return self.span.model_copy(
            update={
                "col": self.span.col + start,
                "end_line": self.span.line,
                "end_col": self.span.col + max(end, start + 1),
            }
        )

    def original(self, text: _Text) -> str:
        """The user's own spelling of a piece of normalised text (no added blanks)."""
        if not text.origin:
            return text.chars
        return self.source[text.start(0) : text.end(0)]

    def error(self, code: Code, message: str, at: _Text | None, hint: str) -> None:
        self.diagnostics.append(code(message, self.span_of(at), hint=hint))


def _hint_for_leaf(text: str) -> str:
    if "&&" in text or "||" in text:
        return "use `and` / `or` between parenthesised operands: `(A = 1) and (B = 2)`"
    if text.startswith("!"):
        return "negate with `!( … )`, e.g. `!(DEPLOY = true)`"
    return "write a relation `VARIABLE op VALUE`, e.g. `DEPLOY = true`"


def _check(node: _Raw, side: int, ctx: _Context) -> bool:
    """The helm's syntax check. side 0: a condition; 1: left of a relation; 2: right of one."""
    if node.op is None:
        text = ctx.original(node.text)
        if side == 1:
            if _valid_variable(text):
                return True
            ctx.error(
                P103_BAD_VARIABLE,
                f"`{text}` is not a valid variable name (Bad Condition Syntax)",
                node.text,
                _hint_for_leaf(text) if text.startswith("!") else
                'a variable name may not be empty, contain `" > < = ! ( )` or be `and`/`or`',
            )
            return False
        if side == 2:
            if _right_variable(text) is not None or is_number(text) or _valid_literal(text):
                return True
            ctx.error(
                P104_BAD_VALUE,
                f"`{text}` is not a valid value (Bad Condition Syntax)",
                node.text,
                "parenthesise relations joined by and/or, `(A = 1) and (B = 2)`; a value may not "
                'contain `" > < = ! ( )` except one enclosing pair of quotes',
            )
            return False
        if node.failure is not None and node.failure == "unbalanced parentheses":
            ctx.error(P105_UNBALANCED_PARENS, "unbalanced parentheses (Bad Condition Syntax)", node.text,
                      "balance the `(` and `)`")
        elif node.failure is not None:
            why = node.failure.replace("{}", ctx.original(node.failure_at) if node.failure_at else "")
            ctx.error(P100_UNPARENTHESISED_OPERAND, f"{why} (Bad Condition Syntax)",
                      node.failure_at, "wrap each operand of and/or in parentheses")
        else:
            what = f"`{text}`" if text else "an empty condition"
            ctx.error(P102_NOT_A_RELATION, f"{what} is not a relation (Bad Condition Syntax)", node.text,
                      _hint_for_leaf(text))
        return False
    if node.op == "not":
        return _check(node.children[0], 0, ctx)
    if node.op in ("and", "or"):
        left_ok = _check(node.children[0], 0, ctx)
        return _check(node.children[1], 0, ctx) and left_ok
    left_ok = _check(node.children[0], 1, ctx)
    return _check(node.children[1], 2, ctx) and left_ok


# ----------------------------------------------------------------------------------------------
# Building the AST
# ----------------------------------------------------------------------------------------------


def _build(node: _Raw, ctx: _Context, *, warn: bool) -> Node:
    span = ctx.span_of(node.text)
    if node.op == "not":
        return NotNode(child=_build(node.children[0], ctx, warn=warn), span=span)
    if node.op in ("and", "or"):
        left = _build(node.children[0], ctx, warn=warn)
        right = _build(node.children[1], ctx, warn=warn)
        return And(left=left, right=right, span=span) if node.op == "and" else Or(
            left=left, right=right, span=span
        )
    op = _REL_OP_BY_TEXT[node.op or ""]
    left_raw, right_raw = node.children
    nested_left: NestedRelation | None = None
    var = ctx.original(left_raw.text)
    if left_raw.op is not None:
        nested_left = NestedRelation(
            text=var, inner=_build(left_raw, ctx, warn=False), span=ctx.span_of(left_raw.text)
        )
        if warn:
            ctx.diagnostics.append(
                P121_NESTED_LEFT(
                    f"the left side `{var}` is itself a condition; this relation is always false",
                    ctx.span_of(left_raw.text),
                    hint="write the inner condition on its own",
                )
            )
    else:
        var = helm_trim(var)
        if warn and is_number(var):
            ctx.diagnostics.append(
                P122_NUMERIC_VARIABLE(
                    f"`{var}` on the left of `{op}` is read as a variable name; the relation is "
                    "always false unless a variable of that name is posted",
                    ctx.span_of(left_raw.text),
                    hint="put the variable on the left, e.g. `NAV_SPEED > 5`",
                )
            )
    right_operand = _operand(right_raw, op, ctx, warn=warn)
    return Relation(
        op=op,
        var=var,
        right=right_operand,
        span=span,
        var_span=ctx.span_of(left_raw.text),
        op_span=ctx.span_of(node.op_at),
        nested_left=nested_left,
    )


def _operand(node: _Raw, op: RelOp, ctx: _Context, *, warn: bool) -> Operand:
    text = node.text.chars if node.op is None else ctx.original(node.text)
    span = ctx.span_of(node.text)
    if node.op is not None:
        if warn:
            hint = (
                "use `(A = 1) or (B = 2)` / `(A = 1) and (B = 2)`, or separate condition lines"
                if ("||" in text or "&&" in text or "=" in text)
                else "compare with a value, not a condition"
            )
            ctx.diagnostics.append(
                P120_NESTED_RIGHT(
                    f"the right side `{text}` of `{op}` is itself a relation; today's helm accepts "
                    "this and it is always false",
                    span,
                    hint=hint,
                )
            )
        return NestedRelation(text=text, inner=_build(node, ctx, warn=False), span=span)
    name = _right_variable(text)
    if name is not None:
        return VarOperand(name=name, span=span)
    if is_number(text):
        return NumLit(value=atof(text), text=text, span=span)
    value = unquote(text)
    if warn and op == "==" and len(value.split(":")) >= 3:
        ctx.diagnostics.append(
            P123_THREE_PART_MATCH(
                f"`== {text}`: today's helm mis-matches values with three or more `:` parts "
                "(even an identical value does not match)",
                span,
                hint="match fewer parts (e.g. the last one) or use exact `=`",
            )
        )
    return StrLit(value=value, quoted=value != text, span=span)


# ----------------------------------------------------------------------------------------------
# Public API
# ----------------------------------------------------------------------------------------------


def parse_condition(
    text: str, *, span: Span | None = None, allow_root_double_equals: bool = True
) -> tuple[Condition, list[Diagnostic]]:
    """Parse one condition as today's helm does.

    `span` is where `text` starts in the original file (its `col` is the column of `text[0]`);
    node spans and diagnostic locations are computed from it. Set-block lines pass
    `allow_root_double_equals=False`. Errors give `root=None`; accepted-but-always-false forms
    parse (as in the helm) and come with warnings.
    """
    ctx = _Context(text, span)
    whole_span = ctx.span_of(None) if span is not None else None
    normalised = _normalise(text)
    raw, ok = _parse(normalised, allow_root_double_equals)
    if not ok:
        code = (
            P101_ROOT_DOUBLE_EQUALS
            if raw.failure is not None and raw.failure.startswith("`==`")
            else P100_UNPARENTHESISED_OPERAND
        )
        hint = (
            "use `=` for the parent condition, e.g. `MODE = ACTIVE`"
            if code is P101_ROOT_DOUBLE_EQUALS
            else "wrap each operand of and/or in parentheses: `((A=1) and (B<2)) and (C!=4)`"
        )
        why = (raw.failure or "").replace("{}", ctx.original(raw.failure_at) if raw.failure_at else "")
        ctx.error(code, f"{why} (Bad Condition)", raw.failure_at, hint)
        return Condition(text=text, root=None, span=whole_span), ctx.diagnostics
    if not _check(raw, 0, ctx):
        return Condition(text=text, root=None, span=whole_span), ctx.diagnostics
    root = _build(raw, ctx, warn=True)
    return Condition(text=text, root=root, span=whole_span), ctx.diagnostics


def parse_behavior_condition(text: str, *, span: Span | None = None) -> tuple[Condition, list[Diagnostic]]:
    """A behavior `condition = …` value: the helm first replaces every `,` with `=` (same length)."""
    condition, diagnostics = parse_condition(text.replace(",", "="), span=span)
    return condition.model_copy(update={"text": text}), diagnostics
