"""The analyses the semantic rules and `ivpc modes` share: reachable modes, and the questions asked
about behaviors over them. Every answer is plain data (witness dicts, answers, indices); the rules
(ivpc.checker.semantic, ivpc.checker.mission_rules) turn them into diagnostics and `ivpc modes`
into pictures.

What "reachable" means. The helm evaluates the set blocks once per iteration; every other
variable holds, at any iteration, a value its writers can post (its value set,
ivpc.checker.writers: any value when some writer's value is unknown), and the only state carried
from one iteration to the next is each mode variable's previous value. So the set of values a
mode variable can hold is the least fixpoint of: start unset or with a value something else
writes to it (`initialize MODE = BOOT`, a flag posting `MODE = …`); a value is reachable when some
iteration, starting from such a previous value, ends with an entry assigning it. `ModeAnalysis`
computes that fixpoint with one query per candidate value and round. (Variables are treated
independently, which can only add reachable values.) A value whose subtree (the value and every
value below it, `v:…`) is unreachable is *dead*; an inner node that is never the final value but
has reachable children (ACTIVE in Bravo) is fine.

Behavior conditions are evaluated over the mode values after the iteration, with the previous
mode values restricted to reachable ones, exactly as the helm runs behaviors after `ModeSet`.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import z3

from ivpc.checker.smt.decide import Answer, Proved, Refuted, SolverConfig, Undecided, decide
from ivpc.checker.smt.encode import STRING, Encoder, ModeEncoding, raw_equals
from ivpc.checker.smt.witness import Holds, Value, Witness, make_witness
from ivpc.checker.writers import ValueSet, ValueSets
from ivpc.ir.condition import Condition, Node, NumLit, StrLit, meaning_key, relations
from ivpc.ir.evaluate import all_hold, evaluate, evaluate_modes, iterate_modes
from ivpc.ir.models import Behavior
from ivpc.ir.modes import ModeEntry
from ivpc.ir.span import Span

# An answer shown by a concrete example run through the evaluator, with no solver query.
BY_EXAMPLE = Refuted()
# At most this many example situations a fixpoint round tries before it asks Z3.
_MAX_EXAMPLES = 300


@dataclass
class ValueInfo:
    var: str
    value: str
    entry_index: int
    is_else: bool
    span: Span | None


@dataclass
class ModeAnalysis:
    """Reachable values of every mode variable, with witnesses (see the module doc).

    `value_sets` are the value sets of the inputs (ivpc.checker.writers); for a mode variable, what
    its writers other than the set blocks post. A mode variable without one is written by its
    set blocks only.
    """

    entries: Sequence[ModeEntry]
    config: SolverConfig | None = None
    value_sets: ValueSets = field(default_factory=ValueSets)
    reachable: dict[str, dict[str, Witness]] = field(default_factory=dict)
    unknown: list[tuple[str, str, str]] = field(default_factory=list)
    values: list[ValueInfo] = field(default_factory=list)
    # Familiar values per variable for witnesses (initialize values, literals); see `candidates_of`.
    preferred: dict[str, list[Value]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not self.preferred:
            self.preferred = candidates_of(self.entries, (), values=self.value_sets)
        seen: set[tuple[str, str]] = set()
        for index, entry in enumerate(self.entries):
            for value, is_else, span in (
                (entry.full_value, False, entry.span),
                (entry.full_else_value, True, entry.else_span or entry.span),
            ):
                if value and (entry.var, value) not in seen:
                    seen.add((entry.var, value))
                    self.values.append(ValueInfo(entry.var, value, index, is_else, span))
        self.mode_vars = list(dict.fromkeys(e.var for e in self.entries))
        self._shared: tuple[Encoder, ModeEncoding] | None = None
        self._tracked: tuple[Encoder, ModeEncoding] | None = None
        self._fixpoint()

    # -- what the inputs can hold --

    def previous_values(self, var: str) -> ValueSet:
        """What a mode variable's previous value can be: unset (until something writes it), a
        reachable value, or what its other writers post (free when one of those is unknown)."""
        return self.value_sets.sets.get(var, ValueSet()).with_strings(self.reachable.get(var, {}))

    def input_values(self) -> ValueSets:
        """The value sets every encoding of this analysis restricts its inputs with."""
        return ValueSets({**self.value_sets.sets, **{var: self.previous_values(var) for var in self.mode_vars}})

    def start(self) -> dict[str, Value]:
        """The start-up state: what `initialize` posts."""
        return self.value_sets.start()

    # -- encodings --

    def shared(self) -> tuple[Encoder, ModeEncoding]:
        """One encoding of the mode set for every query that only reads it (built on first use).

        Encoding the mode set is most of a query's cost; formulas added for one behavior define
        only their own auxiliary constants, so later queries can share the encoder."""
        if self._shared is None:
            self._shared = self.fresh()
        return self._shared

    def tracked(self) -> tuple[Encoder, ModeEncoding]:
        """One encoding whose entries' definitions are tracked assumptions (for unsat cores over
        the set blocks), shared by every query that needs one (built on first use)."""
        if self._tracked is None:
            self._tracked = self.fresh(track=True)
        return self._tracked

    def fresh(self, track: bool = False) -> tuple[Encoder, ModeEncoding]:
        """A new encoder with the mode set encoded, every input restricted to its value set."""
        encoder = Encoder(unparsed_is_free=True, values=self.input_values())
        return encoder, encoder.modes(self.entries, track=track)

    def assigned(self, encoding: ModeEncoding, var: str, value: str) -> Any:
        """The situation: an entry assigns `value` to `var` in this iteration."""
        fires = [t.fires_value if not is_else else t.fires_else for t in encoding.traces for is_else in (False, True)
                 if t.entry.var == var and (t.entry.full_else_value if is_else else t.entry.full_value) is not None]
        return z3.And(z3.Or(*fires), raw_equals(encoding.final[var], value))

    def decide(self, situation: Any, encoder: Encoder, tracked: Mapping[str, Any] | None = None) -> Answer:
        return decide(situation, encoder, self.config, tracked)

    # -- the fixpoint --

    def _fixpoint(self) -> None:
        """The least fixpoint, one round per growth of the reachable sets. A value an example
        situation reaches (through the evaluator) needs no query; the round's encoding is built
        only for the values no example reaches."""
        self.reachable = {var: {} for var in self.mode_vars}
        changed = True
        while changed:
            changed = False
            values = self.input_values()
            start = self.start()
            examples = self._examples(
                values, [start, *({**start, **w} for reached in self.reachable.values() for w in reached.values())]
            )
            encoded: tuple[Encoder, ModeEncoding] | None = None
            for info in self.values:
                if info.value in self.reachable[info.var]:
                    continue
                shown = next(
                    (e for e, after in examples if e.get(info.var) != info.value and after.get(info.var) == info.value),
                    None,
                )
                if shown is None:
                    encoder, encoding = encoded = encoded or self.fresh()
                    answer = self.decide(self.assigned(encoding, info.var, info.value), encoder)
                    if isinstance(answer, Undecided):
                        # Undecided counts as reachable: nothing is claimed about it.
                        self.unknown.append((info.var, info.value, answer.reason))
                        self.reachable[info.var][info.value] = {}
                        changed = True
                    if not isinstance(answer, Refuted):
                        continue
                    shown = {k: v for k, v in encoder.witness(answer.model).items() if v is not None}
                witness = self.reachable[info.var][info.value] = self._mode_witness(shown, info.var, info.value, values)
                changed = True
                # What this witness reaches, with one more variable changed, may reach more.
                examples += self._examples(values, [{**start, **witness}], len(examples))

    def _examples(
        self, values: ValueSets, bases: Iterable[dict[str, Value]], have: int = 0
    ) -> list[tuple[dict[str, Value], dict[str, str]]]:
        """Situations to try before Z3, each with the mode values after one iteration from it: each
        base (the start-up state, a reachable value's witness on top of it) and the base with one
        variable the set blocks read set to a familiar value. Only situations the inputs' value
        sets allow (the soundness tests hold the evaluator equal to the encoding on them), and at
        most `_MAX_EXAMPLES` in a round (`have` already tried)."""
        read = sorted({r.var for e in self.entries for c in e.conditions for r in relations(c.root)})
        found: list[dict[str, Value]] = []
        for base in bases:
            for situation in [base, *({**base, var: v} for var in read for v in self.preferred.get(var, ()))]:
                if have + len(found) >= _MAX_EXAMPLES:
                    break
                if situation not in found and values.admissible(situation):
                    found.append(situation)
        return [(situation, evaluate_modes(self.entries, situation)) for situation in found]

    def _mode_witness(self, model: Mapping[str, Value | None], var: str, value: str, values: ValueSets) -> Witness:
        """The model's assignment, minimised with the evaluator to what is needed to reach `value`."""

        def reaches(assignment: dict[str, Value]) -> bool:
            return evaluate_modes(self.entries, assignment).get(var) == value

        witness = make_witness(model, reaches, values, self.preferred)
        return witness if witness is not None else {k: v for k, v in model.items() if v is not None}

    def candidates(self) -> list[dict[str, Value]]:
        """Concrete situations inside the encoding's model space: the start-up state, and each mode
        value's witness on top of it. A question one of them answers needs no solver (they are run
        through the evaluator, which the soundness tests hold equal to the encoding)."""
        start = self.start()
        values = self.input_values()
        out: list[dict[str, Value]] = [start] if values.admissible(start) else []
        for reached in self.reachable.values():
            for witness in reached.values():
                candidate = {**start, **witness}
                if candidate not in out and values.admissible(candidate):
                    out.append(candidate)
        return out

    def dead(self, var: str, value: str) -> bool:
        reach = self.reachable.get(var, {})
        return value not in reach and not any(r.startswith(value + ":") for r in reach)

    # -- behaviors --

    def runs(self, encoder: Encoder, encoding: ModeEncoding, behavior: Behavior) -> Any:
        """The situation: the behavior's conditions hold after the mode set is evaluated."""
        return encoder.conditions([c.root for c in behavior.conditions], dict(encoding.final))

    def running(self, behavior: Behavior, values: Mapping[str, Value]) -> bool:
        """The evaluator's answer to `runs` on one assignment."""
        return all_hold(behavior.conditions, iterate_modes(self.entries, values))

    def behavior_witness(self, behavior: Behavior) -> Witness | Undecided | None:
        """An assignment (previous mode values included) under which the behavior's conditions hold
        after the mode set is evaluated, minimised with the evaluator; None when it never runs (or
        no model replays), `Undecided` when Z3 gave no answer."""
        encoder, encoding = self.fresh()
        answer = self.decide(self.runs(encoder, encoding, behavior), encoder)
        if isinstance(answer, Undecided):
            return answer
        if not isinstance(answer, Refuted):
            return None
        preferred = {**self.preferred}
        for var, extra in candidates_of((), behavior.conditions).items():
            preferred[var] = [*preferred.get(var, []), *[v for v in extra if v not in preferred.get(var, [])]]
        return make_witness(
            encoder.witness(answer.model), lambda v: self.running(behavior, v), self.input_values(), preferred
        )

    def witness_of(self, model: Any, encoder: Encoder, holds: Holds) -> Witness | None:
        """A replayable witness of a model of the shared encoding (see ivpc.checker.smt.witness)."""
        return make_witness(encoder.witness(model), holds, self.input_values(), self.preferred)


# ---------------------------------------------------------------------------------------------
# Questions about behaviors (M020, M021, M022, M101, M105, M106)
# ---------------------------------------------------------------------------------------------


class BehaviorQueries:
    """Questions about behaviors over one analysis's shared encoding, each answered from examples
    first (the analysis's candidate situations, through the evaluator) and by Z3 otherwise."""

    def __init__(self, analysis: ModeAnalysis) -> None:
        self.analysis = analysis
        self.after = [iterate_modes(analysis.entries, c) for c in analysis.candidates()]
        self._decided: dict[tuple[object, ...], tuple[Answer, Answer | None]] = {}

    def _formula(self, root: Node) -> Any:
        encoder, encoding = self.analysis.shared()
        return encoder.condition(root, dict(encoding.final))

    def _decide(self, situation: Any, tracked: Mapping[str, Any] | None = None) -> Answer:
        encoder, _ = self.analysis.shared()
        return self.analysis.decide(situation, encoder, tracked)

    def condition(self, root: Node) -> tuple[Answer, Answer | None]:
        """(can it hold, can it fail): for each, Refuted shows it can, Proved that it cannot. The
        second is None when the first is not Refuted. Conditions with one meaning are decided once
        (`MODE==SURVEYING` in five behaviors)."""
        key = meaning_key(root)
        if key not in self._decided:
            outcomes = {evaluate(root, values) for values in self.after}
            holds = BY_EXAMPLE if True in outcomes else self._decide(self._formula(root))
            fails = None
            if isinstance(holds, Refuted):
                fails = BY_EXAMPLE if False in outcomes else self._decide(z3.Not(self._formula(root)))
            self._decided[key] = (holds, fails)
        return self._decided[key]

    def conflict(self, conditions: Sequence[Condition]) -> Answer:
        """Can the conditions hold together? Proved names the indices (as strings) of a conflicting
        subset in its core."""
        roots = [c.root for c in conditions]
        if any(all(evaluate(r, values) for r in roots if r is not None) for values in self.after):
            return BY_EXAMPLE
        tracked = {str(i): self._formula(r) for i, r in enumerate(roots) if r is not None}
        return self._decide(z3.BoolVal(True), tracked)

    def can_run(self, behavior: Behavior) -> Answer:
        """Can the behavior's conditions all hold in some reachable situation?"""
        if any(self.analysis.running(behavior, values) for values in self.analysis.candidates()):
            return BY_EXAMPLE
        encoder, encoding = self.analysis.shared()
        return self._decide(self.analysis.runs(encoder, encoding, behavior))

    def missing_decision(
        self, producers: Sequence[Behavior], deciders: Sequence[Behavior]
    ) -> tuple[Answer, Witness | None]:
        """A situation where some producer runs and no decider does (MissingDecVars), with its
        witness when one replays through the evaluator."""
        encoder, encoding = self.analysis.shared()
        situation = z3.And(
            z3.Or(*[self.analysis.runs(encoder, encoding, b) for b in producers]),
            *[z3.Not(self.analysis.runs(encoder, encoding, b)) for b in deciders],
        )
        answer = self._decide(situation)
        if not isinstance(answer, Refuted):
            return answer, None

        def missing(values: dict[str, Value]) -> bool:
            return any(self.analysis.running(b, values) for b in producers) and not any(
                self.analysis.running(b, values) for b in deciders
            )

        return answer, self.analysis.witness_of(answer.model, encoder, missing)

    def anything_runs_in(self, var: str, value: str, behaviors: Sequence[Behavior]) -> Answer:
        """Can some behavior run in an iteration that assigns `var = value`?"""
        encoder, encoding = self.analysis.shared()
        runs = [self.analysis.runs(encoder, encoding, b) for b in behaviors]
        return self._decide(z3.And(self.analysis.assigned(encoding, var, value), z3.Or(*runs)))


# ---------------------------------------------------------------------------------------------
# Why a declared mode value is dead (M001, M002, M003)
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Overwriter:
    entry_index: int
    values: tuple[str, ...]  # the values it assigns over the dead one (its value, its else value)


@dataclass(frozen=True)
class DeadValue:
    """Why a declared mode value is never the mode: either its entry fires but later entries
    always replace the value (`overwriters`), or it never fires (`core`: the entries that together
    prevent it; `never`: indices of its own conditions that never hold when it is evaluated)."""

    info: ValueInfo
    fires: bool
    overwriters: tuple[Overwriter, ...] = ()
    core: tuple[int, ...] = ()
    never: tuple[int, ...] = ()


def explain_dead(analysis: ModeAnalysis, info: ValueInfo) -> DeadValue:
    """Why a dead value is dead, from the shared encoding and one tracked encoding per analysis."""
    encoder, encoding = analysis.shared()
    trace = encoding.traces[info.entry_index]
    fires = trace.fires_else if info.is_else else trace.fires_value
    if isinstance(analysis.decide(fires, encoder), Refuted):
        return DeadValue(info, True, overwriters=_overwriters(analysis, info, encoder, encoding, fires))
    tracked_encoder, tracked_encoding = analysis.tracked()
    tracked_trace = tracked_encoding.traces[info.entry_index]
    tracked = {f"entry{t.index}": t.definition for t in tracked_encoding.traces if t.index != info.entry_index}
    answer = analysis.decide(z3.Or(tracked_trace.fires_value, tracked_trace.fires_else), tracked_encoder, tracked)
    core = tuple(sorted(int(n.removeprefix("entry")) for n in answer.core)) if isinstance(answer, Proved) else ()
    never: tuple[int, ...] = ()
    if core:
        never = tuple(
            i for i, formula in enumerate(trace.conditions) if isinstance(analysis.decide(formula, encoder), Proved)
        )
    return DeadValue(info, False, core=core, never=never)


def _overwriters(
    analysis: ModeAnalysis, info: ValueInfo, encoder: Encoder, encoding: ModeEncoding, fires: Any
) -> tuple[Overwriter, ...]:
    """The later entries of the same variable that can assign another value in an iteration where
    the dead value's entry fires, each with the values it can assign then."""
    out: list[Overwriter] = []
    for trace in encoding.traces[info.entry_index + 1 :]:
        if trace.entry.var != info.var:
            continue
        outside = [
            (v, f)
            for v, f in ((trace.entry.full_value, trace.fires_value), (trace.entry.full_else_value, trace.fires_else))
            if v and not (v == info.value or v.startswith(info.value + ":"))
        ]
        if not outside:
            continue
        their_fire = z3.Or(*[f for _, f in outside])
        if isinstance(analysis.decide(z3.And(fires, their_fire), encoder), Refuted):
            assigned = tuple(v for v, f in outside if isinstance(analysis.decide(z3.And(fires, f), encoder), Refuted))
            out.append(Overwriter(trace.index, assigned))
    return tuple(out)


# ---------------------------------------------------------------------------------------------
# The behavior-by-mode matrix of `ivpc modes --matrix`
# ---------------------------------------------------------------------------------------------


def leaf_modes(analysis: ModeAnalysis, is_parent: Any) -> list[tuple[str, str]]:
    """(variable, value) of every declared value that no other declared value has as its parent."""
    leaves: list[tuple[str, str]] = []
    for var in analysis.mode_vars:
        values = [i.value for i in analysis.values if i.var == var]
        leaves += [(var, v) for v in values if not any(is_parent(o, v) for o in values)]
    return leaves


def runs_at_leaf(analysis: ModeAnalysis, behavior: Behavior, var: str, value: str) -> bool | None:
    """Can the behavior run while `var` is `value` after the iteration? True, False, or None when
    Z3 gave no answer (shown as undecided, never as either)."""
    if value not in analysis.reachable.get(var, {}):
        return False
    encoder, encoding = analysis.shared()
    final = encoding.final[var]
    at_leaf = z3.And(final.tag == STRING, raw_equals(final, value))
    answer = analysis.decide(z3.And(analysis.runs(encoder, encoding, behavior), at_leaf), encoder)
    if isinstance(answer, Undecided):
        return None
    return isinstance(answer, Refuted)


# ---------------------------------------------------------------------------------------------
# Familiar values for witnesses
# ---------------------------------------------------------------------------------------------


def candidates_of(
    entries: Iterable[ModeEntry],
    conditions: Iterable[Condition],
    initializations: Iterable[Any] = (),
    values: ValueSets | None = None,
) -> dict[str, list[Value]]:
    """Values a mission uses for each variable: initialize values, what its writers post, then
    compared literals."""
    out: dict[str, list[Value]] = {}

    def add(var: str, value: Value) -> None:
        if value not in out.setdefault(var, []):
            out[var].append(value)

    for init in initializations:
        add(init.var, float(init.value) if init.numeric else init.value)
    for var, allowed in (values or ValueSets()).items():
        for value in allowed.candidates():
            add(var, value)
    all_conditions = [*conditions, *(c for e in entries for c in e.conditions)]
    for condition in all_conditions:
        for rel in relations(condition.root):
            if isinstance(rel.right, StrLit):
                add(rel.var, rel.right.value)
            elif isinstance(rel.right, NumLit):
                add(rel.var, rel.right.value)
    for entry in entries:
        for mode_value in (entry.full_value, entry.full_else_value):
            if mode_value:
                add(entry.var, mode_value)
    # For `!=` tests, a value the mission never compares with is often what is wanted.
    for var in out:
        add(var, "false" if "false" not in out[var] else "other")
    return out
