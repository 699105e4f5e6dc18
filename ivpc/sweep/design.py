"""Design points and runs.

* `grid`: every combination of the factors' levels (each factor must be discrete: a list, a
  stepped range or a choice);
* `random`: `samples` independent draws (a list, a range's levels or a choice uniformly, uniform
  and normal as given);
* `lhs`, `sobol`, `halton`: `samples` points of scipy.stats.qmc's Latin hypercube, scrambled
  Sobol or Halton sequences in the unit cube, mapped to each factor by its inverse CDF (a
  discrete factor takes level floor(u * n); a truncated normal its truncated quantile).

The design's draws come from the master seed; each run's seed is derived from the master seed,
the point and the repeat (a hash, so adding repeats or points never changes the seeds of others).
"""

from __future__ import annotations

import hashlib
import itertools
import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass

from ivpc.sweep.spec import FactorSpec, FactorValues, Value


@dataclass(frozen=True)
class RunKey:
    """One run: its index, design point, repeat, seed and the factors' values."""

    index: int
    point: int
    repeat: int
    seed: int
    values: tuple[tuple[str, Value], ...]

    def value_map(self) -> dict[str, Value]:
        return dict(self.values)


def run_seed(master: int, point: int, repeat: int) -> int:
    digest = hashlib.sha256(f"ivpc-sweep:{master}:{point}:{repeat}".encode()).digest()
    return int.from_bytes(digest[:4], "big") & 0x7FFFFFFF


def from_unit(values: FactorValues, u: float) -> Value:
    """The value at quantile u in [0, 1) of one factor."""
    levels = values.levels()
    if levels is not None:
        return levels[min(int(u * len(levels)), len(levels) - 1)]
    if values.uniform is not None:
        low, high = values.uniform
        return float(low + (high - low) * u)
    assert values.normal is not None
    from scipy.stats import truncnorm

    mean, std = values.normal
    a = -math.inf if values.low is None else (values.low - mean) / std
    b = math.inf if values.high is None else (values.high - mean) / std
    u = min(max(u, 1e-12), 1 - 1e-12)
    return float(truncnorm.ppf(u, a, b, loc=mean, scale=std))


def grid_problems(factors: Sequence[FactorSpec]) -> list[FactorSpec]:
    """The factors a full grid cannot enumerate (continuous distributions)."""
    return [f for f in factors if f.values.levels() is None]


def design_points(factors: Sequence[FactorSpec], kind: str, samples: int | None, seed: int
                  ) -> list[tuple[tuple[str, Value], ...]]:
    """The design's points, each a tuple of (factor name, value) in factor order."""
    names = [f.name for f in factors]
    if not factors:
        return [()]
    if kind == "grid":
        level_lists = [f.values.levels() or [] for f in factors]
        return [tuple(zip(names, combo, strict=True)) for combo in itertools.product(*level_lists)]
    count = samples or 10
    if kind == "random":
        import numpy as np

        rng = np.random.default_rng(seed)
        unit = rng.random((count, len(factors)))
    else:
        from scipy.stats import qmc

        engine: qmc.QMCEngine
        if kind == "lhs":
            engine = qmc.LatinHypercube(d=len(factors), rng=seed)
        elif kind == "sobol":
            engine = qmc.Sobol(d=len(factors), scramble=True, rng=seed)
        else:
            engine = qmc.Halton(d=len(factors), scramble=True, rng=seed)
        with warnings.catch_warnings():  # Sobol's balance warning for counts that are not powers of 2
            warnings.simplefilter("ignore")
            unit = engine.random(count)
    points: list[tuple[tuple[str, Value], ...]] = []
    for row in unit:
        point = []
        for factor, u in zip(factors, row, strict=True):
            point.append((factor.name, from_unit(factor.values, float(u))))
        points.append(tuple(point))
    return points


def runs_of(points: Sequence[tuple[tuple[str, Value], ...]], repeats: int, master: int) -> list[RunKey]:
    runs: list[RunKey] = []
    for p, point in enumerate(points):
        for r in range(repeats):
            runs.append(RunKey(len(runs), p, r, run_seed(master, p, r), point))
    return runs
