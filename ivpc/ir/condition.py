"""The logic-condition AST (behavior `condition`, set-block lines, flag `[if]` clauses).

It models what today's helm parses (shared/notes/upstream-parsing.md §4): the only operators are
relations with a variable on the left, `and` / `or` between parenthesised operands, and `!( )`.
The right side of a relation is a string literal, a number literal, a `$(VAR)` reference, or --
the "accepted but always false" quirk -- something that itself parses as a relation
(`A = 1 || B = 2`), kept as `NestedRelation` so the checker can flag it.

One evaluator (ivpc.ir.evaluate) and one Z3 encoding (ivpc.checker) give these nodes meaning.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field

from ivpc.ir.span import Span
from ivpc.ir.values import HELM_BLANKS, helm_is_number
from ivpc.ir.values import atof as atof

RelOp = Literal["=", "==", "!=", "<", "<=", ">", ">="]


class _Node(BaseModel):
    model_config = ConfigDict(frozen=True)

    span: Span | None = None


class StrLit(_Node):
    """A string literal; `value` is unquoted, `quoted` tells whether one outer pair of `"` was there."""

    kind: Literal["str"] = "str"
    value: str
    quoted: bool = False


class NumLit(_Node):
    """A literal the helm reads as a number (`isNumber`); `text` is how it was written."""

    kind: Literal["num"] = "num"
    value: float
    text: str


class VarOperand(_Node):
    """`$(NAME)` on the right of a relation: compares against the current value of NAME."""

    kind: Literal["var"] = "var"
    name: str


class NestedRelation(_Node):
    """A side of a relation that itself parses as a condition (`A = B = C`, `A = 1 || B = 2`).

    Today's helm accepts it: its syntax check recurses into any side that has children instead of
    classifying it as a variable or literal. At run time such a side has no value, so the relation
    is always false. `inner` is what the side parsed as, for messages and the checker.
    """

    kind: Literal["nested"] = "nested"
    text: str
    inner: Node | None = None


Operand = Annotated[StrLit | NumLit | VarOperand | NestedRelation, Field(discriminator="kind")]


class Relation(_Node):
    """`var op right`. The left side is always read as a variable name, even `5` in `5 < X`.

    `nested_left` is set when the left side itself parsed as a condition (`(A=1) = 2`); then `var`
    is its raw text and the relation is always false, like a nested right side.
    """

    kind: Literal["rel"] = "rel"
    op: RelOp
    var: str
    right: Operand
    var_span: Span | None = None
    op_span: Span | None = None
    nested_left: NestedRelation | None = None


class And(_Node):
    kind: Literal["and"] = "and"
    left: Node
    right: Node


class Or(_Node):
    kind: Literal["or"] = "or"
    left: Node
    right: Node


class Not(_Node):
    kind: Literal["not"] = "not"
    child: Node


Node = Annotated[Relation | And | Or | Not, Field(discriminator="kind")]

NestedRelation.model_rebuild()
Relation.model_rebuild()
And.model_rebuild()
Or.model_rebuild()
Not.model_rebuild()


class Condition(BaseModel):
    """One condition as written. `root` is None when the text does not parse (diagnostics say why)."""

    model_config = ConfigDict(frozen=True)

    text: str
    root: Node | None
    span: Span | None = None


def relations(node: Node | None) -> Iterator[Relation]:
    """Every relation of a condition, left to right (nothing for an unparsed condition)."""
    if node is None:
        return
    if isinstance(node, Relation):
        yield node
    elif isinstance(node, Not):
        yield from relations(node.child)
    else:
        yield from relations(node.left)
        yield from relations(node.right)


def meaning_key(node: Node) -> tuple[object, ...]:
    """A hashable key, equal for two conditions exactly when they are the same AST apart from
    source positions and the spelling of number literals: conditions with equal keys always
    have the same truth value."""
    if isinstance(node, Relation):
        right = node.right
        operand: tuple[object, ...]
        if isinstance(right, StrLit):
            operand = ("str", right.value)
        elif isinstance(right, NumLit):
            operand = ("num", right.value)
        elif isinstance(right, VarOperand):
            operand = ("var", right.name)
        else:
            operand = ("nested", right.text)
        return ("rel", node.op, node.var, operand, node.nested_left is not None)
    if isinstance(node, Not):
        return ("not", meaning_key(node.child))
    return (node.kind, meaning_key(node.left), meaning_key(node.right))


def variables(node: Node) -> list[str]:
    """Every variable a condition reads, left sides and `$(VAR)` right sides, in order, no repeats."""
    seen: dict[str, None] = {}
    for rel in relations(node):
        if rel.nested_left is None:
            seen.setdefault(rel.var)
        if isinstance(rel.right, VarOperand):
            seen.setdefault(rel.right.name)
    return list(seen)


# --- How today's helm reads numbers and blanks (shared by the parser, evaluator and Z3 encoding) ---

# The number tests and atof live with the other value helpers (`ivpc.ir.values`); the condition
# parser, the evaluator and the Z3 encoding import them from here too.
BLANKS = HELM_BLANKS
is_number = helm_is_number


def helm_trim(text: str) -> str:
    return text.strip(BLANKS)


def unquote(text: str) -> str:
    """Strip one enclosing pair of double quotes, as the helm does before comparing strings."""
    if len(text) >= 2 and text[0] == '"' and text[-1] == '"':
        return text[1:-1]
    return text
