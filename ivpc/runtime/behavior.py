"""The runtime behavior base class and the services the helm engine gives every behavior.

This is the fixed contract between the helm engine (`ivpc.runtime.helm`) and the behaviors
(`ivpc.runtime.behaviors`). A behavior implements only its own parameters and hooks; the engine
handles the generic IvPBehavior parameters (name, pwt, condition, flags, updates, duration,
perpetual, nostarve, templating, post_mapping) and all run-state bookkeeping
(shared/notes/seed-behaviors.md §1-§8, upstream-runtime.md §5.2).

Hooks follow the seed's per-iteration sequence (seed-behaviors.md §1.2): `on_idle_state` while
idle, `on_idle_to_run_state` / `on_run_to_idle_state` on transitions, `on_run_state` while running
(returning the objective function makes the behavior active), `on_complete_state` once complete.

Services (`now`, `get_double`, `post`, ...) delegate to the `HelmServices` object the engine passes
to the constructor; a behavior never touches the MOOSDB. Posts are queued and published by the
helm at the end of the iteration, through the behavior's `post_mapping` and the duplication filter.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, Protocol

from ivpc.runtime.ivpfunction import IvPDomain, IvPFunction

Value = str | float


@dataclass(frozen=True)
class Pose:
    """Ownship from the info buffer's NAV_* variables. A variable never received reads as 0.0 and
    is named in `missing`, so a behavior can warn "No ownship X/Y info" as today's behaviors do."""

    x: float = 0.0
    y: float = 0.0
    heading: float = 0.0
    speed: float = 0.0
    depth: float = 0.0
    missing: tuple[str, ...] = ()

    @property
    def has_position(self) -> bool:
        return "NAV_X" not in self.missing and "NAV_Y" not in self.missing


@dataclass(frozen=True)
class ContactState:
    """A contact from the info buffer (`<NAME>_NAV_X`, ..., NAME upper-cased as the helm does).
    `contact()` returns one only when X and Y are known; other fields never received read 0.0 and
    are named in `missing`. `utc` is the report time `<NAME>_NAV_UTC` (0.0 if never received)."""

    name: str
    x: float
    y: float
    speed: float = 0.0
    heading: float = 0.0
    depth: float = 0.0
    utc: float = 0.0
    missing: tuple[str, ...] = ()


class HelmServices(Protocol):
    """What the helm engine provides to behaviors. Implemented by `ivpc.runtime.helm`; tests may
    implement it with a small fake."""

    def now(self) -> float: ...

    def buffer_double(self, var: str) -> float | None: ...

    def buffer_string(self, var: str) -> str | None: ...

    def buffer_time_since(self, var: str) -> float | None: ...

    def buffer_all(self, var: str) -> list[Value]: ...

    def behavior_post(self, behavior: Behavior, var: str, value: Value, key: str, repeatable: bool) -> None: ...

    def behavior_warning(self, behavior: Behavior, message: str) -> None: ...

    def behavior_error(self, behavior: Behavior, message: str) -> None: ...

    def behavior_complete(self, behavior: Behavior) -> None: ...

    def behavior_post_flags(self, behavior: Behavior, kind: str, repeatable: bool = False) -> None: ...

    def register_info_vars(self, behavior: Behavior, names: tuple[str, ...]) -> None: ...


class Behavior:
    """Base class of every runtime behavior (the helm's IvPBehavior, minus what the engine owns).

    Subclasses set `KIND` (the registry key, case-sensitive like the helm: "BHV_Waypoint") and
    `DOMAIN_NEEDS` (the decision variables its functions range over; the engine checks they are in
    the helm domain and gives the behavior the sub-domain, seed-behaviors.md §1.2 step 3d; `()`
    keeps the full helm domain) and, when its functions carry their own weight,
    `WEIGHTS_ITS_FUNCTION`.
    """

    KIND: ClassVar[str] = ""
    DOMAIN_NEEDS: ClassVar[tuple[str, ...]] = ()
    # Whether a new instance is perpetual before its configuration says (today's LegRun is).
    DEFAULT_PERPETUAL: ClassVar[bool] = False
    # Behavior-specific flag parameters whose names do not end in `flag` (ZigZag's `portflagx`):
    # the engine keeps their `VAR=value` lines for `post_flags(kind)` like the `...flag` ones.
    FLAG_PARAMS: ClassVar[frozenset[str]] = frozenset()
    # True when the behavior weights its own function (today's ipf->setPWT, e.g. priority x
    # relevance): the engine keeps that weight instead of setting the priority.
    WEIGHTS_ITS_FUNCTION: ClassVar[bool] = False

    def __init__(self, helm: HelmServices, domain: IvPDomain) -> None:
        self.helm = helm
        self.domain = domain
        self.name: str = ""
        # The helm's default priority weight (seed-behaviors.md §2); behaviors may change it.
        self.pwt: float = 100.0
        # Made from a `templating = spawn|clone` template by an update (set by the engine before
        # any parameter is applied), not configured in the .bhv file.
        self.spawned: bool = False
        # The block's `templating` (disallow, spawn, clone) and `updates` variable ("" if none), set
        # by the engine once the configuration is applied (today's isDynamicallySpawnable and
        # m_update_var).
        self.templating: str = "disallow"
        self.updates_var: str = ""

    # --- configuration -------------------------------------------------------------------------

    def set_param(self, name: str, value: str) -> str | None:
        """Apply one behavior-specific parameter (name lower-cased, one leading `_` dropped).
        Return None if accepted, else the error message. The base class knows none."""
        return f"unknown parameter '{name}' for {self.KIND or type(self).__name__}"

    def check_params(self) -> str | None:
        """A collective check after all parameters are set (None = fine)."""
        return None

    def info_vars(self) -> tuple[str, ...]:
        """Extra variables the behavior reads from the info buffer (subscribed by the helm)."""
        return ()

    def on_set_param_complete(self) -> None:
        """Called after the configuration is applied: at helm start, after a spawn's parameters and
        after every `updates` post that changed a parameter (today's onSetParamComplete)."""

    # --- per-iteration hooks (seed §7) ---------------------------------------------------------

    def on_helm_start(self) -> None:
        """Called once, on the helm's first iteration with this behavior."""

    def on_every_state(self, state: str) -> None:
        """Called on every iteration before the state's own hook, with the state the behavior is
        in this iteration ("idle", "running" or "complete"; today's onEveryState)."""

    def on_idle_state(self) -> None:
        """Called on every iteration spent idle."""

    def on_complete_state(self) -> None:
        """Called once when the behavior has become complete."""

    def on_idle_to_run_state(self) -> None:
        """Called on the first running iteration after idle (or the very first running one)."""

    def on_run_to_idle_state(self) -> None:
        """Called on the first idle iteration after running."""

    def on_run_state(self) -> IvPFunction | None:
        """Called on every running iteration; return the objective function or None."""
        return None

    # --- services ------------------------------------------------------------------------------

    def now(self) -> float:
        """Helm time: simulated seconds since the helm started, the same for every behavior."""
        return self.helm.now()

    def helm_iteration(self) -> int:
        """The helm's iteration counter (today's m_helm_iter); 0 from a services object without one."""
        counter = getattr(self.helm, "iteration", 0)
        return counter if isinstance(counter, int) else 0

    def vehicle_name(self) -> str:
        """The vehicle's name: the helm's community (today's `m_us_name`); "" when it has none.
        A services object without `community_name` (a test fake) gives ""."""
        community = getattr(self.helm, "community_name", None)
        return str(community()) if callable(community) else ""

    def get_double(self, var: str) -> float | None:
        """The latest double value of `var`, or None if it has none."""
        return self.helm.buffer_double(var)

    def get_string(self, var: str) -> str | None:
        """The latest string value of `var`, or None if it has none."""
        return self.helm.buffer_string(var)

    def time_since(self, var: str) -> float | None:
        """Seconds since `var` was last updated (0 when in this iteration's mail), None if never."""
        return self.helm.buffer_time_since(var)

    def get_all(self, var: str) -> list[Value]:
        """Every value `var` received since the last iteration, oldest first (empty if none)."""
        return self.helm.buffer_all(var)

    def post(self, var: str, value: Value, key: str = "", repeatable: bool = False) -> None:
        """Queue a post for the end of the iteration. The duplication filter drops it when the
        value equals the last one posted under (behavior, var, key), unless `repeatable`."""
        self.helm.behavior_post(self, var, value, key, repeatable)

    def post_bool(self, var: str, flag: bool, key: str = "") -> None:
        """Post the string "true" or "false" (postBoolMessage)."""
        self.post(var, "true" if flag else "false", key)

    def post_int(self, var: str, value: float, key: str = "") -> None:
        """Post a double rounded to the nearest integer first (postIntMessage)."""
        # Round half away from zero, as C's rounding of the helm does, not Python's banker's rule.
        rounded = float(int(value + 0.5)) if value >= 0 else -float(int(-value + 0.5))
        self.post(var, rounded, key)

    def warn(self, message: str) -> None:
        """Post BHV_WARNING (never filtered)."""
        self.helm.behavior_warning(self, message)

    def error(self, message: str) -> None:
        """Post BHV_ERROR; the helm halts and posts all-stop (BehaviorError) this iteration."""
        self.helm.behavior_error(self, message)

    def set_complete(self) -> None:
        """Declare completion: the engine posts endflags and, unless perpetual, retires the
        behavior after this iteration."""
        self.helm.behavior_complete(self)

    def post_flags(self, kind: str, repeatable: bool = False) -> None:
        """Post the flags of a behavior-specific kind configured on this behavior (e.g.
        "cycleflags", "wptflags"); the engine stores every `<kind> = VAR=value` line it did not
        recognise as generic when the behavior accepted it. As today's IvPBehavior::postFlags, they
        go through the helm's duplication filter (a flag whose value did not change since this
        behavior last posted it is not posted again) unless `repeatable` (Waypoint's cycleflags,
        LegRun's leg and turn flags)."""
        self.helm.behavior_post_flags(self, kind, repeatable)

    def add_info_vars(self, *names: str) -> None:
        """Register more variables to read at any time (registered at the end of the iteration)."""
        self.helm.register_info_vars(self, names)

    @property
    def perpetual(self) -> bool:
        """Whether the behavior survives completion (`perpetual`); a services object without the
        engine's bookkeeping (a test fake) answers the class default."""
        ask = getattr(self.helm, "behavior_perpetual", None)
        return bool(ask(self)) if callable(ask) else self.DEFAULT_PERPETUAL

    def make_perpetual(self) -> None:
        """Make the behavior perpetual (as `repeat` > 0 does in today's LegRun)."""
        tell = getattr(self.helm, "behavior_set_perpetual", None)
        if callable(tell):
            tell(self)

    def contact(self, name: str) -> ContactState | None:
        """The contact's latest report from `<NAME>_NAV_*`, or None if X or Y is unknown."""
        prefix = name.upper() + "_NAV_"
        x = self.get_double(prefix + "X")
        y = self.get_double(prefix + "Y")
        if x is None or y is None:
            return None
        fields: dict[str, float] = {}
        missing: list[str] = []
        for field_name in ("speed", "heading", "depth", "utc"):
            var = prefix + field_name.upper()
            got = self.get_double(var)
            if got is None:
                missing.append(var)
            fields[field_name] = 0.0 if got is None else got
        return ContactState(name=name, x=x, y=y, missing=tuple(missing), **fields)

    def ownship(self) -> Pose:
        """Ownship pose from NAV_X, NAV_Y, NAV_HEADING, NAV_SPEED, NAV_DEPTH."""
        fields: dict[str, float] = {}
        missing: list[str] = []
        for field_name in ("x", "y", "heading", "speed", "depth"):
            var = "NAV_" + field_name.upper()
            got = self.get_double(var)
            if got is None:
                missing.append(var)
            fields[field_name] = 0.0 if got is None else got
        return Pose(missing=tuple(missing), **fields)
