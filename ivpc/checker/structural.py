"""Structural rules over the IR of a `.bhv` file: names, mode declarations, condition forms.

These need no solver: each is a direct reading of how today's helm treats the construct
(shared/notes/upstream-parsing.md §3.5, §4.1, §5). The semantic, Z3-backed rules are in
ivpc.checker.semantic.
"""

from __future__ import annotations

import re
from collections.abc import Iterator

from ivpc.diagnostics import Code, Diagnostic, Related, Severity
from ivpc.ir.condition import Condition, StrLit, relations
from ivpc.ir.models import Behavior, BehaviorFile
from ivpc.ir.modes import ModeEntry

DUPLICATE_NAME = Code(
    "S201",
    Severity.ERROR,
    "duplicate behavior name, or one name a prefix of another",
    doc="""\
## What it detects
Two behaviors with the same `name`, or where one name is a prefix of the other (`loiter` and
`loiter_b`), or two behaviors of the same type without a `name` (both get the type's default name).

## Why it matters
Today's helm checks names with a prefix test and refuses the whole behavior file with
`Duplicate behavior name found`: the helm reports `IVPHELM_STATE=MALCONFIG` and the vehicle never
moves. The prefix rule surprises people: `loiter` and `loiter_b` look distinct.

## Example
```
Behavior = BHV_Loiter { name = loiter ... }
Behavior = BHV_Loiter { name = loiter_b ... }
```

## Fix
Give every behavior a name that is not a prefix of another one (`loiter_a`, `loiter_b`).
""",
)

BAD_NAME = Code(
    "S202",
    Severity.ERROR,
    "behavior name with characters the helm rejects",
    doc="""\
## What it detects
A behavior `name` that is empty or contains a character other than letters, digits and
`_ - [ ] ( ) # @ +`.

## Why it matters
The helm rejects the `name` line, which makes the whole behavior file fail to load
(`IVPHELM_STATE=MALCONFIG`).

## Example
```
name = survey leg 1
```

## Fix
Use letters, digits, `_` and `-`: `name = survey_leg_1`.
""",
)

CHILD_BEFORE_PARENT = Code(
    "S203",
    Severity.WARNING,
    "child mode declared before its parent",
    doc="""\
## What it detects
A `set` block whose condition names a parent mode (`MODE = ACTIVE`) that only a *later* block
produces.

## Why it matters
The manual says declaration order does not matter; today's helm evaluates the blocks in order, so
the child reads the parent's value of the *previous* iteration: it lags one helm iteration behind,
and on the first iteration after a change it decides on a stale parent.

## Example
```
set MODE = SURVEYING { MODE = ACTIVE  ... }
set MODE = ACTIVE { DEPLOY = true } INACTIVE
```

## Fix
Declare every parent before its children.
""",
)

EXACT_MATCH_ON_HIERARCHICAL_MODE = Code(
    "S204",
    Severity.WARNING,
    "`=` on a hierarchical mode value that never matches",
    doc="""\
## What it detects
A condition `MODE = SURVEYING` where the mode variable never takes the value `SURVEYING` itself,
only hierarchical values such as `ACTIVE:SURVEYING`.

## Why it matters
`=` compares whole strings: `ACTIVE:SURVEYING` is not `SURVEYING`, so the condition is never true
and the behavior never runs. `==` matches mode components.

## Example
```
condition = MODE = SURVEYING
```

## Fix
Use `MODE == SURVEYING`, or the full value `MODE = ACTIVE:SURVEYING`.
""",
)

EXACT_STRING_BOOLEAN = Code(
    "S205",
    Severity.WARNING,
    "condition depends on the exact string `false`",
    doc="""\
## What it detects
A condition `VAR = false` (or `off`, `no`).

## Why it matters
MOOS has no Boolean type. The test is true only for the exact, case-sensitive string `false`:
a posting of `False`, or a variable that was never posted, makes it false, and the vehicle can end
up in no mode at all. The manual makes this point about the Alpha mission's `RETURN = false`
(seed §6.4.2): it "really should read `RETURN != true`".

## Example
```
condition = RETURN = false
```

## Fix
Test the positive value instead: `condition = RETURN != true`.
""",
)

_NAME_CHARS = re.compile(r"^[A-Za-z0-9_\-\[\]()#@+]+$")
_NEGATIVE_TOKENS = {"false", "off", "no"}




def _all_conditions(bhv: BehaviorFile) -> Iterator[tuple[Condition, Behavior | ModeEntry]]:
    for behavior in bhv.behaviors:
        for condition in behavior.conditions:
            yield condition, behavior
    for entry in bhv.modes:
        for condition in entry.conditions:
            yield condition, entry


def check_names(bhv: BehaviorFile) -> list[Diagnostic]:
    out = []
    named: list[tuple[str, Behavior]] = []
    for behavior in bhv.behaviors:
        if behavior.name is None:
            named.append((f"<unnamed {behavior.type}>", behavior))
            continue
        if not _NAME_CHARS.match(behavior.name):
            span = behavior.get("name")[-1].value_span if behavior.get("name") else behavior.span
            out.append(
                BAD_NAME(
                    f"behavior name '{behavior.name}' has characters the helm rejects",
                    span,
                    hint="use letters, digits and _ - [ ] ( ) # @ + only",
                )
            )
        named.append((behavior.name, behavior))
    for i, (name, behavior) in enumerate(named):
        for other_name, other in named[:i]:
            if name == other_name:
                what = (
                    f"a second {behavior.type} without a name" if name.startswith("<unnamed")
                    else f"behavior name '{name}' is used twice"
                )
            elif name.startswith(other_name) or other_name.startswith(name):
                if "<unnamed" in name or "<unnamed" in other_name:
                    continue
                short, long = sorted((name, other_name), key=len)
                what = f"behavior name '{short}' is a prefix of '{long}'"
            else:
                continue
            span = behavior.get("name")[-1].value_span if behavior.get("name") else behavior.span
            out.append(
                DUPLICATE_NAME(
                    f"{what}: the helm refuses the behavior file (Duplicate behavior name found)",
                    span,
                    related=(Related(span=other.span, message=f"the other behavior '{other_name}'"),),
                    hint="give each behavior a unique name that is not a prefix of another",
                )
            )
            break
    return out


def check_exact_string_tests(bhv: BehaviorFile) -> list[Diagnostic]:
    out = []
    for condition, _owner in _all_conditions(bhv):
        if condition.root is None:
            continue
        for rel in relations(condition.root):
            span = rel.span or condition.span
            if rel.op == "=" and isinstance(rel.right, StrLit) and rel.right.value.lower() in _NEGATIVE_TOKENS:
                out.append(
                    EXACT_STRING_BOOLEAN(
                        f"'{condition.text}' holds only while {rel.var} is exactly the string "
                        f"'{rel.right.value}'; 'False', or {rel.var} never posted, makes it false",
                        span,
                        hint=f"write {rel.var} != true",
                    )
                )
    return out


def check_mode_order(bhv: BehaviorFile) -> list[Diagnostic]:
    out = []
    first_producer: dict[tuple[str, str], int] = {}
    for i, entry in enumerate(bhv.modes):
        for value in (entry.full_value, entry.full_else_value):
            if value:
                first_producer.setdefault((entry.var, value), i)
    for i, entry in enumerate(bhv.modes):
        if not entry.prefix:
            continue
        producer = first_producer.get((entry.var, entry.prefix))
        if producer is not None and producer > i:
            parent = bhv.modes[producer]
            out.append(
                CHILD_BEFORE_PARENT(
                    f"mode {entry.full_value} is declared before its parent {entry.prefix}: the helm evaluates "
                    "set blocks in order, so this one reads the parent's value from the previous iteration",
                    entry.span,
                    related=(Related(span=parent.span, message=f"{entry.prefix} is declared here"),)
                    if parent.span
                    else (),
                    hint=f"move this set block below the one that sets {entry.var} = {entry.prefix}",
                )
            )
    return out


def check_mode_equality(bhv: BehaviorFile) -> list[Diagnostic]:
    produced: dict[str, set[str]] = {}
    for entry in bhv.modes:
        for value in (entry.full_value, entry.full_else_value):
            if value:
                produced.setdefault(entry.var, set()).add(value)
    out = []
    for condition, owner in _all_conditions(bhv):
        if condition.root is None:
            continue
        for rel in relations(condition.root):
            values = produced.get(rel.var)
            if rel.op != "=" or values is None or not isinstance(rel.right, StrLit):
                continue
            wanted = rel.right.value
            if wanted in values:
                continue
            full = sorted(v for v in values if v.split(":")[-1] == wanted)
            if not full:
                continue
            if isinstance(owner, ModeEntry) and owner.prefix == wanted:
                continue
            out.append(
                EXACT_MATCH_ON_HIERARCHICAL_MODE(
                    f"{rel.var} = {wanted} never holds: {rel.var} takes the value {full[0]}, not {wanted}",
                    rel.span or condition.span,
                    hint=f"use {rel.var} == {wanted} (component match) or {rel.var} = {full[0]}",
                )
            )
    return out


BHV_RULES = (check_names, check_exact_string_tests, check_mode_order, check_mode_equality)
