"""What every simulated app is built from: its codes, its problems as values, its base class and
the reader of its block.

* `SimApp` is a `MoosApp` that keeps the non-fatal problems of its block in `config_problems`.
* `ConfigProblem` is one problem as a value, never an exception: `(param, message, code, hint)`;
  `problem.diagnostic(block)` turns it into an R1xx diagnostic pointing at the parameter's value
  in the original file.
* `AppFactory` is what an app module exports for the registry (`ivpc.runtime.apps`): called as
  `factory(block, community, rng, origin=...)`, it returns the app, or the list of problems that
  stop it when the real app would refuse to start.

Parameter reading follows today's apps (shared/notes/upstream-parsing.md §2.3-§2.4): names are
case-insensitive, values arrive whitespace-stripped; when a scalar parameter is repeated, the
forward-iterating majority (uSimMarine, pMarinePID, pNodeReporter, pBasicContactMgr) ends up
with the *first* line of the file and uTimerScript with the *last*.
"""

from __future__ import annotations

import random
from typing import NamedTuple, Protocol

from ivpc.diagnostics import Code, Diagnostic, Severity
from ivpc.geometry import GeoOrigin
from ivpc.ir.models import Param, ProcessConfig
from ivpc.ir.values import Invalid
from ivpc.runtime.moosdb import MoosApp
from ivpc.schemas import ParamSpec, Problem, Schema

# ------------------------------------------------------------------------------------ codes

R100 = Code(
    "R100",
    Severity.WARNING,
    "app parameter value not usable",
    """What it detects: a parameter of a simulated app (uSimMarine, pMarinePID, pNodeReporter,
uTimerScript, pBasicContactMgr) whose value the app cannot read, for example a number that is
not a number or a boolean that is neither true nor false.

Why it matters: today's apps report an unhandled configuration line and run with the default,
so the mission runs with a value you did not write.

Example: `START_HEADING = south` in the uSimMarine block.

Fix: write the value in the form the message names (a number, true/false, ...).""",
)
R101 = Code(
    "R101",
    Severity.ERROR,
    "app cannot start: mandatory parameter missing",
    """What it detects: an app configuration that today's app refuses to start with, for example a
pMarinePID block without its yaw or speed gains, or DEPTH_CONTROL on without the depth gains.

Why it matters: the app does not start, so nothing drives the vehicle (no rudder, no thrust).

Example: a pMarinePID block with `SPEED_PID_KP` but no `YAW_PID_KP`.

Fix: add the parameters the message lists.""",
)
R102 = Code(
    "R102",
    Severity.WARNING,
    "app entry dropped",
    """What it detects: one entry of a list-valued app parameter that does not parse and is left
out: a uTimerScript `EVENT`, `RAND_VAR` or `CONDITION`, or a pBasicContactMgr `ALERT`.

Why it matters: the entry has no effect at run time; a dropped event is never posted and a
dropped condition never holds the script back.

Example: `EVENT = var=DEPLOY, val=true` (no `time=`).

Fix: correct the entry as the message says.""",
)


R103 = Code(
    "R103",
    Severity.INFO,
    "app launched without a configuration block",
    """What it detects: an ANTLER `Run` line for a simulated app with no `ProcessConfig` block of
its MOOS name.

Why it matters: today's app starts with its defaults (uSimMarine publishes under USM_, not NAV_;
pMarinePID refuses to start without gains), which is rarely what the mission means.

Example: `Run = uSimMarine @ NewConsole = false ~ sim_alpha` with only `ProcessConfig = uSimMarine`.

Fix: add the block, named as the `~` alias if the Run line has one.""",
)
R104 = Code(
    "R104",
    Severity.ERROR,
    "app exits on its configuration",
    """What it detects: a configuration line that makes today's app stop at start-up, for example a
pEchoVar `echo` line that is not `SOURCE -> DEST`.

Why it matters: the app does not run, so nothing it would post (the echoed variables) reaches the
mission.

Example: `echo = NAV_X NAV_XPOS` (no arrow) in the pEchoVar block.

Fix: write the line in the form the message names.""",
)


class ConfigProblem(NamedTuple):
    """One configuration problem of an app, as a value: where, what, which code, how to fix."""

    param: Param | None
    message: str
    code: Code = R100
    hint: str | None = None

    def diagnostic(self, block: ProcessConfig | None = None) -> Diagnostic:
        span = self.param.value_span if self.param is not None else (block.span if block is not None else None)
        app = f"{block.app}: " if block is not None else ""
        return self.code(f"{app}{self.message}", span, hint=self.hint)


# ------------------------------------------------------------------------------------ base


class SimApp(MoosApp):
    """A simulated app built from a ProcessConfig; keeps the non-fatal problems of its block."""

    def __init__(self, name: str, app_tick: float = 4.0) -> None:
        super().__init__(name, app_tick)
        self.config_problems: list[ConfigProblem] = []


# ------------------------------------------------------------------------------------ reading


class ConfigReader:
    """One app's block as its schema reads it (`Schema.read`), collecting problems as values.

    Every value, and its default, comes from the schema (`ivpc.schemas.apps`): `number`,
    `flag` and `text` return the value the app uses (the winning line's, else the schema's
    default). A winning line the schema cannot read becomes an R100 problem saying what the app
    uses instead.
    """

    def __init__(self, block: ProcessConfig, schema: Schema) -> None:
        self.block = block
        self.schema = schema
        self.reading = schema.read(block.params)
        self.problems: list[ConfigProblem] = []
        self._reported: set[int] = set()
        self._by_line: dict[int, Problem] = {}
        for found in self.reading.problems:
            if found.line is not None and found.spec is not None:
                self._by_line.setdefault(id(found.line), found)

    def _spec(self, name: str) -> ParamSpec:
        spec = self.schema.lookup(name)
        if spec is None:
            raise KeyError(f"{self.schema.name} has no parameter {name} in its schema")
        return spec

    def param(self, name: str) -> Param | None:
        """The line the app uses for `name` (any of its spellings), or None."""
        spec = self._spec(name)
        line = self.reading.line(spec.name, spec.winner or self.schema.winner)
        return line if isinstance(line, Param) else None

    def all(self, name: str) -> list[Param]:
        """Every line of `name` (any of its spellings) that the app receives, in file order."""
        return [p for p in self.reading.lines.get(self._spec(name).name, []) if isinstance(p, Param)]

    def each(self, name: str) -> list[tuple[Param, object | None, Problem | None]]:
        """Every line of a repeatable parameter with its typed value (None when it does not read)
        and its problem, in file order."""
        return [(line, value, self._by_line.get(id(line))) for line, value in self.reading.each(self._spec(name).name)
                if isinstance(line, Param)]

    def problem(self, param: Param | None, message: str, *, code: Code = R100, hint: str | None = None) -> None:
        self.problems.append(ConfigProblem(param, message, code, hint))

    def value(self, name: str) -> object:
        """The value the app uses: the winning line's, else the schema's default (None if none)."""
        spec = self._spec(name)
        line = self.param(name)
        if line is not None and id(line) not in self._reported:
            self._reported.add(id(line))
            found = self._by_line.get(id(line))
            if found is not None and not found.warning_only:
                used = f"the default {spec.default} is used" if spec.default is not None else "it is ignored"
                self.problem(line, f"`{line.name} = {line.value}`: {found.message}; {used}", hint=found.hint)
            elif found is not None and found.value is None:
                # Read differently from what it says, and the message says how (a clipped number
                # or a boolean read as false is used as such, silently, as the app does).
                self.problem(line, f"`{line.name} = {line.value}`: {found.message}", hint=found.hint)
        value = self.reading.values.get(spec.name)
        if value is None and spec.default is not None:
            default = spec.kind.parse(spec.default)  # the winning line did not read: the app keeps it
            value = None if isinstance(default, Invalid) else default.value
        return value

    def number(self, name: str) -> float:
        value = self.value(name)
        return float(value) if isinstance(value, int | float) and not isinstance(value, bool) else 0.0

    def flag(self, name: str) -> bool:
        return self.value(name) is True

    def text(self, name: str) -> str:
        value = self.value(name)
        return value if isinstance(value, str) else ""

    def app_tick(self) -> float:
        """`AppTick` (GetConfigurationParam: the first line in the file wins)."""
        return self.number("AppTick")


def format_value(value: float) -> str:
    """A double as today's apps print it in macros: integral values without decimals."""
    if value == int(value) and abs(value) < 1e15:
        return str(int(value))
    return f"{value:.6f}".rstrip("0").rstrip(".")


class AppFactory(Protocol):
    """Builds one app from its block: the app, or the problems that stop it from starting."""

    def __call__(self, block: ProcessConfig, community: str, rng: random.Random, /, *,
                 origin: GeoOrigin | None = None) -> MoosApp | list[ConfigProblem]: ...
