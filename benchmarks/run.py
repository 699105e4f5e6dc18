"""Simulated seconds per wall second of `ivpc run` for Alpha (whole mission, to its default stop)
and Berta (two vehicles and the shoreside, 600 s). Prints measured numbers; asserts nothing.

    .venv/bin/python benchmarks/run.py [--repeat N] [--profile] [--berta-duration S]

The timed run keeps no log (`RunOptions(keep_logs=False)`, what `run_metrics` and sweeps run);
loading and compiling the plan are not timed, and a further run that streams the alogs and CSVs
to disk as `ivpc run` does is timed apart ("with outputs"). The CPU-time ratio is printed too: on
a loaded machine it is the fairer figure. The process's peak RSS (`resource.getrusage`) so far is
printed after each mission.
"""

from __future__ import annotations

import argparse
import cProfile
import os
import pstats
import resource
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from ivpc.grammar.load import load_mission  # noqa: E402
from ivpc.runtime.outputs import OutputStream, write_outputs  # noqa: E402
from ivpc.runtime.plan import CompiledPlan, compile_plan  # noqa: E402
from ivpc.runtime.runner import Runner, RunOptions, RunResult, simulated_app_names  # noqa: E402


def _plan(paths: list[str]) -> CompiledPlan:
    missions = []
    for path in paths:
        mission, _ = load_mission(path)
        assert mission is not None, path
        missions.append(mission)
    plan, diags = compile_plan(missions, simulated_app_names())
    assert plan is not None, [d.message for d in diags]
    return plan


def _berta_files(directory: str) -> list[str]:
    subprocess.run([sys.executable, "-m", "ivpc", "targ", os.path.join(ROOT, "missions", "berta", "fleet.toml"),
                    "--out", directory], check=True, capture_output=True, cwd=ROOT)
    return [os.path.join(directory, f"targ_{n}.moos") for n in ("henry", "gilda", "shoreside")]


def _measure(name: str, plan: CompiledPlan, options: RunOptions, repeat: int, profile: bool) -> None:
    best = float("inf")
    best_cpu = float("inf")
    result: RunResult | None = None
    for _ in range(repeat):
        runner, diags = Runner.build(plan, options)
        assert runner is not None, [d.message for d in diags]
        profiler = cProfile.Profile() if profile else None
        start, start_cpu = time.perf_counter(), time.process_time()
        if profiler is not None:
            profiler.enable()
        result = runner.run()
        if profiler is not None:
            profiler.disable()
        best = min(best, time.perf_counter() - start)
        best_cpu = min(best_cpu, time.process_time() - start_cpu)
        if profiler is not None:
            pstats.Stats(profiler).sort_stats("cumulative").print_stats(25)
    assert result is not None
    vehicles = sum(1 for c in result.communities if c.has_helm)
    runner, _ = Runner.build(plan, options)
    assert runner is not None
    with tempfile.TemporaryDirectory() as out:
        start_cpu = time.process_time()
        stream = OutputStream(out, name, runner.records)
        write_outputs(runner.run(sink=stream), out, name, stream=stream)
        with_outputs = time.process_time() - start_cpu
    messages = sum(c.message_count for c in result.communities)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"{name:8s} {result.end_time:7.1f} sim s ({result.stop_reason}), {vehicles} vehicle(s): "
          f"run {best:6.3f} s wall = {result.end_time / best:7.1f}x real time "
          f"({best_cpu:.3f} s CPU = {result.end_time / best_cpu:.1f}x); "
          f"{messages} messages; with outputs {with_outputs:.3f} s CPU = {result.end_time / with_outputs:.1f}x; "
          f"peak RSS so far {peak:.0f} MiB")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--profile", action="store_true")
    parser.add_argument("--berta-duration", type=float, default=600.0)
    args = parser.parse_args()
    alpha = _plan([os.path.join(ROOT, "missions", "alpha", "alpha.moos")])
    _measure("alpha", alpha, RunOptions(keep_logs=False), args.repeat, args.profile)
    with tempfile.TemporaryDirectory() as tmp:
        berta = _plan(_berta_files(tmp))
        _measure("berta", berta, RunOptions(duration=args.berta_duration, keep_logs=False), args.repeat, args.profile)


if __name__ == "__main__":
    main()
