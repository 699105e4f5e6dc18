"""Fleet-level checks: the mistakes a launch script makes that no single targ file shows.

Each check is a function over the loaded fleet and its resolved runs, returning diagnostics with
spans in the fleet file (or, for template macros, in the template line that uses the macro):

* F010 two communities with the same name;
* F011 two runs writing the same targ file;
* F012 two communities (or two ports of one) listening on the same port;
* F013 the time warp differs between targ files;
* F014 a macro a template uses that the fleet does not define for some (or any) community;
* F015 a macro the fleet defines that no template of the community reads;
* F016 a template that does not exist.
"""

from __future__ import annotations

import os
from collections import defaultdict
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from ivpc.diagnostics import Code, Diagnostic, Related, Severity
from ivpc.fleet.model import LoadedFleet, TargetRun, Where, load_fleet, resolve
from ivpc.grammar.nsplug import NsplugOptions, expand_file, referenced_macros
from ivpc.ir.span import Span

DUPLICATE_NAME = Code(
    "F010",
    Severity.ERROR,
    "two vehicles (or a vehicle and the shoreside) share a name",
    doc="""\
## What it detects
Two `[[vehicles]]` with the same `name`, or a vehicle named like the shoreside.

## Why it matters
Both write `targ_<name>.moos`, so one vehicle's files overwrite the other's; two MOOS communities
with one name also confuse pShare routes and node reports.

## Example
```toml
[[vehicles]]
name = "henry"
[[vehicles]]
name = "henry"
```

## Fix
Give every vehicle its own name.
""",
)

DUPLICATE_OUTPUT = Code(
    "F011",
    Severity.ERROR,
    "two runs write the same targ file",
    doc="""\
## What it detects
Two template runs of the fleet whose output is the same file (an `output =` copied without
`{name}`, for example).

## Why it matters
Only the last one survives; the other vehicle launches with the wrong file.

## Example
```toml
[vehicle]
templates = [{ template = "meta_vehicle.bhv", output = "targ_vehicle.bhv" }]
```

## Fix
Use `{name}` in `output` (`targ_{name}.bhv`) or leave `output` out.
""",
)

PORT_CLASH = Code(
    "F012",
    Severity.ERROR,
    "two communities listen on the same port",
    doc="""\
## What it detects
The same port number in a listening-port macro (`[fleet].listen_ports`, by default VPORT,
PSHARE_PORT, SHARE_LISTEN, MOOS_PORT, V_MOOSDB, SHORE_MOOSDB, plus every `[ports]` name) of two
communities, or in two different such macros of one community.

## Why it matters
The second MOOSDB or pShare cannot bind the port: that vehicle never connects, often silently.

## Example
```toml
[[vehicles]]
name = "henry"
macros = { VPORT = "9001" }
[[vehicles]]
name = "gilda"
macros = { VPORT = "9001" }
```

## Fix
Give each its own port, or drop the explicit values and let `[ports]` allocate them.
""",
)

WARP_MISMATCH = Code(
    "F013",
    Severity.ERROR,
    "the time warp differs between targ files",
    doc="""\
## What it detects
The warp macro (`[fleet].warp_macro`, `WARP` by default) with different values in different targ
files of the fleet.

## Why it matters
MOOS communities at different time warps disagree on time: node reports look stale, timeouts
fire early, and the simulation is wrong.

## Example
```toml
[shoreside]
macros = { WARP = "10" }
[[vehicles]]
name = "henry"
macros = { WARP = "1" }
```

## Fix
Set the warp once, with `[fleet] warp = 10`, and remove the per-community values.
""",
)

MACRO_NOT_DEFINED = Code(
    "F014",
    Severity.WARNING,
    "template macro not defined by the fleet",
    doc="""\
## What it detects
A `$(NAME)` or `%(NAME)` (without a default) on a line a template emits, for which the fleet
defines no value for some community, or for none.

## Why it matters
nsplug then copies the whole line unexpanded into the targ file (`ServerPort = $(VPORT)`), which
MOOS reads as a broken value.

## Example
```toml
[vehicle]
templates = ["meta_vehicle.moos"]   # uses $(VPORT)
[[vehicles]]
name = "henry"                      # no VPORT, no [ports]
```

## Fix
Define it (per vehicle, in `[macros]`, or allocate it in `[ports]`). A macro left on purpose for
an app to expand at run time (pMarineViewer's `$(XPOS)`) goes in `[fleet].runtime_macros`.
""",
)

MACRO_NOT_USED = Code(
    "F015",
    Severity.WARNING,
    "fleet macro no template uses",
    doc="""\
## What it detects
A macro the fleet defines for a community (or for all) that none of that community's templates
references, in any branch, with includes followed.

## Why it matters
Usually a misspelt name (`START_POS` vs `STARTPOS`) or a value that was meant to reach a template
and never does; the mission silently runs with the template's default.

## Example
```toml
[[vehicles]]
name = "henry"
macros = { LOITERPOS = "x=0,y=-75" }   # the template uses $(LOITER_POS)
```

## Fix
Correct the name, or remove the macro.
""",
)

TEMPLATE_MISSING = Code(
    "F016",
    Severity.ERROR,
    "template not found",
    doc="""\
## What it detects
A template named in the fleet file that does not exist (relative to the fleet file's folder).

## Why it matters
Its targ file cannot be generated.

## Example
```toml
[vehicle]
templates = ["meta_vehicel.moos"]
```

## Fix
Correct the path.
""",
)


@dataclass(frozen=True)
class FleetContext:
    loaded: LoadedFleet
    runs: list[TargetRun]

    def span(self, where: Where) -> Span:
        return self.loaded.span(where)

    def template_path(self, run: TargetRun) -> str:
        return os.path.join(self.loaded.base, run.template)


Check = Callable[[FleetContext], list[Diagnostic]]


def check_names(ctx: FleetContext) -> list[Diagnostic]:
    fleet = ctx.loaded.fleet
    seen: dict[str, Where] = {}
    diags: list[Diagnostic] = []
    entries: list[tuple[str, Where]] = [(v.name, ("vehicles", i, "name")) for i, v in enumerate(fleet.vehicles)]
    if fleet.shoreside is not None:
        entries.append((fleet.shoreside.name, ("shoreside", "name")))
    for name, where in entries:
        if name in seen:
            diags.append(
                DUPLICATE_NAME(
                    f"the name {name!r} is used twice",
                    ctx.span(where),
                    hint="give every vehicle its own name",
                    related=(Related(span=ctx.span(seen[name]), message="first used here"),),
                )
            )
        else:
            seen[name] = where
    return diags


def check_outputs(ctx: FleetContext) -> list[Diagnostic]:
    first: dict[str, TargetRun] = {}
    diags: list[Diagnostic] = []
    for run in ctx.runs:
        key = os.path.normpath(run.output)
        if key in first:
            other = first[key]
            if other.community == run.community and run.community:
                continue  # two communities with one name: F010 says it once
            diags.append(
                DUPLICATE_OUTPUT(
                    f"{run.output} is written by {_who(run)} and by {_who(other)}",
                    ctx.span(run.where),
                    hint="use {name} in output, or leave output out (targ_<name><suffix>)",
                    related=(Related(span=ctx.span(other.where), message="also written here"),),
                )
            )
        else:
            first[key] = run
    return diags


def _who(run: TargetRun) -> str:
    return f"{run.role} {run.community}" if run.community else f"the file entry for {run.template}"


def check_ports(ctx: FleetContext) -> list[Diagnostic]:
    fleet = ctx.loaded.fleet
    listen = set(fleet.fleet.listen_ports) | set(fleet.ports)
    # port -> [(community, macro, where)], one entry per community and macro
    owners: dict[int, list[tuple[str, str, Where]]] = defaultdict(list)
    for run in ctx.runs:
        community = run.community or run.output
        for name in sorted(listen & set(run.macros)):
            try:
                port = int(run.macros[name])
            except ValueError:
                continue
            entry = (community, name, run.macro_origin.get(name, run.where))
            if not any(c == community and m == name for c, m, _ in owners[port]):
                owners[port].append(entry)
    diags: list[Diagnostic] = []
    for port, users in sorted(owners.items()):
        if len(users) < 2:
            continue
        first = users[0]
        for community, name, where in users[1:]:
            same = community == first[0]
            diags.append(
                PORT_CLASH(
                    f"port {port} is {name} of {community} and also {first[1]} of {first[0]}"
                    + (" (one community, two servers)" if same else ""),
                    ctx.span(where),
                    hint="give each its own port, or let [ports] allocate them",
                    related=(Related(span=ctx.span(first[2]), message=f"{first[1]} of {first[0]}"),),
                    data={"port": port},
                )
            )
    return diags


def check_warp(ctx: FleetContext) -> list[Diagnostic]:
    name = ctx.loaded.fleet.fleet.warp_macro or "WARP"
    values: dict[str, list[TargetRun]] = defaultdict(list)
    for run in ctx.runs:
        if name in run.macros:
            values[run.macros[name]].append(run)
    if len(values) < 2:
        return []
    # the most common value is taken as the intended one; the others are reported
    ranked = sorted(values.items(), key=lambda item: (-len(item[1]), item[0]))
    intended, majority = ranked[0]
    diags: list[Diagnostic] = []
    reported: set[Where] = set()
    for value, runs in ranked[1:]:
        for run in runs:
            where = run.macro_origin.get(name, run.where)
            if where in reported:
                continue
            reported.add(where)
            diags.append(
                WARP_MISMATCH(
                    f"{name} is {value} for {run.output} but {intended} for {majority[0].output}"
                    + (f" and {len(majority) - 1} more" if len(majority) > 1 else ""),
                    ctx.span(where),
                    hint=f"set the warp once: [fleet] warp = {intended}",
                    related=(Related(span=ctx.span(majority[0].macro_origin.get(name, majority[0].where)), message=f"{name} = {intended}"),),
                )
            )
    return diags


def check_templates(ctx: FleetContext) -> list[Diagnostic]:
    diags: list[Diagnostic] = []
    reported: set[str] = set()
    for run in ctx.runs:
        if os.path.isfile(ctx.template_path(run)) or run.template in reported:
            continue
        reported.add(run.template)
        diags.append(
            TEMPLATE_MISSING(
                f"template {run.template} not found (looked in {ctx.loaded.base})",
                ctx.span(run.where),
                hint="template paths are relative to the fleet file's folder",
            )
        )
    return diags


def _undefined_uses(ctx: FleetContext, run: TargetRun) -> dict[tuple[str, int, str], int]:
    """(template file, line, macro) -> column, for each macro left undefined on an emitted line."""
    options = NsplugOptions(
        unknown_macros=True,
        cwd=ctx.loaded.base,
        paths=run.paths,
        tag=run.tag,
        lenient=run.lenient,
        outfile=run.output,
    )
    expansion = expand_file(run.template, run.macros, options)
    found: dict[tuple[str, int, str], int] = {}
    for number, names in expansion.unknown_by_line.items():
        index = number - 1  # keys are 1-based output line numbers
        if not 0 <= index < min(len(expansion.lines), len(expansion.source_map.origins)):
            continue
        if expansion.lines[index].lstrip(" \t").startswith("//"):
            continue  # nsplug does not complain about comment lines
        origin = expansion.source_map.origins[index]
        for name in names:
            if name:
                found[(origin.file, origin.line, name)] = 1
    return found


def check_macro_coverage(ctx: FleetContext) -> list[Diagnostic]:
    runtime = set(ctx.loaded.fleet.fleet.runtime_macros)
    # (file, line, macro) -> communities lacking it; and which communities define each macro
    lacking: dict[tuple[str, int, str], list[str]] = defaultdict(list)
    definers: dict[str, set[str]] = defaultdict(set)
    for run in ctx.runs:
        for name in run.macros:
            definers[name].add(run.community or run.output)
    for run in ctx.runs:
        if not os.path.isfile(ctx.template_path(run)):
            continue
        for key in _undefined_uses(ctx, run):
            if key[2] in runtime:
                continue
            who = run.community or run.output
            if who not in lacking[key]:
                lacking[key].append(who)
    diags: list[Diagnostic] = []
    for (file, line, name), communities in sorted(lacking.items()):
        others = sorted(definers.get(name, set()))
        if others:
            message = f"$({name}) is not defined for {', '.join(communities)} (defined for {', '.join(others)})"
        else:
            message = f"$({name}) is used here but the fleet defines it for no vehicle"
        diags.append(
            MACRO_NOT_DEFINED(
                message + "; nsplug copies the line unexpanded",
                Span(file=_display(file), line=line, col=_column(file, line, name)),
                hint=f"define {name} in the fleet file, or list it in [fleet].runtime_macros if an app expands it at run time",
            )
        )
    return diags


def _display(path: str) -> str:
    rel = os.path.relpath(path)
    return path if rel.startswith("..") else rel


def _column(file: str, line: int, name: str) -> int:
    try:
        with open(file, encoding="utf-8", errors="surrogateescape") as f:
            text = f.read().split("\n")[line - 1]
    except (OSError, IndexError):
        return 1
    for sigil in ("$(", "%("):
        at = text.find(sigil + name)
        if at >= 0:
            return at + 1
    return 1


def check_unused_macros(ctx: FleetContext) -> list[Diagnostic]:
    fleet = ctx.loaded.fleet
    base = ctx.loaded.base
    cache: dict[tuple[str, tuple[str, ...]], set[str]] = {}

    def referenced(run: TargetRun) -> set[str]:
        key = (run.template, run.paths)
        if key not in cache:
            path = ctx.template_path(run)
            search = tuple(os.path.join(base, p) for p in (".", *run.paths))
            cache[key] = referenced_macros(Path(path), paths=search) if os.path.isfile(path) else set()
        return cache[key]

    # where -> (macro, communities reading it, communities given it)
    given: dict[Where, tuple[str, set[str], set[str]]] = {}
    name_macro_wheres = {("vehicles", i, "name") for i in range(len(fleet.vehicles))} | {("shoreside", "name")}
    for run in ctx.runs:
        if not os.path.isfile(ctx.template_path(run)):
            continue
        reads = referenced(run)
        who = run.community or run.output
        for name in run.macros:
            where = run.macro_origin.get(name, run.where)
            if where in name_macro_wheres or (where and where[0] == "nsplug") or where == ("fleet", "indexed"):
                continue  # derived names and macro files are not the fleet author's per-macro choice
            entry = given.setdefault(where, (name, set(), set()))
            entry[2].add(who)
            if name in reads:
                entry[1].add(who)
    diags: list[Diagnostic] = []
    for where, (name, readers, receivers) in given.items():
        if readers:
            continue
        scope = "any template" if len(receivers) > 1 else f"the templates of {next(iter(receivers))}"
        diags.append(
            MACRO_NOT_USED(
                f"{name} is defined but not used by {scope}",
                ctx.span(where),
                hint="check the spelling against the template's $(...) names, or remove it",
            )
        )
    return diags


CHECKS: tuple[Check, ...] = (
    check_names,
    check_outputs,
    check_ports,
    check_warp,
    check_templates,
    check_macro_coverage,
    check_unused_macros,
)


def check_fleet(loaded: LoadedFleet) -> list[Diagnostic]:
    """Every fleet check (F010-F016) on a loaded fleet."""
    ctx = FleetContext(loaded=loaded, runs=resolve(loaded.fleet, loaded.base))
    diags: list[Diagnostic] = []
    for check in CHECKS:
        diags += check(ctx)
    return diags


def fleet_vehicle_defines(fleet_path: str) -> tuple[dict[str, dict[str, str]], list[str], list[Diagnostic]]:
    """For `ivpc check` / `ivpc modes` on a fleet file: community name -> the macros its targ
    files get (merged over its templates, in template order), the template paths (as paths the
    current directory can open), and the diagnostics of loading and checking the fleet."""
    loaded, diags = load_fleet(fleet_path)
    if loaded is None:
        return {}, [], diags
    diags = diags + check_fleet(loaded)
    defines: dict[str, dict[str, str]] = {}
    templates: list[str] = []
    for run in resolve(loaded.fleet, loaded.base):
        key = run.community or run.output
        defines.setdefault(key, {}).update(run.macros)
        path = os.path.relpath(os.path.join(loaded.base, run.template))
        if path not in templates:
            templates.append(path)
    return defines, templates, diags


@dataclass(frozen=True)
class FleetCheckRun:
    """One template run of a fleet, for checking that template exactly as `ivpc targ` expands it."""

    template: str  # a path the current directory can open
    community: str  # vehicle or shoreside name ("" for an extra file)
    output: str
    macros: dict[str, str]
    include_paths: tuple[str, ...]  # the fleet folder, then [nsplug].paths (as nsplug searches)


def fleet_check_runs(fleet_path: str) -> tuple[list[FleetCheckRun], list[Diagnostic]]:
    """Every run of a fleet file (per template, per community) and the fleet's diagnostics: the
    precise form of `fleet_vehicle_defines`, when a template must be checked with the macros of
    its own run (the shoreside template with the shoreside's macros, not a vehicle's)."""
    loaded, diags = load_fleet(fleet_path)
    if loaded is None:
        return [], diags
    diags = diags + check_fleet(loaded)
    runs = []
    for run in resolve(loaded.fleet, loaded.base):
        runs.append(
            FleetCheckRun(
                template=os.path.relpath(os.path.join(loaded.base, run.template)),
                community=run.community,
                output=run.output,
                macros=dict(run.macros),
                include_paths=tuple(os.path.relpath(os.path.join(loaded.base, p)) for p in (".", *run.paths)),
            )
        )
    return runs, diags
