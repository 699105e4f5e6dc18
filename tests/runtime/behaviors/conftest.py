"""A scripted helm for behavior tests: NAV_* and contact values set by the test, posts captured.

`FakeHelm` implements `HelmServices` with an info buffer, a clock, and the per-iteration hook
sequence of seed §7 (idle/run transitions) but none of the engine's generic machinery (no
conditions, flags, duration): a test says whether the behavior is runnable on each step. So the
tests check the behaviors' own logic, independent of the engine's progress.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

import pytest

from ivpc.runtime.behavior import Behavior, Value
from ivpc.runtime.ivpfunction import DomainVar, IvPDomain, IvPFunction

HELM_DOMAIN = IvPDomain((
    DomainVar("course", 0.0, 359.0, 360),
    DomainVar("speed", 0.0, 4.0, 21),
    DomainVar("depth", 0.0, 100.0, 101),
))


@dataclass
class Step:
    """What happened in one iteration."""

    function: IvPFunction | None
    posts: list[tuple[str, Value]]
    warnings: list[str]
    errors: list[str]
    completed: bool
    state: str
    flags: list[str]

    def values(self, var: str) -> list[Value]:
        return [v for name, v in self.posts if name == var]

    def last(self, var: str) -> Value | None:
        found = self.values(var)
        return found[-1] if found else None


@dataclass
class FakeHelm:
    time: float = 0.0
    buffer: dict[str, Value] = field(default_factory=dict)
    written: dict[str, float] = field(default_factory=dict)
    fresh: dict[str, list[Value]] = field(default_factory=dict)
    posts: list[tuple[str, Value]] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    errors: list[str] = field(default_factory=list)
    completions: int = 0
    flag_posts: list[str] = field(default_factory=list)
    registered: set[str] = field(default_factory=set)
    was_running: bool | None = None
    started: bool = False

    # --- HelmServices ---------------------------------------------------------------------------
    def now(self) -> float:
        return self.time

    def buffer_double(self, var: str) -> float | None:
        value = self.buffer.get(var)
        return float(value) if isinstance(value, int | float) else None

    def buffer_string(self, var: str) -> str | None:
        value = self.buffer.get(var)
        return value if isinstance(value, str) else None

    def buffer_time_since(self, var: str) -> float | None:
        return None if var not in self.written else self.time - self.written[var]

    def buffer_all(self, var: str) -> list[Value]:
        return list(self.fresh.get(var, []))

    def behavior_post(self, behavior: Behavior, var: str, value: Value, key: str, repeatable: bool) -> None:
        self.posts.append((var, value))

    def behavior_warning(self, behavior: Behavior, message: str) -> None:
        self.warnings.append(message)

    def behavior_error(self, behavior: Behavior, message: str) -> None:
        self.errors.append(message)

    def behavior_complete(self, behavior: Behavior) -> None:
        self.completions += 1

    def behavior_post_flags(self, behavior: Behavior, kind: str, repeatable: bool = False) -> None:
        self.flag_posts.append(kind)

    def register_info_vars(self, behavior: Behavior, names: tuple[str, ...]) -> None:
        self.registered.update(names)

    # --- scripting ------------------------------------------------------------------------------
    def set(self, **variables: Value) -> None:
        for var, value in variables.items():
            self.buffer[var] = value
            self.written[var] = self.time
            self.fresh.setdefault(var, []).append(value)

    def nav(self, x: float, y: float, heading: float = 0.0, speed: float = 0.0, depth: float = 0.0) -> None:
        self.set(NAV_X=x, NAV_Y=y, NAV_HEADING=heading, NAV_SPEED=speed, NAV_DEPTH=depth)

    def contact(self, name: str, x: float, y: float, heading: float = 0.0, speed: float = 0.0) -> None:
        prefix = name.upper() + "_NAV_"
        self.set(**{prefix + "X": x, prefix + "Y": y, prefix + "HEADING": heading, prefix + "SPEED": speed,
                    prefix + "UTC": self.time})

    def step(self, behavior: Behavior, *, runnable: bool = True, dt: float = 1.0) -> Step:
        """One helm iteration: hooks as seed §7, then the clock advances by `dt`."""
        mark = (len(self.posts), len(self.warnings), len(self.errors), self.completions, len(self.flag_posts))
        if not self.started:
            behavior.on_helm_start()
            self.started = True
        function = None
        behavior.on_every_state("running" if runnable else "idle")
        if runnable:
            if self.was_running is not True:
                behavior.on_idle_to_run_state()
            function = behavior.on_run_state()
            state = "active" if function is not None else "running"
        else:
            if self.was_running is True:
                behavior.on_run_to_idle_state()
            behavior.on_idle_state()
            state = "idle"
        self.was_running = runnable
        self.fresh = {}
        self.time += dt
        return Step(function, self.posts[mark[0]:], self.warnings[mark[1]:], self.errors[mark[2]:],
                    self.completions > mark[3], state, self.flag_posts[mark[4]:])


Factory = Callable[..., tuple[Behavior, FakeHelm]]


def configure(behavior: Behavior, params: Iterable[tuple[str, str]] | dict[str, str]) -> None:
    pairs = params.items() if isinstance(params, dict) else params
    for name, value in pairs:
        problem = behavior.set_param(name.lower(), value)
        assert problem is None, f"{name} = {value}: {problem}"
    assert behavior.check_params() is None


@pytest.fixture
def make() -> Factory:
    """make(BehaviorClass, {"param": "value"}, name=..., domain=...) -> (behavior, helm)."""

    def factory(cls: type[Behavior], params: Iterable[tuple[str, str]] | dict[str, str] = (), *,
                name: str = "bhv", domain: IvPDomain = HELM_DOMAIN, pwt: float = 100.0) -> tuple[Behavior, FakeHelm]:
        helm = FakeHelm()
        sub = domain.sub(cls.DOMAIN_NEEDS) if cls.DOMAIN_NEEDS else domain
        assert sub is not None
        behavior = cls(helm, sub)
        behavior.name = name
        behavior.pwt = pwt
        configure(behavior, params)
        return behavior, helm

    return factory


def best_point(function: IvPFunction) -> dict[str, float]:
    """The native values of the grid point with the highest utility (first one on ties)."""
    import numpy as np

    from ivpc.runtime.coupler import evaluate_on_grid

    grid, _ = evaluate_on_grid(function)
    index = np.unravel_index(int(np.nanargmax(grid)), grid.shape)
    return {var.name: var.value(int(i)) for var, i in zip(function.domain.vars, index, strict=True)}


def utility(function: IvPFunction, **native: float) -> float:
    """The function's value at the grid point nearest to the given native values."""
    point = tuple(var.index_of(native[var.name]) for var in function.domain.vars)
    value = function.value_at(point)
    assert value is not None, f"{native} is not covered"
    return value


@pytest.fixture
def best() -> Callable[[IvPFunction], dict[str, float]]:
    return best_point


@pytest.fixture
def util() -> Callable[..., float]:
    return utility
