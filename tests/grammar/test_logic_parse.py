"""The condition parser accepts and rejects exactly what today's helm does (upstream-parsing.md §4)."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ivpc.grammar.logic import parse_behavior_condition, parse_condition
from ivpc.ir.condition import (
    And,
    NestedRelation,
    Node,
    Not,
    NumLit,
    Or,
    Relation,
    StrLit,
    VarOperand,
    variables,
)
from ivpc.ir.span import Span

SPAN = Span(file="m.bhv", line=7, col=13)


def codes(text: str, *, set_block: bool = False) -> list[str]:
    _, diagnostics = parse_condition(text, span=SPAN, allow_root_double_equals=not set_block)
    return [d.code for d in diagnostics]


def accepted(text: str, *, set_block: bool = False) -> bool:
    condition, _ = parse_condition(text, allow_root_double_equals=not set_block)
    return condition.root is not None


# The examples table of upstream-parsing.md §4.4: (condition, behavior accepts, set block accepts).
TABLE = [
    ("DEPLOY = true", True, True),
    ("MODE==LOITERING", True, False),
    ("(MODE==A) or (X=1)", True, True),
    ("NAV_SPEED > 1.5", True, True),
    ("(A=1) and (B<2) and (C!=4)", False, False),
    ("((A=1) and (B<2)) and (C!=4)", True, True),
    ("A = 1 and B = 2", False, False),
    ("!(DEPLOY = true)", True, True),
    ("!DEPLOY = true", False, False),
    ("(A=1) && (B=2)", False, False),
    ("A = 1 || B = 2", True, True),
    ("X = $(Y)", True, True),
    ('NAME = "hello world"', True, True),
    ('NAME = "x=y"', False, False),
    ("5 < X", True, True),
]


@pytest.mark.parametrize(("text", "in_behavior", "in_set_block"), TABLE)
def test_examples_table(text: str, in_behavior: bool, in_set_block: bool) -> None:
    assert accepted(text) is in_behavior
    assert accepted(text, set_block=True) is in_set_block


def test_bad_condition_and_bad_syntax_have_distinct_codes() -> None:
    assert codes("(A=1) and (B<2) and (C!=4)") == ["P100"]
    assert codes("MODE==LOITERING", set_block=True) == ["P101"]
    assert codes("(A=1) && (B=2)") == ["P102"]
    assert codes("DEPLOY") == ["P102"]
    assert codes("") == ["P102"]
    assert codes("!DEPLOY = true") == ["P103"]
    assert codes("A = 1 and B = 2") == ["P104"]
    assert codes("((A=1) and (B=2)") == ["P105"]


def test_diagnostic_points_at_the_offending_column() -> None:
    _, diagnostics = parse_condition("MODE==LOITERING", span=SPAN, allow_root_double_equals=False)
    assert diagnostics[0].span is not None
    assert (diagnostics[0].span.line, diagnostics[0].span.col) == (7, 13 + 4)
    _, diagnostics = parse_condition("(A=1) and (B<2) and (C!=4)", span=SPAN)
    assert diagnostics[0].span is not None
    assert diagnostics[0].span.col == 13 + len("(A=1) and ")
    assert "`(B<2) and (C!=4)`" in diagnostics[0].message
    assert diagnostics[0].hint


def test_node_spans_map_back_to_original_columns_despite_normalisation() -> None:
    condition, _ = parse_condition("(A=1)or(SPEED>=2.5)", span=SPAN)
    root = condition.root
    assert isinstance(root, Or)
    right = root.right
    assert isinstance(right, Relation)
    assert right.var_span is not None and right.var_span.col == 13 + 8
    assert right.op_span is not None and right.op_span.col == 13 + 13
    assert right.right.span is not None and (right.right.span.col, right.right.span.end_col) == (13 + 15, 13 + 18)


def test_nested_relations_are_accepted_and_flagged() -> None:
    for text in ("A = 1 || B = 2", "A = B = C", "A = (B = 1)", "A = 1 && B = 2"):
        condition, diagnostics = parse_condition(text)
        assert isinstance(condition.root, Relation)
        assert isinstance(condition.root.right, NestedRelation)
        assert [d.code for d in diagnostics] == ["P120"]
    condition, diagnostics = parse_condition("(A=1) = 2")
    assert isinstance(condition.root, Relation) and condition.root.nested_left is not None
    assert [d.code for d in diagnostics] == ["P121"]


def test_behavior_commas_become_equals_and_give_an_always_false_condition() -> None:
    condition, diagnostics = parse_behavior_condition("A = 1, B = 2")
    assert condition.text == "A = 1, B = 2"
    assert isinstance(condition.root, Relation) and isinstance(condition.root.right, NestedRelation)
    assert [d.code for d in diagnostics] == ["P120"]


def test_numeric_left_side_is_a_variable_name() -> None:
    condition, diagnostics = parse_condition("5 < X")
    assert isinstance(condition.root, Relation)
    assert condition.root.var == "5" and condition.root.right == StrLit(value="X")
    assert [d.code for d in diagnostics] == ["P122"]


def test_leftmost_operator_wins_not_precedence() -> None:
    # `=<` is read as `=` followed by the relation `< 3`, whose left side is empty: rejected.
    assert codes("A =< 3") == ["P103"]
    condition, _ = parse_condition("A = B < 3")
    assert isinstance(condition.root, Relation) and condition.root.op == "="
    assert isinstance(condition.root.right, NestedRelation)
    condition, _ = parse_condition("X != 4")
    assert isinstance(condition.root, Relation) and condition.root.op == "!="


def test_right_side_classification() -> None:
    def right(text: str) -> object:
        condition, _ = parse_condition(text)
        assert isinstance(condition.root, Relation)
        return condition.root.right

    assert right("X = $(Y)") == VarOperand(name="Y")
    assert right("X = --5") == NumLit(value=0.0, text="--5")
    assert right("X = -2.5") == NumLit(value=-2.5, text="-2.5")
    assert right('X = "888"') == StrLit(value="888", quoted=True)
    assert right("X = rock and roll") == StrLit(value="rock and roll")
    assert right('X = "or"') == StrLit(value="or", quoted=True)
    assert not accepted("X = or")
    assert right("X = 1e3") == StrLit(value="1e3")  # no exponents in the helm's isNumber


def test_keywords_are_case_insensitive_names_are_not() -> None:
    condition, _ = parse_condition("(A=1) AND (b=2)")
    assert isinstance(condition.root, And)
    assert variables(condition.root) == ["A", "b"]
    condition, _ = parse_condition("(A=1) Or (B=2)")
    assert isinstance(condition.root, Or)


def test_three_part_component_match_warns() -> None:
    assert codes("MODE == ALPHA:ECHO:SIERRA") == ["P123"]
    assert codes("MODE == ECHO:SIERRA") == []


def test_malformed_input_never_raises() -> None:
    for text in ["(", ")", "!(", "$(", "=", "==", "! ()", "()", "(())", "A = $()", '"', "a\tand\tb", "(A=1) or"]:
        condition, _ = parse_condition(text, span=SPAN)
        assert condition.text == text


# ---- round trip: printing a random AST the canonical way and parsing it gives the AST back ----

names = st.from_regex(r"[A-Z][A-Z_0-9]{0,6}", fullmatch=True)
literals = st.from_regex(r"[a-z][a-z0-9_:]{0,6}", fullmatch=True).filter(lambda s: s not in ("and", "or"))
numbers = st.integers(min_value=-50, max_value=50).map(lambda n: NumLit(value=float(n), text=str(n)))
operands = st.one_of(literals.map(lambda s: StrLit(value=s)), numbers, names.map(lambda n: VarOperand(name=n)))
ops = st.sampled_from(["=", "==", "!=", "<", "<=", ">", ">="])
relations = st.builds(lambda var, op, right: Relation(var=var, op=op, right=right), names, ops, operands)
trees: st.SearchStrategy[Node] = st.recursive(
    relations,
    lambda sub: st.one_of(
        st.builds(lambda a, b: And(left=a, right=b), sub, sub),
        st.builds(lambda a, b: Or(left=a, right=b), sub, sub),
        st.builds(lambda a: Not(child=a), sub),
    ),
    max_leaves=6,
)


def render(node: Node) -> str:
    if isinstance(node, Relation):
        right = node.right
        if isinstance(right, VarOperand):
            text = f"$({right.name})"
        elif isinstance(right, NumLit):
            text = right.text
        else:
            assert isinstance(right, StrLit)
            text = right.value
        return f"{node.var} {node.op} {text}"
    if isinstance(node, Not):
        return f"!({render(node.child)})"
    keyword = "and" if isinstance(node, And) else "or"
    assert isinstance(node, And | Or)
    return f"({render(node.left)}) {keyword} ({render(node.right)})"


def strip_spans(node: Node) -> object:
    data = node.model_dump(exclude={"span", "var_span", "op_span"})

    def clean(value: object) -> object:
        if isinstance(value, dict):
            return {k: clean(v) for k, v in value.items() if k not in ("span", "var_span", "op_span")}
        return value

    return clean(data)


@settings(max_examples=200, deadline=None)
@given(trees)
def test_canonical_text_round_trips(tree: Node) -> None:
    condition, diagnostics = parse_condition(render(tree))
    assert condition.root is not None, (render(tree), diagnostics)
    assert strip_spans(condition.root) == strip_spans(tree)


@settings(max_examples=300, deadline=None)
@given(st.text(alphabet='AB =!<>()$"&|:,\t 5.-oranOR', max_size=30), st.booleans())
def test_any_text_gives_a_condition_or_an_error_never_an_exception(text: str, set_block: bool) -> None:
    condition, diagnostics = parse_condition(text, span=SPAN, allow_root_double_equals=not set_block)
    errors = [d for d in diagnostics if d.severity == "error"]
    assert (condition.root is None) == bool(errors)
    for d in diagnostics:
        assert d.span is not None and d.span.line == 7 and 13 <= d.span.col <= 13 + max(len(text), 1)
