"""Rules that read a behavior file in the context of its mission (the .moos file naming it):
the helm's decision domain, and who writes each variable.

Codes M100–M149 (the Z3-backed mode rules are M001–M099 in ivpc.checker.semantic).
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from typing import Any

from ivpc.checker.inputs import RuleInput
from ivpc.checker.writers import mission_writers
from ivpc.diagnostics import Code, Diagnostic, Related, Severity
from ivpc.ir.condition import Node, NumLit, Relation, StrLit
from ivpc.ir.models import Behavior, Domain
from ivpc.ir.span import Span
from ivpc.ir.values import Parsed, helm_is_number
from ivpc.ir.xref import Access, behavior_kind, is_written, relation_vars
from ivpc.schemas.behaviors import behavior_schema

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
Today's helm builds the behavior with an empty domain and says nothing at start-up (no
MALCONFIG): each time its conditions hold it posts `BHV_ERROR = Null IvPDomain given to Behavior`
and stays idle, so whenever the mission counts on it, it does nothing.

Severity: an error when the behavior can run (some reachable situation, with values the mission's
writers can post, satisfies its conditions; the witness is in the diagnostic's data): the
mission then certainly does not do what this behavior says, in every run that gets there. A
behavior that can never run gets the "can never run" finding (M020, M022) instead, and no M101;
one Z3 could not decide gets M101 as a warning.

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
    Severity.ERROR,
    "parameter the helm domain refuses, clips or ignores",
    # The error is BHV_AvoidCollision::setParam refusing collision_depth without a depth domain:
    # the helm goes MALCONFIG at launch (the clipped and ignored values are warnings).
    refuses_launch=True,
    doc="""\
## What it detects
A behavior parameter whose meaning depends on a helm decision variable (the schema's `domain_var`
in docs/behaviors.md): an AvoidCollision `collision_depth` on a helm without a `depth` domain
variable (an error), or at or beyond the upper end of the `depth` domain (a warning: ignored); a
Waypoint or Loiter `speed` above the upper end of the `speed` domain (a warning: clipped); a LegRun
`speed` above it (an error: refused).

## Why it matters
Today's helm refuses `collision_depth` when its domain has no depth and goes MALCONFIG; a depth at
or beyond the domain's end is accepted and never applied; a speed beyond the domain is silently
lowered to its upper end, so the vehicle goes slower than the file says; a LegRun refuses such a
speed (MALCONFIG).

## Example
```
Behavior = BHV_AvoidCollision { collision_depth = 5 ... }   // helm: course and speed only
```

## Fix
Add `domain = depth:...` to pHelmIvP if the vehicle controls depth, or remove the parameter; keep
speeds inside the speed domain.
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
    queries = None
    for b in inp.bhv.behaviors:
        needs = decided_variables(b.type, names)
        missing = [v for v in needs if v not in names]
        if missing:
            from ivpc.checker.semantic import rule_analysis
            from ivpc.checker.smt.analysis import BehaviorQueries

            queries = queries or BehaviorQueries(rule_analysis(inp))
            finding = _null_domain(b, needs, missing, domain_text, helm.span if helm else None, queries)
            out += [finding] if finding is not None else []
        out += _domain_bound_params(b, domain)
    return out


def _null_domain(
    b: Behavior, needs: tuple[str, ...], missing: list[str], domain_text: str, helm: Span | None, queries: Any
) -> Diagnostic | None:
    """M101 for a behavior whose domain lacks `missing`: an error when it can run, nothing when it
    never runs (M020 / M022 say so, and the null domain never shows), a warning when undecided."""
    from ivpc.checker.smt.decide import Proved, Undecided

    runs = queries.can_run(b)
    if isinstance(runs, Proved):
        return None
    undecided = isinstance(runs, Undecided)
    found = None if undecided else queries.analysis.behavior_witness(b)
    return DOMAIN_LACKS_VARIABLE(
        f"{b.type} '{b.name or '?'}' decides {', '.join(needs)} but the helm domain has only "
        f"{domain_text}: when it runs the helm posts 'Null IvPDomain given to Behavior'"
        + (f" (could not decide whether it can run: {runs.reason})" if undecided else ""),
        b.span,
        related=(Related(span=helm, message="the pHelmIvP block and its domain lines"),) if helm else (),
        hint=f"add 'domain = {missing[0]}:LOW:HIGH:POINTS' to pHelmIvP, or remove the behavior",
        severity=Severity.WARNING if undecided else None,
        data={"missing": missing, "runs": "undecided" if undecided else "yes",
              "witness": found if isinstance(found, dict) else None},
    )


def _domain_bound_params(b: Behavior, domain: tuple[Domain, ...]) -> list[Diagnostic]:
    """M102: the parameters of `b` whose schema ties them to a helm decision variable (domain_var)."""
    schema = behavior_schema(b.type)
    if schema is None:
        return []
    by_name = {d.name: d for d in domain}
    out: list[Diagnostic] = []
    for spec in schema.params:
        if not spec.domain_var:
            continue
        rules = spec.domain_rule.split("+")
        var = by_name.get(spec.domain_var)
        for p in b.get(spec.name) + tuple(q for alias in spec.aliases for q in b.get(alias)):
            if var is None and "needs" in rules:
                out.append(PARAMETER_WITHOUT_EFFECT(
                    f"{spec.name} = {p.value.strip()}: today's helm refuses {spec.name} when its domain has no "
                    f"{spec.domain_var} decision variable (MALCONFIG)", p.span,
                    hint=f"add a {spec.domain_var} domain to pHelmIvP, or remove {spec.name}"))
                continue
            parsed = spec.kind.parse(p.value)
            if var is None or not isinstance(parsed, Parsed) or not isinstance(parsed.value, float):
                continue
            if "ignore-high" in rules and parsed.value >= var.high:
                out.append(PARAMETER_WITHOUT_EFFECT(
                    f"{spec.name} = {p.value.strip()} is at or beyond the end of the helm's {var.name} domain "
                    f"({var.high:g}): today's helm accepts it and ignores it", p.span, severity=Severity.WARNING,
                    hint=f"use a value below {var.high:g}, or remove {spec.name}"))
            elif "refuse-high" in rules and parsed.value > var.high:
                out.append(PARAMETER_WITHOUT_EFFECT(
                    f"{spec.name} = {p.value.strip()} is beyond the end of the helm's {var.name} domain "
                    f"({var.high:g}): today's helm refuses it (MALCONFIG)", p.span,
                    hint=f"use a value up to {var.high:g}, or widen the {var.name} domain"))
            elif "summit" in rules and not var.low <= parsed.value <= var.high:
                out.append(PARAMETER_WITHOUT_EFFECT(
                    f"{spec.name} = {p.value.strip()} is outside the helm's {var.name} domain ({var.low:g} to "
                    f"{var.high:g}): today's helm warns \"given summit value out of domain range (suspicious)\" "
                    f"and the limit cuts nothing off", p.span, severity=Severity.WARNING,
                    hint=f"use a value between {var.low:g} and {var.high:g}, or widen the {var.name} domain"))
            elif "clip-high" in rules and parsed.value > var.high:
                out.append(PARAMETER_WITHOUT_EFFECT(
                    f"{spec.name} = {p.value.strip()} is beyond the end of the helm's {var.name} domain ({var.high:g}): "
                    f"today's helm uses {var.high:g}", p.span, severity=Severity.WARNING,
                    hint=f"use a value up to {var.high:g}, or widen the {var.name} domain"))
    return out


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


def _mission_writers(inp: RuleInput) -> dict[str, list[Access]]:
    return mission_writers(inp.bhv, inp.context.moos if inp.context is not None else None)


def check_unwritten(inp: RuleInput) -> list[Diagnostic]:
    if inp.context is None:
        return []
    writers = _mission_writers(inp)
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
            elif isinstance(rel.right, StrLit) and not helm_is_number(rel.right.value) and rel.op != "==":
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



MISSING_DECISION = Code(
    "M105",
    Severity.WARNING,
    "reachable situation with no behavior deciding a mandatory variable (MissingDecVars)",
    doc="""\
## What it detects
A situation the mission can reach (the witness assignment of MOOS variables shows one, using
only values the mission's writers can post) in which at least one behavior that produces an
objective function runs, but no running behavior decides one of the helm's mandatory decision
variables: a depth-domain helm whose only depth behavior runs in `LOITERING` while a waypoint
behavior runs in `RETURNING`.

## Why it matters
Today's helm then posts `IVPHELM_ALLSTOP = MissingDecVars:depth` (and `BHV_ERROR`) and zero for
every decision (`DESIRED_SPEED = 0`): the vehicle stops there. It does not refuse the mission:
it stays in DRIVE and resumes as soon as a behavior decides the variable again.

Severity: a warning, since the all-stop holds only in the situations the witness shows (often a
moment the mission passes through: deployed before the survey is started, or after the last
behavior completed); `ivpc run` goes ahead and its summary shows the all-stop. It is an error
only when no behavior can ever decide the variable (none exists, or none can run): then the
vehicle never moves in any run.

## Example
```
domain = depth:0:100:101                      // mandatory
Behavior = BHV_ConstantDepth { condition = MODE == LOITERING ... }
Behavior = BHV_Waypoint      { condition = MODE == RETURNING ... }
```
witness: `MODE = ACTIVE:RETURNING`.

## Fix
Give the variable a behavior in that situation (a ConstantDepth whose condition covers it), or
mark the domain variable optional (`domain = depth:0:100:101:optional`).
""",
)

NOTHING_RUNS_IN_MODE = Code(
    "M106",
    Severity.WARNING,
    "reachable mode in which no behavior can run (NothingToDo)",
    doc="""\
## What it detects
A mode value that a `set` block produces (not an else value) and that is reachable, in which no
behavior's conditions can hold.

## Why it matters
While the vehicle is in that mode the helm has no objective function: it posts
`IVPHELM_ALLSTOP = NothingToDo` and then zero decisions, so the vehicle stops. Usually a behavior's
condition names the mode wrongly, or the mode was declared and forgotten.

Severity: a warning. The helm does not refuse the mission; it stays in DRIVE while nothing runs
(as it does after the last behavior of a mission completes) and resumes when the mode changes.

## Example
```
set MODE = LOITERING { MODE = ACTIVE  LOITER = true }
// no behavior has a condition that holds in ACTIVE:LOITERING
```

## Fix
Add a behavior for the mode, or correct the conditions that should select it.
""",
)


def check_decisions(inp: RuleInput) -> list[Diagnostic]:
    """M105 (MissingDecVars) with a witness; M106 (a reachable mode where nothing can run)."""
    from ivpc.checker.semantic import rule_analysis
    from ivpc.checker.smt.analysis import BehaviorQueries
    from ivpc.checker.smt.decide import Proved
    from ivpc.ir.evaluate import evaluate_modes

    behaviors = list(inp.bhv.behaviors)
    if not behaviors:
        return []
    entries = list(inp.bhv.modes)
    analysis = rule_analysis(inp)
    queries = BehaviorQueries(analysis)
    start = analysis.start()
    out: list[Diagnostic] = []
    domain = inp.context.moos.helm_domain if inp.context is not None else ()
    names = tuple(d.name for d in domain)
    # A spawn template exists only once spawned: it may decide a variable, it is never counted on.
    instances = [b for b in behaviors if b.templating != "spawn"]
    producers = [b for b in instances if decided_variables(b.type, names)]
    for d in domain:
        if d.optional or not producers:
            continue
        deciders = [b for b in behaviors if d.name in decided_variables(b.type, names)]
        _, witness = queries.missing_decision(producers, deciders)
        if witness is None:
            continue  # never, undecided, or the encoding's situation does not replay: claim nothing
        situation = {**start, **witness}
        culprit = next(b for b in producers if analysis.running(b, situation))
        shown = ", ".join(f"{k} = {v}" for k, v in sorted(witness.items())) or "nothing is posted"
        modes = evaluate_modes(entries, situation)
        if modes:
            shown += " (" + ", ".join(f"{k} = {v}" for k, v in sorted(modes.items())) + ")"
        never_decided = all(isinstance(queries.can_run(b), Proved) for b in deciders)
        out.append(
            MISSING_DECISION(
                f"when {shown}, {culprit.type} '{culprit.name or '?'}' runs but no running behavior decides "
                f"'{d.name}': the helm all-stops with MissingDecVars:{d.name}"
                + (f"; no behavior can ever decide '{d.name}', so the vehicle never moves" if never_decided else ""),
                culprit.span,
                related=(Related(span=d.span, message=f"'{d.name}' is a mandatory decision variable here"),),
                hint=f"add a behavior that decides {d.name} in this situation, or mark the domain '{d.name}:...:optional'",
                severity=Severity.ERROR if never_decided else None,
                data={"witness": dict(witness), "modes": modes, "variable": d.name, "ever_decided": not never_decided},
            )
        )
    values = analysis.input_values()
    leaves = [v for v in analysis.values if not v.is_else and v.value in analysis.reachable.get(v.var, {})]
    for info in leaves:
        if any(other.var == info.var and other.value.startswith(info.value + ":") for other in analysis.values):
            continue  # a parent mode: its children say what runs
        example = {**start, **analysis.reachable[info.var][info.value]}
        if (
            example.get(info.var) != info.value  # assigned this iteration, not a stale previous value
            and evaluate_modes(entries, example).get(info.var) == info.value
            and values.admissible(example)
            and any(analysis.running(b, example) for b in behaviors)
        ):
            continue  # the mode's own witness runs a behavior: no solver needed
        if isinstance(queries.anything_runs_in(info.var, info.value, behaviors), Proved):
            out.append(
                NOTHING_RUNS_IN_MODE(
                    f"{info.var} = {info.value} is reachable but no behavior can run in it: the helm posts "
                    "NothingToDo and stops the vehicle",
                    info.span,
                    hint=f"add a behavior whose condition holds in {info.value}, or correct the conditions",
                    data={"witness": analysis.reachable[info.var][info.value]},
                )
            )
    return out


BHV_RULES = (check_domain, check_unwritten, check_types, check_decisions)
