"""The mission runner: every community of a compiled plan, run together in simulated time.

Each community is an in-process MOOSDB with its scheduler (ivpc.runtime.moosdb); its apps are
the helm (ivpc.runtime.helm), the simulated apps of the app registry (ivpc.runtime.apps), and a
poke app that plays the user's pokes. The communities advance in lock step, one *bridge period*
(0.25 s, pShare's usual 4 Hz) at a time; at every boundary the variables routed between
communities are delivered, the way today's field apps route them:

* pShare: `output` routes to the community whose `input` listens on that port, renamed to
  `dest_name`;
* uFldNodeBroker: a vehicle's NODE_REPORT_LOCAL reaches the shoreside as NODE_REPORT;
* uFldShoreBroker: shoreside `X_ALL` posts reach every vehicle as `X` (`qbridge`/`bridge`);
* uFldNodeComms: node reports that reach the shoreside are passed to the other vehicles, as
  NODE_REPORT, within `comms_range` and at most once per `min_msg_interval`.

A bridged post is published in the target community at the boundary time, with the bridge as
its source and the origin community as its community; bridged posts are never bridged again.

Pokes: the mission's pMarineViewer DEPLOY button (or BUTTON_ONE) is poked at t=0 so a mission
deploys itself; `Poke`s given by the caller add to or replace those. A run ends at `duration`,
when `until` holds in some community, when every vehicle is idle and stopped after having been
deployed (the default), or at `limit`. A KeyboardInterrupt ends the run early: what was
recorded so far is kept (`RunResult.interrupted`).

Memory: with `RunOptions.keep_logs` (the default, for tests and scripts) a run keeps every
message and every simulator step in its `CommunityRecord`s. Without it a run keeps only state
that does not grow with mission time (events, counts, the last row, a down-sampled track, the
closest approaches: ivpc.runtime.recording); a `RunSink` given to `Runner.run` sees every message
and row as the run goes (`ivpc run` streams the alog and the CSVs to disk that way), and
`run_metrics` is the one call for a run that only wants the metrics.

Runs are pure functions of the plan, the options and the seed.
"""

from __future__ import annotations

import gc
import math
import random
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field, replace

from ivpc.diagnostics import Code, Diagnostic, Severity
from ivpc.geometry import GeoOrigin
from ivpc.grammar.load import load_mission
from ivpc.ir.condition import Condition
from ivpc.ir.evaluate import holds
from ivpc.ir.models import MoosFile, ProcessConfig
from ivpc.ir.span import Span
from ivpc.ir.values import is_number_literal
from ivpc.runtime.apps import APPS, factory_for, mission_origin
from ivpc.runtime.apps.base import AppFactory, SimApp
from ivpc.runtime.evaluation import Evaluation, Evaluator
from ivpc.runtime.helm import Helm, helm_config_from_moos
from ivpc.runtime.moosdb import Message, MoosApp, MoosDB, Scheduler, Value, VarRecord
from ivpc.runtime.plan import WATCHER_POSTS, AppPlan, CommunityPlan, CompiledPlan, RoutePlan, compile_plan
from ivpc.runtime.recording import TRAJECTORY_COLUMNS, ClosestApproaches, RunSink, TrackSampler, TrajectoryRow

R160 = Code(
    "R160",
    Severity.WARNING,
    "simulated app not available",
    """What it detects: an app the runtime knows (uSimMarine, pMarinePID, ...) whose implementation
could not be loaded in this installation.

Why it matters: the app does not run; without a simulator the vehicle never moves and the helm
waits for NAV_* forever.

Example: an ivpc build without the simulator module.

Fix: reinstall ivpc; report the problem if it persists.""",
    removed="the app registry imports every app module with the runtime, so an app the registry "
            "knows is always there (the runner probed for it with ImportError).",
)
R161 = Code(
    "R161",
    Severity.ERROR,
    "app configuration refused",
    """What it detects: an app block the simulated app refuses to start with (the field app would
refuse too).

Why it matters: the mission cannot run as configured.

Example: `START_X = left` in the uSimMarine block.

Fix: correct the parameter the message names.""",
)
R162 = Code(
    "R162",
    Severity.WARNING,
    "viewer button not understood",
    """What it detects: a pMarineViewer `BUTTON_*` component that is not `VAR=value` (and not the
label).

Why it matters: the runner pokes the DEPLOY button's posts at t=0; a component it cannot read
is not poked.

Example: `BUTTON_ONE = DEPLOY # DEPLOY:true`.

Fix: write each posting as `VAR=value`, separated by `#`.""",
)

R155 = Code(
    "R155",
    Severity.WARNING,
    "grade reads what an app the run does not simulate posts",
    """What it detects: a pMissionEval condition or report macro that reads a variable posted by an
app the runtime does not simulate: a watcher such as uProcessWatch (PROC_WATCH_*), pHostInfo
(PHI_*), uLoadWatch (ULW_*), pRealm, a viewer or logger, or the MOOSDB itself (DB_UPTIME,
DB_CLIENTS, ...).

Why it matters: the run has no such post, so the condition reads an unset variable (false for
every relation) and the grade can differ from the one MOOS-IvP gives.

Example: `pass_condition = PROC_WATCH_ALL_OK = true` with uProcessWatch in the ANTLER block.

Fix: grade on what the mission itself does, or poke the variable with `--poke T:VAR=VALUE`.""",
)

BRIDGE_PERIOD = 0.25
DEFAULT_LIMIT = 3600.0
SETTLE_TIME = 5.0
STOPPED_SPEED = 0.05
# The manual documents four buttons; today's viewer takes more (Charlie uses BUTTON_FIVE and SIX).
_BUTTONS = tuple(f"button_{n}" for n in ("one", "two", "three", "four", "five", "six", "seven", "eight", "nine",
                                          "ten"))
_WATCHED = frozenset({"MODE", "IVPHELM_ALLSTOP", "IVPHELM_ENGAGED", "WPT_INDEX", "VIEW_SEGLIST",
                      "VIEW_POLYGON", "VIEW_POINT", "BHV_ERROR"})

AppFactoryLookup = Callable[[str], AppFactory | None]
__all__ = ["TRAJECTORY_COLUMNS", "TrajectoryRow"]  # re-exported: their home is ivpc.runtime.recording


# ------------------------------------------------------------------------------------ pokes


@dataclass(frozen=True)
class Poke:
    """Post `var = value` at simulated time `time` in `community` (None: the default target:
    the communities with a viewer, or every community when none has one)."""

    time: float
    var: str
    value: Value
    community: str | None = None


def typed_value(text: str) -> Value:
    """The viewer's and uPokeDB's typing: a number is a double, a quoted text is a string."""
    raw = text.strip()
    if len(raw) >= 2 and raw[0] == raw[-1] == '"':
        return raw[1:-1]
    if is_number_literal(raw):
        return float(raw)
    return raw


def parse_poke(text: str) -> Poke | str:
    """`T:VAR=VALUE` or `T:COMMUNITY/VAR=VALUE`; a message when it does not parse."""
    head, colon, rest = text.partition(":")
    if not colon:
        return f"'{text}': expected T:VAR=VALUE (T in seconds)"
    try:
        time = float(head)
    except ValueError:
        return f"'{text}': the time '{head}' is not a number of seconds"
    if not math.isfinite(time) or time < 0:
        return f"'{text}': the time must be >= 0"
    name, eq, value = rest.partition("=")
    name = name.strip()
    if not eq or not name:
        return f"'{text}': expected VAR=VALUE after the time"
    community, name = community_and_var(name)
    if not name or any(c.isspace() for c in name):
        return f"'{text}': '{name}' is not a variable name"
    return Poke(time, name, typed_value(value), community)


def community_and_var(text: str) -> tuple[str | None, str]:
    """`COMMUNITY/VAR` -> (COMMUNITY, VAR); `VAR` -> (None, VAR) (both trimmed)."""
    community: str | None = None
    name = text.strip()
    if "/" in name:
        community, _, name = name.partition("/")
        community = community.strip() or None
        name = name.strip()
    return community, name


def _split_components(text: str) -> list[str]:
    parts: list[str] = []
    current: list[str] = []
    quoted = False
    for char in text:
        if char == '"':
            quoted = not quoted
        if char == "#" and not quoted:
            parts.append("".join(current))
            current = []
        else:
            current.append(char)
    parts.append("".join(current))
    return [p.strip() for p in parts if p.strip()]


@dataclass(frozen=True)
class Button:
    key: str
    label: str
    posts: tuple[tuple[str, Value], ...]


def viewer_buttons(moos: MoosFile) -> tuple[list[Button], list[Diagnostic]]:
    """The pMarineViewer buttons of a community (several lines with one key add to one button)."""
    block = moos.block("pMarineViewer")
    if block is None:
        return [], []
    diags: list[Diagnostic] = []
    labels: dict[str, str] = {}
    posts: dict[str, list[tuple[str, Value]]] = {}
    for param in block.params:
        if param.key not in _BUTTONS:
            continue
        for part in _split_components(param.raw_value):
            var, eq, value = part.partition("=")
            if not eq:
                labels.setdefault(param.key, part)
                continue
            if not var.strip() or any(c.isspace() for c in var.strip()):
                diags.append(R162(f"{param.name}: '{part}' is not VAR=value", param.value_span,
                                  hint="write each posting as VAR=value"))
                continue
            posts.setdefault(param.key, []).append((var.strip(), typed_value(value)))
    buttons = [Button(key, labels.get(key, key), tuple(posts.get(key, ()))) for key in _BUTTONS
               if key in posts or key in labels]
    return buttons, diags


def deploy_button(buttons: Sequence[Button]) -> Button | None:
    """The button a user presses to start: the one labelled DEPLOY, else BUTTON_ONE."""
    for button in buttons:
        if button.label.strip().upper() == "DEPLOY":
            return button
    return next((b for b in buttons if b.key == "button_one"), None)


def merge_pokes(defaults: Sequence[Poke], extra: Sequence[Poke]) -> list[Poke]:
    """The default pokes with the caller's: a caller's poke of the same variable, time and
    community replaces the default one."""
    merged = list(defaults)
    for poke in extra:
        merged = [p for p in merged if not (p.var == poke.var and p.time == poke.time and p.community == poke.community)]
        merged.append(poke)
    return sorted(merged, key=lambda p: p.time)


class PokeApp(MoosApp):
    """uPokeDB in simulated time: posts each poke at its time (event-driven)."""

    EVENT_DRIVEN = True

    def __init__(self, pokes: Sequence[Poke], name: str = "uPokeDB") -> None:
        super().__init__(name, 0.0)
        self.pokes = sorted(pokes, key=lambda p: p.time)
        self._next = 0

    def iterate(self) -> None:
        now = self.now()
        while self._next < len(self.pokes) and self.pokes[self._next].time <= now + 1e-9:
            poke = self.pokes[self._next]
            self.notify(poke.var, poke.value)
            self._next += 1

    def next_wakeup(self, now: float) -> float | None:
        return self.pokes[self._next].time if self._next < len(self.pokes) else None


# ------------------------------------------------------------------------------------ recording


class _RecordView(Mapping[str, Value]):
    """A community's current values as the condition evaluator wants them, without copying."""

    def __init__(self, records: dict[str, VarRecord]) -> None:
        self._records = records

    def __getitem__(self, key: str) -> Value:
        return self._records[key].value

    def __iter__(self) -> Iterator[str]:
        return iter(self._records)

    def __len__(self) -> int:
        return len(self._records)


@dataclass(frozen=True)
class TimedValue:
    time: float
    value: str


@dataclass(frozen=True)
class StateChange:
    time: float
    behavior: str
    previous: str
    state: str


@dataclass
class CommunityRecord:
    """What one community did: the events of the summary, counts, the last simulator step and a
    down-sampled track; with `RunOptions.keep_logs`, also every message and every step."""

    name: str
    messages: list[Message] = field(default_factory=list)
    trajectory: list[TrajectoryRow] = field(default_factory=list)
    message_count: int = 0
    last_row: TrajectoryRow | None = None
    track: TrackSampler = field(default_factory=TrackSampler)
    modes: list[TimedValue] = field(default_factory=list)
    allstops: list[TimedValue] = field(default_factory=list)
    engaged: list[TimedValue] = field(default_factory=list)
    # (time, index of the waypoint reached, x, y) each time WPT_INDEX moves on
    waypoints: list[tuple[float, int, float, float]] = field(default_factory=list)
    behavior_states: list[StateChange] = field(default_factory=list)
    errors: list[TimedValue] = field(default_factory=list)
    geometry: dict[str, dict[str, str]] = field(default_factory=dict)
    not_simulated: list[str] = field(default_factory=list)
    has_helm: bool = False
    has_trajectory: bool = False
    # A behavior of the helm has been active: the vehicle was deployed and had work to do.
    ever_active: bool = False
    # What each evaluator (pMissionEval) of the community concluded (ivpc.runtime.evaluation).
    evaluations: list[Evaluation] = field(default_factory=list)


class TrajectoryRecorder(MoosApp):
    """Runs right after the simulator at its AppTick and records one row per simulator step
    (`emit` gets each row; by default it is kept in the record's trajectory)."""

    def __init__(self, record: CommunityRecord, app_tick: float, name: str = "ivpc_trajectory",
                 emit: Callable[[TrajectoryRow], None] | None = None) -> None:
        super().__init__(name, app_tick)
        self.record = record
        self.emit = emit or record.trajectory.append

    def iterate(self) -> None:
        records = self.db.records

        def number(var: str) -> float:
            rec = records.get(var)
            return rec.value if rec is not None and isinstance(rec.value, float) else math.nan

        mode_rec = records.get("MODE")
        if mode_rec is not None and isinstance(mode_rec.value, str):
            mode = mode_rec.value
        else:
            engaged = records.get("IVPHELM_ENGAGED")
            mode = engaged.value if engaged is not None and isinstance(engaged.value, str) else ""
        self.emit((
            self.now(), number("NAV_X"), number("NAV_Y"), number("NAV_HEADING"), number("NAV_SPEED"),
            number("NAV_DEPTH"), number("DESIRED_HEADING"), number("DESIRED_SPEED"), number("DESIRED_DEPTH"),
            mode,
        ))


class HelmWatcher(MoosApp):
    """Runs right after the helm at its AppTick and records every behavior state change
    (`removed` when a completed or spawned behavior leaves the set)."""

    def __init__(self, helm: Helm, record: CommunityRecord) -> None:
        super().__init__(f"{helm.name}_watch", helm.app_tick)
        self.helm = helm
        self.record = record
        self._states: dict[str, str] = {}

    def iterate(self) -> None:
        now = self.now()
        current: dict[str, str] = {}
        for slot in self.helm.slots:
            state = slot.state
            if not state:
                continue
            current[slot.name] = state
            if state == "active":
                self.record.ever_active = True
            if self._states.get(slot.name) != state:
                self.record.behavior_states.append(StateChange(now, slot.name, self._states.get(slot.name, ""), state))
        for name, state in self._states.items():
            if name not in current:
                self.record.behavior_states.append(StateChange(now, name, state, "removed"))
        self._states = current


class NodeCounter(MoosApp):
    """uFldShoreBroker's UFSB_NODE_COUNT: the vehicles connected to the shoreside (in a run: those
    whose node reports have reached it through their uFldNodeBroker), posted when the count changes
    and at least every 30 s, from the broker's first iteration."""

    def __init__(self, name: str, app_tick: float) -> None:
        super().__init__(name, app_tick)
        self.nodes: set[str] = set()
        self._posted: tuple[int, float] | None = None

    def iterate(self) -> None:
        now, count = self.now(), len(self.nodes)
        if self._posted is None or self._posted[0] != count or now - self._posted[1] > 30.0:
            self.notify("UFSB_NODE_COUNT", float(count))
            self._posted = (count, now)


def _unsimulated_reads(cplan: CommunityPlan, evaluators: Sequence[Evaluator]) -> list[Diagnostic]:
    """R155 for every variable an evaluator reads that only an app the run skips would post."""
    if not evaluators:
        return []
    skipped = {a.program.lower(): a.program for a in cplan.apps if a.status in ("not-simulated", "database")}
    found: list[Diagnostic] = []
    for evaluator in evaluators:
        block = cplan.mission.moos.block(getattr(evaluator, "name", "")) or cplan.mission.moos.block("pMissionEval")
        where = block.span if block is not None else Span(file=cplan.source, line=1)
        for var in sorted(evaluator.reads()):
            for program, prefixes in WATCHER_POSTS.items():
                if program in skipped and var.startswith(prefixes):
                    found.append(R155(f"the grade of {cplan.name} reads {var}, which {skipped[program]} posts; the run "
                                      f"does not simulate {skipped[program]}, so {var} is never set", where,
                                      hint=f"grade on what the mission does, or poke it: --poke T:{var}=VALUE"))
                    break
    return found


def _geometry_label(text: str) -> str:
    for part in text.split(","):
        key, _, value = part.partition("=")
        if key.strip().lower() == "label":
            return value.strip()
    lowered = text.lower()
    index = lowered.find(":label,")
    if index >= 0:
        return text[index + 7:].split(",")[0].split(":")[0].strip()
    return text


# ------------------------------------------------------------------------------------ communities


@dataclass
class _Community:
    plan: CommunityPlan
    db: MoosDB
    scheduler: Scheduler
    record: CommunityRecord
    helm: Helm | None = None
    deployed: bool = False
    idle_since: float | None = None
    wpt_index: int | None = None
    routes: dict[str, list[RoutePlan]] = field(default_factory=dict)
    evaluators: list[Evaluator] = field(default_factory=list)
    node_counter: NodeCounter | None = None


@dataclass(frozen=True)
class RunOptions:
    duration: float | None = None
    until: Condition | None = None
    pokes: tuple[Poke, ...] = ()
    default_pokes: bool = True
    seed: int = 0
    limit: float = DEFAULT_LIMIT
    post_ipf: bool = False
    bridge_period: float = BRIDGE_PERIOD
    # With an evaluator, stop once every evaluator's community has MISSION_EVALUATED = true
    # (uMayFinish's rule); --duration, --until and --limit still end the run earlier.
    finish_on_evaluation: bool = True
    # Keep every message and simulator step in memory (RunResult's records); False: only the
    # bounded state of the summary and the plot (ivpc.runtime.recording).
    keep_logs: bool = True


@dataclass
class RunResult:
    end_time: float
    stop_reason: str
    interrupted: bool
    communities: list[CommunityRecord]
    pokes: list[Poke]
    # (a, b, distance, time) per pair of vehicles with a track (`closest_approaches`)
    closest: list[tuple[str, str, float, float]] = field(default_factory=list)
    # The records hold every message and simulator step (RunOptions.keep_logs)
    logs_kept: bool = True

    def community(self, name: str) -> CommunityRecord:
        return next(c for c in self.communities if c.name == name)

    @property
    def evaluations(self) -> list[Evaluation]:
        """Every evaluator's outcome, community by community (ivpc.runtime.evaluation)."""
        return [e for c in self.communities for e in c.evaluations]


class Runner:
    """Build with `Runner.build(plan, options)`; `run()` once."""

    def __init__(self, plan: CompiledPlan, options: RunOptions) -> None:
        self.plan = plan
        self.options = options
        self.communities: list[_Community] = []
        self.pokes: list[Poke] = []
        self._outbox: list[tuple[RoutePlan, Message]] = []
        self._comms_last: dict[tuple[str, str], float] = {}
        self._node_reports: list[Message] = []
        self._sink: RunSink | None = None
        self._closest = ClosestApproaches([])

    @property
    def records(self) -> list[CommunityRecord]:
        """What each community records, in community order (filled by `run`)."""
        return [c.record for c in self.communities]

    # --- construction -------------------------------------------------------------------------

    @classmethod
    def build(cls, plan: CompiledPlan, options: RunOptions | None = None,
              factory_lookup: AppFactoryLookup = factory_for) -> tuple[Runner | None, list[Diagnostic]]:
        """The runner of a plan; `factory_lookup` finds the factory of a program (the app registry's
        `factory_for` unless a test brings its own apps)."""
        runner = cls(plan, options or RunOptions())
        diags = runner._build(factory_lookup)
        return (None if any(d.severity == Severity.ERROR for d in diags) else runner), diags

    def _build(self, lookup: AppFactoryLookup) -> list[Diagnostic]:
        diags: list[Diagnostic] = []
        defaults: list[Poke] = []
        viewer_communities: list[str] = []
        for cplan in self.plan.communities:
            buttons, button_diags = viewer_buttons(cplan.mission.moos)
            diags.extend(button_diags)
            if cplan.mission.moos.block("pMarineViewer") is not None and any(
                    a.program.lower() == "pmarineviewer" for a in cplan.apps):
                viewer_communities.append(cplan.name)
            button = deploy_button(buttons) if self.options.default_pokes else None
            if button is not None:
                defaults.extend(Poke(0.0, var, value, cplan.name) for var, value in button.posts)
        targets = viewer_communities or [c.name for c in self.plan.communities]
        extra: list[Poke] = []
        for poke in self.options.pokes:
            if poke.community is not None:
                extra.append(poke)
            else:
                extra.extend(Poke(poke.time, poke.var, poke.value, name) for name in targets)
        self.pokes = merge_pokes(defaults, extra)
        for index, cplan in enumerate(self.plan.communities):
            diags.extend(self._build_community(cplan, index, lookup))
        by_source: dict[str, dict[str, list[RoutePlan]]] = {}
        for route in self.plan.routes:
            by_source.setdefault(route.source, {}).setdefault(route.src_var, []).append(route)
        for community in self.communities:
            community.routes = by_source.get(community.plan.name, {})
            community.db.observers.append(self._observer(community))
        return diags

    def _build_community(self, cplan: CommunityPlan, index: int, lookup: AppFactoryLookup) -> list[Diagnostic]:
        diags: list[Diagnostic] = []
        db = MoosDB(cplan.name)
        scheduler = Scheduler(db)
        record = CommunityRecord(cplan.name, has_helm=cplan.has_helm)
        community = _Community(cplan, db, scheduler, record)
        self.communities.append(community)
        rng = random.Random(f"{self.options.seed}:{cplan.name}")
        origin = mission_origin(cplan.mission.moos)
        scheduler.add(PokeApp([p for p in self.pokes if p.community == cplan.name]))
        for app in cplan.apps:
            if app.status == "not-simulated":
                record.not_simulated.append(app.name)
                continue
            if app.status == "helm":
                diags.extend(self._add_helm(community, app))
                continue
            if app.status != "simulated":
                continue
            built, app_diags = _build_app(cplan, app, lookup, rng, origin)
            diags.extend(app_diags)
            if built is None:
                record.not_simulated.append(app.name)
                continue
            if any(a.name == built.name for a in scheduler.apps):
                continue
            scheduler.add(built)
            if isinstance(built, Evaluator):
                community.evaluators.append(built)
            if app.program.lower().startswith("usimmarine") and not record.has_trajectory:
                record.has_trajectory = True
                scheduler.add(TrajectoryRecorder(record, built.app_tick, emit=self._row_recorder(record, index)))
        broker = next((a for a in cplan.apps if a.program.lower() == "ufldshorebroker"), None)
        if broker is not None:
            community.node_counter = NodeCounter(broker.name, broker.app_tick)
            scheduler.add(community.node_counter)
        diags.extend(_unsimulated_reads(cplan, community.evaluators))
        return diags

    def _add_helm(self, community: _Community, app: AppPlan) -> list[Diagnostic]:
        config, diags = helm_config_from_moos(community.plan.mission.moos, post_ipf=self.options.post_ipf)
        if config is None:
            return diags
        helm, build_diags = Helm.build(config, community.plan.mission.behavior_files)
        diags = diags + build_diags
        community.helm = helm
        community.scheduler.add(helm)
        community.scheduler.add(HelmWatcher(helm, community.record))
        return diags

    # --- observing and routing ----------------------------------------------------------------

    def _row_recorder(self, record: CommunityRecord, index: int) -> Callable[[TrajectoryRow], None]:
        keep = self.options.keep_logs
        trajectory = record.trajectory
        sample = record.track.add

        def emit(row: TrajectoryRow) -> None:
            if keep:
                trajectory.append(row)
            record.last_row = row
            sample(row)
            self._closest.add(index, row)
            sink = self._sink
            if sink is not None:
                sink.row(index, row)

        return emit

    def _observer(self, community: _Community) -> Callable[[Message], None]:
        record = community.record
        index = next(i for i, c in enumerate(self.communities) if c is community)
        keep: Callable[[Message], None] | None = record.messages.append if self.options.keep_logs else None
        routes = community.routes
        own = community.plan.name
        outbox = self._outbox
        is_comms_hub = self.plan.node_comms is not None and self.plan.node_comms.community == own
        node_reports = self._node_reports
        # Most messages are only recorded: one set lookup tells the few that need more.
        noteworthy = frozenset(routes) | _WATCHED | ({"NODE_REPORT"} if is_comms_hub else set())

        def observe(message: Message) -> None:
            record.message_count += 1
            if keep is not None:
                keep(message)
            sink = self._sink
            if sink is not None:
                sink.message(index, message)
            var = message.var
            if var not in noteworthy:
                return
            local = message.community == own
            if local and var in routes:
                for route in routes[var]:
                    outbox.append((route, message))
            if is_comms_hub and not local and var == "NODE_REPORT":
                node_reports.append(message)
            if var in _WATCHED:
                self._watch(community, message)

        return observe

    def _watch(self, community: _Community, message: Message) -> None:
        record = community.record
        var = message.var
        value = message.value
        text = value if isinstance(value, str) else repr(value)
        if var == "MODE":
            if not record.modes or record.modes[-1].value != text:
                record.modes.append(TimedValue(message.time, text))
        elif var == "IVPHELM_ALLSTOP":
            if not record.allstops or record.allstops[-1].value != text:
                record.allstops.append(TimedValue(message.time, text))
            if text == "clear":
                community.deployed = True
        elif var == "IVPHELM_ENGAGED":
            if not record.engaged or record.engaged[-1].value != text:
                record.engaged.append(TimedValue(message.time, text))
        elif var == "WPT_INDEX" and isinstance(value, float):
            # The index moves on when the waypoint it named is reached (back to 0 after the last).
            index = int(value)
            previous = community.wpt_index
            community.wpt_index = index
            if previous is not None and previous != index:
                x = community.db.value("NAV_X")
                y = community.db.value("NAV_Y")
                record.waypoints.append((message.time, previous, x if isinstance(x, float) else math.nan,
                                         y if isinstance(y, float) else math.nan))
        elif var == "BHV_ERROR":
            record.errors.append(TimedValue(message.time, text))
        elif var.startswith("VIEW_") and isinstance(value, str):
            record.geometry.setdefault(var, {})[_geometry_label(value)] = value

    def _deliver(self, now: float) -> None:
        by_name = {c.plan.name: c for c in self.communities}
        pending, self._outbox[:] = list(self._outbox), []
        for route, message in pending:
            source = {"pshare": "pShare", "node-broker": "uFldNodeBroker", "shore-broker": "uFldShoreBroker"}[route.kind]
            for target in route.targets:
                community = by_name.get(target)
                if community is not None:
                    community.db.publish(Message(route.dest_var, message.value, source, now, message.community))
                    if route.kind == "node-broker" and community.node_counter is not None:
                        community.node_counter.nodes.add(route.source)
        comms = self.plan.node_comms
        if comms is None or not self._node_reports:
            return
        reports, self._node_reports[:] = list(self._node_reports), []
        for message in reports:
            sender = by_name.get(message.community)
            if sender is None:
                continue
            for receiver in self.communities:
                if receiver is sender or receiver.plan.name == comms.community:
                    continue
                if _distance(sender.db, receiver.db) > comms.comms_range:
                    continue
                key = (sender.plan.name, receiver.plan.name)
                last = self._comms_last.get(key)
                if last is not None and now - last < comms.min_interval:
                    continue
                self._comms_last[key] = now
                receiver.db.publish(Message("NODE_REPORT", message.value, "uFldNodeComms", now, message.community))

    # --- running ------------------------------------------------------------------------------

    def _all_idle(self, now: float) -> bool:
        vehicles = [c for c in self.communities if c.helm is not None]
        if not vehicles or (self.pokes and now < self.pokes[-1].time):
            return False  # nothing to wait for, or the user still has something to say
        settled = True
        for community in vehicles:
            allstop = community.db.value("IVPHELM_ALLSTOP")
            speed = community.db.value("NAV_SPEED")
            idle = community.deployed and community.record.ever_active and allstop != "clear" and (
                not isinstance(speed, float) or abs(speed) < STOPPED_SPEED)
            if not idle:
                community.idle_since = None
                settled = False
                continue
            if community.idle_since is None:
                community.idle_since = now
            if now - community.idle_since < SETTLE_TIME:
                settled = False
        return settled

    def _all_evaluated(self) -> bool:
        """uMayFinish's rule, in every community that runs an evaluator: MISSION_EVALUATED = true."""
        return all(c.db.value("MISSION_EVALUATED") == "true" for c in self.communities if c.evaluators)

    def _until_holds(self) -> str | None:
        condition = self.options.until
        if condition is None:
            return None
        for community in self.communities:
            if holds(condition, _RecordView(community.db.records)):
                return community.plan.name
        return None

    def run(self, progress: Callable[[float, float], None] | None = None, sink: RunSink | None = None) -> RunResult:
        """Run the plan once; `sink` sees every message and trajectory row as the run goes."""
        options = self.options
        self._sink = sink
        self._closest = ClosestApproaches([c.plan.name for c in self.communities],
                                          [c.record.has_trajectory for c in self.communities])
        end = options.duration if options.duration is not None else options.limit
        period = options.bridge_period
        step = 0
        now = 0.0
        reason = "limit" if options.duration is None else "duration"
        interrupted = False
        # With an evaluator the idle rule gives way to uMayFinish's (a grade may come later).
        evaluating = any(c.evaluators for c in self.communities)
        evaluated_stop = evaluating and options.finish_on_evaluation
        # A run that keeps its logs keeps every message (about 90,000 for Alpha), so with the
        # default thresholds the cycle collector keeps re-walking a young generation full of
        # records that will live to the end: about 8% of a run. Collections are rarer, not off,
        # while it runs.
        thresholds = gc.get_threshold()
        gc.set_threshold(max(thresholds[0], _RUN_GC_THRESHOLD), *thresholds[1:])
        try:
            while True:
                step += 1
                now = min(step * period, end)
                for community in self.communities:
                    community.scheduler.run_until(now)
                self._deliver(now)
                if sink is not None:
                    sink.boundary(now)
                if progress is not None and step % 40 == 0:
                    progress(now, end)
                where = self._until_holds()
                if where is not None:
                    reason = f"until condition held in {where}"
                    break
                if evaluated_stop and self._all_evaluated():
                    reason = "mission evaluated (MISSION_EVALUATED = true: uMayFinish's rule)"
                    break
                if options.duration is None and not evaluating and self._all_idle(now):
                    reason = "every vehicle idle and stopped"
                    break
                if now >= end:
                    break
        except KeyboardInterrupt:
            interrupted = True
            reason = "interrupted"
        finally:
            gc.set_threshold(*thresholds)
        if progress is not None:
            progress(now, end)
        for community in self.communities:
            community.record.evaluations = [e.evaluation() for e in community.evaluators]
        return RunResult(now, reason, interrupted, [c.record for c in self.communities], list(self.pokes),
                         self._closest.result(), options.keep_logs)


# Allocations between young-generation collections during a run (Python's default is 700).
_RUN_GC_THRESHOLD = 50_000


def _distance(a: MoosDB, b: MoosDB) -> float:
    ax, ay, bx, by = a.value("NAV_X"), a.value("NAV_Y"), b.value("NAV_X"), b.value("NAV_Y")
    if not all(isinstance(v, float) for v in (ax, ay, bx, by)):
        return math.inf
    return math.hypot(float(ax) - float(bx), float(ay) - float(by))  # type: ignore[arg-type]


def simulated_app_names() -> frozenset[str]:
    """Every program name (aliases included, lower case) the app registry simulates."""
    return frozenset(name for entry in APPS for name in entry.names)


def _build_app(cplan: CommunityPlan, app: AppPlan, lookup: AppFactoryLookup, rng: random.Random,
               origin: GeoOrigin | None) -> tuple[MoosApp | None, list[Diagnostic]]:
    block = cplan.block(app)
    where = block.span if block is not None else Span(file=cplan.source, line=1)
    factory = lookup(app.program)
    if factory is None:
        return None, []
    if block is None:
        block = ProcessConfig(app=app.name, span=where)
    built = factory(block, cplan.name, rng, origin=origin)
    if isinstance(built, MoosApp):
        if app.name != built.name:
            built.name = app.name  # the MOOS name from the ANTLER block (`~ alias`) is the client name
        problems = built.config_problems if isinstance(built, SimApp) else []
        return built, [p.diagnostic(block) for p in problems]
    diags = [p.diagnostic(block) for p in built]
    if not diags:
        diags = [R161(f"{app.program} refused its configuration", where, hint="check the block")]
    return None, diags


def pair_distances(first: CommunityRecord, second: CommunityRecord) -> list[tuple[float, float]]:
    """(t, distance) between two vehicles at each trajectory row of `first`, against the latest
    row at or before it of `second` (rows of `first` before `second` has any are skipped)."""
    found: list[tuple[float, float]] = []
    j = 0
    rows_b = second.trajectory
    if not rows_b:
        return found
    for row in first.trajectory:
        t = row[0]
        while j + 1 < len(rows_b) and rows_b[j + 1][0] <= t + 1e-9:
            j += 1
        other = rows_b[j]
        if other[0] > t + 1e-9:
            continue
        found.append((t, math.hypot(row[1] - other[1], row[2] - other[2])))
    return found


def closest_approaches(records: Sequence[CommunityRecord]) -> list[tuple[str, str, float, float]]:
    """(a, b, distance, time) of the closest approach of every pair of vehicles with a trajectory,
    comparing each row of one with the latest row at or before it of the other."""
    tracks = [r for r in records if r.trajectory]
    found: list[tuple[str, str, float, float]] = []
    for i, first in enumerate(tracks):
        for second in tracks[i + 1:]:
            best = (math.inf, math.nan)
            for t, d in pair_distances(first, second):
                if d < best[0]:
                    best = (d, t)
            if math.isfinite(best[0]):
                found.append((first.name, second.name, best[0], best[1]))
    return found


def run_metrics(plan: CompiledPlan, options: RunOptions | None = None, sink: RunSink | None = None
                ) -> tuple[RunResult | None, list[Diagnostic]]:
    """Run a plan for its outcome and metrics without keeping its logs: memory stays the same
    however long the mission. The result's records hold the events (modes, all-stops, behavior
    state changes, waypoints reached, BHV_ERROR), the message count, the last simulator step and
    a down-sampled track, and `RunResult.closest` the closest approaches; no message and no
    trajectory row is kept. `sink` (a RunSink), if given, sees every message and row as the run
    goes, for metrics of one's own. None (with the diagnostics) when the runner cannot be built."""
    runner, diags = Runner.build(plan, replace(options or RunOptions(), keep_logs=False))
    if runner is None:
        return None, diags
    return runner.run(sink=sink), diags


def run_missions(paths: Sequence[str], options: RunOptions | None = None, defines: Mapping[str, str] | None = None
                 ) -> tuple[RunResult | None, list[Diagnostic]]:
    """Load, compile and run `.moos` files (one per community) without the checker: for tests,
    benchmarks and scripts. None (with the diagnostics) when loading or building fails."""
    diags: list[Diagnostic] = []
    missions = []
    for path in paths:
        mission, load_diags = load_mission(path, defines)
        diags.extend(load_diags)
        if mission is None:
            return None, diags
        missions.append(mission)
    if any(d.severity == Severity.ERROR for d in diags):
        return None, diags
    plan, plan_diags = compile_plan(missions, simulated_app_names(), defines)
    diags.extend(plan_diags)
    if plan is None:
        return None, diags
    runner, build_diags = Runner.build(plan, options)
    diags.extend(build_diags)
    if runner is None:
        return None, diags
    return runner.run(), diags
