"""`--search falsify`: look for runs that violate a requirement, with a budget of runs.

The search works in the unit cube of the factors (each factor's value is its inverse CDF at u, as
in the sampled designs) and minimises the objective of a run: the least robustness over the
requirements (negative: a violation). Runs go in batches to the same executor as a passive
design, so a batch runs in parallel on local workers or a Dask cluster. Methods:

* `ce`, the cross-entropy method: a Gaussian per factor (mean 0.5, std 0.3) sampled a batch at a
  time; the best 20% of each batch (the elite) move the mean and std (smoothed, std >= 0.02);
* `anneal`, simulated annealing: a batch of neighbours of the current point (Gaussian steps that
  shrink with the temperature); the best neighbour replaces the current point when it is better,
  or with probability exp(-delta / T); T falls by 0.8 a batch;
* `tpe` and `cmaes`: Optuna's samplers through its ask/tell interface (`pip install 'ivpc[optuna]'`);
* `random`: uniform draws, the baseline.

Every choice comes from the master seed, so a search is as reproducible as a design.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

from ivpc.sweep.design import from_unit
from ivpc.sweep.spec import FactorSpec, Value

METHODS = ("ce", "anneal", "tpe", "cmaes", "random")
Point = tuple[tuple[str, Value], ...]
# Evaluates a batch of points (run in parallel) and returns each one's objective (inf: failed).
Evaluate = Callable[[list[Point]], list[float]]


class SearchUnavailable(Exception):
    pass


def point_of(factors: Sequence[FactorSpec], unit: Sequence[float]) -> Point:
    return tuple((f.name, from_unit(f.values, min(max(float(u), 0.0), 1.0 - 1e-12))) for f, u in zip(factors, unit, strict=True))


def search(factors: Sequence[FactorSpec], evaluate: Evaluate, *, method: str, budget: int, batch: int,
           seed: int) -> None:
    """Spend `budget` runs looking for low objectives (the caller records every run)."""
    import numpy as np

    rng = np.random.default_rng(seed)
    dims = len(factors)
    batch = max(1, min(batch, budget))
    spent = 0

    def run(units: list[list[float]]) -> list[float]:
        nonlocal spent
        spent += len(units)
        return evaluate([point_of(factors, u) for u in units])

    def take() -> int:
        return min(batch, budget - spent)

    if method == "random":
        while spent < budget:
            run([list(rng.random(dims)) for _ in range(take())])
    elif method == "ce":
        mean = np.full(dims, 0.5)
        std = np.full(dims, 0.3)
        while spent < budget:
            units = [list(np.clip(rng.normal(mean, std), 0.0, 1.0)) for _ in range(take())]
            scores = run(units)
            order = sorted(range(len(units)), key=lambda i: _key(scores[i]))
            elite = np.array([units[i] for i in order[:max(1, math.ceil(0.2 * len(units)))]])
            mean = 0.7 * elite.mean(axis=0) + 0.3 * mean
            std = np.maximum(0.7 * elite.std(axis=0) + 0.3 * std, 0.02)
    elif method == "anneal":
        current = list(rng.random(dims))
        current_score = run([current])[0]
        temperature = 1.0
        while spent < budget:
            units = [list(np.clip(np.array(current) + rng.normal(0.0, 0.25 * temperature + 0.02, dims), 0.0, 1.0))
                     for _ in range(take())]
            scores = run(units)
            best = min(range(len(units)), key=lambda i: _key(scores[i]))
            delta = _key(scores[best]) - _key(current_score)
            scale = max(abs(_key(current_score)), 1e-9) * temperature
            if delta < 0 or rng.random() < math.exp(-delta / scale):
                current, current_score = units[best], scores[best]
            temperature *= 0.8
    elif method in ("tpe", "cmaes"):
        try:
            _optuna(factors, run, method, budget, take, seed)
        except ImportError as exc:  # optuna, or cmaes for its CMA-ES sampler
            raise SearchUnavailable(f"{exc.name or 'Optuna'} is not installed: pip install 'ivpc[optuna]'") from exc
    else:
        raise SearchUnavailable(f"unknown search method '{method}' (one of {', '.join(METHODS)})")


def _key(score: float) -> float:
    return score if math.isfinite(score) else math.inf


def _optuna(factors: Sequence[FactorSpec], run: Callable[[list[list[float]]], list[float]], method: str,
            budget: int, take: Callable[[], int], seed: int) -> None:
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    sampler = (optuna.samplers.TPESampler(seed=seed) if method == "tpe"
               else optuna.samplers.CmaEsSampler(seed=seed, warn_independent_sampling=False))
    study = optuna.create_study(direction="minimize", sampler=sampler)
    names = [f"u{i}" for i in range(len(factors))]
    spent = 0
    while spent < budget:
        count = take()
        trials = [study.ask() for _ in range(count)]
        units = [[trial.suggest_float(name, 0.0, 1.0) for name in names] for trial in trials]
        scores = run(units)
        spent += count
        for trial, score in zip(trials, scores, strict=True):
            study.tell(trial, _key(score) if math.isfinite(score) else 1e300)
