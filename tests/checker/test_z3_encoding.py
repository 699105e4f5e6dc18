"""The Z3 encoding means what the evaluator means (DESIGN.md "one meaning of a condition").

Oracles: the evaluator (ivpc.ir.evaluate) on concrete assignments, and exhaustive enumeration
over small finite value sets for "unreachable" answers.
"""

from __future__ import annotations

import itertools

import pytest
import z3
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ivpc.checker.smt.decide import Answer, Proved, Refuted, SolverConfig, Undecided, decide
from ivpc.checker.smt.encode import Encoder, decode_string
from ivpc.checker.smt.witness import Witness, minimise_witness
from ivpc.checker.writers import ValueSet
from ivpc.grammar.logic import parse_condition
from ivpc.ir.condition import And, Condition, Node, Not, NumLit, Or, Relation, StrLit, VarOperand, atof
from ivpc.ir.evaluate import Value, evaluate, evaluate_modes, iterate_modes
from ivpc.ir.modes import ModeEntry

VARS = ["A", "B", "MODE"]
STRINGS = ["true", "TRUE", "5", " 5", "--5", "+-1", "0.5", '"5"', "A", "B", "A:B", "B:A", "A:B:C", "A: B", ""]
FLOATS = [0.0, -0.0, 0.5, 5.0, -1.0, 0.1, 1.25]
NUM_TEXTS = ["5", "-1", "0.1", "--5", ".5", "1.25", "0"]

strings = st.one_of(
    st.sampled_from(STRINGS),
    st.text(alphabet='AB: "5.-+', max_size=6).filter(lambda s: s.count(":") < 5),
)
values_st = st.one_of(strings, st.sampled_from(FLOATS))
assignments = st.dictionaries(st.sampled_from(VARS), values_st, max_size=len(VARS))

operands = st.one_of(
    strings.map(lambda s: StrLit(value=s)),
    st.sampled_from(NUM_TEXTS).map(lambda t: NumLit(value=atof(t), text=t)),
    st.sampled_from(VARS).map(lambda n: VarOperand(name=n)),
)


relations = st.builds(
    lambda var, op, right: Relation(var=var, op=op, right=right),
    st.sampled_from(VARS),
    st.sampled_from(["=", "==", "!=", "<", "<=", ">", ">="]),
    operands,
)


def combine(leaves: st.SearchStrategy[Relation]) -> st.SearchStrategy[Node]:
    return st.recursive(
        leaves,
        lambda sub: st.one_of(
            st.builds(lambda a, b: And(left=a, right=b), sub, sub),
            st.builds(lambda a, b: Or(left=a, right=b), sub, sub),
            st.builds(lambda a: Not(child=a), sub),
        ),
        max_leaves=4,
    )


trees = combine(relations)
# `==` between two variables is encoded exactly, but Z3's string solver often cannot decide it on
# free strings within a time limit (the checker then reports "unknown"); searches over free
# variables use the other forms so that they finish.
searchable_trees = combine(relations.filter(lambda r: not (r.op == "==" and isinstance(r.right, VarOperand))))

SLOW = settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def forced_value(encoder: Encoder, formula: z3.BoolRef, values: dict[str, Value]) -> bool:
    """The value the encoding gives `formula` under `values`; asserts it is the only one."""
    pairs = encoder.substitution(values)
    formula = z3.simplify(z3.substitute(formula, *pairs))
    constraints = [z3.substitute(c, *pairs) for c in encoder.all_constraints]
    # Z3's string reasoning is randomised: a query that runs out of resources with one seed is
    # usually decided at once with another, so each query gets a few seeds before "undecided"
    # fails the test.
    first = _decide(constraints)
    assert isinstance(first, Refuted), first
    value = bool(z3.is_true(first.model.eval(formula, model_completion=True)))
    second = _decide([*constraints, formula != z3.BoolVal(value)])
    assert isinstance(second, Proved), (second, values)
    return value


def _decide(assertions: list[z3.BoolRef]) -> Answer:
    answer: Answer = Undecided("no seed tried")
    for seed in (0, 1, 2):
        answer = decide(z3.And(*assertions), config=SolverConfig(seed=seed))
        if not isinstance(answer, Undecided):
            break
    return answer


@SLOW
@given(trees, assignments)
def test_condition_encoding_agrees_with_the_evaluator(tree: Node, values: dict[str, Value]) -> None:
    encoder = Encoder()
    formula = encoder.condition(tree)
    for name in VARS:
        encoder.var(name)
    assert forced_value(encoder, formula, values) == evaluate(tree, values)


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(searchable_trees)
def test_models_run_through_the_evaluator(tree: Node) -> None:
    encoder = Encoder()
    formula = encoder.condition(tree)
    for goal, expected in ((formula, True), (z3.Not(formula), False)):
        result = decide(goal, encoder, SolverConfig(rlimit=2_000_000))
        if isinstance(result, Refuted):
            witness = encoder.witness(result.model)
            values = {k: v for k, v in witness.items() if v is not None}
            assert evaluate(tree, values) is expected, witness


@pytest.mark.parametrize(
    ("text", "values", "expected"),
    [
        ("MODE == A:B:C", {"MODE": "A:B:C"}, False),
        ("MODE == A:B:C", {"MODE": "A:B:C:C"}, True),
        ("MODE == LOITERING", {"MODE": "ACTIVE:LOITERING"}, True),
        ("MODE == LOITER", {"MODE": "ACTIVE:LOITERING"}, False),
        ("X != true", {}, False),
        ("X = 0.1", {"X": "0.1"}, True),
        ("X = 0", {"X": "--5"}, True),
        ("X < 10", {"X": '"9"'}, True),
        ("X = $(Y)", {"X": "a", "Y": "a"}, True),
        ("X == $(Y)", {"X": "a:b", "Y": " b"}, False),
        ("X == $(Y)", {"X": "a: b", "Y": " b"}, True),
    ],
)
def test_quirks_in_the_encoding(text: str, values: dict[str, Value], expected: bool) -> None:
    condition, _ = parse_condition(text)
    assert condition.root is not None
    encoder = Encoder()
    formula = encoder.condition(condition.root)
    assert forced_value(encoder, formula, values) is expected
    assert evaluate(condition.root, values) is expected


def test_witness_is_minimised_with_the_evaluator() -> None:
    condition, _ = parse_condition("(DEPLOY = true) or (RETURN = true)")
    assert condition.root is not None
    root = condition.root
    witness: Witness = {"DEPLOY": "true", "RETURN": "true", "OTHER": 3.0}
    assert minimise_witness(witness, lambda v: evaluate(root, v)) == {"RETURN": "true"}


def test_undecided_is_an_answer_not_an_exception() -> None:
    x, y, z = z3.Ints("x y z")
    # A hard nonlinear problem the solver cannot finish within a tiny resource limit: the same
    # answer on every machine, however loaded.
    hard = z3.And(x * x * x + y * y * y == z * z * z, x > 1000, y > 1000, z > 1000)
    answers = {decide(hard, config=SolverConfig(rlimit=2_000)) for _ in range(3)}
    assert len(answers) == 1
    (answer,) = answers
    assert isinstance(answer, Undecided) and answer.reason


def test_unsat_core_names_the_tracked_assumptions() -> None:
    encoder = Encoder()
    a = parse_condition("DEPLOY = true")[0].root
    b = parse_condition("DEPLOY = false")[0].root
    c = parse_condition("SPEED > 1")[0].root
    assert a is not None and b is not None and c is not None
    tracked = {"first": encoder.condition(a), "second": encoder.condition(b), "third": encoder.condition(c)}
    result = decide(z3.BoolVal(True), encoder, tracked=tracked)
    assert isinstance(result, Proved)
    assert sorted(result.core) == ["first", "second"]


# ---- mode sets ----

MODE_VALUES = ["A", "B", "C"]


@st.composite
def mode_sets(draw: st.DrawFn) -> list[ModeEntry]:
    entries: list[ModeEntry] = []
    for _ in range(draw(st.integers(min_value=1, max_value=4))):
        var = draw(st.sampled_from(["MODE", "MODE", "M2"]))
        value = draw(st.sampled_from(MODE_VALUES))
        conditions: list[Condition] = []
        modevar: tuple[int, ...] = ()
        prefix = None
        parents: list[str] = [e.full_value for e in entries if e.var == var]
        parents += [e.full_else_value for e in entries if e.var == var and e.full_else_value]
        use_prefix: bool = draw(st.booleans())
        if parents and use_prefix:
            prefix = draw(st.sampled_from(parents))
            conditions.append(Condition(text=f"{var} = {prefix}", root=Relation(var=var, op="=", right=StrLit(value=prefix))))
            modevar = (0,)
        for tree in draw(st.lists(searchable_trees, max_size=2)):
            conditions.append(Condition(text="generated", root=tree))
        else_value = draw(st.one_of(st.none(), st.sampled_from(MODE_VALUES)))
        entries.append(
            ModeEntry(
                var=var,
                value=value,
                conditions=tuple(conditions),
                modevar_conditions=modevar,
                else_value=else_value,
                prefix=prefix,
            )
        )
    return entries


def mode_result(encoder: Encoder, entries: list[ModeEntry], values: dict[str, Value]) -> dict[str, str]:
    encoding = encoder.modes(entries)
    for name in VARS + ["M2"]:
        encoder.var(name)
    pairs = encoder.substitution(values)
    constraints = [z3.substitute(c, *pairs) for c in encoder.all_constraints]
    result = decide(z3.And(*constraints))
    assert isinstance(result, Refuted), result
    out: dict[str, str] = {}
    for var, final in encoding.final.items():
        present = z3.substitute(encoding.present[var], *pairs)
        if z3.is_true(result.model.eval(present, model_completion=True)):
            # The final string is determined: check that no other value is possible.
            text = result.model.eval(z3.substitute(final.s, *pairs), model_completion=True)
            assert isinstance(decide(z3.And(*constraints, z3.substitute(final.s, *pairs) != text)), Proved)
            out[var] = decode_string(result.model, z3.substitute(final.s, *pairs))
    return out


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mode_sets(), st.dictionaries(st.sampled_from(VARS + ["M2"]), values_st, max_size=4))
def test_mode_encoding_agrees_with_the_evaluator(entries: list[ModeEntry], values: dict[str, Value]) -> None:
    assert mode_result(Encoder(), entries, values) == evaluate_modes(entries, values)


def small_value_sets(entries: list[ModeEntry]) -> dict[str, list[Value | None]]:
    """For exhaustive enumeration: unset, every constant the entries mention, and two others."""
    constants: set[str] = {"zz"}
    numbers: set[float] = {7.0}
    for entry in entries:
        constants.update(v for v in (entry.full_value, entry.full_else_value) if v)
        for condition in entry.conditions:
            stack = [condition.root] if condition.root is not None else []
            while stack:
                node = stack.pop()
                if isinstance(node, Relation):
                    if isinstance(node.right, StrLit):
                        constants.add(node.right.value)
                    elif isinstance(node.right, NumLit):
                        numbers.add(node.right.value)
                elif isinstance(node, Not):
                    stack.append(node.child)
                elif isinstance(node, And | Or):
                    stack += [node.left, node.right]
    domain: list[Value | None] = [None, *sorted(constants), *sorted(numbers)]
    return {name: domain for name in ["A", "B", "MODE", "M2"]}


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mode_sets())
def test_unreachable_modes_are_confirmed_by_enumeration(entries: list[ModeEntry]) -> None:
    targets = {(e.var, v) for e in entries for v in (e.full_value, e.full_else_value) if v}
    domains = small_value_sets(entries)
    names = list(domains)
    if len(list(itertools.product(*domains.values()))) > 20_000:
        return
    reachable_by_enumeration: set[tuple[str, str]] = set()
    for combo in itertools.product(*domains.values()):
        values = {n: v for n, v in zip(names, combo, strict=True) if v is not None}
        for var, value in evaluate_modes(entries, values).items():
            reachable_by_enumeration.add((var, value))
    for var, value in sorted(targets):
        encoder = Encoder()
        encoding = encoder.modes(entries)
        goal = z3.And(encoding.present[var], encoding.final[var].s == z3.StringVal(value))
        result = decide(goal, encoder)
        if isinstance(result, Proved):
            assert (var, value) not in reachable_by_enumeration, (var, value)
        elif isinstance(result, Refuted):
            witness = {k: v for k, v in encoder.witness(result.model).items() if v is not None}
            assert evaluate_modes(entries, witness).get(var) == value, witness


def candidate_values(entries: list[ModeEntry]) -> dict[str, list[str]]:
    out: dict[str, list[str]] = {}
    for e in entries:
        for v in (e.full_value, e.full_else_value):
            if v and v not in out.setdefault(e.var, []):
                out[e.var].append(v)
    return out


@st.composite
def restricted_cases(draw: st.DrawFn) -> tuple[list[ModeEntry], dict[str, Value], Node]:
    entries = draw(mode_sets())
    allowed = candidate_values(entries)
    values: dict[str, Value] = draw(st.dictionaries(st.sampled_from(["A", "B"]), values_st, max_size=2))
    for var, options in allowed.items():
        previous = draw(st.one_of(st.none(), st.sampled_from(options)))
        if previous is not None:
            values[var] = previous
    return entries, values, draw(trees)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(restricted_cases())
def test_finite_mode_versions_agree_with_the_evaluator(case: tuple[list[ModeEntry], dict[str, Value], Node]) -> None:
    """The checker's path: previous mode values restricted, relations decided by cases."""
    entries, values, behavior_condition = case
    previous = {var: ValueSet(strings=frozenset(options)) for var, options in candidate_values(entries).items()}
    encoder = Encoder(values=previous)
    encoding = encoder.modes(entries)
    formula = encoder.condition(behavior_condition, dict(encoding.final))
    for name in VARS + ["M2"]:
        encoder.var(name)
    after = iterate_modes(entries, values)
    assert forced_value(encoder, formula, values) == evaluate(behavior_condition, after)


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mode_sets())
def test_checker_unreachable_modes_are_unreachable_over_many_iterations(entries: list[ModeEntry]) -> None:
    """The checker's fixpoint vs a breadth-first simulation of helm iterations over small value sets."""
    from ivpc.checker.smt.analysis import ModeAnalysis

    analysis = ModeAnalysis(entries, SolverConfig(rlimit=2_000_000))
    domains = small_value_sets(entries)
    inputs = ["A", "B"]
    combos = list(itertools.product(*(domains[n] for n in inputs)))
    mode_vars = sorted({e.var for e in entries})
    start: tuple[tuple[str, str | None], ...] = tuple((v, None) for v in mode_vars)
    seen_states = {start}
    frontier = [start]
    reached: set[tuple[str, str]] = set()
    while frontier:
        state = frontier.pop()
        for combo in combos:
            values: dict[str, Value] = {n: v for n, v in zip(inputs, combo, strict=True) if v is not None}
            values.update({var: val for var, val in state if val is not None})
            result = evaluate_modes(entries, values)
            reached.update(result.items())
            nxt = tuple((var, result.get(var)) for var in mode_vars)
            if nxt not in seen_states:
                seen_states.add(nxt)
                frontier.append(nxt)
    unknown = {(var, value) for var, value, _ in analysis.unknown}
    for info in analysis.values:
        key = (info.var, info.value)
        if key in unknown:
            continue
        if info.value in analysis.reachable[info.var]:
            witness = analysis.reachable[info.var][info.value]
            values = {k: v for k, v in witness.items() if isinstance(v, str | float)}
            assert evaluate_modes(entries, values).get(info.var) == info.value
        else:
            assert key not in reached, key


# ---- value sets (ivpc.checker.writers): the encoding's restriction means `ValueSet.allows` ----

value_sets_st = st.builds(
    lambda strings, numbers, free, unset, kind: ValueSet(
        strings=frozenset(strings) if kind != "number" else frozenset(),
        numbers=frozenset(numbers) if kind != "string" else frozenset(),
        free=free,
        unset=unset,
        kind=kind,
    ),
    st.lists(strings, max_size=3),
    st.lists(st.sampled_from(FLOATS), max_size=3),
    st.booleans(),
    st.booleans(),
    st.sampled_from([None, "string", "number"]),
)


@settings(max_examples=200, deadline=None)
@given(value_sets_st, st.one_of(st.none(), values_st))
def test_value_set_restriction_agrees_with_allows(allowed: ValueSet, value: Value | None) -> None:
    encoder = Encoder(values={"X": allowed})
    encoder.var("X")
    pairs = encoder.substitution({} if value is None else {"X": value})
    restriction = z3.simplify(z3.And(*[z3.substitute(c, *pairs) for c in encoder.constraints]))
    # The other side constraints (the short-decimal bound of an unset double) need a model; the
    # restriction itself is decided by substitution alone.
    assert isinstance(decide(restriction), Refuted) is allowed.allows(value), (allowed, value)
