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

import math
import random
from typing import NamedTuple, Protocol

from ivpc.diagnostics import Code, Diagnostic, Severity
from ivpc.geometry import GeoOrigin
from ivpc.ir.models import Param, ProcessConfig
from ivpc.ir.values import Invalid, is_number, parse_bool, strip_quotes
from ivpc.runtime.moosdb import MoosApp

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
    """Reads one app's block the way today's apps do, collecting problems instead of raising.

    `last_line_wins` is True for the apps that iterate the block in file order (uTimerScript),
    whose scalar setters end with the last line; the others end with the first line.
    """

    def __init__(self, block: ProcessConfig, *, last_line_wins: bool = False) -> None:
        self.block = block
        self.last_line_wins = last_line_wins
        self.problems: list[ConfigProblem] = []

    def param(self, *names: str) -> Param | None:
        """The effective line among every spelling in `names` (aliases), or None."""
        keys = {n.lower() for n in names}
        found = [p for p in self.block.params if p.key in keys and p.value != ""]
        if not found:
            return None
        return found[-1] if self.last_line_wins else found[0]

    def all(self, *names: str) -> list[Param]:
        """Every line with one of these names, in file order."""
        keys = {n.lower() for n in names}
        return [p for p in self.block.params if p.key in keys]

    def problem(self, param: Param | None, message: str, *, code: Code = R100, hint: str | None = None) -> None:
        self.problems.append(ConfigProblem(param, message, code, hint))

    def number(self, *names: str, default: float, low: float | None = None, high: float | None = None,
               clip: bool = False) -> float:
        """A number; out of `[low, high]` it is clipped (`clip`) or rejected (default kept)."""
        p = self.param(*names)
        if p is None:
            return default
        raw = strip_quotes(p.value)
        if not is_number(raw) or not math.isfinite(float(raw)):
            self.problem(p, f"`{p.name} = {p.value}`: not a number; the default {default:g} is used",
                         hint=f"write a number, e.g. `{p.name} = {default:g}`")
            return default
        value = float(raw)
        if (low is not None and value < low) or (high is not None and value > high):
            bounds = f"[{'-inf' if low is None else f'{low:g}'}, {'inf' if high is None else f'{high:g}'}]"
            if clip:
                return min(max(value, low if low is not None else value), high if high is not None else value)
            self.problem(p, f"`{p.name} = {p.value}`: outside {bounds}; the default {default:g} is used",
                         hint=f"give a value in {bounds}")
            return default
        return value

    def flag(self, *names: str, default: bool) -> bool:
        p = self.param(*names)
        if p is None:
            return default
        parsed = parse_bool(p.value)
        if isinstance(parsed, Invalid):
            self.problem(p, f"`{p.name} = {p.value}`: {parsed.message}; the default {str(default).lower()} is used",
                         hint=parsed.hint)
            return default
        return parsed.value

    def text(self, *names: str, default: str) -> str:
        p = self.param(*names)
        return default if p is None else p.value

    def app_tick(self, default: float = 4.0) -> float:
        """`AppTick` (GetConfigurationParam: the first line in the file wins)."""
        found = [p for p in self.block.params if p.key == "apptick" and p.value != ""]
        if not found:
            return default
        raw = strip_quotes(found[0].value)
        if not is_number(raw) or float(raw) < 0:
            self.problem(found[0], f"`AppTick = {found[0].value}`: not a non-negative number; {default:g} Hz is used",
                         hint="write e.g. `AppTick = 4`")
            return default
        return float(raw)


def parse_range(text: str) -> tuple[float, float] | None:
    """`v` or `lo:hi` (lo <= hi), as uTimerScript times, delays and warps are written."""
    raw = strip_quotes(text)
    parts = raw.split(":")
    if len(parts) > 2 or not all(is_number(p) for p in parts):
        return None
    low, high = float(parts[0]), float(parts[-1])
    if not (math.isfinite(low) and math.isfinite(high)) or low > high:
        return None
    return low, high


def split_outside_quotes(text: str, sep: str = ",") -> list[str]:
    """Split at `sep` except inside double quotes (MOOS strings quote values with commas)."""
    if len(sep) == 1 and '"' not in text:
        return text.split(sep)  # nothing quoted (the usual case): the same parts, without the walk
    parts: list[str] = []
    current: list[str] = []
    quoted = False
    for ch in text:
        if ch == '"':
            quoted = not quoted
        if ch == sep and not quoted:
            parts.append("".join(current))
            current = []
        else:
            current.append(ch)
    parts.append("".join(current))
    return parts


def key_values(text: str) -> dict[str, str]:
    """`a=1, b="x,y"` -> {"a": "1", "b": "\"x,y\""}, keys lower-cased, first `=` splits."""
    fields: dict[str, str] = {}
    for part in split_outside_quotes(text):
        key, eq, value = part.partition("=")
        if eq:
            fields[key.strip().lower()] = value.strip()
    return fields


def format_value(value: float) -> str:
    """A double as today's apps print it in macros: integral values without decimals."""
    if value == int(value) and abs(value) < 1e15:
        return str(int(value))
    return f"{value:.6f}".rstrip("0").rstrip(".")


class AppFactory(Protocol):
    """Builds one app from its block: the app, or the problems that stop it from starting."""

    def __call__(self, block: ProcessConfig, community: str, rng: random.Random, /, *,
                 origin: GeoOrigin | None = None) -> MoosApp | list[ConfigProblem]: ...
