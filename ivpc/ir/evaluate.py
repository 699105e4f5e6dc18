"""THE evaluator of logic conditions and mode sets: the meaning the runtime uses.

It models today's helm (shared/notes/upstream-parsing.md §4.2-4.3 and §5.2); the checker's Z3
encoding (ivpc.checker.smt.encode) must agree with it, and property tests hold the two equal.

Values. `values` maps a variable name to its current value, a `str` or a `float`; a name that is
absent has never been posted ("unset"). Names are case-sensitive.

Relations (`ParseNode::recursiveEvaluate`):
* an unset side, or a nested relation on either side, makes the relation false for every operator,
  `!=` included;
* string vs string: both sides lose one enclosing pair of `"`; `=`/`!=` are exact, case-sensitive
  equality; `==` is the component match below; `< <= > >=` compare lexicographically (code point
  order, which is UTF-8 byte order, as `std::string` compares);
* string vs double, either way round: the string (unquoted) must be a number by the helm's
  `isNumber`, otherwise false for every operator; then the comparison is numeric on `atof`;
* double vs double: numeric; `=` and `==` are both exact equality.
* `and` / `or` / `!( )` are the usual connectives.

The type a condition node keeps. The helm's condition nodes keep the type they received first,
forever (a node that once held a string ignores a later double and vice versa). A MOOS variable's
type is fixed when it is first posted (the MOOSDB refuses a post of the other type), so for every
ordinary variable "the type it received first" *is* its type, and a stateless evaluator over one
value per variable is exact. The one place the helm itself writes a variable is the mode variable:
`ModeSet` propagates every mode value as a string, and conditions read it as a string. We model
mode variables as string-valued throughout (a numeric mode value such as `set MODE = 5` is the
string "5", which still compares numerically against a number, as the helm's string-typed node
does). A mode variable whose previous value was posted as a double by someone else is outside
this model.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from ivpc.ir.condition import (
    And,
    Condition,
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
from ivpc.ir.modes import ModeEntry

Value = str | float
Values = Mapping[str, Value]


def component_match(left: str, right: str) -> bool:
    """The helm's `==` on two (unquoted) strings, `strFieldMatch`, including its index bug.

    One string must contain the other. Both are split on `:` and the parts trimmed; the side with
    fewer parts (the right one on a tie) is the short one, and it must match parts of the long
    one starting at some index j. The helm advances j cumulatively inside the inner loop
    (`j = j + i`), so the short side's third part is compared with long[j+3], not long[j+2], and
    the outer loop resumes from the advanced j. So any three-part match fails, even `A:B:C ==
    A:B:C`, and `A:A:B == A:B` is false. Two-part values, the whole corpus, behave as the manual says.
    """
    if right not in left and left not in right:
        return False
    left_parts = [helm_trim(p) for p in left.split(":")]
    right_parts = [helm_trim(p) for p in right.split(":")]
    if len(left_parts) < len(right_parts):
        short, long = left_parts, right_parts
    else:
        short, long = right_parts, left_parts
    j = 0
    while j < len(long):
        matched = True
        for i in range(len(short)):
            j += i
            if j >= len(long) or long[j] != short[i]:
                matched = False
                break
        if matched:
            return True
        j += 1
    return False


def _compare_numbers(op: RelOp, a: float, b: float) -> bool:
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


def _compare_strings(op: RelOp, a: str, b: str) -> bool:
    a, b = unquote(a), unquote(b)
    if op == "=":
        return a == b
    if op == "==":
        return component_match(a, b)
    if op == "!=":
        return a != b
    if op == "<":
        return a < b
    if op == "<=":
        return a <= b
    if op == ">":
        return a > b
    return a >= b


def compare(op: RelOp, left: Value | None, right: Value | None) -> bool:
    """One relation between two typed values (None = unset), exactly as the helm compares them."""
    if left is None or right is None:
        return False
    if isinstance(left, str) and isinstance(right, str):
        return _compare_strings(op, left, right)
    if isinstance(left, str):
        text = unquote(left)
        return is_number(text) and _compare_numbers(op, atof(text), float(right))
    if isinstance(right, str):
        text = unquote(right)
        return is_number(text) and _compare_numbers(op, float(left), atof(text))
    return _compare_numbers(op, float(left), float(right))


def right_value(relation: Relation, values: Values) -> Value | None:
    """The typed value of a relation's right side (None: unset, or a nested relation)."""
    right = relation.right
    if isinstance(right, StrLit):
        return right.value
    if isinstance(right, NumLit):
        return right.value
    if isinstance(right, VarOperand):
        return values.get(right.name)
    assert isinstance(right, NestedRelation)
    return None


def evaluate(node: Node, values: Values) -> bool:
    """Whether a condition holds under `values` (see the module doc for the exact rules)."""
    if isinstance(node, Relation):
        if node.nested_left is not None:
            return False
        return compare(node.op, values.get(node.var), right_value(node, values))
    if isinstance(node, Not):
        return not evaluate(node.child, values)
    if isinstance(node, And):
        return evaluate(node.left, values) and evaluate(node.right, values)
    assert isinstance(node, Or)
    return evaluate(node.left, values) or evaluate(node.right, values)


def holds(condition: Condition, values: Values) -> bool:
    """A parsed condition; one that failed to parse (root None) never holds."""
    return condition.root is not None and evaluate(condition.root, values)


def all_hold(conditions: Sequence[Condition], values: Values) -> bool:
    """Several conditions (behavior `condition` lines, set-block lines) are ANDed; none is true."""
    return all(holds(c, values) for c in conditions)


def entry_assignment(entry: ModeEntry, values: Values) -> str | None:
    """The value one set block assigns under `values`, or None when it assigns nothing.

    All conditions hold: the full mode value. Otherwise, if all *modevar* conditions hold
    (vacuously when there are none): the full else value, if there is one.
    """
    if all_hold(entry.conditions, values):
        return entry.full_value or None
    if all(holds(entry.conditions[k], values) for k in entry.modevar_conditions):
        return entry.full_else_value
    return None


def evaluate_modes(entries: Sequence[ModeEntry], values: Values) -> dict[str, str]:
    """One helm iteration of `ModeSet::evaluate` (upstream-parsing.md §5.2).

    `values` is what the helm knows at the start of the iteration, including each mode variable's
    value from the previous iteration. Entries run in declaration order; each assigned value is
    visible to every later entry in the same iteration (so the first matching sibling wins, and a
    later top-level entry with an else value overwrites an earlier one). The result maps every
    mode variable to its value after the iteration: the last value assigned, or, when no entry
    assigned it, the stale previous value (omitted when that was unset or not a string).
    """
    current: dict[str, Value] = dict(values)
    result: dict[str, str] = {}
    for entry in entries:
        if entry.var not in result:
            previous = values.get(entry.var)
            if isinstance(previous, str):
                result[entry.var] = previous
        assigned = entry_assignment(entry, current)
        if assigned is not None:
            current[entry.var] = assigned
            result[entry.var] = assigned
    return result


def iterate_modes(entries: Sequence[ModeEntry], values: Values) -> dict[str, Value]:
    """The values after one iteration, ready for the next: `values` updated with the mode values."""
    updated: dict[str, Value] = dict(values)
    updated.update(evaluate_modes(entries, values))
    return updated
