"""How fast `ivpc view` pages open, and how big they are: a 600 s and a 4-hour run of three
vehicles and a shoreside (Berta's templates with a third vehicle, `ida`, deployed by pokes).

    .venv/bin/python benchmarks/view.py [--work DIR] [--ipf] [--hours 4] [--trials 3]

Each run is made once with `ivpc run` into --work (default /tmp/ivpc-view-bench) and reused
afterwards. For each: the time `ivpc view` takes to write the page, the page's size, and in
headless Debian Chromium (the flags of tests/view) the time from navigation to first paint
(the map drawn with every track: `window.ivpcView.firstPaint`, a performance.now() reading) and
to every panel ready, best and worst of --trials loads, and the renderer's main-thread busy time
up to first paint (Chromium's TaskDuration metric: the page's own work, which a loaded machine
does not inflate as much as wall time). Prints a table; asserts nothing.
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from ivpc.cli import main  # noqa: E402

CHROMIUM = os.environ.get("IVPC_CHROMIUM", "/usr/bin/chromium")
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync"]
THIRD = """
[[vehicles]]
name = "ida"

[vehicles.macros]
START_POS = "40,-130"
PEER_LISTEN = "9301"
LOITER_POS = "x=60,y=-110"
"""


def make_run(work: Path, seconds: float, ipf: bool) -> Path:
    out = work / f"run_{int(seconds)}{'_ipf' if ipf else ''}"
    if (out / "summary.json").exists():
        return out
    mission = work / "berta3"
    if not mission.exists():
        shutil.copytree(ROOT / "missions" / "berta", mission)
        with open(mission / "fleet.toml", "a", encoding="utf-8") as f:
            f.write(THIRD)
        cwd = os.getcwd()
        os.chdir(mission)
        try:
            assert main(["targ", "fleet.toml"]) == 0
        finally:
            os.chdir(cwd)
    args = ["run", *(str(mission / f"targ_{n}.moos") for n in ("henry", "gilda", "ida", "shoreside")),
            "--duration", str(seconds), "--no-plot", "-q", "--out", str(out),
            "--poke", "0:ida/DEPLOY=true", "--poke", "0:ida/MOOS_MANUAL_OVERRIDE=false", "--poke", "0:ida/RETURN=false"]
    if ipf:
        args.append("--ipf")
    started = time.perf_counter()
    assert main(args) == 0
    print(f"  made {out.name} in {time.perf_counter() - started:.0f} s", flush=True)
    return out


def open_times(page_path: Path, trials: int) -> list[tuple[float, float, float]]:
    from playwright.sync_api import sync_playwright

    results: list[tuple[float, float, float]] = []
    profile = tempfile.mkdtemp(prefix="ivpc-bench-")
    try:
        with sync_playwright() as p:
            context = p.chromium.launch_persistent_context(profile, executable_path=CHROMIUM, headless=True,
                                                           args=CHROMIUM_ARGS, viewport={"width": 1400, "height": 1000})
            for _ in range(trials):
                page = context.new_page()
                cdp = context.new_cdp_session(page)
                cdp.send("Performance.enable")
                page.goto(page_path.resolve().as_uri())
                page.wait_for_function("window.ivpcView && window.ivpcView.firstPaint", timeout=120_000)
                metrics = {m["name"]: m["value"] for m in cdp.send("Performance.getMetrics")["metrics"]}
                page.wait_for_function("window.ivpcView.ready", timeout=120_000)
                first = page.evaluate("window.ivpcView.firstPaint")
                ready = page.evaluate("performance.now()")
                results.append((first / 1000.0, ready / 1000.0, float(metrics.get("TaskDuration", 0.0))))
                page.close()
            context.close()
    finally:
        shutil.rmtree(profile, ignore_errors=True)
    return results


def main_bench() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--work", default=os.path.join(tempfile.gettempdir(), "ivpc-view-bench"))
    parser.add_argument("--hours", type=float, default=4.0)
    parser.add_argument("--ipf", action="store_true", help="runs with the helm's functions logged (--ipf)")
    parser.add_argument("--trials", type=int, default=3)
    args = parser.parse_args()
    work = Path(args.work)
    work.mkdir(parents=True, exist_ok=True)
    rows = []
    for seconds in (600.0, args.hours * 3600.0):
        run = make_run(work, seconds, args.ipf)
        log_mb = sum(f.stat().st_size for f in run.glob("*.alog")) / 1e6
        page = run / "view.html"
        started = time.perf_counter()
        assert main(["view", str(run), "-o", str(page), "--no-open", "-q"]) == 0
        build = time.perf_counter() - started
        size = page.stat().st_size / 1e6
        loads = open_times(page, args.trials)
        firsts = sorted(f for f, _, _ in loads)
        readies = sorted(r for _, r, _ in loads)
        busy = sorted(b for _, _, b in loads)
        rows.append((f"{seconds / 3600:.2f} h" if seconds >= 3600 else f"{seconds:.0f} s", log_mb, build, size,
                     firsts[0], firsts[-1], busy[0], readies[0], readies[-1]))
    print()
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores; 'main thread' is the renderer's "
          "busy time up to first paint (Chromium's TaskDuration), the part of first paint that is ours")
    print(f"{'run (3 vehicles + shoreside)':<30} {'logs MB':>8} {'build s':>8} {'page MB':>8} "
          f"{'first paint s':>16} {'main thread s':>14} {'all panels s':>14}")
    for name, log_mb, build, size, f0, f1, b0, r0, r1 in rows:
        print(f"{name + (' --ipf' if args.ipf else ''):<30} {log_mb:8.1f} {build:8.1f} {size:8.1f} "
              f"{f0:7.2f} - {f1:5.2f} {b0:14.2f}  {r0:6.2f} - {r1:5.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main_bench())
