"""Loading what `ivpc modes` and `ivpc graph` render, the way `ivpc check` loads it: a template once
per configured vehicle (`[tool.ivpc.vehicles]`), a fleet file once per run, a .moos file with the
behavior files its pHelmIvP block names, a .bhv file with the .moos file beside it that uses it."""

from __future__ import annotations

import argparse
import os
import sys
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ivpc.checker.config import CheckConfig
    from ivpc.checker.engine import CheckOptions
    from ivpc.diagnostics import Diagnostic
    from ivpc.ir.models import BehaviorFile, MoosFile
    from ivpc.ir.xref import Access


@dataclass
class Mission:
    """One vehicle's (or the only) mission: its .moos file when there is one, and its behavior files."""

    vehicle: str | None
    moos: MoosFile | None = None
    bhvs: list[BehaviorFile] = field(default_factory=list)

    def add(self, bhv: BehaviorFile) -> None:
        if all(os.path.abspath(b.path) != os.path.abspath(bhv.path) for b in self.bhvs):
            self.bhvs.append(bhv)


def add_mission_options(parser: argparse.ArgumentParser) -> None:
    """-D, --vehicle, -I and --config: how the input is expanded, as `ivpc check` expands it."""
    from ivpc.commands._options import add_define_option

    add_define_option(parser)
    parser.add_argument("--vehicle", help="only this vehicle of the configuration or fleet")
    parser.add_argument("-I", "--path", dest="include", action="append", default=[], metavar="DIR",
                        help="extra #include folder")
    parser.add_argument("--config", metavar="FILE", help="an ivpc.toml to use instead of searching for one")


def usable_input(path: str, command: str) -> bool:
    """Whether `path` is a file; otherwise (after a one-line error) False."""
    if os.path.isdir(path):
        print(f"{command}: {path} is a folder; give a .bhv, .moos or fleet file", file=sys.stderr)
        return False
    if not os.path.isfile(path):
        print(f"{command}: {path}: no such file", file=sys.stderr)
        return False
    return True


def known_vehicle(command: str, vehicle: str, names: list[str]) -> bool:
    """Whether `--vehicle` names one of `names`; otherwise (after a one-line error) False."""
    if vehicle in names:
        return True
    known = ", ".join(names) or "none configured"
    print(f"{command}: unknown vehicle '{vehicle}' (vehicles: {known})", file=sys.stderr)
    return False


def resolve_config(args: argparse.Namespace, command: str) -> CheckConfig | None:
    """`--config FILE`, else the ivpc.toml / pyproject.toml found from the input; None (after a
    one-line error) when the file has no ivpc table or `--vehicle` names no vehicle of the
    configuration (of the fleet, for a fleet file)."""
    from ivpc.checker.config import CheckConfig, find_config, load_config_file

    if args.config:
        config, _ = load_config_file(Path(args.config))
        if config is None:
            print(f"{command}: {args.config} has no [tool.ivpc] table", file=sys.stderr)
            return None
    else:
        config, _ = find_config(args.path)
    config = config or CheckConfig()
    if args.vehicle:
        from ivpc.checker.engine import vehicle_names

        if not known_vehicle(command, args.vehicle, vehicle_names(args.path, config)):
            return None
    return config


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
    from ivpc.checker.engine import CheckOptions, define_sets, is_fleet_file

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
    from ivpc.checker.engine import find_context_moos, load_cached, resolve_behavior_file
    from ivpc.ir.models import BehaviorFile, MoosFile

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
    from ivpc.checker.mission_rules import peer_communities

    return peer_communities(moos)


def mission_xref(mission: Mission, missions: list[Mission]) -> list[Access]:
    """Who writes and reads each variable in this community: its files and apps, and what the other
    communities share into it (pShare, uFldShoreBroker), as the checker's "nothing writes this
    variable" rule sees it."""
    from ivpc.codegen.xref_graph import combine
    from ivpc.ir.xref import behavior_accesses, mission_accesses, shared_into_peers

    first = mission.bhvs[0] if mission.bhvs else None
    groups = [mission_accesses(first, mission.moos)] + [behavior_accesses(b) for b in mission.bhvs[1:]]
    groups += [shared_into_peers(peer) for peer in peers_of(mission, missions)]
    return combine(groups)
