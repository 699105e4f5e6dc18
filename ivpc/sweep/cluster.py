"""Running a sweep's runs on a Dask distributed cluster (`ivpc sweep --scheduler tcp://HOST:PORT`,
`pip install 'ivpc[dask]'`).

The compiled plans and the settings are scattered to every worker once; each run is then one
task carrying only its key (factor values and seed) and the plan's id, so nothing is read from a
shared disk. Rows come back as tasks finish. A task whose worker dies is rescheduled by the
scheduler on another worker (up to its `allowed-failures`, 3 by default); when it gives up the
run is a failed row. The workers need the same ivpc installed.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from ivpc.runtime.plan import CompiledPlan
from ivpc.sweep.design import RunKey
from ivpc.sweep.execute import OnResult, RunSettings, Task, run_one
from ivpc.sweep.metrics import Row


class ClusterUnavailable(Exception):
    """Dask is not installed, or the scheduler cannot be reached."""


def _run_task(plans: dict[str, CompiledPlan], settings: RunSettings, key: RunKey, plan_id: str) -> Row:
    return run_one(plans[plan_id], settings, key)


class DaskExecutor:
    """A client of the scheduler at `address`, with the plans and settings scattered once; `run`
    may be called for several batches. Use as a context manager."""

    def __init__(self, address: str, plans: dict[str, CompiledPlan], settings: RunSettings, *,
                 timeout: float = 30.0) -> None:
        try:
            from distributed import Client
        except ImportError as exc:
            raise ClusterUnavailable("Dask is not installed: pip install 'ivpc[dask]'") from exc
        try:
            self.client: Any = Client(address, timeout=timeout, set_as_default=False)
        except (OSError, TimeoutError, ValueError) as exc:
            raise ClusterUnavailable(f"cannot reach the Dask scheduler at {address}: {exc}") from exc
        with self.client.as_current():
            # A list of one: scattered as one object each (a bare dict would be scattered value by value).
            self._plans = self.client.scatter([plans], broadcast=True, hash=False)[0]
            self._settings = self.client.scatter([settings], broadcast=True, hash=False)[0]

    def __enter__(self) -> DaskExecutor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.client.close()

    def run(self, tasks: Sequence[Task], on_result: OnResult) -> None:
        from distributed import as_completed

        with self.client.as_current():
            by_key: dict[str, Task] = {}
            futures = []
            for task in tasks:
                future = self.client.submit(_run_task, self._plans, self._settings, task.key, task.plan_id,
                                            key=f"ivpc-run-{task.hash}-{task.key.index}", pure=False)
                by_key[future.key] = task
                futures.append(future)
            for future in as_completed(futures):
                task = by_key[future.key]
                try:
                    row: Row = future.result()
                except Exception as exc:  # KilledWorker after too many deaths, or a task that could not run
                    row = {"status": "failed", "error": f"{type(exc).__name__}: {exc}"}
                on_result(task, row)
                future.release()
