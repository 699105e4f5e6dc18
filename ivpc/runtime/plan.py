"""The compiled plan: what `ivpc compile` writes and `ivpc run` executes.

A plan is the validated IR of every community of a mission (one `.moos` file each, with the
behavior files its helm reads), plus what the runner derived from it: the app schedule (which
app runs at which AppTick, and which apps the runtime does not simulate), the helm's behavior
set, and the bridges between communities (pShare routes, uFld brokers). It is serialised as
JSON; `PLAN_SCHEMA_VERSION` is bumped on every incompatible change, and `plan_json_schema()`
gives the JSON schema (documented in docs/run.md).

Building a plan never raises for anything in the user's files: problems are diagnostics.
"""

from __future__ import annotations

import json
import os
import posixpath
from collections.abc import Mapping, Sequence
from typing import Literal

from pydantic import BaseModel, ConfigDict, ValidationError

from ivpc.diagnostics import Code, Diagnostic, Severity
from ivpc.ir.models import IR_VERSION, Mission, MoosFile, ProcessConfig
from ivpc.ir.span import Span
from ivpc.ir.values import Invalid, key_value_fields, parse_pshare_output

PLAN_SCHEMA_VERSION = 1

R150 = Code(
    "R150",
    Severity.WARNING,
    "app not known to the runtime",
    """What it detects: an app in the ANTLER block that the runtime neither simulates nor knows to
be safe to skip (viewers, loggers and process watchers are skipped silently).

Why it matters: whatever that app publishes in the field is missing from the simulated run, so
behaviors that wait for its variables may never run.

Example: `Run = uSimCurrent @ NewConsole = false`.

Fix: nothing, if the app does not matter to the helm; otherwise poke its variables with
`ivpc run --poke T:VAR=VALUE`.""",
)
R151 = Code(
    "R151",
    Severity.ERROR,
    "plan file unusable",
    """What it detects: a plan file that is not JSON, does not match the plan schema, or was written
by an incompatible version of ivpc.

Why it matters: the runner cannot trust a plan it cannot read.

Example: `ivpc run plan.json` with a plan of schema version 0.

Fix: recompile the mission with `ivpc compile mission.moos -o plan.json`.""",
)
R152 = Code(
    "R152",
    Severity.ERROR,
    "two communities with the same name",
    """What it detects: two mission files given to one run whose `Community` globals are equal.

Why it matters: communities are told apart by name (node reports carry it as NAME, bridges route
by it); two with one name would overwrite each other's variables.

Example: `ivpc run targ_henry.moos targ_henry.moos`.

Fix: give each vehicle its own `Community`, or run the files separately.""",
)
R153 = Code(
    "R153",
    Severity.WARNING,
    "bridge route goes nowhere",
    """What it detects: a pShare `output` route whose host:port no community of the run listens on
(no pShare `input = route=...` with that port).

Why it matters: the variables shared on that route are dropped; a vehicle that expects the
shoreside's DEPLOY, or another vehicle's NODE_REPORT, will not get it.

Example: `output = src_name=NODE_REPORT_LOCAL, route=localhost:9300` with no shoreside in the run.

Fix: add the community that listens on that port to the run (`ivpc run a.moos b.moos shore.moos`),
or ignore the warning when the route is not needed.""",
)

R154 = Code(
    "R154",
    Severity.ERROR,
    "community runs nothing",
    """What it detects: a mission file whose ANTLER block launches no app the runtime runs (no helm,
no simulator, no bridge): no ANTLER block, or one with only the MOOSDB and viewers or loggers.

Why it matters: the run would only let simulated time pass; pAntler would launch nothing useful
either.

Example: `ivpc run notes.moos` on a file with no `ProcessConfig = ANTLER` block.

Fix: run the mission's .moos file, or add `Run = uSimMarine @ NewConsole = false` and
`Run = pHelmIvP @ NewConsole = false` to its ANTLER block.""",
)

AppStatus = Literal["simulated", "helm", "bridge", "not-simulated", "database"]

# Apps whose absence changes nothing the helm sees: skipped and listed once as "not simulated".
# (uMayFinish's rule, stop once MISSION_EVALUATED is true, is the run's default stop.)
SKIPPED_APPS = frozenset(
    name.lower()
    for name in (
        "pMarineViewer", "pLogger", "uProcessWatch", "uMS", "uXMS", "uHelmScope", "pAntler", "uMAC",
        "uMACView", "uTermCommand", "iRemote", "uPokeDB", "pRealm", "uFldScope", "pMOOSBridge",
        "pHostInfo", "uFldHazardMgr", "uPlotViewer", "uQueryDB", "uLoadWatch", "uMemWatch", "uMayFinish",
        "alogview", "uPlayBack",
    )
)
# What the watch-only apps post themselves (prefixes): an evaluator that reads one of these reads
# something the run does not have (warning R155).
WATCHER_POSTS: dict[str, tuple[str, ...]] = {
    "uprocesswatch": ("PROC_WATCH_",),
    "phostinfo": ("PHI_",),
    "uloadwatch": ("ULW_", "LOAD_WARNING"),
    "umemwatch": ("UMW_", "MEM_WATCH"),
    "prealm": ("REALMCAST", "WATCHCAST"),
    "pmarineviewer": ("MVIEWER_", "MISSION_HASH", "MHASH", "HELM_MAP_CLEAR"),
    "plogger": ("PLOGGER_", "LOGGER_DIRECTORY"),
    "moosdb": ("DB_",),
}
# Apps the runner implements itself as routes between communities.
BRIDGE_APPS = frozenset(n.lower() for n in ("pShare", "uFldNodeBroker", "uFldShoreBroker", "uFldNodeComms"))


class _Frozen(BaseModel):
    model_config = ConfigDict(frozen=True)


class AppPlan(_Frozen):
    """One launched app: its MOOS name (the ProcessConfig it reads), program and AppTick."""

    name: str
    program: str
    app_tick: float
    status: AppStatus
    note: str = ""


class BehaviorPlan(_Frozen):
    """One behavior of the helm's set, as configured: name, kind, and where it was declared."""

    name: str
    kind: str
    span: Span
    templating: str | None = None


class RoutePlan(_Frozen):
    """A variable forwarded between communities: `src_var` in `source` becomes `dest_var` in every
    community of `targets`. `kind` tells which app does it (pshare, node-broker, shore-broker)."""

    kind: Literal["pshare", "node-broker", "shore-broker"]
    source: str
    src_var: str
    dest_var: str
    targets: tuple[str, ...]


class NodeCommsPlan(_Frozen):
    """uFldNodeComms on the shoreside: node reports reach other vehicles within `comms_range`
    metres, at most one per `min_interval` seconds per sender and receiver."""

    community: str
    comms_range: float = 100.0
    min_interval: float = 0.0


class CommunityPlan(_Frozen):
    """One MOOS community: its mission IR, its app schedule and its helm's behavior set."""

    name: str
    source: str
    mission: Mission
    apps: tuple[AppPlan, ...] = ()
    behaviors: tuple[BehaviorPlan, ...] = ()

    @property
    def has_helm(self) -> bool:
        return any(a.status == "helm" for a in self.apps)

    def block(self, app: AppPlan) -> ProcessConfig | None:
        return self.mission.moos.block(app.name) or self.mission.moos.block(app.program)


class CompiledPlan(_Frozen):
    """Every community of a run, with the routes between them. Versioned: `schema_version`."""

    schema_version: int = PLAN_SCHEMA_VERSION
    ir_version: int = IR_VERSION
    communities: tuple[CommunityPlan, ...] = ()
    routes: tuple[RoutePlan, ...] = ()
    node_comms: NodeCommsPlan | None = None
    defines: dict[str, str] = {}


def plan_json_schema() -> dict[str, object]:
    """The JSON schema of a plan file."""
    schema = CompiledPlan.model_json_schema()
    schema["$id"] = f"https://ivpc.dev/schemas/plan-v{PLAN_SCHEMA_VERSION}.json"
    return schema


# ------------------------------------------------------------------------------------ building


def community_name(moos: MoosFile) -> str:
    found = moos.global_value("community")
    if found is not None and found.value:
        return found.value
    return os.path.splitext(os.path.basename(moos.path))[0]


def _number(text: str, default: float) -> float:
    try:
        value = float(text)
    except ValueError:
        return default
    return value if value >= 0 else default


def app_schedule(moos: MoosFile, simulated: frozenset[str]) -> tuple[list[AppPlan], list[Diagnostic]]:
    """The apps the community launches (its ANTLER block, in launch order; all blocks when there
    is none), each with its AppTick and whether the runtime simulates it."""
    diags: list[Diagnostic] = []
    launched: list[tuple[str, str, Span]] = []
    if moos.antler is not None and moos.antler.runs:
        launched = [(r.moos_name, posixpath.basename(r.program), r.span) for r in moos.antler.runs]
    else:
        launched = [(b.app, b.app, b.span) for b in moos.blocks if b.app.lower() != "antler"]
    apps: list[AppPlan] = []
    seen: set[str] = set()
    for name, program, span in launched:
        if name.lower() in seen:
            continue  # launched twice: in-process only one client of a name can exist
        seen.add(name.lower())
        block = moos.block(name)
        tick_param = block.get("apptick") if block is not None else ()
        tick = _number(tick_param[0].value, 4.0) if tick_param else 4.0
        base = program.lower()
        status: AppStatus
        note = ""
        if base == "moosdb":
            status = "database"
        elif base in ("phelmivp",):
            status = "helm"
        elif base in BRIDGE_APPS:
            status = "bridge"
        elif base in simulated:
            status = "simulated"
        elif base in SKIPPED_APPS:
            status = "not-simulated"
            note = "does not affect the vehicles"
        else:
            status = "not-simulated"
            note = "unknown to the runtime"
            diags.append(R150(f"{program} is not simulated; its publications are missing from the run", span,
                              hint="poke the variables it would publish with --poke T:VAR=VALUE"))
        apps.append(AppPlan(name=name, program=program, app_tick=tick, status=status, note=note))
    return apps, diags


def behavior_set(mission: Mission) -> tuple[BehaviorPlan, ...]:
    return tuple(
        BehaviorPlan(name=b.name or "", kind=b.type, span=b.span, templating=b.templating)
        for f in mission.behavior_files
        for b in f.behaviors
    )


def _split_route(text: str) -> list[str]:
    return [part for part in text.split("&") if part]


def _port_key(route: str) -> str:
    """`localhost:9301` and `127.0.0.1:9301` name the same listener; ports identify it."""
    host, _, port = route.rpartition(":")
    if host.lower() in ("localhost", "127.0.0.1", "") or not port:
        return port or route
    return f"{host.lower()}:{port}"


def _pshare_outputs(block: ProcessConfig) -> list[tuple[str, str, list[str], Span]]:
    """(src, dest, routes, span) of each `output` line's (src, dest) pair, read by the one pShare
    output parser (`ivpc.ir.values.parse_pshare_output`) that the checker's cross-reference uses."""
    found: list[tuple[str, str, list[str], Span]] = []
    for param in block.get("output"):
        parsed = parse_pshare_output(param.value)
        if isinstance(parsed, Invalid):
            continue
        grouped: dict[tuple[str, str], list[str]] = {}
        for route in parsed.value:
            grouped.setdefault((route.src, route.dest), []).append(route.route)
        found.extend((src, dest, routes, param.value_span) for (src, dest), routes in grouped.items())
    return found


def _pshare_inputs(block: ProcessConfig) -> list[str]:
    keys: list[str] = []
    for param in block.get("input"):
        value = param.value
        fields = key_value_fields(value)
        route = fields.get("route", value)
        keys.extend(_port_key(r) for r in _split_route(route))
    return keys


def build_routes(communities: Sequence[CommunityPlan]) -> tuple[list[RoutePlan], NodeCommsPlan | None, list[Diagnostic]]:
    """The routes between communities: pShare outputs matched to pShare inputs by port, the
    uFldNodeBroker → shoreside node reports, and the uFldShoreBroker `*_ALL` bridges."""
    diags: list[Diagnostic] = []
    listeners: dict[str, str] = {}
    for plan in communities:
        block = plan.mission.moos.block("pShare")
        if block is not None and any(a.program.lower() == "pshare" for a in plan.apps):
            for key in _pshare_inputs(block):
                listeners.setdefault(key, plan.name)
    routes: list[RoutePlan] = []
    for plan in communities:
        block = plan.mission.moos.block("pShare")
        if block is None or not any(a.program.lower() == "pshare" for a in plan.apps):
            continue
        for src, dest, route_list, span in _pshare_outputs(block):
            targets: list[str] = []
            for route in route_list:
                target = listeners.get(_port_key(route))
                if target is None:
                    if len(communities) > 1:
                        diags.append(R153(f"{plan.name}: pShare route {route} for {src}: no community of the run listens there",
                                          span, hint="add the listening community's .moos file to the run"))
                    continue
                if target != plan.name and target not in targets:
                    targets.append(target)
            if targets:
                routes.append(RoutePlan(kind="pshare", source=plan.name, src_var=src, dest_var=dest, targets=tuple(targets)))
    shore = next((p for p in communities if any(a.program.lower() == "ufldshorebroker" for a in p.apps)), None)
    vehicles = [p for p in communities if p is not shore]
    node_comms: NodeCommsPlan | None = None
    if shore is not None:
        for plan in vehicles:
            if any(a.program.lower() == "ufldnodebroker" for a in plan.apps):
                routes.append(RoutePlan(kind="node-broker", source=plan.name, src_var="NODE_REPORT_LOCAL",
                                        dest_var="NODE_REPORT", targets=(shore.name,)))
        block = shore.mission.moos.block("uFldShoreBroker")
        names = tuple(p.name for p in vehicles)
        if block is not None:
            for param in block.params:
                key = param.key
                if key == "qbridge":
                    for var in (v for v in param.value.split(",") if v):
                        routes.append(RoutePlan(kind="shore-broker", source=shore.name, src_var=f"{var}_ALL",
                                                dest_var=var, targets=names))
                        for name in names:
                            routes.append(RoutePlan(kind="shore-broker", source=shore.name,
                                                    src_var=f"{var}_{name.upper()}", dest_var=var, targets=(name,)))
                elif key == "bridge":
                    fields = key_value_fields(param.value)
                    src = fields.get("src", "")
                    alias = fields.get("alias", src)
                    if not src:
                        continue
                    if "$v" in src.lower():
                        for name in names:
                            routes.append(RoutePlan(kind="shore-broker", source=shore.name,
                                                    src_var=_subst_vname(src, name), dest_var=_subst_vname(alias, name),
                                                    targets=(name,)))
                    else:
                        routes.append(RoutePlan(kind="shore-broker", source=shore.name, src_var=src, dest_var=alias,
                                                targets=names))
        comms_app = next((a for a in shore.apps if a.program.lower() == "ufldnodecomms"), None)
        if comms_app is not None:
            comms_block = shore.mission.moos.block(comms_app.name)
            comms_range, interval = 100.0, 0.0
            if comms_block is not None:
                for param in comms_block.params:
                    if param.key == "comms_range":
                        comms_range = _number(param.value, comms_range)
                    elif param.key in ("min_msg_interval", "min_rpt_interval"):
                        interval = _number(param.value, interval)
            node_comms = NodeCommsPlan(community=shore.name, comms_range=comms_range, min_interval=interval)
    return routes, node_comms, diags


def _subst_vname(text: str, name: str) -> str:
    for macro in ("$V", "$v"):
        text = text.replace(macro, name.upper())
    return text


def compile_plan(missions: Sequence[Mission], simulated: frozenset[str], defines: Mapping[str, str] | None = None
                 ) -> tuple[CompiledPlan | None, list[Diagnostic]]:
    """A plan from loaded missions (one per community). None when two communities clash."""
    diags: list[Diagnostic] = []
    plans: list[CommunityPlan] = []
    for mission in missions:
        name = community_name(mission.moos)
        if any(p.name == name for p in plans):
            diags.append(R152(f"community {name} is given twice", Span(file=mission.moos.path, line=1),
                              hint="give each vehicle its own Community global"))
            continue
        apps, app_diags = app_schedule(mission.moos, simulated)
        diags.extend(app_diags)
        plans.append(CommunityPlan(name=name, source=mission.moos.path, mission=mission, apps=tuple(apps),
                                   behaviors=behavior_set(mission)))
    for plan in plans:
        if not any(app.status in ("simulated", "helm", "bridge") for app in plan.apps):
            antler = plan.mission.moos.block("ANTLER")
            where = antler.span if antler is not None else Span(file=plan.source, line=1)
            diags.append(R154(f"community {plan.name} launches no app that the runtime runs (helm, simulator or "
                              "bridge)", where, hint="add `Run = uSimMarine @ NewConsole = false` and "
                              "`Run = pHelmIvP @ NewConsole = false` to the ANTLER block"))
    if any(d.code in ("R152", "R154") for d in diags):
        return None, diags
    routes, node_comms, route_diags = build_routes(plans)
    diags.extend(route_diags)
    return CompiledPlan(communities=tuple(plans), routes=tuple(routes), node_comms=node_comms,
                        defines=dict(defines or {})), diags


# ------------------------------------------------------------------------------------ files


def plan_to_json(plan: CompiledPlan) -> str:
    return json.dumps(plan.model_dump(mode="json"), indent=1, sort_keys=False) + "\n"


def load_plan(path: str) -> tuple[CompiledPlan | None, list[Diagnostic]]:
    where = Span(file=path, line=1)
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
    except OSError as exc:
        return None, [R151(f"cannot read {path}: {exc.strerror or exc}", where, hint="check the path")]
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        return None, [R151(f"{path} is not JSON: {exc}", where, hint="recompile with ivpc compile")]
    version = data.get("schema_version") if isinstance(data, dict) else None
    if version != PLAN_SCHEMA_VERSION:
        return None, [R151(f"{path} has plan schema version {version!r}; this ivpc reads version {PLAN_SCHEMA_VERSION}",
                           where, hint="recompile the mission with this ivpc: ivpc compile mission.moos -o plan.json")]
    try:
        return CompiledPlan.model_validate(data), []
    except ValidationError as exc:
        first = exc.errors()[0] if exc.errors() else {"loc": (), "msg": str(exc)}
        loc = ".".join(str(p) for p in first.get("loc", ()))
        return None, [R151(f"{path} does not match the plan schema at {loc or 'top level'}: {first.get('msg')}",
                           where, hint="recompile with ivpc compile")]
