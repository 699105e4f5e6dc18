"""The mission's behavior files, for the conditions behind each behavior state the helm reports.

The log says *that* a behavior went idle or active (IVPHELM_SUMMARY); the behavior file says
*why*: its `condition` lines. Given the mission (`--mission`, or the `._moos` / `._bhv` copies
pLogger keeps next to a log), each state change is shown with every condition evaluated by the
one condition evaluator (ivpc.ir.evaluate) on the values the log had posted just before that
helm iteration, and the mode variables' values that iteration's IVPHELM_SUMMARY reports (the
helm sets them before it checks conditions, and does not always post them). A variable the log
never posted shows as unset; nothing is filled in.

Which community a file belongs to: a `.moos` file's `Community` global; a behavior file alone
goes with the only community, or the one whose name is in its file name (`targ_henry.bhv`).

The same files give the map the mission's geometry as written (waypoints, loiter and op-region
polygons, obstacles, station-keep points and radii) and the contact-alert ranges of
pBasicContactMgr, drawn dashed: the log's VIEW_* posts show what the behaviors drew in the run.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

from ivpc.ir.condition import variables
from ivpc.ir.evaluate import holds
from ivpc.ir.models import Behavior, BehaviorFile, MoosFile
from ivpc.view import extract as ex


def _load(path: str) -> tuple[MoosFile | BehaviorFile | None, str]:
    from ivpc.grammar.load import LoadOptions, load_file

    low = path.lower()
    kind = "moos" if low.endswith(("._moos", ".moos")) else "bhv"
    loaded, diags = load_file(path, None, LoadOptions(kind=kind))  # type: ignore[arg-type]
    errors = [d for d in diags if d.severity.value == "error"]
    return loaded, (errors[0].message if errors and loaded is None else "")


def _behavior_files_of(moos: MoosFile, path: str) -> list[str]:
    folder = os.path.dirname(path)
    out: list[str] = []
    for name in moos.behavior_files:
        target = name if os.path.isabs(name) else os.path.join(folder, name)
        copy = os.path.join(folder, os.path.splitext(os.path.basename(name))[0] + "._bhv")
        for candidate in (target, copy):
            if os.path.isfile(candidate):
                out.append(candidate)
                break
    return out


@dataclass
class MissionFiles:
    """The mission's files per community (lower-cased name)."""

    behaviors: dict[str, list[BehaviorFile]] = field(default_factory=dict)
    moos: dict[str, MoosFile] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)


def load_missions(paths: Sequence[str], communities: Mapping[str, ex.Community]) -> MissionFiles:
    out = MissionFiles()
    loose: list[tuple[str, BehaviorFile]] = []
    used: set[str] = set()
    for path in paths:
        if path in used:
            continue
        used.add(path)
        loaded, problem = _load(path)
        if loaded is None:
            out.notes.append(f"{path}: not read ({problem or 'nothing to parse'}); conditions not shown")
            continue
        if isinstance(loaded, MoosFile):
            name = loaded.global_value("Community")
            community = (name.value if name else "").lower()
            if len(communities) == 1 and community not in communities:
                community = next(iter(communities))
            out.moos[community] = loaded
            for bhv_path in _behavior_files_of(loaded, path):
                used.add(bhv_path)
                bhv, _ = _load(bhv_path)
                if isinstance(bhv, BehaviorFile):
                    out.behaviors.setdefault(community, []).append(bhv)
        else:
            loose.append((path, loaded))
    names = [n for n, c in communities.items() if c.behaviors]
    for path, bhv in loose:
        base = os.path.basename(path).lower()
        match = [n for n in names if n in base] if len(names) > 1 else names
        if len(match) == 1:
            out.behaviors.setdefault(match[0], []).append(bhv)
        else:
            out.notes.append(f"{path}: cannot tell which community's behavior file this is; conditions not shown")
    return out


def evaluators(files: MissionFiles, communities: Mapping[str, ex.Community]) -> dict[str, ex.Evaluator]:
    out: dict[str, ex.Evaluator] = {}
    for community, bhvs in files.behaviors.items():
        c = communities.get(community)
        if c is None:
            continue
        c.conditions_from = ", ".join(b.path for b in bhvs)
        out[community] = _evaluator(c, [b for f in bhvs for b in f.behaviors])
    return out


# Behavior parameters that hold geometry, by behavior type (lower-cased): (parameter, kind).
_GEOMETRY = {
    "bhv_waypoint": (("points", "seglist"), ("polygon", "seglist")),
    "bhv_loiter": (("polygon", "polygon"),),
    "bhv_opregion": (("polygon", "polygon"),),
    "bhv_opregionv24": (("polygon", "polygon"), ("core_poly", "polygon"), ("save_poly", "polygon"),
                        ("halt_poly", "polygon")),
    "bhv_avoidobstacle": (("poly", "polygon"), ("polygon", "polygon")),
    "bhv_avoidobstaclev21": (("poly", "polygon"), ("polygon", "polygon")),
    "bhv_stationkeep": (("station_pt", "point"),),
}


def _number(text: str) -> float | None:
    try:
        return float(text)
    except ValueError:
        return None


def mission_shapes(files: MissionFiles) -> tuple[list[dict[str, object]], dict[str, list[float]]]:
    """The geometry written in the behavior files (as written: before any update in the run),
    and per community the contact-alert ranges of its pBasicContactMgr block."""
    from ivpc.geometry import parse_point, parse_polygon, parse_seglist
    from ivpc.ir.values import Parsed

    shapes: list[dict[str, object]] = []
    for community, bhvs in files.behaviors.items():
        for bhv_file in bhvs:
            for b in bhv_file.behaviors:
                label = f"{community}: {b.name or b.type}"
                for param, kind in _GEOMETRY.get(b.type.lower(), ()):
                    for p in b.get(param)[-1:]:
                        if "$(" in p.value:
                            continue
                        if kind == "point":
                            point = parse_point(p.value)
                            if isinstance(point, Parsed):
                                shapes.append({"k": "point", "l": label, "p": [[point.value.x, point.value.y]]})
                                for key in ("inner_radius", "outer_radius"):
                                    radius = _number(b.get(key)[-1].value) if b.get(key) else None
                                    if radius:
                                        shapes.append({"k": "circle", "l": f"{label} {key}", "r": radius,
                                                       "p": [[point.value.x, point.value.y]]})
                            continue
                        parsed = parse_seglist(p.value) if kind == "seglist" else parse_polygon(p.value, require_convex=False)
                        if isinstance(parsed, Parsed):
                            shapes.append({"k": kind, "l": label, "p": [list(v) for v in parsed.value.vertices]})
    ranges: dict[str, list[float]] = {}
    for community, moos in files.moos.items():
        block = moos.block("pBasicContactMgr")
        if block is None:
            continue
        found = [r for key in ("alert_range", "alert_cpa_range") for p in block.get(key)[-1:]
                 if (r := _number(p.value)) is not None and r > 0]
        if found:
            ranges[community] = found
    return shapes, ranges


def _evaluator(c: ex.Community, behaviors: Sequence[Behavior]) -> ex.Evaluator:
    by_name = {b.name: b for b in behaviors if b.name}
    templates = sorted(((b.name, b) for b in behaviors if b.name and b.templating == "spawn"),
                       key=lambda item: -len(item[0]))

    def find(name: str) -> Behavior | None:
        if name in by_name:
            return by_name[name]
        return next((b for prefix, b in templates if name.startswith(prefix)), None)

    def evaluate(name: str, log_time: float, modes: dict[str, str]) -> list[ex.ConditionCheck] | None:
        behavior = find(name)
        if behavior is None:
            return None
        names = sorted({v for cond in behavior.conditions if cond.root is not None for v in variables(cond.root)})
        values = ex.values_before(c.log, [n for n in names if n not in modes], log_time)
        values.update({n: modes[n] for n in names if n in modes})
        checks: list[ex.ConditionCheck] = []
        for cond in behavior.conditions:
            used = sorted(set(variables(cond.root))) if cond.root is not None else []
            shown: dict[str, str | None] = {v: (None if v not in values else _text(values[v])) for v in used}
            checks.append(ex.ConditionCheck(text=cond.text, holds=holds(cond, values), values=shown))
        return checks

    return evaluate


def _text(value: str | float) -> str:
    if isinstance(value, float):
        return str(int(value)) if value == int(value) and abs(value) < 1e15 else repr(value)
    return value
