"""Runs per minute of `ivpc sweep` on Alpha (300 s of mission each): 1, 2 and every local worker,
and a Dask LocalCluster of 2 worker processes (when the dask extra is installed); the scaling
efficiency (speed-up / workers). Prints measured numbers; asserts nothing.

    .venv/bin/python benchmarks/sweep.py [--runs N] [--duration S]

Each executor is warmed up first (its workers started and one run each done), so the figures are
the steady rate of a long sweep, not the start-up of the worker processes. CPU time of this
process is not the cost (the workers do the work): read the numbers on an otherwise idle machine.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from ivpc.grammar.load import load_mission  # noqa: E402
from ivpc.runtime.plan import CompiledPlan, compile_plan  # noqa: E402
from ivpc.runtime.runner import simulated_app_names  # noqa: E402
from ivpc.sweep.design import design_points, runs_of  # noqa: E402
from ivpc.sweep.execute import LocalExecutor, RunSettings, Task, TaskMaker  # noqa: E402
from ivpc.sweep.factors import resolve  # noqa: E402
from ivpc.sweep.metrics import Row  # noqa: E402
from ivpc.sweep.spec import FactorSpec as Factor  # noqa: E402
from ivpc.sweep.spec import FactorValues, SweepError  # noqa: E402

ALPHA = os.path.join(ROOT, "missions", "alpha", "alpha.moos")


def _plan() -> CompiledPlan:
    mission, _ = load_mission(ALPHA)
    assert mission is not None
    plan, diags = compile_plan([mission], simulated_app_names())
    assert plan is not None, [d.message for d in diags]
    return plan


def _tasks(plan: CompiledPlan, settings: RunSettings, count: int, offset: int) -> list[Task]:
    factor = Factor("uSimMarine.start_x", FactorValues(uniform=(-40.0, 40.0)), SweepError("", 0, 0, ""))
    keys = runs_of(design_points([factor], "random", count, offset), 1, offset)
    maker = TaskMaker({"[]": plan}, settings)
    return [maker.task(key, "[]") for key in keys]


def _rate(executor: object, tasks: list[Task], warm: list[Task]) -> float:
    rows: list[Row] = []

    def keep(_task: Task, row: Row) -> None:
        assert row.get("status") == "ok", row
        rows.append(row)

    run = executor.run  # type: ignore[attr-defined]
    run(warm, keep)
    started = time.perf_counter()
    run(tasks, keep)
    elapsed = time.perf_counter() - started
    return len(tasks) / elapsed * 60.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--runs", type=int, default=8, help="timed runs per executor (default 8)")
    parser.add_argument("--duration", type=float, default=300.0, help="mission seconds per run (default 300)")
    args = parser.parse_args()
    plan = _plan()
    factor = Factor("uSimMarine.start_x", FactorValues(uniform=(-40.0, 40.0)), SweepError("", 0, 0, ""))
    target = resolve(factor, plan)
    assert not isinstance(target, SweepError)
    settings = RunSettings(targets=(target,), duration=args.duration)
    cores = os.cpu_count() or 1
    rates: dict[str, float] = {}
    for workers in sorted({1, 2, cores}):
        with LocalExecutor({"[]": plan}, settings, workers) as executor:
            rates[f"local {workers}"] = _rate(executor, _tasks(plan, settings, args.runs, 1),
                                              _tasks(plan, settings, workers, 2))
        print(f"local workers={workers}: {rates[f'local {workers}']:.1f} runs/min", flush=True)
    try:
        from distributed import LocalCluster

        from ivpc.sweep.cluster import DaskExecutor
    except ImportError:
        print("dask: not installed (pip install 'ivpc[dask]')")
    else:
        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:  # type: ignore[no-untyped-call]
            with DaskExecutor(cluster.scheduler_address, {"[]": plan}, settings) as dask:
                rates["dask 2"] = _rate(dask, _tasks(plan, settings, args.runs, 1), _tasks(plan, settings, 2, 2))
        print(f"dask LocalCluster workers=2: {rates['dask 2']:.1f} runs/min")
    one = rates["local 1"]
    for name, rate in rates.items():
        workers = int(name.split()[-1])
        print(f"{name}: speed-up {rate / one:.2f}, efficiency {rate / one / workers:.2f}")


if __name__ == "__main__":
    main()
