"""The iteration engine: pHelmIvP's startup, mail, iterate loop and solving, as an in-process app.

The behavior settings it keeps per behavior are in `ivpc.runtime.helm.settings`, what it posts
and how in `ivpc.runtime.helm.publish`, its own configuration in `ivpc.runtime.helm.config`; the
facts it implements are listed in `ivpc.runtime.helm`.
"""

from __future__ import annotations

import time as wallclock
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ivpc.diagnostics import Diagnostic
from ivpc.ir.evaluate import all_hold, evaluate_modes, holds
from ivpc.ir.models import Behavior as BehaviorSpec
from ivpc.ir.models import BehaviorFile, Initialization, Param, normalize_behavior_key
from ivpc.ir.modes import ModeEntry
from ivpc.ir.span import Span
from ivpc.ir.values import Invalid, is_number_literal, parse_number, split_updates, strip_quotes
from ivpc.runtime.behavior import Behavior
from ivpc.runtime.behaviors import all_behaviors, plugin_classes
from ivpc.runtime.coupler import expand_to_domain
from ivpc.runtime.helm.config import R005, HelmConfig
from ivpc.runtime.helm.publish import Publication, desired_name, modeset_description
from ivpc.runtime.helm.settings import (
    R001,
    R002,
    R003,
    R004,
    R007,
    R008,
    Slot,
    Template,
    add_condition,
    condition_vars,
    flag_key,
    set_param,
    update_short_name,
)
from ivpc.runtime.infobuffer import InfoBuffer
from ivpc.runtime.ipf import encode_ipf, format_domain, helm_packet_id, ipf_to_packets
from ivpc.runtime.ivpfunction import DomainVar, IvPDomain, IvPFunction
from ivpc.runtime.moosdb import Message, MoosApp, Value
from ivpc.runtime.solver import Solver
from ivpc.runtime.zaic import BuildError
from ivpc.schemas.behaviors import parse_behavior_param
from ivpc.schemas.bhv.avoid_obstacle import DEPRECATED_KINDS, DEPRECATION_FLAG, deprecation_lines

Registry = Mapping[str, type[Behavior]]
NAV_VARS = ("NAV_X", "NAV_Y", "NAV_HEADING", "NAV_SPEED")
OVERRIDE_VARS = ("MOOS_MANUAL_OVERIDE", "MOOS_MANUAL_OVERRIDE")


@dataclass
class HelmStats:
    """Measured work, for benchmarks: iterations, and time building functions vs solving."""

    iterations: int = 0
    create_seconds: float = 0.0
    solve_seconds: float = 0.0
    loop_seconds: float = 0.0


# ------------------------------------------------------------------------------------ the engine


class Helm(MoosApp):
    """pHelmIvP as an in-process MOOS app. Build with `Helm.build(...)`, which returns the startup
    diagnostics (a helm with errors in them is not runnable, as today's helm goes MALCONFIG)."""

    def __init__(self, config: HelmConfig, registry: Registry | None = None) -> None:
        super().__init__(config.name, config.app_tick)
        self.config = config
        self.domain = config.domain
        self.registry: Registry = registry if registry is not None else all_behaviors()
        self.buffer = InfoBuffer()
        self.posts = Publication(self.notify, self.buffer, self.domain)
        self.slots: list[Slot] = []
        self.templates: list[Template] = []
        self.mode_entries: list[ModeEntry] = []
        self.initializations: list[Initialization] = []
        self.diagnostics: list[Diagnostic] = []
        self.stats = HelmStats()
        self.engaged = config.start_engaged
        self.iteration = 0
        self.spawn_count = 0
        self._by_id: dict[int, Slot] = {}
        self._pending_clear = False
        self._engaged_posted: tuple[str, float] | None = None
        self._phase2_ready = False
        self._phase2_done = False
        self._started_iterating = False
        self._start_time = 0.0
        self._life_events: list[str] = []
        self._decision: dict[str, float] = {}
        self._decision_index: dict[str, int] = {}
        self._halt_messages: list[str] = []
        self._registered: set[str] = set()
        self._pending_registrations: list[str] = []
        self._template_spawns: dict[str, int] = {}
        self._template_starts: list[Slot] = []
        self._helm_names = frozenset(self.domain.names)
        self._sub_domains: dict[frozenset[str], IvPDomain] = {}
        # Columns of lo/hi and of coef (the intercept last) per (function domain, problem domain).
        self._permutations: dict[
            tuple[tuple[str, ...], tuple[str, ...]],
            tuple[tuple[DomainVar, ...], tuple[DomainVar, ...],
                  tuple[npt.NDArray[np.intp], npt.NDArray[np.intp], list[int]] | None],
        ] = {}
        self._solver_workspace = bytearray()
        # A BHV_TestFailure that completed: the helm is dead (crash) or hung until this time.
        self.failure: str | None = None
        self._stalled_until = -1.0

    # --- construction -------------------------------------------------------------------------

    @classmethod
    def build(cls, config: HelmConfig, behavior_files: Sequence[BehaviorFile],
              registry: Registry | None = None) -> tuple[Helm, list[Diagnostic]]:
        helm = cls(config, registry)
        helm._configure(behavior_files)
        return helm, helm.diagnostics

    def _configure(self, files: Sequence[BehaviorFile]) -> None:
        if not self.domain.vars:
            self.diagnostics.append(R005("the helm has no decision domain", None, hint="add domain lines"))
            return
        names: list[tuple[str, Span]] = []
        prefix_leak = ""  # today's BehaviorSpec keeps the previous block's name prefix (quirk §3.6)
        for bfile in files:
            self.initializations.extend(bfile.initializations)
            self.mode_entries.extend(e for e in bfile.modes if e.terminated)
            for spec in bfile.behaviors:
                prefix_leak = spec.name or prefix_leak
                self._configure_spec(spec, prefix_leak, names)
        seen: list[tuple[str, Span]] = []
        for name, span in names:
            clash = next((s for s in seen if s[0].startswith(name) or name.startswith(s[0])), None)
            if clash is not None:
                self.diagnostics.append(R004(f"duplicate behavior name: {name!r} and {clash[0]!r}", span,
                                             hint="names must be unique and no name a prefix of another"))
            seen.append((name, span))

    def _configure_spec(self, spec: BehaviorSpec, prefix: str, names: list[tuple[str, Span]]) -> None:
        if spec.type in DEPRECATED_KINDS:
            self._refuse_deprecated(spec)
            return
        cls = self.registry.get(spec.type)
        if cls is None:
            problem = plugin_classes()[1].get(spec.type)
            message = problem or (f"unknown behavior kind {spec.type!r}: ivpc runs the behaviors of today's MOOS-IvP "
                                  f"it models and those of installed plugins (entry-point group `ivpc.behaviors`)")
            self.diagnostics.append(R001(message, spec.span, hint="check the spelling (kinds are case-sensitive), or "
                                         "install the ivpc plugin that declares it (docs/plugins.md)"))
            return
        if getattr(cls, "FROM_BEHAVIOR_DIR", False) and not self.config.behavior_dirs:
            self.diagnostics.append(R008(
                f"today's helm loads {spec.type} only from a behavior directory: failed to load dynamic behavior "
                f"{spec.type}", spec.span, hint="name the folder of its library with `ivp_behavior_dir = DIR` in the "
                                               "pHelmIvP block, or use BHV_Waypoint with one point"))
            return
        slot, errors = self._instantiate(spec.type, cls, spec, spec.params, ())
        for message, span in errors:
            code = R003 if span is None else R002
            self.diagnostics.append(code(message, span or spec.span, hint="see the behavior's parameter reference"))
        if errors or slot is None:
            return
        names.append((slot.name, spec.span))
        templating = spec.templating
        if templating in ("clone", "spawn") and slot.updates_var and not any(c.isspace() for c in slot.updates_var):
            max_spawn = 0
            for param in spec.get("max_spawnings"):
                number = parse_number(param.value)
                if not isinstance(number, Invalid):
                    max_spawn = int(number.value)
            self.templates.append(Template(spec.type, spec, slot.updates_var, slot.name or prefix, max_spawn))
        if templating == "spawn":
            # Built only to validate the configuration, then dropped (BehaviorSet.cpp:284-285); its
            # onHelmStart posts are made all the same (an obstacle template's OBM_ALERT_REQUEST).
            self._template_starts.append(slot)
            return
        self._add_slot(slot)

    def _refuse_deprecated(self, spec: BehaviorSpec) -> None:
        """BHV_AvoidObstacle/V21/X: today's helm refuses them unless the block sets the way out
        (isDeprecated); with it, the helm runs the old behavior, which ivpc does not simulate."""
        flag = [p for p in spec.params if normalize_behavior_key(p.name) == DEPRECATION_FLAG]
        typed, _problem = parse_behavior_param(spec.type, DEPRECATION_FLAG, flag[-1].value) if flag else (None, None)
        if typed is True:
            self.diagnostics.append(R007(
                f"{spec.type} with `{DEPRECATION_FLAG} = true`: today's helm runs the deprecated behavior, which "
                f"the ivpc runtime does not simulate", spec.span,
                hint="move to BHV_AvoidObstacleV24 (its margin is min_util_cpa_dist to max_util_cpa_dist)"))
            return
        self.diagnostics.append(R007(" ".join(deprecation_lines(spec.type)), spec.span,
                                     hint="move to BHV_AvoidObstacleV24, or set "
                                          f"`{DEPRECATION_FLAG} = true` (ivpc run does not simulate it)"))

    def _add_slot(self, slot: Slot) -> None:
        self.slots.append(slot)
        self._by_id[id(slot.behavior)] = slot
        self._subscribe_slot(slot)

    def _instantiate(self, kind: str, cls: type[Behavior], spec: BehaviorSpec, params: Sequence[Param],
                     extra: Sequence[tuple[str, str]], *, spawned: bool = False,
                     ) -> tuple[Slot | None, list[tuple[str, Span | None]]]:
        sub = self.domain.sub(cls.DOMAIN_NEEDS) if cls.DOMAIN_NEEDS else self.domain
        domain = sub if sub is not None else IvPDomain(())
        behavior = cls(self, domain)
        behavior.spawned = spawned
        # A kind may declare its own default duration (ConstantSpeed/Heading/Depth: 0, so they
        # complete at once unless configured, as today's helm does); `duration` overrides it.
        default_duration = getattr(cls, "DEFAULT_DURATION", None)
        slot = Slot(kind=kind, spec=spec, behavior=behavior,
                     duration=float(default_duration) if isinstance(default_duration, (int, float)) else None,
                     perpetual=cls.DEFAULT_PERPETUAL)
        self._by_id[id(behavior)] = slot
        errors: list[tuple[str, Span | None]] = []
        # The block's conditions come parsed from the IR, one per `condition` line in order.
        conditions = iter(spec.conditions)
        for param in params:
            condition = next(conditions, None) if normalize_behavior_key(param.name) == "condition" else None
            if condition is not None:
                problem = add_condition(slot, condition, self._register_later)
            else:
                problem = set_param(slot, param.name, param.value, self._register_later)
            if problem is not None:
                errors.append((f"{param.name} = {param.value}: {problem}", param.span))
        for name, value in extra:
            problem = set_param(slot, name, value, self._register_later)
            if problem is not None:
                errors.append((f"{name}={value}", None))
        behavior.templating = spec.templating or "disallow"
        behavior.updates_var = slot.updates_var or ""
        if not errors:
            collective = behavior.check_params()
            if collective is not None:
                errors.append((f"{slot.name or kind}: {collective}", None))
        self._by_id.pop(id(behavior), None)
        return slot, errors

    # --- subscriptions ---------------------------------------------------------------------------

    def _register_later(self, *names: str) -> None:
        for name in names:
            if name and name not in self._registered:
                self._registered.add(name)
                self._pending_registrations.append(name)

    def _subscribe_slot(self, slot: Slot) -> None:
        self._register_later(*slot.behavior.info_vars())

    def _flush_registrations(self) -> None:
        if self._db is None:
            return
        for name in self._pending_registrations:
            self.register(name)
        self._pending_registrations.clear()

    # --- HelmServices (what behaviors call) ----------------------------------------------------

    def buffer_double(self, var: str) -> float | None:
        return self.buffer.double(var)

    def buffer_string(self, var: str) -> str | None:
        return self.buffer.string(var)

    def buffer_time_since(self, var: str) -> float | None:
        return self.buffer.time_since(var)

    def buffer_all(self, var: str) -> list[Value]:
        return self.buffer.all_since_last_iteration(var)

    def behavior_post(self, behavior: Behavior, var: str, value: Value, key: str, repeatable: bool) -> None:
        slot = self._by_id.get(id(behavior))
        self._queue_post(slot, var, value, key, repeatable or key == "repeatable")

    def behavior_warning(self, behavior: Behavior, message: str) -> None:
        slot = self._by_id.get(id(behavior))
        self._queue_post(slot, "BHV_WARNING", f"{behavior.name}: {message}", "", True)

    def behavior_error(self, behavior: Behavior, message: str) -> None:
        slot = self._by_id.get(id(behavior))
        if slot is not None:
            slot.state_ok = False
        self._halt_messages.append(f"{behavior.name}: {message}")
        self._queue_post(slot, "BHV_ERROR", f"{behavior.name}: {message}", "", True)

    def behavior_complete(self, behavior: Behavior) -> None:
        slot = self._by_id.get(id(behavior))
        if slot is not None:
            self._set_complete(slot)

    def behavior_post_flags(self, behavior: Behavior, kind: str, repeatable: bool = False) -> None:
        slot = self._by_id.get(id(behavior))
        if slot is not None:
            self._post_flags(slot, flag_key(kind), repeatable)

    def behavior_perpetual(self, behavior: Behavior) -> bool:
        slot = self._by_id.get(id(behavior))
        return slot.perpetual if slot is not None else behavior.DEFAULT_PERPETUAL

    def behavior_set_perpetual(self, behavior: Behavior) -> None:
        slot = self._by_id.get(id(behavior))
        if slot is not None:
            slot.perpetual = True

    def community_name(self) -> str:
        """The helm's community: the vehicle's name (today's `m_us_name`)."""
        return self.config.community

    def register_info_vars(self, behavior: Behavior, names: tuple[str, ...]) -> None:
        for name in names:
            for part in name.split(","):
                self._register_later(part.strip())

    # --- posting ---------------------------------------------------------------------------------

    def _queue_post(self, slot: Slot | None, var: str, value: Value, key: str, repeatable: bool) -> None:
        self.posts.queue(slot, var, value, key, repeatable)

    def _post_flags(self, slot: Slot, kind: str, repeatable: bool = True) -> None:
        for flag in slot.flags.get(kind, ()):
            if flag.condition is not None and not holds(flag.condition, self.buffer.values):
                continue
            value = flag.value
            if isinstance(value, str):
                value = self._expand_macros(slot, value)
            # The general flags are posted repeatable by today's helm (BehaviorSet, setComplete:
            # postFlags(kind, true)); a behavior's own flags only when it says so.
            self._queue_post(slot, flag.var, value, "", repeatable)

    @staticmethod
    def _expand_macros(slot: Slot, text: str) -> str:
        if "$[" not in text:
            return text
        expand = getattr(slot.behavior, "expand_macros", None)
        if callable(expand):
            result = expand(text)
            if isinstance(result, str):
                return result
        return text.replace("$[NAME]", slot.name).replace("$[BHVNAME]", slot.name)

    def _publish(self, var: str, value: Value, source_aux: str = "") -> None:
        self.notify(var, value, source_aux)

    # --- MOOS app hooks --------------------------------------------------------------------------

    def on_startup(self) -> None:
        self._start_time = self.now()
        self.buffer.now = self._start_time
        for var in (*OVERRIDE_VARS, "HELM_MAP_CLEAR", "IVPHELM_ENGAGED", "NAV_DEPTH", *NAV_VARS,
                    "NODE_REPORT", "NODE_REPORT_LOCAL"):
            self._register_later(var)
        if self.config.other_override_var:
            self._register_later(self.config.other_override_var)
        for entry in self.mode_entries:
            for condition in entry.conditions:
                self._register_later(*condition_vars(condition))
        for template in self.templates:
            self._register_later(template.updates_var)
        for init in self.initializations:
            if init.deferred:
                # Subscribed so the helm knows whether someone else posted it first.
                self._register_later(init.var)
        self._flush_registrations()
        for init in self.initializations:
            if init.deferred:
                continue
            value: Value = float(init.value) if init.numeric else init.value
            if value == "":
                value = 0.0  # an empty initialization is posted as the double 0 (§3.4)
            self.buffer.set(init.var, value)
            self._publish(init.var, value, "HELM_VAR_INIT")
        self._publish("IVPHELM_DOMAIN", format_domain(self.domain))
        self._publish("IVPHELM_MODESET", modeset_description(self.mode_entries))

    def on_new_mail(self, mail: list[Message]) -> None:
        other = self.config.other_override_var
        for msg in mail:
            var = msg.var
            if var in OVERRIDE_VARS or (other is not None and var == other):
                if isinstance(msg.value, str):
                    word = msg.value.strip().lower()
                    if word == "false":
                        if not self.engaged:
                            self._pending_clear = True
                        self.engaged = True
                    elif word == "true" and self.config.allow_disengage:
                        self.engaged = False
                continue
            if var == "IVPHELM_ENGAGED":
                if msg.source == self.name:
                    self._phase2_ready = True
                continue
            if var == "HELM_MAP_CLEAR":
                self.posts.refresh_pending = True
                continue
            if var in ("NODE_REPORT", "NODE_REPORT_LOCAL") and isinstance(msg.value, str):
                self._node_report(msg.value, msg.time)
                continue
            if msg.source_aux == "HELM_VAR_INIT":
                continue
            self.buffer.set(var, msg.value, msg.time)

    def _node_report(self, text: str, stamp: float) -> None:
        fields: dict[str, str] = {}
        for part in text.split(","):
            key, _, value = part.partition("=")
            fields[key.strip().upper()] = value.strip()
        name = fields.get("NAME")
        if not name:
            self._queue_post(None, "BHV_WARNING", "Unhandled NODE REPORT", "", True)
            return
        prefix = name.upper() + "_NAV_"
        for key, var in (("X", "X"), ("Y", "Y"), ("SPD", "SPEED"), ("SPEED", "SPEED"), ("HDG", "HEADING"),
                         ("HEADING", "HEADING"), ("DEP", "DEPTH"), ("DEPTH", "DEPTH"), ("TIME", "UTC"),
                         ("LAT", "LAT"), ("LON", "LONG")):
            if key in fields and is_number_literal(fields[key]):
                self.buffer.set(prefix + var, float(fields[key]), stamp)

    def helm_failure(self, behavior: Behavior, kind: str, seconds: float) -> None:
        """A BHV_TestFailure completed: today's helm aborts (crash) or spins `seconds` of wall time
        (burn/hang), i.e. `seconds` x MOOSTimeWarp of mission time without iterating."""
        now = self.now()
        if kind == "crash":
            self.failure = f"crash at t={now:.2f} ({behavior.name})"
            self._stalled_until = float("inf")
        else:
            self.failure = f"hang of {seconds:g} s at t={now:.2f} ({behavior.name})"
            self._stalled_until = max(self._stalled_until, now + seconds * self.config.time_warp)

    def iterate(self) -> None:
        loop_start = wallclock.perf_counter()
        now = self.now()
        if now < self._stalled_until:
            return
        self.buffer.now = now
        if not self._started_iterating:
            self._started_iterating = True
            self._helm_start_messages()
        engaged_word = "ENGAGED" if self.engaged else "DISENGAGED"
        self._publish("IVPHELM_STATE", "DRIVE" if self.engaged else "PARK")
        if self._engaged_posted is None or self._engaged_posted[0] != engaged_word or now - self._engaged_posted[1] >= 1.0:
            self._publish("IVPHELM_ENGAGED", engaged_word)
            self._engaged_posted = (engaged_word, now)
        needed = NAV_VARS + (("NAV_DEPTH",) if self.domain.has("depth") else ())
        if not all(self.buffer.has(v) for v in needed):
            self.posts.flush()
            return
        if self._phase2_ready and not self._phase2_done:
            self._phase2_done = True
            for init in self.initializations:
                if init.deferred and not self.buffer.has(init.var):
                    value: Value = float(init.value) if init.numeric else init.value
                    self.buffer.set(init.var, value)
                    self._publish(init.var, value, "HELM_VAR_INIT")
        if not self.engaged:
            self.posts.flush()
            self.posts.all_stop("ManualOverride")
            return
        if self._pending_clear:
            self._pending_clear = False
            self.posts.clear_all_stop()
        if now - self._start_time < self.config.startup_hold:
            self.posts.flush()
            return
        self._run_iteration(now, loop_start)

    def _helm_start_messages(self) -> None:
        for slot in self.slots:
            self._by_id[id(slot.behavior)] = slot
            slot.behavior.on_set_param_complete()
            slot.behavior.on_helm_start()
        for slot in self._template_starts:
            self._by_id[id(slot.behavior)] = slot
            slot.behavior.on_helm_start()
            self._by_id.pop(id(slot.behavior), None)
        self._template_starts.clear()
        self.posts.flush()

    # --- one helm iteration ----------------------------------------------------------------------

    def _run_iteration(self, now: float, loop_start: float) -> None:
        self.iteration += 1
        self.stats.iterations += 1
        self._halt_messages.clear()
        if self.iteration == 1:
            for slot in self.slots:
                self._life_event("spawn", slot)
        self._handle_spawns()
        self._evaluate_modes()
        create_start = wallclock.perf_counter()
        halted = False
        functions: dict[str, IvPFunction] = {}
        for slot in list(self.slots):
            self._produce(slot, now)
            if not slot.state_ok:
                halted = True
                break
            if slot.ipf is not None:
                functions[slot.name] = slot.ipf
        create_seconds = wallclock.perf_counter() - create_start
        decision: dict[str, float] = {}
        solve_seconds = 0.0
        if not halted and functions:
            solve_start = wallclock.perf_counter()
            decision, problem = self._solve(functions)
            solve_seconds = wallclock.perf_counter() - solve_start
            if problem is not None:
                halted = True
                self._halt_messages.append(problem)
                self._queue_post(None, "BHV_ERROR", problem, "", True)
        self.posts.refresh_filter(now)
        self._flush_registrations()
        self.posts.flush()
        self._remove_completed()
        self._post_life_events()
        self.posts.mode_vars(self.mode_entries)
        ipf_count = 0 if halted else len(functions)
        self.posts.summary(self.iteration, now, ipf_count, decision, halted, create_seconds, solve_seconds,
                           report_cpu=self.config.report_cpu, mode_entries=self.mode_entries, slots=self.slots)
        self._publish("IVPHELM_IPF_CNT", float(ipf_count))
        if halted:
            reason = "BehaviorError"
        elif not functions:
            reason = "NothingToDo"
        else:
            missing = [v.name for v in self.domain.vars if v.name not in decision and not v.optional]
            reason = "MissingDecVars:" + ",".join(missing) if missing else "clear"
            if missing:
                self._publish("BHV_ERROR", reason)
        if reason == "clear":
            self.posts.all_stop("clear")
            for var in self.domain.vars:
                if var.name in decision:
                    self._publish(desired_name(var.name), decision[var.name])
        else:
            self.posts.all_stop(reason)
        loop_seconds = wallclock.perf_counter() - loop_start
        self.stats.create_seconds += create_seconds
        self.stats.solve_seconds += solve_seconds
        self.stats.loop_seconds += loop_seconds
        cpu = self.config.report_cpu
        self._publish("CREATE_CPU", round(create_seconds, 6) if cpu else 0.0)
        self._publish("LOOP_CPU", round(create_seconds + solve_seconds, 6) if cpu else 0.0)
        if reason != "clear" and self.config.allow_disengage and self.config.disengage_on_allstop:
            self.engaged = False
        self.buffer.clear_deltas()

    def _evaluate_modes(self) -> None:
        if not self.mode_entries:
            return
        modes = evaluate_modes(self.mode_entries, self.buffer.values)
        for var, value in modes.items():
            # Written straight into the buffer so this iteration's conditions see the new mode.
            self.buffer.values[var] = value
            self.buffer.updated[var] = self.buffer.now

    # --- behavior participation (BehaviorSet::produceOF) ---------------------------------------

    def _produce(self, slot: Slot, now: float) -> None:
        self._by_id[id(slot.behavior)] = slot
        slot.state_ok = True
        slot.ipf = None
        slot.pieces = 0
        slot.iterations += 1
        self._check_updates(slot)
        self._check_duration_reset(slot)
        if slot.iterations == 1:
            self._post_flags(slot, "configflag")
            self._post_flags(slot, "spawnxflag")
        if slot.completed:
            return
        bhv = slot.behavior
        previous = slot.state
        state = self._run_state(slot, now)
        bhv.on_every_state("complete" if slot.completed else state)
        if slot.completed:
            self._finish_complete(slot, now, previous)
            return
        if state == "idle":
            if previous != "idle":
                self._post_flags(slot, "idleflag")
                self._post_flags(slot, "inactiveflag")
            if previous in ("running", "active"):
                bhv.on_run_to_idle_state()
            bhv.on_idle_state()
            if not slot.duration_idle_decay and slot.clock_start is not None and slot.pause_start is None:
                slot.pause_start = now
            self._enter(slot, "idle", now)
        else:
            if slot.pause_start is not None:
                slot.paused_total += now - slot.pause_start
                slot.pause_start = None
            self._post_duration_status(slot, now)
            if previous in ("", "idle"):
                bhv.on_idle_to_run_state()
                self._post_flags(slot, "runflag")
            ipf = bhv.on_run_state()
            self._post_flags(slot, "runxflag")
            if ipf is not None:
                ipf = self._checked_ipf(slot, ipf)
            if ipf is not None:
                slot.ipf = ipf
                slot.pieces = ipf.pieces
                if previous != "active":
                    self._post_flags(slot, "activeflag")
                self._enter(slot, "active", now)
                if self.config.post_ipf:
                    self._post_ipf(slot, ipf)
            else:
                if previous == "active":
                    self._post_flags(slot, "inactiveflag")
                self._enter(slot, "running", now)
        if slot.completed:
            self._finish_complete(slot, now, previous)
            return
        self.posts.status(slot)

    def _enter(self, slot: Slot, state: str, now: float) -> None:
        if slot.state != state:
            slot.state = state
            slot.state_since = now

    def _finish_complete(self, slot: Slot, now: float, previous: str) -> None:
        slot.ipf = None
        self._enter(slot, "complete", now)
        slot.behavior.on_complete_state()
        self.posts.status(slot)

    def _run_state(self, slot: Slot, now: float) -> str:
        """isRunnable: conditions, then duration, then domain and nostarve."""
        if not all_hold(slot.conditions, self.buffer.values):
            return "idle"
        if slot.duration is not None:
            if slot.clock_start is None:
                slot.clock_start = now
                slot.paused_total = 0.0
                slot.pause_start = None
            elif slot.elapsed(now) >= slot.duration:
                self._set_complete(slot)
                if slot.perpetual:
                    slot.clock_start = None
                    slot.paused_total = 0.0
                    slot.pause_start = None
                else:
                    return "complete"
        if slot.behavior.domain.size == 0:
            self.behavior_error(slot.behavior, "Null IvPDomain given to Behavior")
            return "idle"
        if slot.nostarve is not None:
            stale = [v for v in slot.nostarve.variables
                     if (age := self.buffer.time_since(v)) is None or age > slot.nostarve.seconds]
            if stale:
                self.behavior_error(slot.behavior, f"stale variables (nostarve): {','.join(stale)}")
                return "idle"
        return "running"

    def _set_complete(self, slot: Slot) -> None:
        self._post_flags(slot, "endflag")
        if not slot.perpetual:
            slot.completed = True

    def _post_duration_status(self, slot: Slot, now: float) -> None:
        if slot.duration is None or slot.duration_status is None:
            return
        remaining = max(0.0, slot.duration - slot.elapsed(now))
        shown = float(round(remaining)) if remaining >= 10 else round(remaining, 2)
        self._queue_post(slot, slot.duration_status, shown, "", False)

    def _checked_ipf(self, slot: Slot, ipf: IvPFunction) -> IvPFunction | None:
        if not np.isfinite(ipf.coef).all():
            self.behavior_error(slot.behavior, "NaN detected in IvP Function")
            return None
        if not slot.behavior.WEIGHTS_ITS_FUNCTION:
            ipf.pwt = slot.behavior.pwt
        if not ipf.pwt > 0:
            return None
        return ipf

    def _post_ipf(self, slot: Slot, ipf: IvPFunction) -> None:
        text = encode_ipf(ipf, context=f"{self.iteration}:{slot.name}")
        for packet in ipf_to_packets(text, helm_packet_id(slot.name, self.iteration)):
            self._queue_post(slot, "BHV_IPF", packet, "", True)

    # --- updates, duration reset, spawning ---------------------------------------------------

    def _check_updates(self, slot: Slot) -> None:
        if slot.updates_var is None:
            return
        for update in self.buffer.all_since_last_iteration(slot.updates_var):
            if not isinstance(update, str):
                continue
            if update == slot.last_update and not any(w in update for w in ("toggle", "engage", "mod")):
                continue
            pairs = split_updates(update)
            if isinstance(pairs, Invalid):
                slot.last_update = update
                slot.upd_total += 1
                self._queue_post(None, "BHV_WARNING", f"Faulty update for behavior: {slot.name}. {pairs.message}", "", True)
                continue
            named = [v for k, v in pairs.value if normalize_behavior_key(k) in ("name", "descriptor")]
            if named and strip_quotes(named[-1]) not in (slot.name, slot.name[len(slot.spawn_prefix):]):
                continue  # routed to another behavior (or a spawn)
            slot.last_update = update
            slot.upd_total += 1
            bad: list[str] = []
            reasons: list[str] = []
            for k, v in pairs.value:
                if normalize_behavior_key(k) in ("name", "descriptor"):
                    continue
                problem = set_param(slot, k, v, self._register_later)
                if problem is not None:
                    bad.append(k)
                    reasons.append(problem)
            if bad:
                # The behavior's own words say what is wrong with the value, not only which one.
                self._queue_post(None, "BHV_WARNING",
                                 f"Faulty update for behavior: {slot.name}. Bad parameter(s): {','.join(bad)}. "
                                 + "; ".join(reasons), "", True)
            else:
                slot.upd_ok += 1
            if len(bad) < len(pairs.value):
                slot.behavior.on_set_param_complete()
            self._subscribe_slot(slot)

    def _check_duration_reset(self, slot: Slot) -> None:
        if slot.duration_reset is None:
            return
        var, wanted = slot.duration_reset
        for value in self.buffer.all_since_last_iteration(var):
            matches = (isinstance(value, str) and strip_quotes(value) == wanted) or (
                isinstance(value, float) and is_number_literal(wanted) and float(wanted) == value)
            if matches and slot.clock_start is not None:
                slot.clock_start = self.buffer.now
                slot.paused_total = 0.0
                slot.pause_start = None if slot.pause_start is None else self.buffer.now

    def _handle_spawns(self) -> None:
        for template in self.templates:
            for update in self.buffer.all_since_last_iteration(template.updates_var):
                if not isinstance(update, str) or "name" not in update:
                    continue
                pairs = split_updates(update)
                if isinstance(pairs, Invalid):
                    continue
                named = [v for k, v in pairs.value if normalize_behavior_key(k) in ("name", "descriptor")]
                if not named:
                    continue
                short = strip_quotes(named[-1])
                full = short if short.startswith(template.prefix) else template.prefix + short
                if any(s.name in (short, full) for s in self.slots):
                    continue
                if template.max_spawnings and self._template_spawns.get(template.prefix, 0) >= template.max_spawnings:
                    continue
                self._spawn(template, full, update, pairs.value)

    def _spawn(self, template: Template, name: str, update: str, pairs: tuple[tuple[str, str], ...]) -> None:
        cls = self.registry[template.kind]
        extra = [("name", name)] + [(k, v) for k, v in pairs if normalize_behavior_key(k) not in ("name", "descriptor")]
        slot, errors = self._instantiate(template.kind, cls, template.spec, template.spec.params, extra, spawned=True)
        if slot is None or errors:
            bad = next((m for m, _ in errors), update)
            self._queue_post(None, "BHV_WARNING", f"Failed to spawn {name}. Bad config: {bad}", "", True)
            self._life_events.append(self._life_text("abort", "", template.kind, update))
            return
        slot.seed = update
        slot.last_update = update
        if name != update_short_name(pairs):
            slot.spawn_prefix = template.prefix
        self._template_spawns[template.prefix] = self._template_spawns.get(template.prefix, 0) + 1
        self.spawn_count += 1
        self._add_slot(slot)
        self._by_id[id(slot.behavior)] = slot
        slot.behavior.on_set_param_complete()
        slot.behavior.on_helm_start()
        self._post_flags(slot, "spawnflag")
        self._life_event("spawn", slot)

    def _remove_completed(self) -> None:
        alive: list[Slot] = []
        for slot in self.slots:
            if slot.completed:
                self._life_event("death", slot)
                self._by_id.pop(id(slot.behavior), None)
            else:
                alive.append(slot)
        self.slots = alive

    def _life_event(self, event: str, slot: Slot) -> None:
        self._life_events.append(self._life_text(event, slot.name, slot.kind, slot.seed))

    def _life_text(self, event: str, name: str, kind: str, seed: str) -> str:
        elapsed = self.now() - self._start_time
        return f"time={elapsed:.2f},iter={self.iteration},event={event},bname={name},btype={kind},seed={seed}"

    def _post_life_events(self) -> None:
        for text in self._life_events:
            self._publish("IVPHELM_LIFE_EVENT", text)
        self._life_events.clear()

    # --- solving ---------------------------------------------------------------------------------

    def _solve(self, functions: Mapping[str, IvPFunction]) -> tuple[dict[str, float], str | None]:
        names = sorted(functions)  # the helm's std::map order: lexicographic by behavior name
        helm_names = self._helm_names
        used: set[str] = set()
        for name in names:
            for var_name in functions[name].domain.names:
                if var_name not in helm_names:
                    return {}, f"DomainVar {var_name} not recognized"
                used.add(var_name)
        sub = self._sub_domains.get(frozenset(used))
        if sub is None:
            sub = IvPDomain(tuple(v for v in self.domain.vars if v.name in used))
            self._sub_domains[frozenset(used)] = sub
        aligned: list[IvPFunction] = []
        for name in names:
            expanded = self._align(functions[name], sub)
            if isinstance(expanded, BuildError):
                return {}, f"{name}: {expanded}"
            aligned.append(expanded)
        index = self._decision_index
        seed = [index[v.name] for v in sub.vars] if all(v.name in index for v in sub.vars) else None
        result = Solver(sub, aligned, workspace=self._solver_workspace).solve(seed)
        decision: dict[str, float] = {}
        for k, var in enumerate(sub.vars):
            if result.found:
                decision[var.name] = result.point[k]
                index[var.name] = result.index[k]
            else:
                decision[var.name] = 0.0  # no maximum: today's getResult gives 0 and it is posted
        self._decision = decision
        return decision, None

    def _align(self, f: IvPFunction, sub: IvPDomain) -> IvPFunction | BuildError:
        """`f` over the problem's sub-domain (`alignOFs`). A function over the same variables in
        another order, the common case, is permuted with a cached index plan; anything else
        goes through the builders' general `expand_to_domain`."""
        if f.domain == sub:
            return f
        if f.domain.size == sub.size and "written_lo" not in f.extra:
            # Keyed by the names (hashing the domains' dataclasses costs more than the rest);
            # the plan is used only if both domains are the ones it was made for.
            key = (f.domain.names, sub.names)
            plan = self._permutations.get(key)
            if plan is None or plan[0] != f.domain.vars or plan[1] != sub.vars:
                same = sorted(f.domain.vars, key=lambda v: v.name) == sorted(sub.vars, key=lambda v: v.name)
                columns = [f.domain.index(v.name) for v in sub.vars]
                # numpy index arrays: a list would be converted on every call
                order = (np.array(columns, dtype=np.intp), np.array([*columns, len(columns)], dtype=np.intp),
                         columns) if same else None
                plan = self._permutations[key] = (f.domain.vars, sub.vars, order)
            order = plan[2]
            if order is not None:
                bound_columns, coef_columns, columns = order
                grid = None if f.grid is None else tuple([f.grid[k] for k in columns])
                # take() gives the same contiguous copies as f.lo[:, columns], a few times faster
                return IvPFunction(domain=sub, lo=f.lo.take(bound_columns, axis=1),
                                   hi=f.hi.take(bound_columns, axis=1), coef=f.coef.take(coef_columns, axis=1),
                                   degree=f.degree, pwt=f.pwt, context=f.context, grid=grid, extra=dict(f.extra))
        return expand_to_domain(f, sub)
