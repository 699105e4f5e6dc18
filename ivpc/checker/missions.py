"""A mission loaded the way `ivpc check` loads it, for the commands that render it (`ivpc modes`,
`ivpc graph`) and the language server: a template once per configured vehicle
(`[tool.ivpc.vehicles]`), a fleet file once per run, a .moos file with the behavior files its
pHelmIvP block names, a .bhv file with the .moos file beside it that uses it. The loads are the
check's own (`load_cached`), so after a check nothing is read or parsed again."""

from __future__ import annotations

import os
from dataclasses import dataclass, field, replace

from ivpc.checker.config import CheckConfig
from ivpc.checker.engine import (
    CheckOptions,
    define_sets,
    find_context_moos,
    is_fleet_file,
    load_cached,
    resolve_behavior_file,
)
from ivpc.diagnostics import Diagnostic
from ivpc.ir.models import BehaviorFile, MoosFile
from ivpc.ir.xref import Access, behavior_accesses, mission_accesses, shared_into_peers


@dataclass
class Mission:
    """One vehicle's (or the only) mission: its .moos file when there is one, and its behavior files."""

    vehicle: str | None
    moos: MoosFile | None = None
    bhvs: list[BehaviorFile] = field(default_factory=list)

    def add(self, bhv: BehaviorFile) -> None:
        if all(os.path.abspath(b.path) != os.path.abspath(bhv.path) for b in self.bhvs):
            self.bhvs.append(bhv)


def load_missions(
    path: str,
    defines: dict[str, str],
    vehicle: str | None,
    include_paths: tuple[str, ...],
    config: CheckConfig,
    *,
    context: bool = False,
) -> tuple[list[Mission], list[Diagnostic]]:
    """One `Mission` per vehicle (or one), in configuration or fleet order, and every load
    diagnostic. With `context`, a .bhv file brings the .moos file beside it that uses it."""
    options = CheckOptions(defines=defines, vehicle=vehicle, include_paths=include_paths, config=config)
    missions: dict[str | None, Mission] = {}
    diagnostics: list[Diagnostic] = []
    if is_fleet_file(path):
        from ivpc.fleet.checks import fleet_check_runs

        runs, fleet_diags = fleet_check_runs(path)
        diagnostics += fleet_diags
        for run in runs:
            if vehicle is not None and run.community != vehicle:
                continue
            run_options = replace(options, include_paths=include_paths + run.include_paths)
            # A vehicle's .moos run and its .bhv run name the same behavior file: it is added once.
            name = run.community or None
            diagnostics += _load_into(missions.setdefault(name, Mission(name)), run.template, run.macros,
                                      run_options, False, context)
        return list(missions.values()), diagnostics
    for name, define_set, unknown in define_sets(options):
        diags = _load_into(missions.setdefault(name, Mission(name)), path, define_set, options, unknown, context)
        diagnostics += [d for d in diags if d not in diagnostics]
    return list(missions.values()), diagnostics


def _load_into(
    mission: Mission, path: str, defines: dict[str, str], options: CheckOptions, unknown: bool, context: bool
) -> list[Diagnostic]:
    ir, diags = load_cached(path, defines, options, unknown)
    if isinstance(ir, BehaviorFile):
        mission.add(ir)
        beside = find_context_moos(path) if context and mission.moos is None else None
        if beside is not None:
            loaded, _ = load_cached(beside, defines, options, unknown)
            mission.moos = loaded if isinstance(loaded, MoosFile) else None
    elif isinstance(ir, MoosFile):
        mission.moos = mission.moos or ir
        for name in ir.behavior_files:
            bhv_path = resolve_behavior_file(path, name)
            if not os.path.isfile(bhv_path):
                continue
            bhv, bdiags = load_cached(bhv_path, defines, options, unknown)
            diags += bdiags
            if isinstance(bhv, BehaviorFile):
                mission.add(bhv)
    return diags


def peers_of(mission: Mission, missions: list[Mission]) -> list[MoosFile]:
    """The other communities that can deliver variables into this one: the fleet's others, or for a
    single mission file the .moos files beside it that share (as `ivpc check` finds them). None
    when this community receives nothing (no pShare, no uFldNodeBroker)."""
    moos = mission.moos
    if moos is None or (moos.block("pShare") is None and moos.block("uFldNodeBroker") is None):
        return []
    others = [m.moos for m in missions if m is not mission and m.moos is not None]
    if others:
        return others
    from ivpc.checker.writers import peer_communities

    return peer_communities(moos)


def mission_xref(mission: Mission, missions: list[Mission]) -> list[Access]:
    """Who writes and reads each variable in this community: its files and apps, and what the other
    communities share into it (pShare, uFldShoreBroker), as the checker's "nothing writes this
    variable" rule sees it."""
    first = mission.bhvs[0] if mission.bhvs else None
    groups = [mission_accesses(first, mission.moos)] + [behavior_accesses(b) for b in mission.bhvs[1:]]
    groups += [shared_into_peers(peer) for peer in peers_of(mission, missions)]
    # Several behavior files may report the same access (an app seen through each): once each.
    return list(dict.fromkeys(a for group in groups for a in group))
