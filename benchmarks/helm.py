"""Helm iterations per second: the Alpha behavior file (2 behaviors), a 10-behavior file, a file
with three BHV_AvoidObstacleV24 behaviors and a waypoint, and a COLREGS file.

Usage: .venv/bin/python benchmarks/helm.py [--seconds SIM_SECONDS] [--repeat N]

The helm runs in the in-process MOOS community at AppTick 4 against a toy kinematic ownship (the
benchmark's own `Kinematics` app: it moves the vehicle along the helm's last decision, so the
behaviors see a changing pose as in a real run, without the simulator's cost). Prints, per case
and with/without BHV_IPF serialization: helm iterations per wall-clock second and per CPU second
(only the helm's iterations, scheduler and kinematics included in the time), and the share of
helm loop time spent building functions (the behaviors' `on_run_state`, flags and posts) vs
solving (sub-domain alignment, packing, C solver). Target: Alpha >= 2,000 iterations/s, and the
obstacle and colregs files within 2x of Alpha per behavior (behavior-iterations per CPU second). The
"colregs" case is a Waypoint and a BHV_AvdColregsV22 whose contact circles ownship at 50 m
(heading roughly at it), so the behavior goes through its head-on, give-way, stand-on and CPA
modes and builds a function (Reflector) on every iteration. The
"engine only" case runs two behaviors that return one precomputed function (one active, one
idle): what the helm itself costs per iteration, without any function building. Each case runs
`--repeat` times on a fresh helm and the best CPU rate is printed (the first run in a process
also pays one-time costs such as lazy imports, and other jobs on a shared machine only ever slow
a run down).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from ivpc.runtime.behavior import Behavior, HelmServices  # noqa: E402
from ivpc.runtime.coupler import couple  # noqa: E402
from ivpc.runtime.helm import Helm  # noqa: E402
from ivpc.runtime.helm_script import Script, ScriptApp, ScriptPost, helm_from_bhv_text, load_helm  # noqa: E402
from ivpc.runtime.ivpfunction import IvPDomain, IvPFunction  # noqa: E402
from ivpc.runtime.moosdb import Message, MoosApp, MoosDB, Scheduler  # noqa: E402
from ivpc.runtime.zaic import PeakComponent, zaic_peak  # noqa: E402

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
ALPHA = os.path.join(ROOT, "missions", "alpha", "alpha.moos")

TEN = """
initialize DEPLOY = true
Behavior = BHV_Waypoint
{
  name = wpt_a
  pwt = 100
  speed = 2.0
  radius = 4
  points = 60,-40:60,-160:150,-160:180,-100:150,-40
  repeat = 100
}
Behavior = BHV_Waypoint
{
  name = wpt_b
  pwt = 50
  speed = 1.5
  points = -50,-50:-50,50:50,50
  repeat = 100
}
Behavior = BHV_Waypoint
{
  name = wpt_c
  pwt = 30
  speed = 1.0
  points = 100,0:0,-100
  repeat = 100
}
Behavior = BHV_Waypoint
{
  name = wpt_d
  pwt = 20
  speed = 2.5
  point = 0,0
}
Behavior = BHV_Loiter
{
  name = loiter_a
  pwt = 40
  speed = 1.3
  polygon = format=radial, x=0, y=-75, radius=40, pts=6
}
Behavior = BHV_Loiter
{
  name = loiter_b
  pwt = 40
  speed = 1.1
  clockwise = false
  polygon = format=radial, x=80, y=-75, radius=30, pts=8
}
Behavior = BHV_ConstantSpeed
{
  name = cspeed
  pwt = 10
  speed = 1.0
  duration = no-time-limit
}
Behavior = BHV_ConstantHeading
{
  name = cheading
  pwt = 10
  heading = 200
  duration = no-time-limit
}
Behavior = BHV_StationKeep
{
  name = station
  pwt = 10
  station_pt = 20,-20
  inner_radius = 5
  outer_radius = 10
}
Behavior = BHV_Timer
{
  name = timer
  runflag = TIMER_RUNNING = true
}
"""


# BHV_AvoidObstacleV24 (three obstacles near the route, so the behaviors build functions most of the
# time) with one waypoint behavior; allstop_on_breach off so a toy-kinematics pass through an
# obstacle does not stop the run.
OBSTACLES = """
initialize DEPLOY = true
Behavior = BHV_Waypoint
{
  name = wpt
  pwt = 100
  speed = 2.0
  radius = 4
  points = 60,-40:60,-160:150,-160:180,-100:150,-40
  repeat = 100
}
""" + "".join(f"""
Behavior = BHV_AvoidObstacleV24
{{
  name = avd_{key}
  pwt = 300
  poly = format=radial, x={x}, y={y}, radius=6, pts=8, label={key}
  min_util_cpa_dist = 3
  max_util_cpa_dist = 10
  allowable_ttc = 5
  pwt_outer_dist = 40
  completed_dist = 400
  holonomic_ok = true
  allstop_on_breach = false
}}
""" for key, x, y in (("a", 40, -60), ("b", 70, -120), ("c", 120, -150)))


class Fixed(Behavior):
    """The engine-overhead case: a behavior returning one precomputed course x speed function."""

    KIND = "BHV_Fixed"
    DOMAIN_NEEDS = ("course", "speed")

    def __init__(self, helm: HelmServices, domain: IvPDomain) -> None:
        super().__init__(helm, domain)
        course = zaic_peak(domain, "course", [PeakComponent(45, 0, 180, 0, 0, 100)], wrap=True)
        speed = zaic_peak(domain, "speed", [PeakComponent(2, 0, 2, 0, 0, 100)])
        assert isinstance(course, IvPFunction) and isinstance(speed, IvPFunction)
        both = couple(course, speed)
        assert isinstance(both, IvPFunction)
        self.function = both

    def set_param(self, name: str, value: str) -> str | None:
        return None

    def on_run_state(self) -> IvPFunction | None:
        return self.function


COLREGS = """
initialize DEPLOY = true
Behavior = BHV_Waypoint
{
  name = transit
  pwt = 100
  speed = 2.0
  points = 0,-400:0,400
  repeat = 100
}
Behavior = BHV_AvdColregsV22
{
  name = avdcol_ben
  pwt = 200
  contact = ben
  pwt_outer_dist = 80
  pwt_inner_dist = 40
  completed_dist = 400
  min_util_cpa_dist = 10
  max_util_cpa_dist = 25
}
"""


class CirclingContact(MoosApp):
    """Contact `ben`: 50 m from ownship, going round it at 3 degrees/s, heading 20 degrees off it."""

    def __init__(self, tick: float = 4.0) -> None:
        super().__init__("uContact", tick)
        self.x = self.y = 0.0

    def on_startup(self) -> None:
        self.register("NAV_X")
        self.register("NAV_Y")

    def on_new_mail(self, mail: list[Message]) -> None:
        for m in mail:
            if m.var == "NAV_X" and isinstance(m.value, float):
                self.x = m.value
            elif m.var == "NAV_Y" and isinstance(m.value, float):
                self.y = m.value

    def iterate(self) -> None:
        now = self.now()
        theta = 3.0 * now
        cx = self.x + 50 * math.sin(math.radians(theta))
        cy = self.y + 50 * math.cos(math.radians(theta))
        self.notify("NODE_REPORT", f"NAME=ben,TYPE=kayak,X={cx:.2f},Y={cy:.2f},SPD=1.5,"
                                   f"HDG={(theta + 200) % 360:.1f},DEP=0,UTC_TIME={now:.2f}")


FIXED = "Behavior = BHV_Fixed\n{\n  name = a\n}\nBehavior = BHV_Fixed\n{\n  name = b\n  condition = X = 1\n}\n"


class Kinematics(MoosApp):
    """A toy ownship: heading and speed jump to the helm's decision; position integrates them."""

    def __init__(self, tick: float = 4.0) -> None:
        super().__init__("uKinematics", tick)
        self.x, self.y, self.heading, self.speed = 0.0, 0.0, 180.0, 0.0
        self._last: float | None = None

    def on_startup(self) -> None:
        self.register("DESIRED_HEADING")
        self.register("DESIRED_SPEED")

    def on_new_mail(self, mail: list[Message]) -> None:
        for m in mail:
            if m.var == "DESIRED_HEADING" and isinstance(m.value, float):
                self.heading = m.value
            elif m.var == "DESIRED_SPEED" and isinstance(m.value, float):
                self.speed = m.value

    def iterate(self) -> None:
        now = self.now()
        if self._last is not None:
            dt = now - self._last
            self.x += self.speed * dt * math.sin(math.radians(self.heading))
            self.y += self.speed * dt * math.cos(math.radians(self.heading))
        self._last = now
        for var, value in (("NAV_X", self.x), ("NAV_Y", self.y), ("NAV_HEADING", self.heading),
                           ("NAV_SPEED", self.speed), ("NAV_DEPTH", 0.0)):
            self.notify(var, value)


def measure(helm: Helm, seconds: float, contact: bool = False) -> dict[str, float]:
    scheduler = Scheduler(MoosDB())
    engage = Script((ScriptPost(0.0, "MOOS_MANUAL_OVERIDE", "false"), ScriptPost(0.0, "DEPLOY", "true")))
    scheduler.add(ScriptApp(engage))
    scheduler.add(Kinematics())
    if contact:
        scheduler.add(CirclingContact())
    scheduler.add(helm)
    wall, cpu = time.perf_counter(), time.process_time()
    scheduler.run_until(seconds)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    stats = helm.stats
    loop = stats.loop_seconds or 1e-12
    return {
        "iterations": stats.iterations,
        "per_wall_s": stats.iterations / wall,
        "per_cpu_s": stats.iterations / cpu if cpu > 0 else float("nan"),
        "create_share": stats.create_seconds / loop,
        "solve_share": stats.solve_seconds / loop,
        "loop_ms": 1000 * loop / max(stats.iterations, 1),
    }


def build(case: str, post_ipf: bool) -> Helm:
    if case == "alpha":
        helm, diags = load_helm(ALPHA, post_ipf=post_ipf)
    else:
        from dataclasses import replace

        from ivpc.runtime.helm import DEFAULT_DOMAIN, HelmConfig

        config = replace(HelmConfig(domain=DEFAULT_DOMAIN), post_ipf=post_ipf)
        if case == "fixed":
            helm, diags = helm_from_bhv_text(FIXED, config, {"BHV_Fixed": Fixed}, path="<fixed>.bhv")
        elif case == "obstacles":
            helm, diags = helm_from_bhv_text(OBSTACLES, config, path="<obstacles>.bhv")
        elif case == "colregs":
            helm, diags = helm_from_bhv_text(COLREGS, config, path="<colregs>.bhv")
        else:
            helm, diags = helm_from_bhv_text(TEN, config, path="<ten>.bhv")
    if helm is None or any(d.severity.value == "error" for d in diags):
        raise SystemExit(f"cannot build the {case} helm: " + "; ".join(str(d) for d in diags))
    return helm


BEHAVIORS_IN = {"alpha": 2, "ten": 10, "fixed": 2, "obstacles": 4, "colregs": 2}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=300.0, help="simulated seconds per case (AppTick 4)")
    parser.add_argument("--repeat", type=int, default=3, help="runs per case; the best CPU rate is printed")
    args = parser.parse_args()
    print(f"helm benchmark: {args.seconds:.0f} simulated seconds per case, AppTick 4, best of {args.repeat}")
    print(f"{'case':<22}{'iters':>7}{'iter/s wall':>13}{'iter/s cpu':>12}{'loop ms':>9}{'build':>8}{'solve':>8}")
    per_behavior: dict[str, float] = {}
    for case, label in (("alpha", "alpha (2 bhv)"), ("ten", "ten (10 bhv)"), ("fixed", "engine only"),
                        ("obstacles", "obstacles (4 bhv)"), ("colregs", "colregs (2 bhv)")):
        for post_ipf in (True, False):
            runs = [measure(build(case, post_ipf), args.seconds, contact=case == "colregs")
                    for _ in range(max(1, args.repeat))]
            result = max(runs, key=lambda r: r["per_cpu_s"])
            name = f"{label}{'' if post_ipf else ' no-IPF'}"
            print(f"{name:<22}{result['iterations']:>7.0f}{result['per_wall_s']:>13.0f}{result['per_cpu_s']:>12.0f}"
                  f"{result['loop_ms']:>9.3f}{100 * result['create_share']:>7.0f}%{100 * result['solve_share']:>7.0f}%")
            if post_ipf:
                per_behavior[case] = result["per_cpu_s"] * BEHAVIORS_IN[case]
    print("target: alpha >= 2000 iterations/s")
    for case in ("obstacles", "colregs"):
        ratio = per_behavior[case] / per_behavior["alpha"]
        print(f"behavior-iterations per cpu second: alpha {per_behavior['alpha']:.0f}, {case} "
              f"{per_behavior[case]:.0f} ({ratio:.2f} of alpha's; target: at least 0.5)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
