"""Rules that read a behavior file in the context of its mission (the .moos file naming it):
the helm's decision domain, and who writes each variable.

Codes M100–M149 (the Z3-backed mode rules are M001–M099 in ivpc.checker.semantic).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Iterator, Mapping
from typing import TYPE_CHECKING, Any

from ivpc.checker.inputs import CheckOptions, RuleInput, load_cached
from ivpc.diagnostics import Code, Diagnostic, Related, Severity
from ivpc.ir.condition import Node, NumLit, Relation, StrLit
from ivpc.ir.models import Behavior, Domain, MoosFile
from ivpc.ir.span import Span
from ivpc.ir.values import Parsed, atof, helm_is_number
from ivpc.ir.xref import (
    Access,
    behavior_kind,
    is_written,
    mission_accesses,
    posted_values,
    relation_vars,
    shared_into_peers,
    unmodelled_apps,
    written_by,
)
from ivpc.schemas.behaviors import BEHAVIOR_SCHEMAS

if TYPE_CHECKING:  # z3 is imported only when the semantic checks run
    from ivpc.checker.z3_encoding import Encoder, ModeEncoding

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
    Severity.ERROR,
    "parameter the helm domain refuses, clips or ignores",
    doc="""\
## What it detects
A behavior parameter whose meaning depends on a helm decision variable (the schema's `domain_var`
in docs/behaviors.md): an AvoidCollision `collision_depth` on a helm without a `depth` domain
variable (an error), or at or beyond the upper end of the `depth` domain (a warning: ignored); a
Waypoint or Loiter `speed` above the upper end of the `speed` domain (a warning: clipped).

## Why it matters
Today's helm refuses `collision_depth` when its domain has no depth and goes MALCONFIG; a depth at
or beyond the domain's end is accepted and never applied; a speed beyond the domain is silently
lowered to its upper end, so the vehicle goes slower than the file says.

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
        out += _domain_bound_params(b, domain)
    return out


def _domain_bound_params(b: Behavior, domain: tuple[Domain, ...]) -> list[Diagnostic]:
    """M102: the parameters of `b` whose schema ties them to a helm decision variable (domain_var)."""
    schema = BEHAVIOR_SCHEMAS.get(b.type)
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
            elif "clip-high" in rules and parsed.value > var.high:
                out.append(PARAMETER_WITHOUT_EFFECT(
                    f"{spec.name} = {p.value.strip()} is beyond the end of the helm's {var.name} domain ({var.high:g}): "
                    f"today's helm uses {var.high:g}", p.span, severity=Severity.WARNING,
                    hint=f"use a value up to {var.high:g}, or widen the {var.name} domain"))
    return out


def peer_communities(moos: MoosFile) -> list[MoosFile]:
    """The other communities of a multi-community mission: the other .moos files in the folder that
    share variables (uFldShoreBroker, pShare), when this one receives shared variables."""
    if moos.block("uFldNodeBroker") is None and moos.block("pShare") is None:
        return []
    folder = os.path.dirname(moos.path)
    names = sorted(os.listdir(folder or "."))
    # Beside templates, targ_* files are their outputs; in a folder of generated files they are the mission.
    templates = any(n.startswith("meta_") and n.endswith(".moos") for n in names)
    peers = []
    for name in names:
        path = os.path.join(folder, name)
        if not name.endswith(".moos") or name.startswith("plug_") or (templates and name.startswith("targ_")):
            continue
        if os.path.abspath(path) == os.path.abspath(moos.path):
            continue
        # Read as the checker reads it (cached, so a folder's files are parsed once), never grepped.
        peer, _ = load_cached(path, {}, CheckOptions(), True)
        if isinstance(peer, MoosFile) and (peer.block("uFldShoreBroker") is not None or peer.block("pShare") is not None):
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


def _mission_writers(inp: RuleInput) -> dict[str, list[Access]]:
    """Who writes each variable: this community's behaviors and apps, and what other communities of
    the mission share into it."""
    moos = inp.context.moos if inp.context is not None else None
    accesses = mission_accesses(inp.bhv, moos)
    if moos is not None:
        for peer in peer_communities(moos):
            accesses += shared_into_peers(peer)
    return written_by(accesses)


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
    Severity.ERROR,
    "reachable situation with no behavior deciding a mandatory variable (MissingDecVars)",
    doc="""\
## What it detects
A situation the mission can reach (the witness assignment of MOOS variables shows one) in which at
least one behavior that produces an objective function runs, but no running behavior decides one
of the helm's mandatory decision variables: a depth-domain helm whose only depth behavior runs in
`LOITERING` while a waypoint behavior runs in `RETURNING`.

## Why it matters
Today's helm then posts `IVPHELM_ALLSTOP = MissingDecVars:depth` and, from the next iteration on,
zero for every decision (`DESIRED_SPEED = 0`): the vehicle stops in the middle of the mission.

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

## Example
```
set MODE = LOITERING { MODE = ACTIVE  LOITER = true }
// no behavior has a condition that holds in ACTIVE:LOITERING
```

## Fix
Add a behavior for the mode, or correct the conditions that should select it.
""",
)


def _runs_formula(encoder: Encoder, encoding: ModeEncoding, behavior: Behavior) -> Any:
    """Z3: the behavior's conditions hold after the mode set is evaluated (completion aside)."""
    return encoder.conditions([c.root for c in behavior.conditions], dict(encoding.final))


def _posted_value_sets(inp: RuleInput, mode_vars: set[str]) -> dict[str, frozenset[str]]:
    """Per variable whose every writer posts a known constant, those constants: `RETURN` posted
    only as `true` / `false` is never `A`. Variables written by something that computes its value,
    declared external, or the helm's mode variables are not listed (they stay free); nothing is
    listed when some app ivpc does not model may post anything."""
    moos = inp.context.moos if inp.context is not None else None
    if moos is None or any(unmodelled_apps(m) for m in (moos, *peer_communities(moos))):
        return {}
    writers = _mission_writers(inp)
    external = set(inp.config.external)
    out: dict[str, frozenset[str]] = {}
    for name in writers:
        if name in mode_vars or name in external:
            continue
        posted = posted_values(name, writers)
        if posted is not None:
            out[name] = posted
    return out


def _posted_value_constraints(encoder: Encoder, posted: Mapping[str, frozenset[str]]) -> list[Any]:
    """`_posted_value_sets` as Z3 constraints on the encoder's input variables (or unset)."""
    import z3

    from ivpc.checker.z3_encoding import DOUBLE, STRING, UNSET, decimal_of, raw_equals

    constraints = []
    for name, value in list(encoder.inputs.items()):
        if name not in posted:
            continue
        options = [value.tag == UNSET]
        for constant in sorted(posted[name]):
            if helm_is_number(constant):
                options.append(z3.And(value.tag == DOUBLE, value.dbl == z3.RealVal(str(decimal_of(atof(constant))))))
            else:
                options.append(z3.And(value.tag == STRING, raw_equals(value, constant)))
        constraints.append(z3.Or(*options))
    return constraints


def _initial_values(inp: RuleInput) -> dict[str, str | float]:
    """What `initialize` lines post at start-up (the first line for a variable wins, like MOOSDB's type)."""
    values: dict[str, str | float] = {}
    for init in inp.bhv.initializations:
        if "$(" not in init.value:
            values.setdefault(init.var, float(init.value) if init.numeric else init.value)
    return values


def _minimise_towards(
    witness: dict[str, str | float],
    start: dict[str, str | float],
    holds: Callable[[dict[str, str | float]], bool],
) -> dict[str, str | float]:
    """The smallest change from the start-up state that still makes `holds` true: each variable, in
    name order, goes back to its initial value (or unset, if it has none) when that keeps `holds`.
    Returns only the variables that differ from the start-up state."""
    current = {**start, **witness}
    for name in sorted(witness):
        trial = dict(current)
        if name in start:
            trial[name] = start[name]
        else:
            del trial[name]
        if holds(trial):
            current = trial
    return {k: v for k, v in current.items() if start.get(k) != v}


def check_decisions(inp: RuleInput) -> list[Diagnostic]:
    """M105 (MissingDecVars) with a witness; M106 (a reachable mode where nothing can run)."""
    import z3

    from ivpc.checker.semantic import analysis_for
    from ivpc.checker.z3_encoding import DOUBLE, STRING, SolverConfig, Verdict, solve
    from ivpc.ir.evaluate import all_hold, evaluate_modes, iterate_modes

    behaviors = list(inp.bhv.behaviors)
    if not behaviors:
        return []
    config = SolverConfig.from_settings(inp.config.z3_rlimit, inp.config.z3_timeout_ms)
    entries = list(inp.bhv.modes)
    analysis = analysis_for(inp.bhv, config)
    encoder, encoding, restriction = analysis.shared()
    runs = {id(b): _runs_formula(encoder, encoding, b) for b in behaviors}
    # A variable the helm initializes is posted at start-up and can never be unset again, nor change
    # type (MOOSDB keeps the type of the first post); every other value is free.
    start = _initial_values(inp)
    posted = _posted_value_sets(inp, set(analysis.mode_vars))
    restriction = z3.And(
        restriction,
        *[encoder.var(var).tag == (DOUBLE if isinstance(value, float) else STRING) for var, value in start.items()],
        *_posted_value_constraints(encoder, posted),
    )

    def running(values: dict[str, str | float], b: Behavior) -> bool:
        return all_hold(b.conditions, iterate_modes(entries, {**start, **values}))

    def admissible(values: dict[str, str | float]) -> bool:
        """`restriction` in the evaluator's terms: initialized variables keep their type, and a
        variable posted only as known constants holds one of them (or is unset)."""
        for var, initial in start.items():
            value = values.get(var)
            if value is None or isinstance(value, float) != isinstance(initial, float):
                return False
        for var, constants in posted.items():
            value = values.get(var)
            if value is None:
                continue
            if isinstance(value, float):
                if not any(helm_is_number(c) and atof(c) == value for c in constants):
                    return False
            elif not any(not helm_is_number(c) and c == value for c in constants):
                return False
        return True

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
        goal = z3.And(
            z3.Or(*[runs[id(b)] for b in producers]),
            *[z3.Not(runs[id(b)]) for b in deciders],
            restriction,
        )
        result = solve(encoder, goal, config)
        if result.verdict is not Verdict.SAT:
            continue

        def missing(values: dict[str, str | float], var: str = d.name, deciders: list[Behavior] = deciders) -> bool:
            return any(running(values, b) for b in producers) and not any(running(values, b) for b in deciders)

        concrete = {k: v for k, v in encoder.witness(result.model).items() if v is not None}
        if not missing(concrete):
            continue  # the encoding's situation does not replay in the evaluator: claim nothing
        witness = _minimise_towards(concrete, start, missing)
        culprit = next(b for b in producers if running(witness, b))
        shown = ", ".join(f"{k} = {v}" for k, v in sorted(witness.items())) or "nothing is posted"
        modes = evaluate_modes(entries, {**start, **witness})
        if modes:
            shown += " (" + ", ".join(f"{k} = {v}" for k, v in sorted(modes.items())) + ")"
        out.append(
            MISSING_DECISION(
                f"when {shown}, {culprit.type} '{culprit.name or '?'}' runs but no running behavior decides "
                f"'{d.name}': the helm all-stops with MissingDecVars:{d.name}",
                culprit.span,
                related=(Related(span=d.span, message=f"'{d.name}' is a mandatory decision variable here"),),
                hint=f"add a behavior that decides {d.name} in this situation, or mark the domain '{d.name}:...:optional'",
                data={"witness": dict(witness), "modes": modes, "variable": d.name},
            )
        )
    leaves = [v for v in analysis.values if not v.is_else and v.value in analysis.reachable.get(v.var, {})]
    for info in leaves:
        if any(other.var == info.var and other.value.startswith(info.value + ":") for other in analysis.values):
            continue  # a parent mode: its children say what runs
        witness = {k: v for k, v in analysis.reachable[info.var][info.value].items() if isinstance(v, (str, float))}
        example = {**start, **witness}
        if (
            example.get(info.var) != info.value  # assigned this iteration, not a stale previous value
            and evaluate_modes(entries, example).get(info.var) == info.value
            and admissible(example)
            and any(running(witness, b) for b in behaviors)
        ):
            continue  # the mode's own witness runs a behavior: no solver needed
        in_mode = z3.And(analysis.assigned(encoding, info.var, info.value), restriction)
        if solve(encoder, in_mode, config).verdict is not Verdict.SAT:
            continue  # not reachable once the posted values are taken into account
        if solve(encoder, z3.And(in_mode, z3.Or(*runs.values())), config).verdict is Verdict.UNSAT:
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
