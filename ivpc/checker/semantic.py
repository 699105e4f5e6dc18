"""Semantic rules over a BehaviorFile, proved with Z3 (issue 4). Codes M001-M099.

The questions are asked by ivpc.checker.smt (the Z3 encoding, which means what the runtime
evaluator means, the one decide function, and the mode analysis: see its module doc for what
"reachable" means); this module turns the answers into diagnostics. Nothing here imports z3, and
ivpc.checker.smt is imported inside the functions, never when ivpc starts.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING

from ivpc.diagnostics import Code, Diagnostic, Related, Severity
from ivpc.ir.condition import Condition, NestedRelation, StrLit, relations
from ivpc.ir.evaluate import component_match
from ivpc.ir.modes import ModeEntry

if TYPE_CHECKING:
    from ivpc.checker.engine import RuleInput
    from ivpc.checker.smt.analysis import DeadValue, ModeAnalysis
    from ivpc.checker.smt.decide import SolverConfig
    from ivpc.checker.writers import ValueSets
    from ivpc.ir.models import Behavior, BehaviorFile, MoosFile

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
Nothing is claimed about that item; other findings are unaffected. The resource limit counts
Z3's steps, not seconds, so the same file gets the same M090s on every machine, however busy;
the message says so when, instead, the wall-clock guard (`z3-timeout-ms`, ten minutes) stopped
a query.

## Example
A `==` between two variables (`MODE == $(OTHER)`) over free strings.

## Fix
None needed; raise the resource limit (`--z3-rlimit`, `z3-rlimit` in `ivpc.toml`) to try harder.
""",
)



# ---------------------------------------------------------------------------------------------
# The analysis of a file, shared by every rule that needs it
# ---------------------------------------------------------------------------------------------

_ANALYSES: dict[int, tuple[BehaviorFile, SolverConfig | None, object, ModeAnalysis]] = {}


def analysis_for(
    bhv: BehaviorFile, config: SolverConfig | None = None, value_sets: ValueSets | None = None
) -> ModeAnalysis:
    """The mode analysis of a behavior file, computed once per file, solver configuration and value
    sets, and shared by every rule that needs it (the IR is immutable; the loader shares file
    objects). Without value sets, the file's own (`ivpc.checker.writers.value_sets` of the file
    alone)."""
    from ivpc.checker.smt.analysis import ModeAnalysis, candidates_of
    from ivpc.checker.writers import value_sets as file_value_sets

    values = value_sets if value_sets is not None else file_value_sets(bhv)
    key = values.key()
    cached = _ANALYSES.get(id(bhv))
    if cached is not None and cached[0] is bhv and cached[1] == config and cached[2] == key:
        return cached[3]
    if len(_ANALYSES) > 64:
        _ANALYSES.clear()
    preferred = candidates_of(
        bhv.modes, [c for b in bhv.behaviors for c in b.conditions], bhv.initializations, values=values
    )
    analysis = ModeAnalysis(list(bhv.modes), config, values, preferred=preferred)
    _ANALYSES[id(bhv)] = (bhv, config, key, analysis)
    return analysis


_VALUE_SETS: dict[int, tuple[RuleInput, ValueSets]] = {}


def rule_value_sets(inp: RuleInput) -> ValueSets:
    """The value sets of a rule's input: the file's, in its mission when it has one. Computed once
    per rule input (one check of one file), for every rule that asks: the files do not change
    during a check, and the next check reads them again."""
    from ivpc.checker.writers import mission_value_sets

    cached = _VALUE_SETS.get(id(inp))
    if cached is not None and cached[0] is inp:
        return cached[1]
    if len(_VALUE_SETS) > 64:
        _VALUE_SETS.clear()
    values = mission_value_sets(inp.bhv, inp.context.moos if inp.context is not None else None, inp.config.external)
    _VALUE_SETS[id(inp)] = (inp, values)
    return values


def mission_analysis(
    bhv: BehaviorFile, moos: MoosFile | None, config: SolverConfig | None = None, external: Iterable[str] = ()
) -> ModeAnalysis:
    """The analysis the check of `bhv` in its mission (`moos`, or None alone) uses: the same
    (cached) object, for callers that show its witnesses (ivpc lsp)."""
    from ivpc.checker.writers import mission_value_sets

    return analysis_for(bhv, config, mission_value_sets(bhv, moos, tuple(external)))


def rule_analysis(inp: RuleInput) -> ModeAnalysis:
    """The analysis of a rule's input, with the configured Z3 limits and its value sets."""
    from ivpc.checker.smt.decide import SolverConfig

    config = SolverConfig.from_settings(getattr(inp.config, "z3_rlimit", None), getattr(inp.config, "z3_timeout_ms", None))
    return analysis_for(inp.bhv, config, rule_value_sets(inp))


def _entry_label(entry: ModeEntry) -> str:
    line = f" (line {entry.span.line})" if entry.span else ""
    return f"`set {entry.var} = {entry.value}`{line}"


def _entry_fact(entry: ModeEntry) -> dict[str, object]:
    """A set block as data: what a renderer needs to name it."""
    return {"var": entry.var, "value": entry.value, "line": entry.span.line if entry.span else None}


def _related(entries: Iterable[ModeEntry], message: str) -> tuple[Related, ...]:
    return tuple(Related(span=e.span, message=message) for e in entries if e.span is not None)


# ---------------------------------------------------------------------------------------------
# Mode rules
# ---------------------------------------------------------------------------------------------


def mode_findings(bhv: BehaviorFile, analysis: ModeAnalysis | None = None) -> list[Diagnostic]:
    """M001 unreachable, M002 overwritten (Figure 14), M003 shadowed, M011 case, M090 unknown."""
    from ivpc.checker.smt.analysis import explain_dead

    entries = list(bhv.modes)
    if not entries:
        return []
    analysis = analysis or analysis_for(bhv)
    out: list[Diagnostic] = []
    out += _mode_variable_case(entries)
    declared = {(info.var, info.value): info.span for info in analysis.values}
    for var, value, reason in analysis.unknown:
        out.append(
            M090_SOLVER_UNKNOWN(
                f"could not decide whether {var} = `{value}` is reachable ({reason})",
                declared.get((var, value)),
                data={"var": var, "value": value, "reason": reason},
            )
        )
    for info in analysis.values:
        if not analysis.dead(info.var, info.value):
            continue
        dead = explain_dead(analysis, info)
        out.append(_overwritten(entries, dead) if dead.fires else _never_assigned(entries, analysis, dead))
    return out


def _overwritten(entries: Sequence[ModeEntry], dead: DeadValue) -> Diagnostic:
    """The entry assigns the value, but later entries always replace it (the Figure 14 case)."""
    info = dead.info
    entry = entries[info.entry_index]
    overwriters = [entries[o.entry_index] for o in dead.overwriters]
    how = ""
    facts: list[dict[str, object]] = []
    for o, block in zip(dead.overwriters, overwriters, strict=True):
        facts.append({**_entry_fact(block), "assigns": list(o.values),
                      "else": [v == block.full_else_value and v != block.full_value for v in o.values],
                      "top_level": not block.modevar_conditions})
    child_first = False
    if dead.overwriters:
        first, assigned = overwriters[0], dead.overwriters[0].values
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
        child_first = entry.prefix is not None and entry.prefix in (first.full_value, first.full_else_value)
        if child_first:
            how += (
                f". The parent block is declared after its child, so the child tests the previous "
                f"iteration's mode and the parent then overwrites it; declare `{entry.prefix}` first"
            )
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
        data={"var": info.var, "value": info.value, "why": "overwritten",
              "overwritten_by": [e.value for e in overwriters], "overwriters": facts, "child_first": child_first},
    )


def _never_assigned(entries: Sequence[ModeEntry], analysis: ModeAnalysis, dead: DeadValue) -> Diagnostic:
    """The entry never assigns: explain with an unsat core over the entries and its conditions."""
    info = dead.info
    entry = entries[info.entry_index]
    core = [entries[i] for i in dead.core]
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
            data={"var": entry.var, "value": entry.value, "why": "shadowed", "sibling": _entry_fact(siblings[0])},
        )
    never = [entry.conditions[i].text for i in dead.never]
    facts: dict[str, object]
    if parent_dead:
        why, facts = (f"its parent condition `{entry.var} = {entry.prefix}` never holds when it is evaluated",
                      {"why": "parent-unreachable", "parent": entry.prefix})
    elif never:
        listed = " and ".join(f"`{text}`" for text in never)
        why = f"{listed} never {'holds' if len(never) == 1 else 'hold'} when this block is evaluated"
        facts = {"why": "conditions-never-hold", "conditions": never}
    elif core:
        why, facts = "its conditions never hold given the blocks before it", {"why": "earlier-blocks"}
    else:
        why, facts = "its conditions can never all hold", {"why": "conditions-conflict"}
    return M001_UNREACHABLE_MODE(
        f"{entry.var} = `{info.value}` can never be reached: {why}",
        info.span,
        hint="correct the parent condition or the contradicting conditions",
        related=_related(core, "involved"),
        data={"var": entry.var, "value": info.value, "core": [e.value for e in core], **facts},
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
                    data={"var": entry.var, "spelling": spelling},
                )
            )
    return out


# ---------------------------------------------------------------------------------------------
# Behavior and condition rules
# ---------------------------------------------------------------------------------------------


def undeclared_mode_values(bhv: BehaviorFile, value_sets: ValueSets | None = None) -> list[Diagnostic]:
    """M010: `MODE == X` / `MODE = X` naming a value no set block declares (with did-you-mean)."""
    from ivpc.checker.writers import value_sets as file_value_sets

    declared: dict[str, list[str]] = {}
    for entry in bhv.modes:
        for value in (entry.full_value, entry.full_else_value):
            if value and value not in declared.setdefault(entry.var, []):
                declared[entry.var].append(value)
    if not declared:
        return []
    # Values an `initialize`, a flag or an app posts to a mode variable are declared too; a writer
    # whose value is not known (or a number) leaves nothing to compare with.
    values = value_sets if value_sets is not None else file_value_sets(bhv)
    for var in list(declared):
        posted = values[var]
        if posted.free or posted.numbers:
            del declared[var]
        else:
            declared[var] += sorted(posted.strings - set(declared[var]))
    conditions: list[Condition] = [c for b in bhv.behaviors for c in b.conditions]
    conditions += [c for e in bhv.modes for c in e.conditions]
    out: list[Diagnostic] = []
    for condition in conditions:
        for rel in relations(condition.root):
            known_values = declared.get(rel.var)
            if known_values is None or not isinstance(rel.right, StrLit) or rel.nested_left is not None:
                continue
            literal = rel.right.value
            if rel.op == "==":
                known = any(component_match(v, literal) for v in known_values)
            elif rel.op in ("=", "!="):
                known = literal in known_values
            else:
                continue
            if known:
                continue
            names = known_values + sorted({p for v in known_values for p in v.split(":")})
            same_but_case = [n for n in names if n.lower() == literal.lower()]
            close = same_but_case or difflib.get_close_matches(literal, names, n=1, cutoff=0.6)
            hint = f"did you mean `{close[0]}`?" if close else f"declared values: {', '.join(known_values)}"
            if same_but_case:
                hint += " (today's helm compares case-sensitively; the manual's case-insensitive reading would match)"
            if rel.op == "=" and any(v.endswith(":" + literal) for v in known_values):
                full = next(v for v in known_values if v.endswith(":" + literal))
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
    from ivpc.checker.smt.analysis import BehaviorQueries
    from ivpc.checker.smt.decide import Proved, Undecided

    analysis = analysis or analysis_for(bhv)
    queries = BehaviorQueries(analysis)
    out: list[Diagnostic] = []
    for behavior in bhv.behaviors:
        parsed = [c for c in behavior.conditions if c.root is not None]
        if not parsed:
            continue
        always_false: list[Condition] = []
        for condition in parsed:
            assert condition.root is not None
            holds, fails = queries.condition(condition.root)
            if isinstance(holds, Proved):
                always_false.append(condition)
                nested = any(
                    r.nested_left is not None or isinstance(r.right, NestedRelation) for r in relations(condition.root)
                )
                if not nested:  # a nested relation is already reported by the parser (P120/P121)
                    out.append(_always_false(behavior, condition, analysis))
                continue
            if isinstance(holds, Undecided):
                out.append(M090_SOLVER_UNKNOWN(f"could not decide condition `{condition.text}` ({holds.reason})",
                                               condition.span, data={"reason": holds.reason}))
                continue
            if isinstance(fails, Proved):
                out.append(
                    M021_CONDITION_ALWAYS_TRUE(
                        f"condition `{condition.text}` of {_behavior_label(behavior)} is always true",
                        condition.span,
                        hint="remove it or correct what it compares",
                    )
                )
        if always_false or len(parsed) < 2:
            continue
        together = queries.conflict(parsed)
        if isinstance(together, Proved):
            core = [parsed[int(name)] for name in together.core]
            listed = " and ".join(f"`{c.text}`" for c in core)
            out.append(
                M020_BEHAVIOR_NEVER_RUNS(
                    f"{_behavior_label(behavior)} can never run: {listed} never hold together",
                    behavior.span,
                    hint="all condition lines of a behavior must hold at the same time",
                    related=tuple(Related(span=c.span, message="conflicting condition") for c in core if c.span),
                    data={"behavior": behavior.name or behavior.type, "conditions": [c.text for c in core]},
                )
            )
        elif isinstance(together, Undecided):
            out.append(M090_SOLVER_UNKNOWN(f"could not decide whether {_behavior_label(behavior)} can run "
                                           f"({together.reason})", behavior.span, data={"reason": together.reason}))
    return out


def _behavior_label(behavior: Behavior) -> str:
    return f"behavior `{behavior.name or behavior.type}`"


def _always_false(behavior: Behavior, condition: Condition, analysis: ModeAnalysis) -> Diagnostic:
    hint = "check the variable and the value it is compared with"
    data: dict[str, object] = {"behavior": behavior.name or behavior.type, "condition": condition.text}
    for rel in relations(condition.root):
        if rel.op == "=" and isinstance(rel.right, StrLit) and rel.var in analysis.mode_vars:
            hint = (
                f"`=` is an exact match of the whole value; for a mode below another use "
                f"`{rel.var} == {rel.right.value}`"
            )
    unposted = _unposted(condition, analysis)
    if unposted is not None:
        var, posted = unposted
        shown = ", ".join(f"`{v}`" for v in posted) or "nothing"
        hint = (
            f"nothing in the mission posts the value this compares with: {var} is only ever {shown}"
            f"{'' if analysis.value_sets[var].unset is False else ' or unset'}; post it from a flag, a button or an "
            f"app, or list {var} in ivpc.toml `external = [...]` if it comes from outside the mission"
        )
        data["posted"] = {"var": var, "values": posted}
    return M022_CONDITION_ALWAYS_FALSE(
        f"condition `{condition.text}` is always false, so {_behavior_label(behavior)} never runs",
        condition.span,
        hint=hint,
        data=data,
    )


def _unposted(condition: Condition, analysis: ModeAnalysis) -> tuple[str, list[str | float]] | None:
    """A variable of the condition (not a mode variable) whose writers post only known values, none
    of them the literal it is compared with: why the condition never holds in this mission."""
    for rel in relations(condition.root):
        if rel.var in analysis.mode_vars or not isinstance(rel.right, StrLit) or rel.op not in ("=", "=="):
            continue
        allowed = analysis.value_sets[rel.var]
        if not allowed.free and rel.right.value not in allowed.strings:
            return rel.var, allowed.candidates()
    return None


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


def check_semantics(
    bhv: BehaviorFile, config: SolverConfig | None = None, value_sets: ValueSets | None = None
) -> list[Diagnostic]:
    """Every semantic rule over one behavior file (alone, or with its mission's value sets)."""
    analysis = analysis_for(bhv, config, value_sets)
    out = mode_findings(bhv, analysis)
    out += undeclared_mode_values(bhv, analysis.value_sets)
    out += behavior_findings(bhv, analysis)
    out += case_divergence(bhv)
    return out


def semantic_rule(inp: RuleInput) -> list[Diagnostic]:
    """The engine's entry point (`BHV_RULES`): every semantic rule, with the configured Z3 limit and
    the value sets of the file's mission."""
    analysis = rule_analysis(inp)
    return check_semantics(inp.bhv, analysis.config, analysis.value_sets)


BHV_RULES = (semantic_rule,)
