"""The behavior settings: the generic IvPBehavior state around each behavior and how it is set.

A `Slot` is the engine's record of one live behavior: its generic settings (conditions, flags,
`updates`, duration, nostarve, post_mapping, ...) and its run state. `set_param` applies one
parameter as today's `IvPBehavior::setParam` does, handing what it does not know to the
behavior's own `set_param`; it is used at startup and for `updates` posts arriving at run time.
A `Template` is a `templating = clone|spawn` block the engine spawns behaviors from.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

from ivpc.diagnostics import Code, Severity
from ivpc.grammar.logic import parse_behavior_condition
from ivpc.ir.condition import Condition, variables
from ivpc.ir.models import FLAG_KINDS, normalize_behavior_key
from ivpc.ir.models import Behavior as BehaviorSpec
from ivpc.ir.values import (
    Flag,
    Invalid,
    NoStarve,
    helm_is_number,
    parse_behavior_name,
    strip_quotes,
)
from ivpc.runtime.behavior import Behavior
from ivpc.runtime.ivpfunction import IvPFunction
from ivpc.runtime.moosdb import Value
from ivpc.schemas.behaviors import GENERAL_SCHEMA, parse_behavior_param
from ivpc.schemas.kinds import parse_helm_flag

R001 = Code(
    "R001",
    Severity.ERROR,
    "unknown behavior kind",
    """What it detects: a `Behavior = KIND` block whose kind the runtime has no implementation of.

Why it matters: today's helm refuses to start (MALCONFIG) when a kind is unknown; the runtime
cannot run the mission either.

Example: `Behavior = BHV_WayPoint` (the kind is case-sensitive: `BHV_Waypoint`).

Fix: spell the kind exactly as the helm does, or remove the block.""",
)
R002 = Code(
    "R002",
    Severity.ERROR,
    "behavior parameter rejected",
    """What it detects: a behavior parameter that neither the generic behavior parameters nor the
behavior itself accept, or whose value does not parse.

Why it matters: today's helm rejects the whole behavior set and does not start.

Example: `speed = fast` in a BHV_Waypoint block.

Fix: correct the value as the message says, or remove the line.""",
)
R003 = Code(
    "R003",
    Severity.ERROR,
    "behavior configuration incomplete",
    """What it detects: a behavior whose parameters are each fine but fail its collective check
(for example a Loiter without a polygon).

Why it matters: today's helm does not start with such a behavior.

Example: `Behavior = BHV_Loiter { name = l }` with no `polygon`.

Fix: add the missing parameters the message names.""",
)
R004 = Code(
    "R004",
    Severity.ERROR,
    "duplicate behavior name",
    """What it detects: two behaviors with the same name, or one name a prefix of another
(`loiter` and `loiter_b`), as today's helm's uniqueness test sees them.

Why it matters: the helm refuses the behavior set (`Duplicate behavior name found`).

Example: two blocks both named `waypt`.

Fix: give every behavior a name that is not a prefix of another.""",
)
R008 = Code(
    "R008",
    Severity.ERROR,
    "behavior only loaded from a behavior directory",
    """What it detects: a behavior type that today's MOOS-IvP builds into its behavior library but
not into the helm's factory (BHV_AbortToPoint), in a helm whose pHelmIvP block names no
`ivp_behavior_dir`.

Why it matters: today's helm cannot load it ("failed to load dynamic behavior") and goes
MALCONFIG.

Example: `Behavior = BHV_AbortToPoint` with no `ivp_behavior_dir` line.

Fix: build the behavior as a shared library and name its folder with `ivp_behavior_dir = DIR` in
the pHelmIvP block (or use BHV_Waypoint with one point).""",
)

R007 = Code(
    "R007",
    Severity.ERROR,
    "behavior type no longer supported",
    """What it detects: a BHV_AvoidObstacle, BHV_AvoidObstacleV21 or BHV_AvoidObstacleX block, which
today's helm refuses ("... is no longer supported", MALCONFIG) unless it sets
`i_understand_this_behavior_is_deprecated = true`; with that flag the helm runs the old behavior,
which the ivpc runtime does not simulate.

Why it matters: the real helm does not drive (without the flag), and ivpc cannot run the mission
(with it).

Example: `Behavior = BHV_AvoidObstacle { ... buffer_dist = 5 }`.

Fix: move to BHV_AvoidObstacleV24 (its margin is `min_util_cpa_dist` to `max_util_cpa_dist`).""",
)

FLAG_POST_KINDS = frozenset(FLAG_KINDS)

# Subscribes the helm to variables a setting reads (conditions, updates, nostarve, ...).
Register = Callable[..., None]


@dataclass
class FlagPost:
    """One flag: post `var = value` (auto-typed) when its event happens and `condition` holds."""

    var: str
    value: Value
    condition: Condition | None = None


@dataclass
class Slot:
    """The engine's record of one live behavior: the generic IvPBehavior state around it."""

    kind: str
    spec: BehaviorSpec
    behavior: Behavior
    seed: str = "helm startup"
    conditions: list[Condition] = field(default_factory=list)
    flags: dict[str, list[FlagPost]] = field(default_factory=dict)
    updates_var: str | None = None
    duration: float | None = None
    duration_status: str | None = None
    duration_reset: tuple[str, str] | None = None
    duration_idle_decay: bool = True
    perpetual: bool = False
    nostarve: NoStarve | None = None
    post_mapping: dict[str, str] = field(default_factory=dict)
    state: str = ""
    state_since: float = 0.0
    clock_start: float | None = None
    paused_total: float = 0.0
    pause_start: float | None = None
    completed: bool = False
    state_ok: bool = True
    iterations: int = 0
    upd_ok: int = 0
    upd_total: int = 0
    last_update: str | None = None
    # The template name a spawned behavior's name was prefixed with (so `name=<short>` reaches it).
    spawn_prefix: str = ""
    ipf: IvPFunction | None = None
    pieces: int = 0
    started: bool = False

    @property
    def name(self) -> str:
        return self.behavior.name

    def elapsed(self, now: float) -> float:
        if self.clock_start is None:
            return 0.0
        paused = self.paused_total + (now - self.pause_start if self.pause_start is not None else 0.0)
        return now - self.clock_start - paused


@dataclass(frozen=True)
class Template:
    """A `templating = clone|spawn` block: spawned on `name=` updates to its `updates` variable."""

    kind: str
    spec: BehaviorSpec
    updates_var: str
    prefix: str
    max_spawnings: int = 0


# ------------------------------------------------------------------------------------ IvPBehavior::setParam


def set_param(slot: Slot, raw_name: str, raw_value: str, register: Register) -> str | None:
    """Apply one parameter; None if accepted, else the reason. `register` subscribes the helm to
    the variables the setting reads."""
    key = normalize_behavior_key(raw_name)
    value = raw_value.strip()
    bhv = slot.behavior
    if key in ("name", "descriptor"):
        name = parse_behavior_name(value)
        if isinstance(name, Invalid):
            return name.message
        bhv.name = name.value
        return None
    if key == "condition":
        # Only an `updates` post brings condition text at run time; the file's conditions come
        # parsed from the IR (`add_condition`).
        condition, diags = parse_behavior_condition(value)
        if condition.root is None:
            bad = next((d.message for d in diags if d.severity is Severity.ERROR), "does not parse")
            return f"bad condition: {bad}"
        return add_condition(slot, condition, register)
    general = GENERAL_SCHEMA.lookup(key)
    if general is None:
        return _set_behavior_param(slot, key, value, register)
    # The shared schema reads the general parameters as today's IvPBehavior::setParam does;
    # `typed` is the value the helm then uses.
    typed, problem = parse_behavior_param(slot.kind, key, value)
    if problem is not None:
        return problem
    param = general.name
    if param == "priority" and isinstance(typed, int | float):
        bhv.pwt = float(typed)
    elif param in FLAG_POST_KINDS:
        return add_flag(slot, param, value, register)
    elif param == "updates":
        slot.updates_var = str(typed)
        register(slot.updates_var)
    elif param == "duration":
        slot.duration = typed if isinstance(typed, float) else None
    elif param == "duration_status":
        slot.duration_status = str(typed)
    elif param == "duration_reset" and isinstance(typed, Flag):
        slot.duration_reset = (typed.var, typed.value)
        register(typed.var)
    elif param == "duration_idle_decay":
        slot.duration_idle_decay = (not slot.duration_idle_decay) if typed == "toggle" else typed is True
    elif param == "perpetual":
        slot.perpetual = typed is True
    elif param == "nostarve" and isinstance(typed, NoStarve):
        slot.nostarve = typed
        register(*typed.variables)
    elif param == "post_mapping" and isinstance(typed, tuple) and typed[0]:
        slot.post_mapping[str(typed[0])] = str(typed[1])
    return None


def _set_behavior_param(slot: Slot, key: str, value: str, register: Register) -> str | None:
    """A parameter of the behavior itself (not one of IvPBehavior's)."""
    problem = slot.behavior.set_param(key, value)
    flag_like = key.endswith(("flag", "flags")) or key in getattr(slot.behavior, "FLAG_PARAMS", ())
    if problem is None and flag_like and ("=" in value or value.lower() == "clearall"):
        # A behavior-specific flag (cycleflag, wptflag) the behavior accepted: kept, with its
        # [if] clause, for `post_flags(kind)`. A value the engine cannot read as a flag is the
        # behavior's business (it accepted it), so it is simply not kept.
        add_flag(slot, flag_key(key), value, register)
    return problem


def add_condition(slot: Slot, condition: Condition, register: Register) -> str | None:
    """One run condition, as the IR holds it (`Behavior.conditions`): the behavior runs only while
    all of them hold."""
    if condition.root is None:
        return "bad condition: it does not parse"
    slot.conditions.append(condition)
    register(*condition_vars(condition))
    return None


def add_flag(slot: Slot, kind: str, value: str, register: Register) -> str | None:
    """A flag as today's addFlagOnString reads it (the schema's reading): `clearall`, or `VAR=value`
    with an optional post tag and `[if]` clause (the text after the last `[if]`)."""
    pair = parse_helm_flag(value)
    if isinstance(pair, Invalid) and not pair.warning_only:
        return pair.message
    if pair.value is None:  # clearall
        slot.flags[kind] = []
        return None
    _, has_clause, clause = value.rpartition("[if]")
    condition: Condition | None = None
    if has_clause and clause.strip():
        condition, _diags = parse_behavior_condition(clause.strip())
        if condition.root is None:
            return "the [if] clause does not parse"
        register(*condition_vars(condition))
    flag = pair.value
    assert isinstance(flag, Flag)
    slot.flags.setdefault(kind, []).append(FlagPost(flag.var, auto_value(flag.value), condition))
    return None


# ------------------------------------------------------------------------------------ helpers


def update_short_name(pairs: tuple[tuple[str, str], ...]) -> str:
    """The `name=` value of an update, as written (the last one wins)."""
    named = [v for k, v in pairs if normalize_behavior_key(k) in ("name", "descriptor")]
    return strip_quotes(named[-1]) if named else ""


def condition_vars(condition: Condition) -> list[str]:
    return variables(condition.root) if condition.root is not None else []


def auto_value(text: str) -> Value:
    """VarDataPair "auto" typing: a number by the helm's isNumber is a double, else a string."""
    return float(text) if helm_is_number(text) and _finite(text) else text


def _finite(text: str) -> bool:
    try:
        return math.isfinite(float(text))
    except ValueError:
        return False


def flag_key(kind: str) -> str:
    """`cycleflags`, `cycle_flag` and `cycleflag` name one flag kind."""
    key = normalize_behavior_key(kind).replace("_flag", "flag")
    return key[:-1] if key.endswith("flags") else key
