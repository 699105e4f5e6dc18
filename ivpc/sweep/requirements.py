"""Requirements: Signal Temporal Logic over a run's signals, evaluated by rtamt into a
robustness (positive: satisfied with that margin; negative: violated by that much).

A requirement is rtamt's STL (`always (min_range >= 10)`, `eventually[0:600] (RETURN == 1)`;
`[a,b]` bounds are read as `[a:b]`). Its identifiers are signals of the run, sampled every 0.25 s
(the runner's bridge period) from t=0 to the end of the run:

* `range_A_B`: the distance between vehicles A and B (metres); `min_range`: the least over every
  pair of vehicles;
* `VAR`: the numeric posts of a MOOS variable (`true`/`false` read as 1/0), in any community;
  `C__VAR` (two underscores): those of community C only. A signal holds each value until the next
  post, and its first value from t=0. A variable never posted makes the robustness NaN.

The requirement's robustness is that of the formula at t=0.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass

from ivpc.runtime.moosdb import Value
from ivpc.runtime.runner import BRIDGE_PERIOD, RunResult, pair_distances

_KEYWORDS = frozenset("""always eventually historically once since until unless and or not implies iff xor
    next prev rise fall abs sqrt exp pow true false precedes float int input output""".split())
_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_BOUNDS = re.compile(r"\[\s*([-+0-9.eE]+)\s*,\s*([-+0-9.eE]+)\s*\]")


@dataclass(frozen=True)
class Requirement:
    name: str
    formula: str

    @property
    def column(self) -> str:
        return f"req:{self.name}"


def parse_require(text: str, number: int) -> tuple[str, str]:
    """`NAME=FORMULA` or a bare FORMULA (named r1, r2, ...)."""
    head, eq, rest = text.partition("=")
    if eq and re.fullmatch(r"\s*[A-Za-z_][A-Za-z0-9_]*\s*", head) and not rest.startswith("="):
        return head.strip(), rest.strip()
    return f"r{number}", text.strip()


def normalised(formula: str) -> str:
    return _BOUNDS.sub(r"[\1:\2]", formula)


def signal_names(formula: str) -> list[str]:
    names: list[str] = []
    stripped = _BOUNDS.sub("", re.sub(r"\[[^\]]*\]", "", formula))
    for found in _IDENT.findall(stripped):
        if found.lower() not in _KEYWORDS and found not in names and not re.fullmatch(r"[eE]\d*", found):
            names.append(found)
    return names


def _spec(formula: str, names: Sequence[str]) -> object:
    import warnings

    with warnings.catch_warnings():  # rtamt's ANTLR parsers import typing.io (deprecated)
        warnings.simplefilter("ignore", DeprecationWarning)
        import rtamt

    spec = rtamt.StlDiscreteTimeSpecification()
    for name in names:
        spec.declare_var(name, "float")
    spec.set_sampling_period(int(BRIDGE_PERIOD * 1000), "ms", 0.1)
    spec.spec = normalised(formula)
    spec.parse()
    return spec


def check_formula(formula: str) -> str | None:
    """Why rtamt cannot read the formula, or None."""
    try:
        _spec(formula, signal_names(formula))
    except Exception as exc:  # rtamt raises its own exception types (and ANTLR's) for bad text
        return str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
    return None


def _numeric(value: Value) -> float | None:
    if isinstance(value, float):
        return value
    lowered = value.strip().lower()
    if lowered in ("true", "false"):
        return 1.0 if lowered == "true" else 0.0
    try:
        return float(lowered)
    except ValueError:
        return None


def _hold(series: Sequence[tuple[float, float]], grid: Sequence[float]) -> list[float]:
    """Sample-and-hold of a time-sorted series on the grid (its first value before it starts)."""
    out: list[float] = []
    j = 0
    for t in grid:
        while j + 1 < len(series) and series[j + 1][0] <= t + 1e-9:
            j += 1
        out.append(series[j][1])
    return out


def _signal(result: RunResult, name: str, grid: Sequence[float]) -> list[float] | None:
    vehicles = [r for r in result.communities if r.trajectory]
    if name == "min_range" or name.startswith("range_"):
        pairs = []
        for i, first in enumerate(vehicles):
            for second in vehicles[i + 1:]:
                if name in ("min_range", f"range_{first.name}_{second.name}", f"range_{second.name}_{first.name}"):
                    series = pair_distances(first, second)
                    if series:
                        pairs.append(_hold(series, grid))
        if pairs:
            return [min(values) for values in zip(*pairs, strict=True)]
    community, sep, var = name.partition("__")
    if not sep:
        community, var = "", name
    posts: list[tuple[float, float]] = []
    for record in result.communities:
        if community and record.name != community:
            continue
        for message in record.messages:
            if message.var == var and message.community == record.name:
                number = _numeric(message.value)
                if number is not None:
                    posts.append((message.time, number))
    if not posts:
        return None
    posts.sort(key=lambda p: p[0])
    return _hold(posts, grid)


def robustness(result: RunResult, requirement: Requirement) -> tuple[float, str]:
    """The robustness at t=0 and, when it cannot be computed, why (else "")."""
    names = signal_names(requirement.formula)
    steps = int(math.floor(result.end_time / BRIDGE_PERIOD + 1e-9))
    grid = [i * BRIDGE_PERIOD for i in range(steps + 1)]
    data: dict[str, list[float]] = {"time": grid}
    for name in names:
        signal = _signal(result, name, grid)
        if signal is None:
            return math.nan, f"requirement {requirement.name}: no signal `{name}` (never posted)"
        data[name] = signal
    spec = _spec(requirement.formula, names)
    values = spec.evaluate(data)  # type: ignore[attr-defined]
    return float(values[0][1]), ""
