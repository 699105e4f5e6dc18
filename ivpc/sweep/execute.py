"""Running the runs: `run_one` is one run, a pure function of (plan, settings, run key); the
local executor runs many in worker processes and hands each row back as it finishes.

A run that raises, or that takes more than `wall_limit` seconds of real time (checked every 10 s
of simulated time), is a row with status `failed` and its error; a mission the runner refuses
is `refused`. A worker process that dies takes its runs with it: they are run again in a fresh
pool, and after `ATTEMPTS` deaths they are recorded as failed. No run is ever silently missing.
"""

from __future__ import annotations

import hashlib
import json
import math
import time
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import asdict, dataclass

from ivpc.ir.condition import Condition
from ivpc.ir.span import Span
from ivpc.runtime.plan import CompiledPlan, plan_to_json
from ivpc.runtime.runner import Poke, Runner, RunOptions, RunResult
from ivpc.sweep.design import RunKey
from ivpc.sweep.factors import Target, apply
from ivpc.sweep.metrics import Row, measure
from ivpc.sweep.requirements import Requirement, robustness
from ivpc.sweep.spec import MetricsSection, UserMetric

ATTEMPTS = 3


@dataclass(frozen=True)
class RunSettings:
    """What every run of a sweep shares (everything but the plan, the factor values and the seed)."""

    targets: tuple[Target, ...]
    duration: float | None = None
    until: Condition | None = None
    limit: float = 3600.0
    deploy: bool = True
    pokes: tuple[Poke, ...] = ()
    wall_limit: float = 600.0
    metrics: MetricsSection = MetricsSection()
    user_metrics: tuple[UserMetric, ...] = ()
    conditions: tuple[tuple[str, Condition], ...] = ()
    requirements: tuple[Requirement, ...] = ()
    source: str = "sweep"

    def fingerprint(self) -> str:
        """The settings that change a run's row, as text (part of every run's hash)."""
        data = {
            "duration": self.duration, "until": self.until.model_dump(mode="json") if self.until else None,
            "limit": self.limit, "deploy": self.deploy, "pokes": [asdict(p) for p in self.pokes],
            "metrics": self.metrics.model_dump(mode="json"), "user": [asdict(m) for m in self.user_metrics],
            "conditions": [(n, c.model_dump(mode="json")) for n, c in self.conditions],
            "targets": [asdict(t) for t in self.targets],
            "requirements": [asdict(r) for r in self.requirements],
        }
        return json.dumps(data, sort_keys=True, default=str)


@dataclass(frozen=True)
class Task:
    """One run to do: its key, the plan it starts from (by macro values) and its hash."""

    key: RunKey
    plan_id: str
    hash: str


def run_hash(plan_text: str, settings_text: str, key: RunKey) -> str:
    digest = hashlib.sha256()
    for part in (plan_text, settings_text, json.dumps([list(v) for v in key.values], default=str),
                 str(key.seed)):
        digest.update(part.encode())
        digest.update(b"\0")
    return digest.hexdigest()[:16]


class TaskMaker:
    """Tasks of runs, with their hashes (the plans' text is made once)."""

    def __init__(self, plans: Mapping[str, CompiledPlan], settings: RunSettings) -> None:
        self._texts = {pid: plan_to_json(plan) for pid, plan in plans.items()}
        self._fingerprint = settings.fingerprint()

    def task(self, key: RunKey, plan_id: str) -> Task:
        return Task(key, plan_id, run_hash(self._texts[plan_id], self._fingerprint, key))


def make_tasks(plans: Mapping[str, CompiledPlan], settings: RunSettings, keys: Sequence[RunKey],
               plan_of: Callable[[RunKey], str]) -> list[Task]:
    maker = TaskMaker(plans, settings)
    return [maker.task(key, plan_of(key)) for key in keys]


class WallLimit(Exception):
    pass


def build_runner(plan: CompiledPlan, settings: RunSettings, key: RunKey) -> Runner | str:
    """The runner of one run (the factors applied to the plan, the key's seed), or why it is refused."""
    applied, pokes = apply(plan, settings.targets, key.value_map(), Span(file=settings.source, line=1))
    options = RunOptions(duration=settings.duration, until=settings.until, pokes=(*settings.pokes, *pokes),
                         default_pokes=settings.deploy, seed=key.seed, limit=settings.limit)
    runner, diags = Runner.build(applied, options)
    if runner is None:
        first = next((d for d in diags if d.severity.value == "error"), None)
        return f"{first.span}: {first.code} {first.message}" if first is not None else "the runner refused the plan"
    return runner


def replay(plan: CompiledPlan, settings: RunSettings, key: RunKey) -> RunResult | None:
    """One run again, in this process (for its trajectories)."""
    runner = build_runner(plan, settings, key)
    return None if isinstance(runner, str) else runner.run()


def run_one(plan: CompiledPlan, settings: RunSettings, key: RunKey) -> Row:
    """One run: the factors applied to the plan, run with the key's seed, measured."""
    started = time.monotonic()
    try:
        runner = build_runner(plan, settings, key)
        if isinstance(runner, str):
            return {"status": "refused", "error": runner}

        def watch(_now: float, _end: float) -> None:
            if time.monotonic() - started > settings.wall_limit:
                raise WallLimit(f"exceeded the wall limit of {settings.wall_limit:g} s")

        result = runner.run(watch)
        if result.interrupted:
            raise KeyboardInterrupt
        row = measure(result, settings.metrics, settings.user_metrics, dict(settings.conditions))
        notes = []
        scores: list[float] = []
        for requirement in settings.requirements:
            value, why = robustness(result, requirement)
            row[requirement.column] = value
            scores.append(value)
            if why:
                notes.append(why)
        if settings.requirements:
            row["robustness"] = math.nan if any(math.isnan(v) for v in scores) else min(scores)
            row["satisfied"] = float(all(v >= 0 for v in scores))
    except WallLimit as exc:
        return {"status": "failed", "error": str(exc)}
    except Exception as exc:  # a crash of one run is a result, not the end of the sweep
        return {"status": "failed", "error": f"{type(exc).__name__}: {exc}"}
    return {"status": "ok", "error": "; ".join(notes), **row}


# ------------------------------------------------------------------------------------ local pool


_WORKER: dict[str, object] = {}


def _init_worker(plans: dict[str, CompiledPlan], settings: RunSettings) -> None:
    _WORKER["plans"] = plans
    _WORKER["settings"] = settings


def _work(key: RunKey, plan_id: str) -> Row:
    plans = _WORKER["plans"]
    settings = _WORKER["settings"]
    assert isinstance(plans, dict) and isinstance(settings, RunSettings)
    return run_one(plans[plan_id], settings, key)


OnResult = Callable[[Task, Row], None]


class LocalExecutor:
    """`jobs` worker processes, started on the first batch and kept for the next ones (an active
    search sends many small batches). Use as a context manager."""

    def __init__(self, plans: dict[str, CompiledPlan], settings: RunSettings, jobs: int) -> None:
        self.plans = plans
        self.settings = settings
        self.jobs = max(1, jobs)
        self._pool: ProcessPoolExecutor | None = None

    def __enter__(self) -> LocalExecutor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close(wait=exc[0] is None)

    def close(self, wait: bool = True) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=wait, cancel_futures=True)
            self._pool = None

    def _fresh_pool(self) -> ProcessPoolExecutor:
        import multiprocessing

        self.close(wait=False)
        self._pool = ProcessPoolExecutor(max_workers=self.jobs, mp_context=multiprocessing.get_context("spawn"),
                                         initializer=_init_worker, initargs=(self.plans, self.settings))
        return self._pool

    def run(self, tasks: Sequence[Task], on_result: OnResult) -> None:
        """Every task; `on_result` is called in this process as each one finishes."""
        attempts: dict[int, int] = {}
        pending = list(tasks)
        while pending:
            pool = self._pool or self._fresh_pool()
            futures: dict[Future[Row], Task] = {pool.submit(_work, t.key, t.plan_id): t for t in pending}
            pending = []
            broken = False
            remaining = set(futures)
            while remaining:
                done, remaining = wait(remaining, return_when=FIRST_COMPLETED)
                for future in sorted(done, key=lambda f: futures[f].key.index):
                    task = futures[future]
                    try:
                        row = future.result()
                    except BrokenProcessPool:
                        broken = True
                        count = attempts.get(task.key.index, 0) + 1
                        attempts[task.key.index] = count
                        if count >= ATTEMPTS:
                            on_result(task, {"status": "failed", "error": f"its worker process died {count} times"})
                        else:
                            pending.append(task)
                        continue
                    on_result(task, row)
            if broken:
                self.close(wait=False)
            pending.sort(key=lambda t: t.key.index)


def run_local(plans: dict[str, CompiledPlan], settings: RunSettings, tasks: Sequence[Task], jobs: int,
              on_result: OnResult) -> None:
    """Every task in `jobs` worker processes (one batch)."""
    with LocalExecutor(plans, settings, jobs) as executor:
        executor.run(tasks, on_result)
