"""Peak memory of `ivpc run` against mission time: Berta (two vehicles and the shoreside) for 600 s
and for 3,600 s, each in a fresh process, the way `ivpc run --out DIR` runs (alogs and CSVs
streamed to disk, summary and plots at the end). Prints each run's peak RSS
(`resource.getrusage`) and CPU time, and the ratios 3,600 s / 600 s: a run whose memory does not
grow with mission time has a peak-RSS ratio of about 1 (issue 18). Asserts nothing.

    .venv/bin/python benchmarks/memory.py [--durations 600,3600] [--keep-logs]

`--keep-logs` runs with `RunOptions(keep_logs=True)` instead (every message and step kept in
memory, as tests and scripts do): the memory that grows.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)


def _child(duration: float, keep_logs: bool) -> None:
    from ivpc.grammar.load import load_mission
    from ivpc.runtime.outputs import OutputStream, write_outputs
    from ivpc.runtime.plan import compile_plan
    from ivpc.runtime.runner import Runner, RunOptions, simulated_app_names

    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run([sys.executable, "-m", "ivpc", "targ", os.path.join(ROOT, "missions", "berta", "fleet.toml"),
                        "--out", tmp], check=True, capture_output=True, cwd=ROOT)
        missions = []
        for name in ("henry", "gilda", "shoreside"):
            mission, _ = load_mission(os.path.join(tmp, f"targ_{name}.moos"))
            assert mission is not None
            missions.append(mission)
        plan, diags = compile_plan(missions, simulated_app_names())
        assert plan is not None, [d.message for d in diags]
        runner, diags = Runner.build(plan, RunOptions(duration=duration, keep_logs=keep_logs))
        assert runner is not None, [d.message for d in diags]
        out = os.path.join(tmp, "out")
        stream = None if keep_logs else OutputStream(out, "targ_henry.moos", runner.records)
        start = time.process_time()
        result = runner.run(sink=stream)
        run_cpu = time.process_time() - start
        write_outputs(result, out, "targ_henry.moos", stream=stream)
        peak_kib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        alog = os.path.getsize(os.path.join(out, "run.alog"))
    print(json.dumps({"duration": duration, "peak_mib": peak_kib / 1024, "run_cpu": run_cpu, "alog_bytes": alog}))


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--durations", default="600,3600")
    parser.add_argument("--keep-logs", action="store_true")
    parser.add_argument("--child", type=float, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child is not None:
        _child(args.child, args.keep_logs)
        return
    runs = []
    for duration in (float(d) for d in args.durations.split(",")):
        command = [sys.executable, __file__, "--child", str(duration), *(["--keep-logs"] if args.keep_logs else [])]
        done = subprocess.run(command, check=True, capture_output=True, text=True, cwd=ROOT)
        run = json.loads(done.stdout.strip().splitlines()[-1])
        runs.append(run)
        print(f"berta {run['duration']:6.0f} s: peak RSS {run['peak_mib']:7.1f} MiB, run {run['run_cpu']:6.2f} s CPU "
              f"= {run['duration'] / run['run_cpu']:6.1f}x real time, run.alog {run['alog_bytes'] / 1e6:.1f} MB")
    if len(runs) >= 2:
        first, last = runs[0], runs[-1]
        speed = (last["duration"] / last["run_cpu"]) / (first["duration"] / first["run_cpu"])
        print(f"peak RSS {last['duration']:.0f} s / {first['duration']:.0f} s = {last['peak_mib'] / first['peak_mib']:.2f}; "
              f"speed (simulated s per CPU s) ratio = {speed:.2f}")


if __name__ == "__main__":
    main()
