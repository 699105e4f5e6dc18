"""Semantic rules over a BehaviorFile, proved with Z3 (issue 4). Codes M001-M099.

Every rule uses the Z3 encoding (ivpc.checker.z3_encoding), which means what the runtime
evaluator means; z3 is imported inside the functions, never when ivpc starts.

What "reachable" means. The helm evaluates the set blocks once per iteration; every variable
other than the mode variables can take any value at any iteration, and the only state carried
from one iteration to the next is each mode variable's previous value. So the set of values a
mode variable can hold is the least fixpoint of: start unset or with a value something else
writes to it (`initialize MODE = BOOT`, a flag posting `MODE = …`); a value is reachable when some
iteration, starting from such a previous value, ends with an entry assigning it. When one of those
other writers posts a value the file does not state, the previous value is left free.
`ModeAnalysis` computes that fixpoint with one query per candidate value and round. (Mode
variables are treated independently, which can only add reachable values; writers of the mode
variable outside the behavior file, such as a viewer button, are not seen.) A value whose
subtree (the value and every value below it, `v:…`) is unreachable is *dead*; an inner node that
is never the final value but has reachable children (ACTIVE in Bravo) is fine.

Behavior conditions are evaluated over the mode values after the iteration, with the previous
mode values restricted to reachable ones, exactly as the helm runs behaviors after `ModeSet`.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from ivpc.diagnostics import Code, Diagnostic, Related, Severity
from ivpc.ir.condition import (
    Condition,
    NestedRelation,
    Node,
    NumLit,
    StrLit,
    is_number,
    meaning_key,
    relations,
)
from ivpc.ir.evaluate import component_match
from ivpc.ir.modes import ModeEntry
from ivpc.ir.span import Span

if TYPE_CHECKING:
    from ivpc.checker.engine import RuleInput
    from ivpc.checker.z3_encoding import Encoder, ModeEncoding, SolverConfig
    from ivpc.ir.models import Behavior, BehaviorFile

M001_UNREACHABLE_MODE = Code(
    "M001",
    Severity.WARNING,
    "mode can never be reached",
    doc="""## What it detects
A mode value declared by a set block (its value or its else value) that the mode variable can
never hold, neither itself nor any mode below it, under today's helm. The message names the set
blocks that together make it unreachable (an unsat core).

## Why it matters
Behaviors tied to that mode never run; usually a parent condition names a value that is never
the current mode, or the block's conditions contradict each other.

## Example
```
set MODE = ACTIVE { DEPLOY = true } INACTIVE
set MODE = SURVEY { MODE = ACTIV }
```

## Fix
Correct the parent condition (`MODE = ACTIVE`) or the contradicting conditions.
""",
)

M002_OVERWRITTEN_MODE = Code(
    "M002",
    Severity.WARNING,
    "mode is always overwritten by a later set block",
    doc="""## What it detects
A set block that does assign its mode, but a later block for the same variable always assigns
another value in the same iteration, so the mode (and its children) is never in force. The classic
case is the manual's Figure 14: two top-level blocks, the second with an else value.

## Why it matters
Today's pHelmIvP applies an else value whenever the block's parent conditions hold, which is
vacuously true for a top-level block, and the last assignment wins. The manual describes a
different reading (a block is skipped unless its parent is the current mode) under which the mode
would be reachable; missions written from the manual silently lose whole subtrees.

## Example
```
set MODE = Alpha { MISSION = SURVEYING }
set MODE = Bravo { MISSION = LOITERING } Charlie
```
`Bravo`'s else value `Charlie` overwrites `Alpha` whenever `MISSION != LOITERING`.

## Fix
Give the later block a condition that excludes the earlier case, or declare one top-level block
with an else value and make the others its children, e.g. `set MODE = Charlie { MISSION !=
SURVEYING; MISSION != LOITERING }`.
""",
)

M003_SHADOWED_ENTRY = Code(
    "M003",
    Severity.WARNING,
    "set block is shadowed by an earlier sibling",
    doc="""## What it detects
A set block whose conditions could hold, but never do when it is evaluated because an earlier
block with the same parent always matches first (the first matching sibling wins: after it
assigns `ACTIVE:X`, a later `MODE = ACTIVE` is false).

## Why it matters
The shadowed mode is never entered; its behaviors never run.

## Example
```
set MODE = RETURNING { MODE = ACTIVE; DEPLOY = true }
set MODE = DOCKING   { MODE = ACTIVE; DEPLOY = true; DOCK = true }
```

## Fix
Order the more specific block first, or make the conditions exclusive.
""",
)

M010_UNDECLARED_MODE_VALUE = Code(
    "M010",
    Severity.WARNING,
    "condition names a mode that is not declared",
    doc="""## What it detects
A behavior condition or set-block condition that compares a mode variable with a value no set
block declares (`MODE == SURVEYNG` where the modes are `SURVEYING`, `RETURNING`, ...).

## Why it matters
The comparison is never true (or `!=` is always true): a behavior that should run in that mode
never does. Today's helm does not check this.

## Example
`condition = MODE == SURVEYNG`

## Fix
Use a declared mode name (the message suggests the closest one).
""",
)

M011_MODE_VARIABLE_CASE = Code(
    "M011",
    Severity.WARNING,
    "mode variable differs from another only by case",
    doc="""## What it detects
Set blocks that declare mode variables whose names differ only by letter case (`MODE` and
`Mode`), as the manual's Figure 14 does for its level-3 blocks.

## Why it matters
Variable names are case-sensitive: `Set Mode = Sierra` declares a separate variable `Mode`, not a
child of `MODE`, so it is not part of the hierarchy the author meant.

## Example
`Set Mode = Sierra { MODE = Alpha:Echo }`

## Fix
Spell the variable the same way in every block (`Set MODE = Sierra`).
""",
)

M020_BEHAVIOR_NEVER_RUNS = Code(
    "M020",
    Severity.WARNING,
    "behavior can never run",
    doc="""## What it detects
A behavior whose `condition` lines can never all hold together, given the mode declarations
(today's helm semantics: unset variables and type mismatches make a relation false). The message
names the conditions (and set blocks) responsible (an unsat core).

## Why it matters
The behavior never becomes active; whatever it was meant to do never happens.

## Example
```
condition = MODE == SURVEYING
condition = MODE == RETURNING
```

## Fix
Correct the conditions; a behavior with several `condition` lines needs all of them true at once.
""",
)

M021_CONDITION_ALWAYS_TRUE = Code(
    "M021",
    Severity.INFO,
    "condition is always true",
    doc="""## What it detects
A behavior condition that holds under every assignment (given the mode declarations).

## Why it matters
It has no effect; often a sign that the intended variable or value is misspelled.

## Example
`condition = MODE != SURVEYNG` (no such mode; but note `!=` is false while MODE is unset).

## Fix
Remove it, or correct what it compares.
""",
)

M022_CONDITION_ALWAYS_FALSE = Code(
    "M022",
    Severity.WARNING,
    "condition is always false",
    doc="""## What it detects
A single behavior condition that can never hold, e.g. `MODE = SURVEYING` when the mode value is
always `ACTIVE:SURVEYING` (use `==` for a component match), or a relation with a nested relation.

## Why it matters
The behavior never runs.

## Example
`condition = MODE = SURVEYING` with `set MODE = SURVEYING { MODE = ACTIVE }`.

## Fix
Use `MODE == SURVEYING`, or the full value `MODE = ACTIVE:SURVEYING`.
""",
)

M030_CASE_DIVERGENCE = Code(
    "M030",
    Severity.WARNING,
    "string comparison differs only by case from a posted value",
    doc="""## What it detects
A condition comparing a variable with a string that differs only by letter case from a value the
file posts to that variable (`initialize`, a flag, or a mode value): `DEPLOY = TRUE` while the
file initialises `DEPLOY = true`.

## Why it matters
Today's helm compares strings case-sensitively, so the comparison fails; the manual says matching
is case-insensitive, under which it would succeed. The mission behaves differently from what the
manual promises.

## Example
```
initialize DEPLOY = true
condition = DEPLOY = TRUE
```

## Fix
Spell the value exactly as it is posted.
""",
)

M090_SOLVER_UNKNOWN = Code(
    "M090",
    Severity.INFO,
    "semantic check gave no answer",
    doc="""## What it detects
A semantic question (is this mode reachable, can this behavior run) that Z3 could not answer
within its resource limit (`z3-rlimit`), or that lies outside the encoding's model space.

## Why it matters
Nothing is claimed about that item; other findings are unaffected.

## Example
A `==` between two variables (`MODE == $(OTHER)`) over free strings.

## Fix
None needed; raise the resource limit (`--z3-rlimit`, `z3-rlimit` in `ivpc.toml`) to try harder.
""",
)


# ---------------------------------------------------------------------------------------------
# The mode analysis (shared by the rules)
# ---------------------------------------------------------------------------------------------


@dataclass
class ValueInfo:
    var: str
    value: str
    entry_index: int
    is_else: bool
    span: Span | None


@dataclass
class ModeAnalysis:
    """Reachable values of every mode variable, with witnesses (see the module doc)."""

    entries: Sequence[ModeEntry]
    config: SolverConfig | None = None
    reachable: dict[str, dict[str, dict[str, object]]] = field(default_factory=dict)
    unknown: list[tuple[str, str, str]] = field(default_factory=list)
    values: list[ValueInfo] = field(default_factory=list)
    # Familiar values per variable for witnesses (initialize values, literals); see `candidates_of`.
    preferred: dict[str, list[str | float]] = field(default_factory=dict)
    # What writers other than the set blocks post to each mode variable (see `written_outside`):
    # strings a previous value can also be; None when some such value is unknown or a number.
    outside: dict[str, frozenset[str] | None] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not self.preferred:
            self.preferred = candidates_of(self.entries, ())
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
        self._shared: tuple[Encoder, ModeEncoding, Any] | None = None
        self._fixpoint()

    def shared(self) -> tuple[Encoder, ModeEncoding, Any]:
        """One encoding of the mode set for every query that only reads it (built on first use).

        Encoding the mode set is most of a query's cost; formulas added for one behavior define
        only their own auxiliary constants, so later queries can share the encoder."""
        if self._shared is None:
            self._shared = self.fresh()
        return self._shared

    def fresh(self, track: bool = False) -> tuple[Encoder, ModeEncoding, Any]:
        """A new encoder with the mode set encoded, previous values restricted to reachable ones."""
        import z3

        from ivpc.checker.z3_encoding import Encoder

        encoder = Encoder(unparsed_is_free=True)
        previous = {}
        for var in self.mode_vars:
            allowed = self.previous_values(var)
            if allowed is not None:
                previous[var] = sorted(allowed)
        encoding = encoder.modes(self.entries, track=track, previous_values=previous)
        return encoder, encoding, z3.BoolVal(True)

    def assigned(self, encoding: ModeEncoding, var: str, value: str) -> Any:
        import z3

        from ivpc.checker.z3_encoding import raw_equals

        fires = [t.fires_value if not is_else else t.fires_else for t in encoding.traces for is_else in (False, True)
                 if t.entry.var == var and (t.entry.full_else_value if is_else else t.entry.full_value) is not None]
        return z3.And(z3.Or(*fires), raw_equals(encoding.final[var], value))

    def _fixpoint(self) -> None:
        from ivpc.checker.z3_encoding import Verdict, solve

        self.reachable = {var: {} for var in self.mode_vars}
        changed = True
        while changed:
            changed = False
            encoder, encoding, restriction = self.fresh()
            for info in self.values:
                if info.value in self.reachable[info.var]:
                    continue
                goal = self.assigned(encoding, info.var, info.value)
                result = solve(encoder, _and(goal, restriction), self.config)
                if result.verdict is Verdict.SAT:
                    self.reachable[info.var][info.value] = self._mode_witness(
                        encoder.witness(result.model), info.var, info.value
                    )
                    changed = True
                elif result.verdict is Verdict.UNKNOWN:
                    # Unknown counts as reachable: nothing is claimed about it.
                    self.unknown.append((info.var, info.value, result.reason))
                    self.reachable[info.var][info.value] = {}
                    changed = True

    def _mode_witness(self, witness: dict[str, str | float | None], var: str, value: str) -> dict[str, object]:
        """The model's assignment, minimised with the evaluator to what is needed to reach `value`."""
        from ivpc.checker.z3_encoding import minimise_witness, prettify_witness
        from ivpc.ir.evaluate import evaluate_modes

        def reaches(values: dict[str, str | float]) -> bool:
            return evaluate_modes(self.entries, values).get(var) == value

        return dict(prettify_witness(minimise_witness(witness, reaches), reaches, self.preferred))

    def candidates(self) -> list[dict[str, str | float]]:
        """Concrete input assignments inside the encoding's model space: nothing posted, and each
        mode value's witness. A question one of them answers needs no solver (they are run through
        the evaluator, which the soundness tests hold equal to the encoding)."""
        out: list[dict[str, str | float]] = [{}]
        for values in self.reachable.values():
            for witness in values.values():
                candidate = {k: v for k, v in witness.items() if isinstance(v, (str, float))}
                if candidate not in out and self._admissible(candidate):
                    out.append(candidate)
        return out

    def previous_values(self, var: str) -> set[str] | None:
        """The strings a mode variable's previous value can be (besides unset): the reachable values
        and what other writers post; None (free) when one of those writers' values is unknown."""
        outside = self.outside.get(var, frozenset())
        return None if outside is None else {*self.reachable.get(var, {}), *outside}

    def _admissible(self, values: Mapping[str, str | float]) -> bool:
        """Whether every mode variable's previous value is one `fresh` allows."""
        for var in self.mode_vars:
            value = values.get(var)
            allowed = self.previous_values(var)
            if value is not None and allowed is not None and not (isinstance(value, str) and value in allowed):
                return False
        return True

    def dead(self, var: str, value: str) -> bool:
        reach = self.reachable.get(var, {})
        return value not in reach and not any(r.startswith(value + ":") for r in reach)


def behavior_witness(analysis: ModeAnalysis, behavior: Behavior) -> dict[str, object] | None:
    """An assignment (previous mode values included) under which the behavior's conditions hold
    after the mode set is evaluated, minimised with the evaluator; None if none was found."""
    from ivpc.checker.z3_encoding import Verdict, minimise_witness, prettify_witness, solve
    from ivpc.ir.evaluate import all_hold, iterate_modes

    encoder, encoding, restriction = analysis.fresh()
    goal = encoder.conditions([c.root for c in behavior.conditions], dict(encoding.final))
    result = solve(encoder, _and(goal, restriction), analysis.config)
    if result.verdict is not Verdict.SAT:
        return None

    def runs(values: dict[str, str | float]) -> bool:
        return all_hold(behavior.conditions, iterate_modes(analysis.entries, values))

    witness = encoder.witness(result.model)
    if not runs({k: v for k, v in witness.items() if v is not None}):
        return None
    preferred = {**analysis.preferred}
    for var, extra in candidates_of((), behavior.conditions).items():
        preferred[var] = [*preferred.get(var, []), *[v for v in extra if v not in preferred.get(var, [])]]
    return dict(prettify_witness(minimise_witness(witness, runs), runs, preferred))


def candidates_of(
    entries: Iterable[ModeEntry], conditions: Iterable[Condition], initializations: Iterable[Any] = ()
) -> dict[str, list[str | float]]:
    """Values a mission uses for each variable: initialize values, then compared literals."""
    out: dict[str, list[str | float]] = {}

    def add(var: str, value: str | float) -> None:
        if value not in out.setdefault(var, []):
            out[var].append(value)

    for init in initializations:
        add(init.var, float(init.value) if init.numeric else init.value)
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


def _and(*formulas: Any) -> Any:
    import z3

    return z3.And(*formulas)


def _entry_label(entry: ModeEntry) -> str:
    line = f" (line {entry.span.line})" if entry.span else ""
    return f"`set {entry.var} = {entry.value}`{line}"


def _related(entries: Iterable[ModeEntry], message: str) -> tuple[Related, ...]:
    return tuple(Related(span=e.span, message=message) for e in entries if e.span is not None)


# ---------------------------------------------------------------------------------------------
# Mode rules
# ---------------------------------------------------------------------------------------------


def mode_findings(bhv: BehaviorFile, analysis: ModeAnalysis | None = None) -> list[Diagnostic]:
    """M001 unreachable, M002 overwritten (Figure 14), M003 shadowed, M011 case, M090 unknown."""
    from ivpc.checker.z3_encoding import Verdict, solve

    entries = list(bhv.modes)
    if not entries:
        return []
    analysis = analysis or ModeAnalysis(entries)
    out: list[Diagnostic] = []
    out += _mode_variable_case(entries)
    for var, value, reason in analysis.unknown:
        out.append(M090_SOLVER_UNKNOWN(f"could not decide whether {var} = `{value}` is reachable ({reason})"))
    for info in analysis.values:
        if not analysis.dead(info.var, info.value):
            continue
        entry = entries[info.entry_index]
        encoder, encoding, restriction = analysis.fresh()
        trace = encoding.traces[info.entry_index]
        fires = trace.fires_else if info.is_else else trace.fires_value
        can_fire = solve(encoder, _and(fires, restriction), analysis.config)
        if can_fire.verdict is Verdict.SAT:
            out.append(_overwritten(entries, analysis, info, encoder, encoding, restriction, fires))
            continue
        out.append(_never_assigned(entries, analysis, info, entry))
    return out


def _overwritten(
    entries: Sequence[ModeEntry],
    analysis: ModeAnalysis,
    info: ValueInfo,
    encoder: Encoder,
    encoding: ModeEncoding,
    restriction: Any,
    fires: Any,
) -> Diagnostic:
    """The entry assigns `info.value`, but later entries always replace it (the Figure 14 case)."""
    import z3

    from ivpc.checker.z3_encoding import Verdict, solve

    overwriters: list[ModeEntry] = []
    overwriting_values: list[list[str]] = []
    for trace in encoding.traces[info.entry_index + 1 :]:
        if trace.entry.var != info.var:
            continue
        outside = [
            v
            for v, f in ((trace.entry.full_value, trace.fires_value), (trace.entry.full_else_value, trace.fires_else))
            if v and not (v == info.value or v.startswith(info.value + ":"))
        ]
        if not outside:
            continue
        their_fire = z3.Or(
            *[
                f
                for v, f in ((trace.entry.full_value, trace.fires_value), (trace.entry.full_else_value, trace.fires_else))
                if v in outside
            ]
        )
        if solve(encoder, _and(fires, restriction, their_fire), analysis.config).verdict is Verdict.SAT:
            overwriters.append(trace.entry)
            overwriting_values.append(
                [
                    v
                    for v, f in (
                        (trace.entry.full_value, trace.fires_value),
                        (trace.entry.full_else_value, trace.fires_else),
                    )
                    if v in outside
                    and solve(encoder, _and(fires, restriction, f), analysis.config).verdict is Verdict.SAT
                ]
            )
    entry = entries[info.entry_index]
    first = overwriters[0] if overwriters else None
    how = ""
    if first is not None:
        assigned = overwriting_values[0]
        what = " or ".join(
            f"its else value `{v}`" if v == first.full_else_value and v != first.full_value else f"`{v}`"
            for v in assigned
        )
        gate = (
            "; a top-level block's else value applies whenever its own conditions fail"
            if first.full_else_value in assigned and not first.modevar_conditions
            else ""
        )
        how = f": the later block {_entry_label(first)} then assigns {what}{gate}"
        if entry.prefix is not None and entry.prefix in (first.full_value, first.full_else_value):
            how += (
                f". The parent block is declared after its child, so the child tests the previous "
                f"iteration's mode and the parent then overwrites it; declare `{entry.prefix}` first"
            )
    child_first = "The parent block is declared after its child" in how
    manual = (
        "the manual requires a parent's block before its children's"
        if child_first
        else "the manual's reading (a block applies only below the current mode) differs"
    )
    return M002_OVERWRITTEN_MODE(
        f"{info.var} = `{info.value}` is assigned by {_entry_label(entry)} but never survives the iteration"
        f"{how}. Under today's helm the last assignment wins, so `{info.value}` and everything below it is "
        f"unreachable; {manual}",
        info.span,
        hint="make the later block's conditions exclude this case, or put both under one parent",
        related=_related(overwriters, "overwrites it"),
        data={"var": info.var, "value": info.value, "overwritten_by": [e.value for e in overwriters]},
    )


def _never_assigned(
    entries: Sequence[ModeEntry], analysis: ModeAnalysis, info: ValueInfo, entry: ModeEntry
) -> Diagnostic:
    """The entry never assigns: explain with an unsat core over the entries and its conditions."""
    import z3

    from ivpc.checker.z3_encoding import Verdict, solve

    encoder, encoding, restriction = analysis.fresh(track=True)
    trace = encoding.traces[info.entry_index]
    fires = z3.Or(trace.fires_value, trace.fires_else)
    tracked = {f"entry{t.index}": t.definition for t in encoding.traces if t.index != info.entry_index}
    result = solve(encoder, _and(fires, restriction), analysis.config, tracked=tracked)
    core = [entries[int(name.removeprefix("entry"))] for name in result.core] if result.verdict is Verdict.UNSAT else []
    siblings = [e for e in core if e.var == entry.var and e.prefix == entry.prefix and e is not entry]
    # A parent condition naming a value that is never the mode.
    parent_dead = entry.prefix is not None and analysis.dead(entry.var, entry.prefix)
    if siblings and not parent_dead:
        return M003_SHADOWED_ENTRY(
            f"{_entry_label(entry)} never applies: an earlier block with the same parent, "
            f"{_entry_label(siblings[0])}, always matches first (the first matching sibling wins)",
            entry.span,
            hint="order the more specific block first, or make the conditions exclusive",
            related=_related(siblings, "matches first"),
            data={"var": entry.var, "value": entry.value},
        )
    if parent_dead:
        why = f"its parent condition `{entry.var} = {entry.prefix}` never holds when it is evaluated"
    elif core:
        why = "its conditions never hold given the blocks before it"
        plain_encoder, plain_encoding, plain_restriction = analysis.fresh()
        plain_trace = plain_encoding.traces[info.entry_index]
        never = [
            condition.text
            for condition, formula in zip(entry.conditions, plain_trace.conditions, strict=True)
            if solve(plain_encoder, _and(formula, plain_restriction), analysis.config).verdict is Verdict.UNSAT
        ]
        if never:
            listed = " and ".join(f"`{text}`" for text in never)
            why = f"{listed} never {'holds' if len(never) == 1 else 'hold'} when this block is evaluated"
    else:
        why = "its conditions can never all hold"
    return M001_UNREACHABLE_MODE(
        f"{entry.var} = `{info.value}` can never be reached: {why}",
        info.span,
        hint="correct the parent condition or the contradicting conditions",
        related=_related(core, "involved"),
        data={"var": entry.var, "value": info.value, "core": [e.value for e in core]},
    )


def _mode_variable_case(entries: Sequence[ModeEntry]) -> list[Diagnostic]:
    out: list[Diagnostic] = []
    first_spelling: dict[str, str] = {}
    reported: set[str] = set()
    for entry in entries:
        key = entry.var.lower()
        spelling = first_spelling.setdefault(key, entry.var)
        if spelling != entry.var and entry.var not in reported:
            reported.add(entry.var)
            out.append(
                M011_MODE_VARIABLE_CASE(
                    f"`set {entry.var} = {entry.value}` declares the variable `{entry.var}`, not `{spelling}`: "
                    "names are case-sensitive",
                    entry.span,
                    hint=f"write `set {spelling} = {entry.value}`",
                )
            )
    return out


# ---------------------------------------------------------------------------------------------
# Behavior and condition rules
# ---------------------------------------------------------------------------------------------




def undeclared_mode_values(bhv: BehaviorFile) -> list[Diagnostic]:
    """M010: `MODE == X` / `MODE = X` naming a value no set block declares (with did-you-mean)."""
    declared: dict[str, list[str]] = {}
    for entry in bhv.modes:
        for value in (entry.full_value, entry.full_else_value):
            if value and value not in declared.setdefault(entry.var, []):
                declared[entry.var].append(value)
    if not declared:
        return []
    # Values an `initialize` or a flag posts to a mode variable are declared too; a writer whose
    # value is not known leaves nothing to compare with.
    for var, posted in written_outside(bhv).items():
        if posted is None:
            del declared[var]
        else:
            declared[var] += sorted(posted - set(declared[var]))
    conditions: list[Condition] = [c for b in bhv.behaviors for c in b.conditions]
    conditions += [c for e in bhv.modes for c in e.conditions]
    out: list[Diagnostic] = []
    for condition in conditions:
        for rel in relations(condition.root):
            values = declared.get(rel.var)
            if values is None or not isinstance(rel.right, StrLit) or rel.nested_left is not None:
                continue
            literal = rel.right.value
            if rel.op == "==":
                known = any(component_match(v, literal) for v in values)
            elif rel.op in ("=", "!="):
                known = literal in values
            else:
                continue
            if known:
                continue
            names = values + sorted({p for v in values for p in v.split(":")})
            same_but_case = [n for n in names if n.lower() == literal.lower()]
            close = same_but_case or difflib.get_close_matches(literal, names, n=1, cutoff=0.6)
            hint = f"did you mean `{close[0]}`?" if close else f"declared values: {', '.join(values)}"
            if same_but_case:
                hint += " (today's helm compares case-sensitively; the manual's case-insensitive reading would match)"
            if rel.op == "=" and any(v.endswith(":" + literal) for v in values):
                full = next(v for v in values if v.endswith(":" + literal))
                hint = f"the mode value is `{full}`; use `{rel.var} == {literal}` or `{rel.var} = {full}`"
            out.append(
                M010_UNDECLARED_MODE_VALUE(
                    f"`{rel.var} {rel.op} {literal}`: no set block gives {rel.var} the value `{literal}`",
                    rel.right.span or rel.span or condition.span,
                    hint=hint,
                    data={"var": rel.var, "value": literal},
                )
            )
    return out


def behavior_findings(bhv: BehaviorFile, analysis: ModeAnalysis | None = None) -> list[Diagnostic]:
    """M020 never runs (unsat core), M021 always-true / M022 always-false conditions, M090."""
    import z3

    from ivpc.checker.z3_encoding import CheckResult, Verdict, solve
    from ivpc.ir.evaluate import evaluate, iterate_modes

    entries = list(bhv.modes)
    analysis = analysis or ModeAnalysis(entries)
    out: list[Diagnostic] = []
    # Behaviors repeat the same conditions (`MODE==SURVEYING` in five of them): each distinct one
    # is decided once, as (can hold, can fail).
    decided: dict[tuple[object, ...], tuple[CheckResult, CheckResult | None]] = {}
    # The values after one iteration from each candidate assignment: a condition that holds in one
    # can hold, one that fails in one can fail, with no solver query.
    after = [iterate_modes(entries, c) for c in analysis.candidates()]
    sat_by_example = CheckResult(Verdict.SAT)

    # The shared encoding is built on the first query that needs it, not before.
    def formula(root: Node) -> Any:
        encoder, encoding, _ = analysis.shared()
        return encoder.condition(root, dict(encoding.final))

    def query(goal: Any, tracked: Mapping[str, Any] | None = None) -> CheckResult:
        encoder, _, restriction = analysis.shared()
        return solve(encoder, _and(goal, restriction), analysis.config, tracked=tracked)

    def decide(root: Node) -> tuple[CheckResult, CheckResult | None]:
        key = meaning_key(root)
        if key not in decided:
            outcomes = {evaluate(root, values) for values in after}
            sat = sat_by_example if True in outcomes else query(formula(root))
            never = None
            if sat.verdict is Verdict.SAT:
                never = sat_by_example if False in outcomes else query(z3.Not(formula(root)))
            decided[key] = (sat, never)
        return decided[key]

    for behavior in bhv.behaviors:
        parsed = [c for c in behavior.conditions if c.root is not None]
        if not parsed:
            continue
        verdicts = [decide(c.root) for c in parsed if c.root is not None]
        always_false: list[Condition] = []
        for condition, (sat, never) in zip(parsed, verdicts, strict=True):
            if sat.verdict is Verdict.UNSAT:
                always_false.append(condition)
                nested = any(
                    r.nested_left is not None or isinstance(r.right, NestedRelation) for r in relations(condition.root)
                )
                if not nested:  # a nested relation is already reported by the parser (P120/P121)
                    out.append(_always_false(behavior, condition))
                continue
            if sat.verdict is Verdict.UNKNOWN:
                out.append(M090_SOLVER_UNKNOWN(f"could not decide condition `{condition.text}` ({sat.reason})",
                                               condition.span))
                continue
            if never is not None and never.verdict is Verdict.UNSAT:
                out.append(
                    M021_CONDITION_ALWAYS_TRUE(
                        f"condition `{condition.text}` of {_behavior_label(behavior)} is always true",
                        condition.span,
                        hint="remove it or correct what it compares",
                    )
                )
        if always_false or len(parsed) < 2:
            continue
        if any(all(evaluate(c.root, values) for c in parsed if c.root is not None) for values in after):
            continue  # an example runs it
        result = query(z3.BoolVal(True), {f"cond{i}": formula(c.root) for i, c in enumerate(parsed) if c.root is not None})
        if result.verdict is Verdict.UNSAT:
            core = [parsed[int(name.removeprefix("cond"))] for name in result.core]
            listed = " and ".join(f"`{c.text}`" for c in core)
            out.append(
                M020_BEHAVIOR_NEVER_RUNS(
                    f"{_behavior_label(behavior)} can never run: {listed} never hold together",
                    behavior.span,
                    hint="all condition lines of a behavior must hold at the same time",
                    related=tuple(Related(span=c.span, message="conflicting condition") for c in core if c.span),
                )
            )
        elif result.verdict is Verdict.UNKNOWN:
            out.append(M090_SOLVER_UNKNOWN(f"could not decide whether {_behavior_label(behavior)} can run "
                                           f"({result.reason})", behavior.span))
    return out


def _behavior_label(behavior: Behavior) -> str:
    return f"behavior `{behavior.name or behavior.type}`"


def _always_false(behavior: Behavior, condition: Condition) -> Diagnostic:
    hint = "check the variable and the value it is compared with"
    for rel in relations(condition.root):
        if rel.op == "=" and isinstance(rel.right, StrLit):
            hint = (
                f"`=` is an exact match of the whole value; for a mode below another use "
                f"`{rel.var} == {rel.right.value}`"
            )
    return M022_CONDITION_ALWAYS_FALSE(
        f"condition `{condition.text}` is always false, so {_behavior_label(behavior)} never runs",
        condition.span,
        hint=hint,
    )


def case_divergence(bhv: BehaviorFile) -> list[Diagnostic]:
    """M030: a string compared case-sensitively with a value that is posted with other case."""
    posted: dict[str, set[str]] = {}
    for init in bhv.initializations:
        if not init.numeric:
            posted.setdefault(init.var, set()).add(init.value)
    for behavior in bhv.behaviors:
        for flag in behavior.flags:
            value = flag.value.strip()
            if flag.var and value and " " not in value:
                posted.setdefault(flag.var, set()).add(value.strip('"'))
    for entry in bhv.modes:
        for mode_value in (entry.full_value, entry.full_else_value):
            if mode_value:
                posted.setdefault(entry.var, set()).update([mode_value, *mode_value.split(":")])
    conditions: list[Condition] = [c for b in bhv.behaviors for c in b.conditions]
    conditions += [c for e in bhv.modes for c in e.conditions]
    out: list[Diagnostic] = []
    for condition in conditions:
        for rel in relations(condition.root):
            if rel.op not in ("=", "!=", "==") or not isinstance(rel.right, StrLit):
                continue
            values = posted.get(rel.var, set())
            literal = rel.right.value
            if literal in values:
                continue
            same = sorted(v for v in values if v.lower() == literal.lower())
            if same:
                out.append(
                    M030_CASE_DIVERGENCE(
                        f"`{rel.var} {rel.op} {literal}` is compared case-sensitively by today's helm and does "
                        f"not match the posted value `{same[0]}`; the manual's case-insensitive reading would match",
                        rel.right.span or condition.span,
                        hint=f"write `{same[0]}`",
                    )
                )
    return out


_ANALYSES: dict[int, tuple[BehaviorFile, SolverConfig | None, ModeAnalysis]] = {}


def analysis_for(bhv: BehaviorFile, config: SolverConfig | None = None) -> ModeAnalysis:
    """The mode analysis of a behavior file, computed once per file and solver configuration and
    shared by every rule that needs it (the IR is immutable; the loader shares file objects)."""
    cached = _ANALYSES.get(id(bhv))
    if cached is not None and cached[0] is bhv and cached[1] == config:
        return cached[2]
    if len(_ANALYSES) > 64:
        _ANALYSES.clear()
    preferred = candidates_of(bhv.modes, [c for b in bhv.behaviors for c in b.conditions], bhv.initializations)
    analysis = ModeAnalysis(list(bhv.modes), config, preferred=preferred, outside=written_outside(bhv))
    _ANALYSES[id(bhv)] = (bhv, config, analysis)
    return analysis


def written_outside(bhv: BehaviorFile) -> dict[str, frozenset[str] | None]:
    """Per mode variable that something besides the set blocks writes: the strings it posts, or
    None when one of them is not a known constant or is a number (posted as a double)."""
    from ivpc.ir.xref import behavior_accesses

    mode_vars = {entry.var for entry in bhv.modes}
    out: dict[str, frozenset[str] | None] = {}
    for access in behavior_accesses(bhv):
        if access.kind != "write" or access.category == "mode" or access.var not in mode_vars:
            continue
        known = out.get(access.var, frozenset())
        if known is None or access.value is None or is_number(access.value):
            out[access.var] = None
        else:
            out[access.var] = known | {access.value}
    return out


def check_semantics(bhv: BehaviorFile, config: SolverConfig | None = None) -> list[Diagnostic]:
    """Every semantic rule over one behavior file."""
    analysis = analysis_for(bhv, config)
    out = mode_findings(bhv, analysis)
    out += undeclared_mode_values(bhv)
    out += behavior_findings(bhv, analysis)
    out += case_divergence(bhv)
    return out


def semantic_rule(inp: RuleInput) -> list[Diagnostic]:
    """The engine's entry point (`BHV_RULES`): every semantic rule, with the configured Z3 limit."""
    from ivpc.checker.z3_encoding import SolverConfig

    config = SolverConfig.from_settings(getattr(inp.config, "z3_rlimit", None), getattr(inp.config, "z3_timeout_ms", None))
    return check_semantics(inp.bhv, config)


BHV_RULES = (semantic_rule,)
