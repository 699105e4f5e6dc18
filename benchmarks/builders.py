"""Time the IvP function builders the helm calls every iteration; prints measured numbers.

    .venv/bin/python benchmarks/builders.py [--runs 7] [--iterations 300]

Domain course:0:359:360, speed:0:4:21 (the upstream benchmark's, upstream-runtime.md §8.2).
Each case is timed `runs` times over `iterations` builds with varying summits; min and median
per build are printed, as wall and CPU (process) time. For reference, upstream's C++ toolbox built 5 coupled course x speed
functions in ~100 us (-Os) on the same kind of machine, i.e. ~20 us per coupled function.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable

import numpy as np

from ivpc.runtime.coupler import couple
from ivpc.runtime.ivpfunction import DomainVar, IvPDomain, IvPFunction
from ivpc.runtime.reflector import ReflectorSpec, reflect
from ivpc.runtime.zaic import BuildError, PeakComponent, zaic_peak

COURSE = DomainVar("course", 0, 359, 360)
SPEED = DomainVar("speed", 0, 4, 21)
HELM = IvPDomain((COURSE, SPEED))
UPSTREAM_COUPLED_US = 100.2 / 5


def timed(label: str, build: Callable[[int], object], runs: int, iterations: int) -> float:
    """Wall and CPU time per build (CPU time is less disturbed by other load on the machine)."""
    wall: list[float] = []
    cpu: list[float] = []
    for _ in range(runs):
        start, start_cpu = time.perf_counter(), time.process_time()
        for i in range(iterations):
            result = build(i)
            if isinstance(result, BuildError):
                raise SystemExit(f"{label}: {result}")
        wall.append((time.perf_counter() - start) / iterations * 1e6)
        cpu.append((time.process_time() - start_cpu) / iterations * 1e6)
    median = statistics.median(cpu)
    print(f"{label:56s} wall min {min(wall):8.1f} med {statistics.median(wall):8.1f} us"
          f" | cpu min {min(cpu):8.1f} med {median:8.1f} us")
    return median


def waypoint_course(i: int) -> IvPFunction | BuildError:
    return zaic_peak(
        HELM, "course",
        [PeakComponent((37 * i) % 360 + 0.3, 0, 180, 50, 0, 100), PeakComponent((11 * i) % 360, 30, 180, 5, 0, 20)],
        wrap=True, combine="sum",
    )


def coupled(i: int) -> IvPFunction | BuildError:
    course = waypoint_course(i)
    cruise = 0.5 + (i % 30) / 10
    speed = zaic_peak(HELM, "speed", [PeakComponent(cruise, cruise / 2, 1.6, 20)])
    if isinstance(course, BuildError) or isinstance(speed, BuildError):
        return BuildError("benchmark", ("build failed",))
    return couple(course, speed)


def cpa_like(x: np.ndarray) -> np.ndarray:
    return np.asarray(100.0 * np.exp(-(((x[:, 0] - 120.0) / 40.0) ** 2) - ((x[:, 1] - 2.0) / 1.0) ** 2))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--runs", type=int, default=7)
    parser.add_argument("--iterations", type=int, default=300)
    args = parser.parse_args()
    runs, n = args.runs, args.iterations

    timed("ZAIC_PEAK course, 1 summit (ConstantHeading)",
          lambda i: zaic_peak(HELM, "course", [PeakComponent(i % 360, 10, 170, 25)], wrap=True), runs, n)
    timed("ZAIC_PEAK course, 2 summits summed (Waypoint)", waypoint_course, runs, n)
    median = timed("coupled course x speed (2 ZAIC_PEAK + couple)", coupled, runs, n)
    print(f"{'':56s} cpu median = {median / UPSTREAM_COUPLED_US:.1f}x upstream C++ (~{UPSTREAM_COUPLED_US:.0f} us)")

    uniform = ReflectorSpec(uniform_piece=(8, 1))  # 45 x 21 = 945 pieces
    smart = ReflectorSpec(uniform_amount=500, smart_amount=1000 - 450)  # 450 uniform + 550 splits
    pieces_uniform = reflect(HELM, cpa_like, uniform)
    pieces_smart = reflect(HELM, cpa_like, smart)
    assert isinstance(pieces_uniform, IvPFunction) and isinstance(pieces_smart, IvPFunction)
    few = max(3, n // 30)
    timed(f"Reflector 2-D uniform, {pieces_uniform.pieces} pieces", lambda i: reflect(HELM, cpa_like, uniform), runs, few)
    timed(f"Reflector 2-D uniform + smart refinement, {pieces_smart.pieces} pieces",
          lambda i: reflect(HELM, cpa_like, smart), runs, few)


if __name__ == "__main__":
    main()
