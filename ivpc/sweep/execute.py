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
import time
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import asdict, dataclass

from ivpc.ir.condition import Condition
from ivpc.ir.span import Span
from ivpc.runtime.plan import CompiledPlan, plan_to_json
from ivpc.runtime.runner import Poke, Runner, RunOptions
from ivpc.sweep.design import RunKey
from ivpc.sweep.factors import Target, apply
from ivpc.sweep.metrics import Row, measure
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
    source: str = "sweep"

    def fingerprint(self) -> str:
        """The settings that change a run's row, as text (part of every run's hash)."""
        data = {
            "duration": self.duration, "until": self.until.model_dump(mode="json") if self.until else None,
            "limit": self.limit, "deploy": self.deploy, "pokes": [asdict(p) for p in self.pokes],
            "metrics": self.metrics.model_dump(mode="json"), "user": [asdict(m) for m in self.user_metrics],
            "conditions": [(n, c.model_dump(mode="json")) for n, c in self.conditions],
            "targets": [asdict(t) for t in self.targets],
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


def make_tasks(plans: Mapping[str, CompiledPlan], settings: RunSettings, keys: Sequence[RunKey],
               plan_of: Callable[[RunKey], str]) -> list[Task]:
    texts = {pid: plan_to_json(plan) for pid, plan in plans.items()}
    fingerprint = settings.fingerprint()
    return [Task(key, plan_of(key), run_hash(texts[plan_of(key)], fingerprint, key)) for key in keys]


class WallLimit(Exception):
    pass


def run_one(plan: CompiledPlan, settings: RunSettings, key: RunKey) -> Row:
    """One run: the factors applied to the plan, run with the key's seed, measured."""
    started = time.monotonic()
    try:
        applied, pokes = apply(plan, settings.targets, key.value_map(), Span(file=settings.source, line=1))
        options = RunOptions(duration=settings.duration, until=settings.until,
                             pokes=(*settings.pokes, *pokes), default_pokes=settings.deploy,
                             seed=key.seed, limit=settings.limit)
        runner, diags = Runner.build(applied, options)
        if runner is None:
            first = next((d for d in diags if d.severity.value == "error"), None)
            why = f"{first.span}: {first.code} {first.message}" if first is not None else "the runner refused the plan"
            return {"status": "refused", "error": why}

        def watch(_now: float, _end: float) -> None:
            if time.monotonic() - started > settings.wall_limit:
                raise WallLimit(f"exceeded the wall limit of {settings.wall_limit:g} s")

        result = runner.run(watch)
        if result.interrupted:
            raise KeyboardInterrupt
        row = measure(result, settings.metrics, settings.user_metrics, dict(settings.conditions))
    except WallLimit as exc:
        return {"status": "failed", "error": str(exc)}
    except Exception as exc:  # a crash of one run is a result, not the end of the sweep
        return {"status": "failed", "error": f"{type(exc).__name__}: {exc}"}
    return {"status": "ok", "error": "", **row}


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


def run_local(plans: dict[str, CompiledPlan], settings: RunSettings, tasks: Sequence[Task], jobs: int,
              on_result: OnResult) -> None:
    """Every task in `jobs` worker processes; `on_result` is called in this process as each finishes."""
    import multiprocessing

    context = multiprocessing.get_context("spawn")
    attempts: dict[int, int] = {}
    pending = list(tasks)
    while pending:
        pool = ProcessPoolExecutor(max_workers=max(1, jobs), mp_context=context, initializer=_init_worker,
                                   initargs=(plans, settings))
        futures: dict[Future[Row], Task] = {}
        try:
            for task in pending:
                futures[pool.submit(_work, task.key, task.plan_id)] = task
            pending = []
            remaining = set(futures)
            while remaining:
                done, remaining = wait(remaining, return_when=FIRST_COMPLETED)
                for future in sorted(done, key=lambda f: futures[f].key.index):
                    task = futures[future]
                    try:
                        row = future.result()
                    except BrokenProcessPool:
                        count = attempts.get(task.key.index, 0) + 1
                        attempts[task.key.index] = count
                        if count >= ATTEMPTS:
                            on_result(task, {"status": "failed",
                                             "error": f"its worker process died {count} times"})
                        else:
                            pending.append(task)
                        continue
                    on_result(task, row)
        except BaseException:
            pool.shutdown(wait=False, cancel_futures=True)
            raise
        pool.shutdown(wait=True)
        pending.sort(key=lambda t: t.key.index)
