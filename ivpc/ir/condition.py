"""The logic-condition AST (behavior `condition`, set-block lines, flag `[if]` clauses).

It models what today's helm parses (shared/notes/upstream-parsing.md §4): the only operators are
relations with a variable on the left, `and` / `or` between parenthesised operands, and `!( )`.
The right side of a relation is a string literal, a number literal, a `$(VAR)` reference, or --
the "accepted but always false" quirk -- something that itself parses as a relation
(`A = 1 || B = 2`), kept as `NestedRelation` so the checker can flag it.

One evaluator (ivpc.ir.evaluate) and one Z3 encoding (ivpc.checker) give these nodes meaning.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field

from ivpc.ir.span import Span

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
    """A right side that is itself a relation: today's helm accepts it and it is always false."""

    kind: Literal["nested"] = "nested"
    text: str


Operand = Annotated[StrLit | NumLit | VarOperand | NestedRelation, Field(discriminator="kind")]


class Relation(_Node):
    kind: Literal["rel"] = "rel"
    op: RelOp
    var: str
    right: Operand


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

And.model_rebuild()
Or.model_rebuild()
Not.model_rebuild()


class Condition(BaseModel):
    """One condition as written. `root` is None when the text does not parse (diagnostics say why)."""

    model_config = ConfigDict(frozen=True)

    text: str
    root: Node | None
    span: Span | None = None


def variables(node: Node) -> list[str]:
    """Every variable a condition reads, left sides and `$(VAR)` right sides, in order, no repeats."""
    seen: dict[str, None] = {}

    def walk(n: Node) -> None:
        if isinstance(n, Relation):
            seen.setdefault(n.var)
            if isinstance(n.right, VarOperand):
                seen.setdefault(n.right.name)
        elif isinstance(n, Not):
            walk(n.child)
        else:
            walk(n.left)
            walk(n.right)

    walk(node)
    return list(seen)
