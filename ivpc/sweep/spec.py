"""The sweep file (`sweep.toml`) and the `--vary` command line, read into one `SweepSpec`.

A sweep file (every key but `mission` optional; docs/sweep.md has the full schema):

    mission = "alpha.moos"            # or a list of .moos files, one per community
    seed = 7                          # the master seed: every run's seed derives from it
    repeats = 3                       # runs per design point
    defines = { VNAME = "henry" }     # fixed nsplug macros

    [run]
    duration = 600                    # or `until = "RETURN = true"`, `limit = 3600`
    wall_limit = 300                  # seconds of real time before a run is recorded as failed

    [design]
    kind = "grid"                     # grid | random | lhs | sobol | halton
    samples = 16                      # points of a random / lhs / sobol / halton design

    [factors]
    "waypt_survey.speed" = [1.5, 2.0, 2.5]                  # a list
    "uSimMarine.start_heading" = { range = [0, 270], step = 90 }
    "uSimMarine.start_x" = { uniform = [-20, 20] }
    "pMarinePID.speed_factor" = { normal = [20, 2], low = 15, high = 25 }
    "-D:VTYPE" = { choice = ["kayak", "uuv"] }             # an nsplug macro
    "poke:30:RETURN" = ["true", "false"]                    # a poke at t=30 s

    [metrics]
    collision_range = 2.0
    near_miss_range = 10.0
    variables = ["max:NAV_SPEED", "last:alpha/WPT_INDEX"]
    conditions = { returned = "RETURN = true" }

    [requirements]                    # Signal Temporal Logic (ivpc.sweep.requirements)
    safe = "always (min_range >= 10)"

Problems are `SweepError`s with the file's line and column (TOML's own position for a syntax
error; the key's line for a value the schema refuses).
"""

from __future__ import annotations

import math
import os
import re
import tomllib
from dataclasses import dataclass, field
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from ivpc.runtime.runner import community_and_var

Value = float | str
DesignKind = Literal["grid", "random", "lhs", "sobol", "halton"]
STATS = ("last", "min", "max", "mean")


@dataclass(frozen=True)
class SweepError:
    """One problem of a sweep: where (file:line:col, or the command line), what, how to fix it."""

    file: str
    line: int
    col: int
    message: str
    hint: str = ""

    def __str__(self) -> str:
        hint = f"; {self.hint}" if self.hint else ""
        where = f"{self.file}:{self.line}:{self.col}: " if self.file else ""
        return f"{where}{self.message}{hint}"


# ------------------------------------------------------------------------------------ factor values


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class FactorValues(_Strict):
    """The values of one factor: exactly one of `values` (a list), `range` (low, high with a
    `step` or a number of `points`), `uniform` (low, high), `normal` (mean, std, optionally
    truncated to `low`/`high`) or `choice` (a list drawn at random)."""

    values: list[Value] | None = None
    range: tuple[float, float] | None = None
    step: Annotated[float, Field(gt=0)] | None = None
    points: Annotated[int, Field(ge=2)] | None = None
    uniform: tuple[float, float] | None = None
    normal: tuple[float, Annotated[float, Field(gt=0)]] | None = None
    low: float | None = None
    high: float | None = None
    choice: list[Value] | None = None

    @model_validator(mode="after")
    def _one_kind(self) -> FactorValues:
        kinds = [k for k in ("values", "range", "uniform", "normal", "choice") if getattr(self, k) is not None]
        if len(kinds) != 1:
            raise ValueError("give exactly one of values, range, uniform, normal, choice"
                             + (f" (found {', '.join(kinds)})" if kinds else ""))
        kind = kinds[0]
        if kind in ("values", "choice") and not getattr(self, kind):
            raise ValueError(f"`{kind}` needs at least one value")
        if kind == "range":
            assert self.range is not None
            if not self.range[0] < self.range[1]:
                raise ValueError("a range is [low, high] with low < high")
            if (self.step is None) == (self.points is None):
                raise ValueError("a range needs a `step` or a number of `points` (not both)")
        elif self.step is not None or self.points is not None:
            raise ValueError("`step` and `points` belong to a range")
        if kind == "uniform":
            assert self.uniform is not None
            if not self.uniform[0] < self.uniform[1]:
                raise ValueError("uniform is [low, high] with low < high")
        if (self.low is not None or self.high is not None) and kind != "normal":
            raise ValueError("`low` and `high` bound a normal distribution")
        if self.low is not None and self.high is not None and not self.low < self.high:
            raise ValueError("`low` must be below `high`")
        for number in (*(self.range or ()), *(self.uniform or ()), *(self.normal or ()),
                       *(x for x in (self.low, self.high, self.step) if x is not None)):
            if not math.isfinite(number):
                raise ValueError("bounds must be finite numbers")
        return self

    @property
    def kind(self) -> str:
        return next(k for k in ("values", "range", "uniform", "normal", "choice") if getattr(self, k) is not None)

    def levels(self) -> list[Value] | None:
        """The discrete values (a list, a stepped range, a choice); None for a continuous one."""
        if self.values is not None:
            return list(self.values)
        if self.choice is not None:
            return list(self.choice)
        if self.range is not None:
            low, high = self.range
            if self.points is not None:
                return [low + (high - low) * i / (self.points - 1) for i in range(self.points)]
            assert self.step is not None
            count = int(math.floor((high - low) / self.step + 1e-9)) + 1
            return [_clean(low + i * self.step) for i in range(count)]
        return None

    def bounds(self) -> tuple[float, float] | None:
        """The smallest and largest value a continuous distribution can give (None: unbounded)."""
        if self.uniform is not None:
            return self.uniform
        if self.normal is not None:
            mean, std = self.normal
            return (self.low if self.low is not None else mean - 4 * std,
                    self.high if self.high is not None else mean + 4 * std)
        return None


def _clean(x: float) -> float:
    """A stepped value without the float noise of repeated addition (0.1*3 -> 0.3)."""
    return float(f"{x:.12g}")


# ------------------------------------------------------------------------------------ the sweep file


class RunSection(_Strict):
    duration: Annotated[float, Field(gt=0)] | None = None
    until: str | None = None
    limit: Annotated[float, Field(gt=0)] = 3600.0
    deploy: bool = True
    pokes: list[str] = []
    wall_limit: Annotated[float, Field(gt=0)] = 600.0


class DesignSection(_Strict):
    kind: DesignKind = "grid"
    samples: Annotated[int, Field(ge=1)] | None = None


class MetricsSection(_Strict):
    collision_range: Annotated[float, Field(ge=0)] = 2.0
    near_miss_range: Annotated[float, Field(ge=0)] = 10.0
    variables: list[str] = []
    conditions: dict[str, str] = {}


class SweepFile(_Strict):
    mission: str | list[str]
    seed: Annotated[int, Field(ge=0)] = 0
    repeats: Annotated[int, Field(ge=1)] = 1
    defines: dict[str, str] = {}
    run: RunSection = RunSection()
    design: DesignSection = DesignSection()
    factors: dict[str, list[Value] | FactorValues] = {}
    metrics: MetricsSection = MetricsSection()
    requirements: dict[str, str] = {}


# ------------------------------------------------------------------------------------ the spec


@dataclass(frozen=True)
class UserMetric:
    """`stat:VAR` or `stat:COMMUNITY/VAR`: the last/min/max/mean (time-weighted) of a variable."""

    stat: str
    var: str
    community: str | None = None

    @property
    def column(self) -> str:
        where = f"{self.community}/" if self.community else ""
        return f"{self.stat}:{where}{self.var}"


@dataclass(frozen=True)
class FactorSpec:
    name: str
    values: FactorValues
    where: SweepError  # the position of its key (message unused), for later problems


@dataclass
class SweepSpec:
    """Everything a sweep says, from a file and/or the command line."""

    missions: list[str]
    source: str = ""  # the sweep file, or "" for a command-line sweep
    seed: int = 0
    repeats: int = 1
    defines: dict[str, str] = field(default_factory=dict)
    run: RunSection = field(default_factory=RunSection)
    design: DesignSection = field(default_factory=DesignSection)
    factors: list[FactorSpec] = field(default_factory=list)
    metrics: MetricsSection = field(default_factory=MetricsSection)
    user_metrics: list[UserMetric] = field(default_factory=list)
    requirements: dict[str, str] = field(default_factory=dict)
    # Where a key of the sweep file is (its line and column), for problems found later.
    positions: dict[tuple[str, ...], tuple[int, int]] = field(default_factory=dict)

    def error(self, key: tuple[str, ...], message: str, hint: str = "") -> SweepError:
        """A problem at a key of the sweep file (the command line when it came from there)."""
        if not self.source:
            return SweepError("", 0, 0, message, hint)
        line, col = self.positions.get(key, (1, 1))
        return SweepError(self.source, line, col, message, hint)


def parse_user_metric(text: str) -> UserMetric | str:
    stat, colon, rest = text.partition(":")
    stat = stat.strip().lower()
    if not colon or stat not in STATS:
        return f"'{text}' is not STAT:VAR (STAT one of {', '.join(STATS)})"
    community, var = community_and_var(rest)
    if not var or any(c.isspace() for c in var):
        return f"'{text}': '{var}' is not a variable name"
    return UserMetric(stat, var, community)


def _toml_position(message: str) -> tuple[int, int]:
    found = re.search(r"at line (\d+), column (\d+)", message)
    return (int(found.group(1)), int(found.group(2))) if found else (1, 1)


def locate(text: str, loc: tuple[str | int, ...]) -> tuple[int, int]:
    """The line and column of the key at `loc` (a pydantic error location) in a TOML text: the
    deepest key of the path found inside its table, else the table's header, else line 1."""
    lines = text.splitlines()
    keys = [str(k) for k in loc if isinstance(k, str)]
    best = (1, 1)
    table: list[str] = []
    for number, line in enumerate(lines, 1):
        stripped = line.strip()
        header = re.fullmatch(r"\[\[?\s*([^\]]+?)\s*\]\]?", stripped)
        if header:
            table = [p.strip().strip('"') for p in header.group(1).split(".")]
            if keys[:len(table)] == table and best == (1, 1):
                best = (number, line.index("[") + 1)
            continue
        match = re.match(r'\s*("([^"]*)"|[A-Za-z0-9_.:-]+)\s*=', line)
        if not match:
            continue
        key = match.group(2) if match.group(2) is not None else match.group(1)
        path = table + ([key] if match.group(2) is not None else key.split("."))
        if len(path) <= len(keys) and keys[:len(path)] == path:
            col = line.index(match.group(1)) + 1
            if len(path) == len(keys):
                return number, col
            best = (number, col)
        if table == keys[:len(table)] and len(keys) > len(table) and key == keys[len(table)]:
            best = (number, line.index(match.group(1)) + 1)
    return best


def read_sweep_file(path: str) -> tuple[SweepSpec | None, list[SweepError]]:
    """The spec of a sweep file, or None and its problems."""
    try:
        with open(path, "rb") as f:
            raw = f.read()
    except OSError as exc:
        return None, [SweepError(path, 1, 1, f"cannot read the sweep file: {exc.strerror or exc}")]
    text = raw.decode("utf-8", errors="replace")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        line, col = _toml_position(str(exc))
        return None, [SweepError(path, line, col, f"not valid TOML: {str(exc).split(' (at ')[0]}",
                                 "see docs/sweep.md for the sweep file's form")]
    try:
        model = SweepFile.model_validate(data)
    except ValidationError as exc:
        errors: list[SweepError] = []
        for error in exc.errors():
            loc = tuple(error["loc"])
            # A factor's value is a list or a table: report the table's complaint, not both.
            if len(loc) >= 3 and loc[0] == "factors" and loc[2] == "list[union[float,str]]":
                continue
            shown = tuple(p for p in loc if p not in ("FactorValues", "list[union[float,str]]", "float", "str"))
            line, col = locate(text, shown)
            what = ".".join(str(p) for p in shown) or "the file"
            message = str(error["msg"]).removeprefix("Value error, ")
            hint = ""
            if error["type"] == "extra_forbidden":
                message = f"`{what}` is not a key of a sweep file"
                hint = "see docs/sweep.md for the keys"
                what = ""
            elif error["type"] == "missing":
                message = f"`{what}` is missing"
                hint = "name the mission: mission = \"alpha.moos\"" if what == "mission" else ""
                what = ""
            errors.append(SweepError(path, line, col, f"{what}: {message}" if what else message, hint))
        return None, errors or [SweepError(path, 1, 1, "the sweep file does not match its schema")]
    base = os.path.dirname(os.path.abspath(path))
    missions = [model.mission] if isinstance(model.mission, str) else list(model.mission)
    problems: list[SweepError] = []
    if not missions:
        problems.append(SweepError(path, *locate(text, ("mission",)), "`mission` names no file",
                                   "name the .moos file(s) to run"))
    factors: list[FactorSpec] = []
    for name, value in model.factors.items():
        line, col = locate(text, ("factors", name))
        values = FactorValues(values=value) if isinstance(value, list) else value
        if isinstance(value, list) and not value:
            problems.append(SweepError(path, line, col, f"factor `{name}` has no values", "give at least one"))
            continue
        factors.append(FactorSpec(name, values, SweepError(path, line, col, "")))
    user: list[UserMetric] = []
    for text_metric in model.metrics.variables:
        parsed = parse_user_metric(text_metric)
        if isinstance(parsed, str):
            problems.append(SweepError(path, *locate(text, ("metrics", "variables")), parsed,
                                       "write e.g. \"max:NAV_SPEED\""))
        else:
            user.append(parsed)
    spec = SweepSpec(missions=[m if os.path.isabs(m) else os.path.join(base, m) for m in missions], source=path,
                     seed=model.seed, repeats=model.repeats, defines=dict(model.defines), run=model.run,
                     design=model.design, factors=factors, metrics=model.metrics, user_metrics=user,
                     requirements=dict(model.requirements))
    keys: list[tuple[str, ...]] = [("run", "until"), ("run", "pokes")]
    keys += [("requirements", name) for name in model.requirements]
    keys += [("metrics", "conditions", name) for name in model.metrics.conditions]
    spec.positions = {key: locate(text, key) for key in keys}
    return (None if problems else spec), problems


# ------------------------------------------------------------------------------------ --vary


_CALL = re.compile(r"^(uniform|normal|range|choice)\((.*)\)$")


def _value(text: str) -> Value:
    raw = text.strip()
    try:
        number = float(raw)
    except ValueError:
        return raw
    return number if math.isfinite(number) else raw


def parse_vary(text: str) -> FactorSpec | str:
    """`NAME=a,b,c`, `NAME=range(low,high,step)`, `NAME=uniform(low,high)`,
    `NAME=normal(mean,std[,low,high])` or `NAME=choice(a,b)`; a message when it does not parse."""
    name, eq, rest = text.partition("=")
    name = name.strip()
    rest = rest.strip()
    where = SweepError("", 0, 0, "")
    if not eq or not name or not rest:
        return f"--vary '{text}': expected NAME=VALUES, e.g. waypt_survey.speed=1.5,2,2.5"
    call = _CALL.match(rest)
    parts = [p for p in (call.group(2) if call else rest).split(",")]
    if any(not p.strip() for p in parts):
        return f"--vary '{text}': an empty value"
    try:
        if call is None:
            values = FactorValues(values=[_value(p) for p in parts])
        elif call.group(1) == "choice":
            values = FactorValues(choice=[_value(p) for p in parts])
        else:
            numbers = [float(p) for p in parts]
            kind = call.group(1)
            if kind == "uniform" and len(numbers) == 2:
                values = FactorValues(uniform=(numbers[0], numbers[1]))
            elif kind == "range" and len(numbers) == 3:
                values = FactorValues(range=(numbers[0], numbers[1]), step=numbers[2])
            elif kind == "normal" and len(numbers) in (2, 4):
                values = FactorValues(normal=(numbers[0], numbers[1]),
                                      low=numbers[2] if len(numbers) == 4 else None,
                                      high=numbers[3] if len(numbers) == 4 else None)
            else:
                return (f"--vary '{text}': {kind}() takes "
                        + {"uniform": "(low,high)", "range": "(low,high,step)", "normal": "(mean,std[,low,high])"}[kind])
    except ValidationError as exc:
        why = str(exc.errors()[0]["msg"]).removeprefix("Value error, ") if exc.errors() else "not a valid factor"
        return f"--vary '{text}': {why}"
    except ValueError:
        return f"--vary '{text}': {call.group(1) if call else 'the'} bounds must be numbers"
    return FactorSpec(name, values, where)
