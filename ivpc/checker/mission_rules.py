"""Rules that read a behavior file in the context of its mission (the .moos file naming it):
the helm's decision domain, and who writes each variable.

Codes M100–M149 (the Z3-backed mode rules are M001–M099 in ivpc.checker.semantic).
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Iterator

from ivpc.checker.engine import CheckOptions, RuleInput, load_cached
from ivpc.diagnostics import Code, Diagnostic, Related, Severity
from ivpc.ir.condition import Node, NumLit, Relation, StrLit
from ivpc.ir.models import Behavior, MoosFile
from ivpc.ir.span import Span
from ivpc.ir.xref import (
    Access,
    behavior_kind,
    is_written,
    mission_accesses,
    relation_vars,
    shared_into_peers,
    written_by,
)

# Decision variables each behavior type builds its IvP function over (upstream-parsing.md §6.2).
# A behavior whose variables are not all in the helm domain gets an empty domain and, when it
# would run, posts `BHV_ERROR = Null IvPDomain given to Behavior`.
DOMAIN_NEEDS: dict[str, tuple[str, ...]] = {
    **{
        k: ("course", "speed")
        for k in (
            "Waypoint", "Loiter", "StationKeep", "RStationKeep", "Trail", "Shadow", "CutRange", "Convoy",
            "LegRun", "ZigZag", "FullStop", "FixedTurn", "HeadingChange", "OpRegionRecover", "OpRegionV24",
            "PModelView", "AvoidObstacleV24", "AbortToPoint", "AvdColregsV17", "AvdColregsV19",
            "AvdColregsV22", "AvdColregsV26", "AvoidCollision", "Attractor", "AvoidObstacle",
            "AvoidObstacleV21", "AvoidObstacleX", "FixTurn", "HAttractor", "RubberBand",
        )
    },
    **{k: ("course",) for k in ("ConstantHeading", "HeadingBias", "HeadingHysteresis", "Hysteresis",
                                "MaintainHeading", "MemoryTurnLimit")},
    **{k: ("speed",) for k in ("ConstantSpeed", "MaxSpeed", "PeriodicSpeed")},
    **{k: ("depth",) for k in ("ConstantDepth", "GoToDepth", "MaxDepth", "MinAltitudeX")},
    "PeriodicSurface": ("speed", "depth"),
}


def decided_variables(behavior_type: str, domain: tuple[str, ...]) -> tuple[str, ...]:
    """The domain variables a behavior of this type decides, given the helm domain's names."""
    kind = behavior_kind(behavior_type)
    needs = DOMAIN_NEEDS.get(kind, ())
    if kind == "AvoidCollision" and "depth" in domain:
        needs = ("course", "speed", "depth")
    return needs


DOMAIN_LACKS_VARIABLE = Code(
    "M101",
    Severity.ERROR,
    "behavior needs a decision variable the helm domain lacks",
    doc="""\
## What it detects
A behavior whose IvP function is over a variable that the pHelmIvP `domain` lines do not declare:
a ConstantDepth or GoToDepth on a course/speed helm, a ConstantSpeed on a course-only helm.

## Why it matters
Today's helm builds the behavior with an empty domain and says nothing at start-up; the first
time its conditions hold it posts `BHV_ERROR = Null IvPDomain given to Behavior` and stays idle,
so the vehicle does not do what the mission says, in the middle of a run.

## Example
```
// pHelmIvP: domain = course:0:359:360, domain = speed:0:4:21
Behavior = BHV_ConstantDepth { name = hold_depth  depth = 10 }
```

## Fix
Add the variable to the helm (`domain = depth:0:100:101`), or remove the behavior.
""",
)

PARAMETER_WITHOUT_EFFECT = Code(
    "M102",
    Severity.WARNING,
    "parameter has no effect on this helm domain",
    doc="""\
## What it detects
An AvoidCollision `collision_depth` on a helm without a `depth` domain variable.

## Why it matters
The behavior then decides course and speed only; the depth limit you configured is never applied.

## Example
```
Behavior = BHV_AvoidCollision { collision_depth = 5 ... }   // helm: course and speed only
```

## Fix
Add `domain = depth:...` to pHelmIvP if the vehicle controls depth, or remove the parameter.
""",
)

NOTHING_WRITES = Code(
    "M103",
    Severity.WARNING,
    "condition on a variable nothing in the mission writes",
    doc="""\
## What it detects
A variable read by a behavior condition or a `set` block condition that nothing in the mission
writes: no `initialize`, no flag, no behavior output, no app of the community (simulator, viewer
buttons, timer script events, contact manager alerts, broker bridges), not the helm itself.

## Why it matters
An unset variable makes every comparison false, `!=` included: the behavior or mode it guards can
never become true. Usually it is a typo (`DEPLOYED` for `DEPLOY`) or a missing button.

## Example
```
condition = RETRUN = true
```

## Fix
Correct the name, or make something write it. If it really comes from outside the mission
(an operator, another community), list it in `external = [...]` in `ivpc.toml`.
""",
)

TYPE_CONFLICT = Code(
    "M104",
    Severity.WARNING,
    "variable used both as a number and as a string",
    doc="""\
## What it detects
A variable compared with a number in one place and with a non-numeric string in another, or
initialized with one type and compared as the other.

## Why it matters
A MOOS variable holds a double or a string. A comparison between a double and a non-numeric
string is false for every operator, `!=` included, so one of the two uses is always false.

## Example
```
initialize SPEED_MODE = fast
condition = SPEED_MODE > 2
```

## Fix
Use one type for the variable everywhere.
""",
)


def check_domain(inp: RuleInput) -> list[Diagnostic]:
    if inp.context is None:
        return []
    domain = inp.context.moos.helm_domain
    if not domain:
        return []  # no domain lines at all is a pHelmIvP configuration error reported elsewhere
    names = tuple(d.name for d in domain)
    helm = inp.context.moos.block("pHelmIvP")
    domain_text = ", ".join(f"{d.name}" for d in domain)
    out = []
    for b in inp.bhv.behaviors:
        needs = decided_variables(b.type, names)
        missing = [v for v in needs if v not in names]
        if missing:
            out.append(
                DOMAIN_LACKS_VARIABLE(
                    f"{b.type} '{b.name or '?'}' decides {', '.join(needs)} but the helm domain has only "
                    f"{domain_text}: when it runs the helm posts 'Null IvPDomain given to Behavior'",
                    b.span,
                    related=(Related(span=helm.span, message="the pHelmIvP block and its domain lines"),)
                    if helm
                    else (),
                    hint=f"add 'domain = {missing[0]}:LOW:HIGH:POINTS' to pHelmIvP, or remove the behavior",
                )
            )
        if behavior_kind(b.type) == "AvoidCollision" and "depth" not in names:
            for p in b.get("collision_depth"):
                out.append(
                    PARAMETER_WITHOUT_EFFECT(
                        "collision_depth has no effect: the helm has no depth decision variable",
                        p.span,
                        hint="add a depth domain to pHelmIvP, or remove collision_depth",
                    )
                )
    return out


def _peer_communities(moos: MoosFile) -> list[MoosFile]:
    """The other communities of a multi-community mission: the other .moos files in the folder that
    share variables (uFldShoreBroker, pShare), when this one receives shared variables."""
    if moos.block("uFldNodeBroker") is None and moos.block("pShare") is None:
        return []
    folder = os.path.dirname(moos.path)
    peers = []
    for name in sorted(os.listdir(folder or ".")):
        path = os.path.join(folder, name)
        if not name.endswith(".moos") or name.startswith(("plug_", "targ_")):
            continue
        if os.path.abspath(path) == os.path.abspath(moos.path):
            continue
        try:
            with open(path, encoding="utf-8", errors="replace") as f:
                text = f.read().lower()
        except OSError:
            continue
        if "ufldshorebroker" not in text and "pshare" not in text:
            continue
        peer, _ = load_cached(path, {}, CheckOptions(), True)
        if isinstance(peer, MoosFile):
            peers.append(peer)
    return peers


def _reads(inp: RuleInput) -> Iterator[tuple[str, Span | None, str]]:
    for b in inp.bhv.behaviors:
        for cond in b.conditions:
            if cond.root is not None:
                yield from ((var, span, f"{b.name or b.type}") for var, span in _cond_vars(cond.root, cond.span))
    for entry in inp.bhv.modes:
        for cond in entry.conditions:
            if cond.root is not None:
                yield from ((var, span, f"set {entry.var}") for var, span in _cond_vars(cond.root, cond.span))


def _cond_vars(node: Node, default: Span | None) -> Iterable[tuple[str, Span | None]]:
    for var, rel in relation_vars(node):
        yield var, rel.span or default


def check_unwritten(inp: RuleInput) -> list[Diagnostic]:
    if inp.context is None:
        return []
    accesses = mission_accesses(inp.bhv, inp.context.moos)
    for peer in _peer_communities(inp.context.moos):
        accesses += shared_into_peers(peer)
    writers = written_by(accesses)
    external = set(inp.config.external)
    out = []
    reported: set[str] = set()
    for var, span, owner in _reads(inp):
        if var in reported or var in external or is_written(var, writers) or "$(" in var:
            continue
        reported.add(var)
        near = _did_you_mean(var, writers)
        out.append(
            NOTHING_WRITES(
                f"'{var}' is read here ({owner}) but nothing in the mission writes it, so every "
                "comparison with it is false",
                span,
                hint=(f"did you mean '{near}'? " if near else "")
                + "write it from an initialize line, a flag or an app, or declare it in ivpc.toml external = [...]",
            )
        )
    return out


def _did_you_mean(var: str, writers: dict[str, list[Access]]) -> str | None:
    from difflib import get_close_matches

    near = get_close_matches(var, list(writers), n=1, cutoff=0.8)
    return near[0] if near else None


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def check_types(inp: RuleInput) -> list[Diagnostic]:
    uses: dict[str, dict[str, tuple[Span | None, str]]] = {}

    def note(var: str, kind: str, span: Span | None, what: str) -> None:
        uses.setdefault(var, {}).setdefault(kind, (span, what))

    for init in inp.bhv.initializations:
        if "$(" in init.value:
            continue
        note(init.var, "number" if init.numeric else "string", init.span, f"initialize {init.var} = {init.value}")
    behaviors: list[Behavior] = list(inp.bhv.behaviors)
    conditions = [c for b in behaviors for c in b.conditions] + [c for e in inp.bhv.modes for c in e.conditions]
    for cond in conditions:
        if cond.root is None:
            continue
        for var, rel in relation_vars(cond.root):
            if not isinstance(rel, Relation) or var != rel.var:
                continue
            text = f"{cond.text}"
            if isinstance(rel.right, NumLit):
                note(var, "number", rel.span or cond.span, text)
            elif isinstance(rel.right, StrLit) and not _is_number(rel.right.value) and rel.op != "==":
                note(var, "string", rel.span or cond.span, text)
    out = []
    for var, kinds in uses.items():
        if "number" in kinds and "string" in kinds:
            (num_span, num_what), (str_span, str_what) = kinds["number"], kinds["string"]
            first, second = sorted([(num_span, num_what, "a number"), (str_span, str_what, "a string")],
                                   key=lambda t: (t[0].line if t[0] else 0))
            out.append(
                TYPE_CONFLICT(
                    f"'{var}' is used as {second[2]} here ({second[1]}) but as {first[2]} elsewhere "
                    f"({first[1]}): a double never compares with a non-numeric string",
                    second[0],
                    related=(Related(span=first[0], message=f"used as {first[2]} here"),) if first[0] else (),
                    hint=f"use one type for {var} everywhere",
                )
            )
    return out


BHV_RULES = (check_domain, check_unwritten, check_types)
