"""Witnesses: the assignment a Z3 model gives, made small and familiar with the evaluator.

A witness is a plain `{VAR: value}` dict (a string or a double; a variable left out is unset). It
shows a situation the helm can be in: the evaluator (ivpc.ir.evaluate) confirms what it claims
both on the witness alone and on the start-up state with the witness's posts on top (what
`initialize` posted, then these values), and each of its values is one its variable can hold
(ivpc.checker.writers). No z3 here: a model is read by `Encoder.witness` first.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

from ivpc.checker.writers import ValueSets

Value = str | float
Witness = dict[str, Value]
Holds = Callable[[dict[str, Value]], bool]


def replayable(holds: Holds, values: ValueSets | None = None) -> Holds:
    """`holds` made strict: true on the witness alone and on start-up plus the witness, with every
    value one its variable can hold."""
    if values is None:
        return holds
    start = values.start()

    def ok(witness: dict[str, Value]) -> bool:
        situation = {**start, **witness}
        return values.admissible(situation) and holds(dict(witness)) and holds(situation)

    return ok


def minimise_witness(witness: Mapping[str, Value | None], holds: Holds) -> Witness:
    """Drop every variable that can stay unset while `holds` stays true.

    Greedy, one variable at a time in name order, so the result is deterministic.
    """
    current = {k: v for k, v in witness.items() if v is not None}
    if not holds(dict(current)):
        return current
    for name in sorted(current):
        trial = {k: v for k, v in current.items() if k != name}
        if holds(trial):
            current = trial
    return current


def prettify_witness(witness: Mapping[str, Value], holds: Holds, candidates: Mapping[str, Sequence[Value]]) -> Witness:
    """Replace solver-chosen values (`""`, `"\\x12"`, 0.000001) by familiar ones where possible.

    For each variable, in name order, the first candidate (values the mission itself uses for
    it) that keeps `holds` true replaces the model's value. `holds` runs the evaluator, so the
    result is still a witness.
    """
    current = dict(witness)
    for name in sorted(current):
        for candidate in candidates.get(name, ()):
            if candidate == current[name]:
                break
            trial = {**current, name: candidate}
            if holds(trial):
                current = trial
                break
    return current


def make_witness(
    model_values: Mapping[str, Value | None],
    holds: Holds,
    values: ValueSets | None = None,
    candidates: Mapping[str, Sequence[Value]] | None = None,
) -> Witness | None:
    """The witness of a model's assignment: minimised, then made familiar, always replayable
    (see `replayable`). None when the assignment does not replay (the model is outside what the
    evaluator confirms: claim nothing)."""
    strict = replayable(holds, values)
    found = {k: v for k, v in model_values.items() if v is not None}
    if not strict(found):
        return None
    return prettify_witness(minimise_witness(found, strict), strict, candidates or {})
