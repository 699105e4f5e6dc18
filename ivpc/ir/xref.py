"""The variable cross-reference of a mission: who writes and who reads each MOOS variable.

Built from the IR only. It serves the checker's "condition on a variable nothing writes" rule and
`ivpc graph`. Writers are: `initialize` lines, behavior flags and `post_mapping`, the variables each
modelled behavior type publishes, mode variables (the helm writes them), the helm's own outputs,
and the apps of the community (uSimMarine's NAV_*, pMarineViewer buttons and actions,
uTimerScript events, pBasicContactMgr alerts, uFldNodeBroker bridges, ...). Readers are
conditions (behaviors and set blocks), `updates` variables and the apps' known inputs.

The publication tables come from shared/notes/seed-behaviors.md (per behavior "Published"
sections) and shared/notes/seed-platform.md §9.5, §11, §15, §16.
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Literal

from ivpc.ir.condition import Node, Relation, VarOperand, relations
from ivpc.ir.models import FLAG_KINDS, Behavior, BehaviorFile, MoosFile, ProcessConfig, normalize_behavior_key
from ivpc.ir.span import Span
from ivpc.ir.values import Parsed, ShareRoute, key_value_fields, parse_pshare_output

AccessKind = Literal["write", "read"]


@dataclass(frozen=True)
class Access:
    var: str
    kind: AccessKind
    source: str  # who: "initialize", "behavior waypt_survey (endflag)", "app uSimMarine", ...
    category: str  # initialize | flag | behavior | mode | helm | app | condition | updates | moosdb
    span: Span | None = None
    # For a write: the constant it posts, when the file says it (`initialize X = 1`, `endflag =
    # RETURN = true`, a viewer button's `DEPLOY=true`); None when the value is computed at run time.
    value: str | None = None
    # For what another community shares: the variables of that community whose posts arrive as
    # this one (fnmatch patterns: a shoreside's `qbridge = DEPLOY` sends DEPLOY_ALL and DEPLOY_*).
    origin: tuple[str, ...] = ()


# Variables a behavior type publishes by itself (besides flags), by type name without "BHV_".
BEHAVIOR_PUBLISHES: dict[str, tuple[str, ...]] = {
    "Waypoint": ("WPT_STAT", "WPT_INDEX", "CYCLE_INDEX", "VIEW_POINT", "VIEW_SEGLIST"),
    "OpRegion": (
        "OPREG_TRAJECTORY_PERIM_DIST",
        "OPREG_TRAJECTORY_PERIM_ETA",
        "OPREG_ABSOLUTE_PERIM_DIST",
        "OPREG_ABSOLUTE_PERIM_ETA",
        "OPREG_TIME_REMAINING",
        "VIEW_POLYGON",
    ),
    "Loiter": (
        "LOITER_ACQUIRE",
        "LOITER_DIST_TO_POLY",
        "LOITER_ETA_TO_POLY",
        "LOITER_INDEX",
        "LOITER_MODE",
        "LOITER_REPORT",
        "VIEW_POINT",
        "VIEW_POLYGON",
    ),
    "PeriodicSpeed": ("PS_PENDING_BUSY", "PS_PENDING_LAZY", "PS_BUSY_COUNT"),
    "PeriodicSurface": ("PSURFACE_PENDING", "PSURFACE_STATE"),
    "MemoryTurnLimit": ("MEM_HDG_AVG",),
    "StationKeep": ("PSKEEP_MODE", "VIEW_POLYGON", "VIEW_POINT"),
    "Timer": ("TIMER_IDLE", "TIMER_RUNNING"),
    "BearingLine": ("VIEW_POINT", "VIEW_SEGLIST"),
    "AvoidCollision": ("RANGE_AVD", "CLOSING_SPD_AVD", "CONTACT_RESOLVED", "VIEW_SEGLIST"),
    "CutRange": ("VIEW_SEGLIST",),
    "Trail": ("VIEW_SEGLIST",),
}

# Variables the helm itself publishes (seed-platform.md §9.5), plus the info-buffer entries it
# derives from node reports (`<NAME>_NAV_X` ... for every contact).
HELM_PUBLISHES = (
    "IVPHELM_SUMMARY",
    "IVPHELM_POSTINGS",
    "IVPHELM_MODESET",
    "IVPHELM_STATEVARS",
    "IVPHELM_DOMAIN",
    "IVPHELM_ENGAGED",
    "IVPHELM_ALLSTOP",
    "IVPHELM_LIFE_EVENT",
    "IVPHELM_STATE",
    "IVPHELM_IPF_CNT",
    "HELM_IPF_COUNT",
    "CREATE_CPU",
    "LOOP_CPU",
    "PLOGGER_CMD",
    "BHV_IPF",
    "BHV_WARNING",
    "BHV_ERROR",
    "BCOUNT",
    "TBCOUNT",
    "HITER",
)

MOOSDB_PUBLISHES = ("DB_TIME", "DB_UPTIME", "DB_CLIENTS", "DB_RWSUMMARY", "DB_QOS", "DB_EVENT")

_NAV_SUFFIXES = (
    "X",
    "Y",
    "LAT",
    "LONG",
    "HEADING",
    "SPEED",
    "DEPTH",
    "HEADING_OVER_GROUND",
    "SPEED_OVER_GROUND",
    "ALTITUDE",
    "PITCH",
    "YAW",
    "Z",
)

_PAIR = re.compile(r"([A-Za-z_][A-Za-z0-9_\-]*)\s*=")


def relation_vars(node: Node) -> Iterable[tuple[str, Relation]]:
    """(variable, relation) for each variable a relation reads: its left side and a `$(VAR)` right side."""
    for rel in relations(node):
        yield rel.var, rel
        if isinstance(rel.right, VarOperand):
            yield rel.right.name, rel


def behavior_kind(behavior_type: str) -> str:
    """`BHV_Waypoint` -> `Waypoint` (the helm's factory names are case-sensitive)."""
    return behavior_type[4:] if behavior_type.startswith("BHV_") else behavior_type


def _behavior_label(b: Behavior) -> str:
    return f"behavior {b.name or b.type}"


def behavior_accesses(bhv: BehaviorFile) -> list[Access]:
    out: list[Access] = []
    for init in bhv.initializations:
        out.append(
            Access(init.var, "write", f"{init.keyword} {init.var} = {init.value}", "initialize", init.span, init.value)
        )
    for entry in bhv.modes:
        out.append(Access(entry.var, "write", f"set {entry.var} = {entry.full_value}", "mode", entry.span))
        for cond in entry.conditions:
            if cond.root is not None:
                for var, rel in relation_vars(cond.root):
                    out.append(Access(var, "read", f"set {entry.var} = {entry.full_value}", "condition", rel.span or cond.span))
    for b in bhv.behaviors:
        label = _behavior_label(b)
        for flag in b.flags:
            if flag.var:
                out.append(
                    Access(flag.var, "write", f"{label} ({flag.kind})", "flag", flag.span, _constant(flag.value))
                )
        for param in b.params:
            # A flag of the behavior's own kind (Waypoint's wptflag and cycleflag, ZigZag's zigflag,
            # CutRange's pursueflag, OpRegionV24's breached_poly_flag, ...): `VAR = value` too.
            key = normalize_behavior_key(param.name)
            if key.endswith("flag") and key.replace("_flag", "flag") not in FLAG_KINDS and "=" in param.value:
                var, posted = param.value.split("=", 1)
                if var.strip() and " " not in var.strip():
                    out.append(
                        Access(var.strip(), "write", f"{label} ({key})", "flag", param.span, _constant(posted))
                    )
        for cond in b.conditions:
            if cond.root is not None:
                for var, rel in relation_vars(cond.root):
                    out.append(Access(var, "read", f"{label} (condition)", "condition", rel.span or cond.span))
        if b.updates and " " not in b.updates:
            out.append(Access(b.updates, "read", f"{label} (updates)", "updates", _param_span(b, "updates")))
        published = list(BEHAVIOR_PUBLISHES.get(behavior_kind(b.type), ()))
        if b.name:
            published += [f"PWT_BHV_{b.name.upper()}", f"STATE_BHV_{b.name.upper()}"]
        for p in b.get("duration_status"):
            published.append(p.value)
        for mapping in b.post_mapping:
            if "," in mapping:
                src, dst = (s.strip() for s in mapping.split(",", 1))
                if dst != "SILENT":
                    published.append(dst)
        for var in published:
            out.append(Access(var, "write", label, "behavior", b.span))
    return out


def _param_span(b: Behavior, key: str) -> Span | None:
    params = b.get(key)
    return params[-1].value_span if params else None


def _constant(text: str) -> str | None:
    """The value a post writes, if it is a constant: not a `$[MACRO]`, a `$(MACRO)` or a flag with an
    `[if]`/post tag whose value the helm computes."""
    value = text.strip()
    if not value or "$[" in value or "$(" in value or "[if]" in value.lower():
        return None
    if len(value) >= 2 and value[0] == value[-1] == '"':
        value = value[1:-1]
    return value


def _pairs_after_hash(value: str) -> list[tuple[str, str | None]]:
    """`DEPLOY # DEPLOY=true # RETURN=false` -> [(DEPLOY, true), (RETURN, false)] (the `=` parts)."""
    pairs = []
    for part in value.split("#"):
        if "=" in part:
            name, posted = part.split("=", 1)
            name = name.strip()
            if name and name.upper() != "MENU_KEY":
                pairs.append((name, _constant(posted)))
    return pairs


def _field(value: str, key: str) -> str | None:
    """The value of `key=` in a comma-separated `key=value,...` string (case-insensitive key), quotes off."""
    found = key_value_fields(value).get(key)
    return None if found is None else found.strip('"')


def _shared(value: str) -> list[ShareRoute]:
    parsed = parse_pshare_output(value)
    return list(parsed.value) if isinstance(parsed, Parsed) else []


def app_accesses(block: ProcessConfig) -> list[Access]:
    app = block.app.lower()
    label = f"app {block.app}"
    out: list[Access] = []

    def write(var: str, span: Span | None = None, value: str | None = None) -> None:
        if var:
            out.append(Access(var, "write", label, "app", span or block.span, value))

    def read(var: str, span: Span | None = None) -> None:
        if var:
            out.append(Access(var, "read", label, "app", span or block.span))

    write(f"{block.app.upper()}_STATUS")
    if app.startswith("usimmarine"):
        prefix = next((p.value for p in reversed(block.get("prefix"))), "USM")
        for suffix in _NAV_SUFFIXES:
            write(f"{prefix}_{suffix}")
            write(f"{prefix}_GT_{suffix}")
        for var in ("DESIRED_RUDDER", "DESIRED_THRUST", "DESIRED_ELEVATOR"):
            read(var)
    elif app.startswith("pmarinepid"):
        for var in ("DESIRED_RUDDER", "DESIRED_THRUST", "DESIRED_ELEVATOR"):
            write(var)
        for var in ("DESIRED_HEADING", "DESIRED_SPEED", "DESIRED_DEPTH", "NAV_HEADING", "NAV_SPEED", "NAV_DEPTH"):
            read(var)
    elif app.startswith("pnodereporter"):
        write("NODE_REPORT_LOCAL")
        write("PLATFORM_REPORT_LOCAL")
    elif app.startswith("pmarineviewer"):
        write("HELM_MAP_CLEAR")
        write("MVIEWER_LCLICK")
        write("MVIEWER_RCLICK")
        for p in block.params:
            key = p.key
            if key.startswith(("left_context", "right_context")):
                # `left_context[key] = VAR = value`: the whole rest, `#` included, is the value.
                if "=" in p.raw_value:
                    context_var, context_value = p.raw_value.split("=", 1)
                    write(context_var.strip(), p.value_span, _constant(context_value))
            elif key.startswith("button_") or key in ("action", "action+"):
                for pair_var, pair_value in _pairs_after_hash(p.raw_value):
                    write(pair_var, p.value_span, pair_value)
    elif app.startswith("utimerscript"):
        for p in block.params:
            if p.key == "event":
                event_var = _field(p.raw_value, "var")
                if event_var:
                    event_value = _field(p.raw_value, "val")
                    write(event_var, p.value_span, _constant(event_value) if event_value is not None else None)
        write("UTS_STATUS")
    elif app.startswith("pbasiccontactmgr") or app.startswith("pcontactmgr"):
        write("CONTACTS_LIST")
        write("CONTACT_MGR_WARNING")
        write("CONTACTS_RECAP")
        for p in block.params:
            if p.key == "alert":
                alert_var = _field(p.raw_value, "var")
                if alert_var:
                    write(alert_var, p.value_span)
        read("NODE_REPORT")
        read("NAV_X")
        read("NAV_Y")
    elif app.startswith("ufldnodebroker"):
        for p in block.params:
            if p.key == "bridge":
                alias = _field(p.raw_value, "alias")
                src = _field(p.raw_value, "src")
                if alias or src:
                    out.append(Access(alias or src or "", "write", f"{label} (bridge from shoreside)", "app", p.value_span))
    elif app.startswith("pshare"):
        for p in block.params:
            if p.key == "output":
                for src in dict.fromkeys(route.src for route in _shared(p.value)):
                    read(src, p.value_span)
    elif app.startswith("uprocesswatch"):
        write("PROC_WATCH_SUMMARY")
        write("PROC_WATCH_EVENT")
    else:
        _test_app_accesses(block, app, write, read)
    return out


def _flag_pair(text: str) -> tuple[str, str | None]:
    var, _, value = text.split("[if]", 1)[0].partition("=")
    return var.strip(), _constant(value)


def _test_app_accesses(block: ProcessConfig, app: str, write: Callable[..., None], read: Callable[..., None]) -> None:
    """The apps of self-grading missions (pMissionEval, pMissionHash, pAutoPoke, pEchoVar,
    uFldCollisionDetect, pSpoofNode): what they post, from their blocks."""
    if app.startswith("pmissioneval"):
        for var in ("MISSION_RESULT", "MISSION_EVALUATED", "MISSION_LCHECK_STAT"):
            write(var)
        for p in block.params:
            if p.key in ("result_flag", "pass_flag", "fail_flag"):
                var, value = _flag_pair(p.value)
                write(var, p.value_span, value)
            elif p.key == "mailflag" and "#" in p.value:
                var, value = _flag_pair(p.value.split("#", 1)[1])
                write(var, p.value_span, value)
    elif app.startswith("pmissionhash"):
        for key, default in (("mission_hash_var", "MISSION_HASH"), ("mhash_short_var", "MHASH")):
            found = [p.value for p in block.get(key) if p.value]
            name = found[0] if found else default
            if name.lower() != "off":
                write(name)
    elif app.startswith("pautopoke"):
        for p in block.get("flag"):
            var, value = _flag_pair(p.value)
            write(var, p.value_span, value)
        read("UFSB_NODE_COUNT")
    elif app.startswith("pechovar"):
        for p in block.params:
            if p.key == "echo":
                source, _, target = p.value.replace("!->", "->").partition("->")
                read(source.strip(), p.value_span)
                write(target.strip(), p.value_span)
            elif p.key.startswith("flip") and p.value.startswith("dest_variable"):
                write(p.value.partition("=")[2].strip(), p.value_span)
            elif p.key.startswith("flip") and p.value.startswith("source_variable"):
                read(p.value.partition("=")[2].strip(), p.value_span)
    elif app.startswith("ufldcollisiondetect"):
        for var in ("ENCOUNTER_TOTAL", "NEAR_MISS_TOTAL", "COLLISION_TOTAL", "UCD_REPORT", "COLLISION_DETECT_PARAMS",
                    "VIEW_CIRCLE", "VIEW_RANGE_PULSE", "UCD_CLOSEST_RANGE", "UCD_CLOSEST_RANGE_EVER"):
            write(var)
        for p in block.params:
            if p.key in ("collision_flag", "near_miss_flag", "encounter_flag"):
                var, _ = _flag_pair(p.value)
                if "$" not in var:
                    write(var, p.value_span)
        read("NODE_REPORT")
    elif app.startswith("pspoofnode"):
        write("NODE_REPORT")
        read("SPOOF")
        read("SPOOF_CANCEL")


# Apps whose writes app_accesses models, and apps known to write no mission variable. Any other app
# launched in a community may post anything, so nothing can be concluded from the absence of writers.
_MODELLED_APPS = (
    "usimmarine", "pmarinepid", "pnodereporter", "pmarineviewer", "utimerscript", "pbasiccontactmgr",
    "pcontactmgr", "ufldnodebroker", "ufldshorebroker", "pshare", "uprocesswatch", "phelmivp",
    "pmissioneval", "pmissionhash", "pautopoke", "pechovar", "ufldcollisiondetect", "pspoofnode",
)
_SILENT_APPS = ("moosdb", "plogger", "pantler", "uxms", "ums", "ufldnodecomms", "ufldmessagehandler", "umayfinish")


def unmodelled_apps(moos: MoosFile) -> list[str]:
    """Apps the community launches (its ANTLER block, or its config blocks) whose posts are unknown."""
    names = [r.moos_name for r in moos.antler.runs] if moos.antler else [b.app for b in moos.blocks]
    return [n for n in names if not n.lower().startswith(_MODELLED_APPS + _SILENT_APPS)]


def shared_into_peers(peer: MoosFile) -> list[Access]:
    """What another community of the mission delivers into this one: a shoreside uFldShoreBroker's
    `qbridge = X` (X_ALL or X_<VNAME> arrives as X) and `bridge = src=A, alias=B` (arrives as B),
    and pShare `output = src_name=A, dest_name=B, route=...` lines (arrive as B, or A)."""
    label = f"{os.path.basename(peer.path)}"
    out: list[Access] = []
    for block in peer.blocks:
        app = block.app.lower()
        for p in block.params:
            names: list[tuple[str, tuple[str, ...]]] = []
            if app.startswith("ufldshorebroker") and p.key == "qbridge":
                names = [(v, (f"{v}_ALL", f"{v}_*")) for v in p.value.split(",") if v]
            elif app.startswith("ufldshorebroker") and p.key == "bridge":
                src = _field(p.value, "src") or ""
                names = [(_field(p.value, "alias") or src, (src,) if src else ())]
            elif app.startswith("pshare") and p.key == "output":
                names = list(dict.fromkeys((route.dest, (route.src,)) for route in _shared(p.value)))
            for name, origin in names:
                if name:
                    out.append(Access(name, "write", f"{block.app} of {label}", "app", p.span, origin=origin))
    return out


def mission_accesses(bhv: BehaviorFile | None, moos: MoosFile | None) -> list[Access]:
    out = behavior_accesses(bhv) if bhv is not None else []
    if moos is not None:
        for block in moos.blocks:
            out += app_accesses(block)
        for domain in moos.helm_domain:
            var = "DESIRED_HEADING" if domain.name == "course" else f"DESIRED_{domain.name.upper()}"
            out.append(Access(var, "write", "helm decision", "helm", domain.span))
    for var in HELM_PUBLISHES:
        out.append(Access(var, "write", "helm", "helm"))
    for var in MOOSDB_PUBLISHES:
        out.append(Access(var, "write", "MOOSDB", "moosdb"))
    return out


def posted_values(var: str, writers: dict[str, list[Access]]) -> frozenset[str] | None:
    """Every value anything in the mission posts to `var`, when all of them are known constants;
    None when some writer computes its value (or nothing writes it)."""
    accesses = writers.get(var)
    if not accesses or any(a.value is None for a in accesses):
        return None
    return frozenset(a.value for a in accesses if a.value is not None)


def written_by(accesses: Iterable[Access]) -> dict[str, list[Access]]:
    table: dict[str, list[Access]] = {}
    for a in accesses:
        if a.kind == "write":
            table.setdefault(a.var, []).append(a)
    return table


def is_written(var: str, writers: dict[str, list[Access]]) -> bool:
    """Whether something writes `var`; `X_DELTA` is derived by the helm from X, and the helm stores
    node reports of every contact as `<NAME>_NAV_*`."""
    if var in writers:
        return True
    if var.endswith("_DELTA") and var[: -len("_DELTA")] in writers:
        return True
    return bool(re.search(r"_NAV_(X|Y|SPEED|HEADING|DEPTH|LAT|LONG|UTC)$", var))
