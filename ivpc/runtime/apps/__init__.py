"""The simulated MOOS apps a mission launches, by name: the registry the mission runner uses.

One module per app (`sim_marine`, `marine_pid`, `node_reporter`, `timer_script`, `contact_mgr`,
`obstacle_mgr`, `obstacle_sim`, `contact_mgr_v20`, and the apps test missions use: `mission_eval`, `mission_hash`,
`auto_poke`, `echo_var`, `collision_detect`, `spoof_node`; their shared postings and macros in
`postings`), each exporting a factory (`ivpc.runtime.apps.base.AppFactory`); what they share
(codes, the problem value, the `SimApp` base class, the block reader) is in `ivpc.runtime.apps.base`. The app
modules never import this registry, so importing it has no cycle.

`factory_for(app_name)` returns a factory for an app name as written in the ANTLER block or a
`ProcessConfig` header (case-insensitive; today's versioned names such as `uSimMarineV22` and
`pMarinePIDV22` are aliases). A factory is called as `factory(block, community, rng)`:

* `block` is the app's `ProcessConfig` (the one named by its MOOSName);
* `community` is the mission's `Community` global (the vehicle name);
* `rng` is a seeded `random.Random` owned by the runner, so random script times are reproducible;
* optional keyword `origin=GeoOrigin(lat, lon)` (the `LatOrigin`/`LongOrigin` globals) lets the
  simulator publish NAV_LAT/NAV_LONG and the node reporter LAT/LON.

It returns the app (a `MoosApp`, its non-fatal configuration problems in `app.config_problems`)
or, when the app would refuse to start, the list of `ConfigProblem`s that stop it.

Adding an app: its schema in `ivpc.schemas.apps`, its module here with a `build_<app>` factory,
one `AppEntry` line below, its tests and docs (docs/architecture.md, "Adding an app").
"""

from __future__ import annotations

import random
from collections.abc import Sequence
from dataclasses import dataclass, field

from ivpc.diagnostics import Diagnostic
from ivpc.geometry import GeoOrigin
from ivpc.ir.models import MoosFile, ProcessConfig
from ivpc.ir.span import Span
from ivpc.ir.values import is_number_literal, strip_quotes
from ivpc.runtime.apps.auto_poke import build_auto_poke
from ivpc.runtime.apps.base import R103, AppFactory, SimApp
from ivpc.runtime.apps.collision_detect import build_collision_detect
from ivpc.runtime.apps.contact_mgr import build_contact_mgr
from ivpc.runtime.apps.contact_mgr_v20 import build_contact_mgr_v20
from ivpc.runtime.apps.echo_var import build_echo_var
from ivpc.runtime.apps.marine_pid import build_marine_pid
from ivpc.runtime.apps.mission_eval import build_mission_eval
from ivpc.runtime.apps.mission_hash import build_mission_hash
from ivpc.runtime.apps.node_reporter import build_node_reporter
from ivpc.runtime.apps.obstacle_mgr import build_obstacle_mgr
from ivpc.runtime.apps.obstacle_sim import build_obstacle_sim
from ivpc.runtime.apps.sim_marine import build_sim_marine
from ivpc.runtime.apps.spoof_node import build_spoof_node
from ivpc.runtime.apps.timer_script import build_timer_script
from ivpc.runtime.moosdb import MoosApp

__all__ = ["APPS", "AppEntry", "AppFactory", "build_registered_apps", "entry_for", "factory_for", "known_apps",
           "mission_origin"]


@dataclass(frozen=True)
class AppEntry:
    """One registered app: its canonical name, accepted aliases and factory."""

    name: str
    aliases: tuple[str, ...]
    factory: AppFactory
    doc: str = ""
    names: frozenset[str] = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "names", frozenset(n.lower() for n in (self.name, *self.aliases)))


APPS: tuple[AppEntry, ...] = (
    AppEntry("uSimMarine", ("uSimMarineV22", "uSimMarineV23"), build_sim_marine, "marine vehicle simulator"),
    AppEntry("pMarinePID", ("pMarinePIDV22",), build_marine_pid, "PID controller"),
    AppEntry("pNodeReporter", (), build_node_reporter, "NODE_REPORT_LOCAL publisher"),
    AppEntry("uTimerScript", (), build_timer_script, "timed event script"),
    AppEntry("pBasicContactMgr", (), build_contact_mgr, "contact manager and alerts"),
    AppEntry("pContactMgrV20", (), build_contact_mgr_v20, "today's contact manager: alerts by id, helm alert requests"),
    AppEntry("pMissionEval", (), build_mission_eval, "mission evaluation: the run's grade"),
    AppEntry("pMissionHash", (), build_mission_hash, "MISSION_HASH publisher"),
    AppEntry("pAutoPoke", (), build_auto_poke, "pokes once enough vehicles are connected"),
    AppEntry("pEchoVar", (), build_echo_var, "echo and flip of variables"),
    AppEntry("uFldCollisionDetect", (), build_collision_detect, "encounters, near misses, collisions"),
    AppEntry("pSpoofNode", (), build_spoof_node, "node reports of spoofed contacts"),
    AppEntry("pObstacleMgr", (), build_obstacle_mgr, "obstacle manager and obstacle alerts"),
    AppEntry("uFldObstacleSim", (), build_obstacle_sim, "obstacle field simulator"),
)


def entry_for(app_name: str) -> AppEntry | None:
    """The registered app for a program name (`uSimMarineV22`, `/usr/bin/pMarinePID`, any case)."""
    base = app_name.replace("\\", "/").rsplit("/", 1)[-1].lower()
    return next((e for e in APPS if base in e.names), None)


def factory_for(app_name: str) -> AppFactory | None:
    entry = entry_for(app_name)
    return None if entry is None else entry.factory


def known_apps() -> Sequence[str]:
    return tuple(e.name for e in APPS)


# ------------------------------------------------------------------------------------ missions


def mission_origin(moos: MoosFile) -> GeoOrigin | None:
    """The `LatOrigin` / `LongOrigin` globals, when both are numbers."""
    lat, lon = moos.global_value("LatOrigin"), moos.global_value("LongOrigin")
    if lat is None or lon is None:
        return None
    lat_text, lon_text = strip_quotes(lat.value), strip_quotes(lon.value)
    if not (is_number_literal(lat_text) and is_number_literal(lon_text)):
        return None
    return GeoOrigin(float(lat_text), float(lon_text))


def build_registered_apps(moos: MoosFile, rng: random.Random) -> tuple[list[MoosApp], list[Diagnostic]]:
    """Every simulated app the ANTLER block launches, in launch order, built from its block.

    Without an ANTLER block every registered block is built. Apps that are not registered (the
    helm, the viewer, the logger, ...) are left to the caller; a MOOS name launched twice is built
    once (two clients cannot share a name).
    """
    community_param = moos.global_value("Community")
    community = strip_quotes(community_param.value) if community_param is not None else ""
    origin = mission_origin(moos)
    launches: list[tuple[str, str, ProcessConfig | None, Span]] = []
    if moos.antler is not None:
        for run in moos.antler.runs:
            launches.append((run.program, run.moos_name, moos.block(run.moos_name), run.span))
    else:
        for each in moos.blocks:
            launches.append((each.app, each.app, each, each.span))
    apps: list[MoosApp] = []
    diagnostics: list[Diagnostic] = []
    seen: set[str] = set()
    for program, moos_name, found, span in launches:
        factory = factory_for(program)
        if factory is None or moos_name.lower() in seen:
            continue
        seen.add(moos_name.lower())
        block = found
        if block is None:
            diagnostics.append(R103(f"{moos_name} is launched but has no `ProcessConfig = {moos_name}` block; "
                                    "it runs with its defaults", span,
                                    hint=f"add `ProcessConfig = {moos_name} {{ ... }}`"))
            block = ProcessConfig(app=moos_name, span=span)
        result = factory(block, community, rng, origin=origin)
        if isinstance(result, MoosApp):
            problems = result.config_problems if isinstance(result, SimApp) else []
            apps.append(result)
        else:
            problems = result
        diagnostics.extend(p.diagnostic(block) for p in problems)
    return apps, diagnostics
