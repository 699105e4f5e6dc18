"""Compare what `ivpc check` and `ivpc run` say about the missions of a MOOS-IvP distribution with
what the real MOOS-IvP does at launch. Prints a table; asserts nothing.

    .venv/bin/python scripts/dist_missions.py FOLDER [--tools DIR] [--duration S] [--only NAME ...]

FOLDER holds mission folders (a checkout's `ivp/missions`, e.g. made with
`git -C moos-ivp archive HEAD ivp/missions | tar -x -C /tmp/dist`); it is never written to: each
mission is copied to a scratch folder first. Distribution files are never part of this repository.

For each mission folder with a `launch.sh`, the script makes the targ files the way the mission
does: its own launch script runs in just-make mode (`-j`, when the script has one; otherwise it runs
as is and the `.moos` files it hands to `pAntler` are recorded) with `nsplug` and `pickpos` taken
from `--tools DIR` (a real MOOS-IvP build's `bin`), or else ivpc's `ivpc nsplug` and a small
`pickpos` stand-in for the forms the distribution uses. `pAntler`, `uMAC` and every other
launcher are stand-ins that record their arguments and start nothing.

Then `ivpc check` and `ivpc run --duration S` run on the launched `.moos` files (every community
together), and the table gives, per mission: the real helm's verdict (`REAL_VERDICTS`: what
MOOS-IvP 24.8 does when launched headless on the same files), what ivpc run did (refused, with the
codes that refused it, or drove, with the all-stops it showed) and the verdict: agree, FALSE
REFUSAL (ivpc refuses what the real helm drives), MISSED REFUSAL, or "needs issue 13" when ivpc
refuses only because its runtime lacks a behavior kind (R001). The last lines count them.
`--ivpc-path CHECKOUT` runs another checkout's ivpc (a before/after comparison).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import stat
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# What real MOOS-IvP does with each mission launched headless with the targ files its own launch
# script makes (real nsplug and pickpos, default options): "refused: <why>" when the helm comes up
# MALCONFIG, else it drives. Measured with a MOOS-IvP 24.8 build (MOOSDB, pAntler, pHelmIvP and the
# apps of each community, 60 mission seconds at warp 10, IVPHELM_STATE logged): exactly these 7 of
# the 54 missions with a launch.sh are refused, as issue 12 reports. The reasons are read in
# today's source and the helm's terminal output.
REAL_VERDICTS: dict[str, str] = {
    "m2_berta_obstacles": "refused: BHV_AvoidObstacleV24 buffer_dist = 3",
    "m2_berta_otest": "refused: BHV_AvoidObstacleV21 (a behavior it no longer supports)",
    "m2_berta_tx": "refused: BHV_AvoidObstacleX (a behavior it no longer supports)",
    "s1_alpha_obsavoid": "refused: BHV_AvoidObstacleV21 (a behavior it no longer supports)",
    "s1_alpha_obstaclemgr": "refused: BHV_AvoidObstacle (a behavior it no longer supports)",
    "ufld_convoy": "refused: ivp_behavior_dir that does not exist (Could not find behavior directory)",
    "x1_legs": "refused: BHV_LegRun legflag with a $[...] macro, and mid_pct",
}

# Behavior kinds today's helm has that ivpc does not model yet (a later issue).
NEEDS_ISSUE_13 = "needs issue 13"

STANDIN = """#!/bin/sh
echo "$(basename "$0") $*" >> "{log}"
exit 0
"""

PICKPOS = '''#!{python}
"""pickpos stand-in: the forms the distribution's scripts use, deterministic."""
import sys
NAMES = ["abe", "ben", "cal", "deb", "eve", "fin", "gil", "hal", "ike", "jim", "kay", "lou"]
COLORS = ["yellow", "red", "dodger_blue", "green", "purple", "orange", "white", "khaki"]
args = dict((a.split("=", 1) + [""])[:2] for a in sys.argv[1:])
amt = int(args.get("--amt", "1") or 1)
for i in range(amt):
    if "--vnames" in args:
        print(NAMES[i % len(NAMES)])
    elif "--colors" in args:
        print(COLORS[i % len(COLORS)])
    elif "--spd" in args:
        lo, _, hi = args["--spd"].partition(":")
        print(f"{{float(lo) if not hi else (float(lo) + float(hi)) / 2:g}}")
    elif "--grps" in args:
        groups = args["--grps"].split(":")[0].split(",")
        print(groups[i % len(groups)])
    elif "--poly" in args:
        x, y = args["--poly"].split(":")[0].split(",")
        print(f"x={{float(x) + 5 * i:g}},y={{y}},heading=0")
    else:
        print(f"{{10 * i}},0")
'''

LAUNCHERS = ("pAntler", "uMAC", "uMACView", "pMarineViewer", "uPokeDB", "uXMS", "ktm", "mykill",
             "get_heron_info.sh")


@dataclass
class Outcome:
    mission: str
    files: list[str] = field(default_factory=list)
    problem: str = ""                 # why the mission could not be prepared
    check_errors: list[str] = field(default_factory=list)    # "CODE file:line"
    check_exit: int | None = None
    run_exit: int | None = None
    run_refusal: list[str] = field(default_factory=list)     # "CODE file:line message"
    allstops: list[str] = field(default_factory=list)        # "vehicle: reason"
    helm_errors: list[str] = field(default_factory=list)
    unknown_kinds: list[str] = field(default_factory=list)


def _write_exec(path: str, text: str) -> None:
    with open(path, "w") as f:
        f.write(text)
    os.chmod(path, os.stat(path).st_mode | stat.S_IXUSR | stat.S_IXGRP | stat.S_IXOTH)


def _bin_dir(scratch: str, tools: str | None, log: str) -> str:
    bindir = os.path.join(scratch, "bin")
    os.makedirs(bindir, exist_ok=True)
    for name in LAUNCHERS:
        _write_exec(os.path.join(bindir, name), STANDIN.format(log=log))
    # uMAC holds the script until the mission quits; a moment lets a backgrounded pAntler record
    # itself before the script's `kill -- -$$`.
    _write_exec(os.path.join(bindir, "uMAC"), STANDIN.format(log=log).replace("exit 0", "sleep 0.5\nexit 0"))
    real = {n: os.path.join(tools, n) for n in ("nsplug", "pickpos")} if tools else {}
    if real.get("nsplug") and os.access(real["nsplug"], os.X_OK):
        os.symlink(real["nsplug"], os.path.join(bindir, "nsplug"))
    else:
        _write_exec(os.path.join(bindir, "nsplug"), f'#!/bin/sh\nexec "{sys.executable}" -m ivpc nsplug "$@"\n')
    if real.get("pickpos") and os.access(real["pickpos"], os.X_OK):
        os.symlink(real["pickpos"], os.path.join(bindir, "pickpos"))
    else:
        _write_exec(os.path.join(bindir, "pickpos"), PICKPOS.format(python=sys.executable))
    return bindir


def make_targs(src: str, scratch: str, tools: str | None) -> tuple[list[str], str]:
    """Copy the mission, run its launch script as the distribution does; the .moos files launched."""
    work = os.path.join(scratch, os.path.basename(src))
    shutil.copytree(src, work, symlinks=True)
    log = os.path.join(scratch, "launched.txt")
    bindir = _bin_dir(scratch, tools, log)
    script = os.path.join(work, "launch.sh")
    with open(script, errors="replace") as f:
        text = f.read()
    just_make = "just_make" in text.lower()
    before = set(os.listdir(work))
    env = dict(os.environ, PATH=bindir + os.pathsep + os.environ.get("PATH", ""))
    env.pop("DISPLAY", None)
    os.chmod(script, os.stat(script).st_mode | stat.S_IXUSR)
    try:
        command = ["./launch.sh"] if text.startswith("#!") else ["bash", "launch.sh"]
        subprocess.run([*command, *(["-j"] if just_make else [])], cwd=work, env=env,
                       stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                       start_new_session=True, timeout=120)
    except subprocess.TimeoutExpired:
        return [], "launch script did not finish in 120 s"
    launched: list[str] = []
    if os.path.exists(log):
        with open(log) as f:
            for line in f:
                words = line.split()
                if words and words[0] == "pAntler":
                    launched.extend(os.path.join(work, w) for w in words[1:] if w.endswith(".moos"))
    if not launched:
        made = sorted(set(os.listdir(work)) - before)
        launched = [os.path.join(work, n) for n in made if n.endswith(".moos")]
    if not launched:
        # A script that never reached pAntler here (it waits on `read`, or its stand-ins were not
        # enough): the mission's own top-level .moos files with an ANTLER block, as pAntler would get.
        for name in sorted(os.listdir(work)):
            path = os.path.join(work, name)
            if name.endswith(".moos") and not name.startswith(("plug", "meta_")) and os.path.isfile(path):
                with open(path, errors="replace") as f:
                    if "processconfig = antler" in " ".join(f.read().lower().split()):
                        launched.append(path)
    launched = [p for p in dict.fromkeys(launched) if os.path.isfile(p)]
    if not launched:
        return [], "the launch script made no .moos file"
    return launched, ""


IVPC_PATH: str | None = None  # --ivpc-path: run another checkout's ivpc (for before/after tables)


def _ivpc(args: list[str], cwd: str) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ)
    if IVPC_PATH:
        env["PYTHONPATH"] = IVPC_PATH + os.pathsep + env.get("PYTHONPATH", "")
    return subprocess.run([sys.executable, "-m", "ivpc", *args], cwd=cwd, capture_output=True, text=True,
                          stdin=subprocess.DEVNULL, timeout=900, env=env)


_RUNTIME_LACKS = "R001"  # a behavior kind ivpc's runtime does not have: issue 13


def evaluate(mission: str, files: list[str], duration: float) -> Outcome:
    out = Outcome(mission, files=[os.path.basename(f) for f in files])
    cwd = os.path.dirname(files[0])
    checked = _ivpc(["check", "--format", "json", *files], cwd)
    out.check_exit = checked.returncode
    try:
        report = json.loads(checked.stdout)
    except json.JSONDecodeError:
        out.problem = f"ivpc check printed no JSON (exit {checked.returncode}): {checked.stderr.strip()[:200]}"
        return out
    for d in report.get("diagnostics", []):
        span = d.get("span") or {}
        where = f"{os.path.basename(span.get('file', '-'))}:{span.get('line', '-')}"
        if d["severity"] == "error":
            out.check_errors.append(f"{d['code']} {where}")
    run_dir = os.path.join(cwd, "ivpc_run")
    ran = _ivpc(["run", *files, "--duration", str(duration), "--quiet", "--no-plot", "--out", run_dir], cwd)
    out.run_exit = ran.returncode
    if ran.returncode == 1:
        for line in ran.stderr.splitlines():
            match = re.match(r"(.*?): error: (.*) \[([A-Z]\d{3})\]$", line)
            if match:
                where, message, code = match.groups()
                out.run_refusal.append(f"{code} {os.path.basename(where)} {message}")
                if code == _RUNTIME_LACKS:
                    kind = re.search(r"`?(BHV_\w+)`?", message)
                    out.unknown_kinds.append(kind.group(1) if kind else message)
    summary = os.path.join(run_dir, "summary.json")
    if ran.returncode == 0 and os.path.exists(summary):
        with open(summary) as f:
            data = json.load(f)
        for name, v in data.get("vehicles", {}).items():
            # The all-stops a vehicle went through after it was first engaged, and its last state.
            reasons = [a["reason"] for a in v.get("allstops", [])]
            shown = list(dict.fromkeys(r for r in reasons if r not in ("clear", "ManualOverride")))
            if reasons and reasons[-1] == "ManualOverride" and "ManualOverride" not in shown:
                shown.append("ManualOverride (never engaged)")
            out.allstops.extend(f"{name}: {r}" for r in shown)
            out.helm_errors.extend(f"{name}: {e['message']}" for e in v.get("errors", [])[:3])
    return out


def real_verdict(mission: str) -> str:
    return REAL_VERDICTS.get(mission, "drives")


def refusing(o: Outcome) -> list[str]:
    """The run's error lines that refuse the mission (an M error is printed, and the mission runs)."""
    from ivpc.checker.registry import lookup

    found = []
    for line in o.run_refusal:
        code = lookup(line.split(" ", 1)[0])
        if code is None or code.refuses_launch:
            found.append(line)
    return found


def verdict(o: Outcome) -> str:
    refused_real = real_verdict(o.mission).startswith("refused")
    refused_ivpc = o.run_exit == 1
    only_lacks = refused_ivpc and all(r.startswith(_RUNTIME_LACKS) for r in refusing(o))
    if o.problem:
        return "not evaluated"
    if only_lacks:
        return NEEDS_ISSUE_13 + (" (both refuse)" if refused_real else " (the real helm drives it)")
    if refused_ivpc == refused_real:
        return "agree"
    return "FALSE REFUSAL" if refused_ivpc else "MISSED REFUSAL"


def table(outcomes: list[Outcome]) -> str:
    rows = []
    for o in outcomes:
        real = real_verdict(o.mission)
        if o.problem:
            ivpc = f"not evaluated: {o.problem}"
        elif o.run_exit == 1:
            codes = sorted({r.split(" ", 1)[0] for r in refusing(o)})
            kinds = sorted(set(o.unknown_kinds))
            ivpc = "refused: " + " ".join(codes) + (f" ({', '.join(kinds)})" if kinds else "")
        elif o.run_exit == 0:
            ivpc = "drives" + (f"; shows {'; '.join(o.allstops)}" if o.allstops else "")
        else:
            ivpc = f"exit {o.run_exit}"
        rows.append((o.mission, real[:70], ivpc[:90], verdict(o)))
    head = ("mission", "real MOOS-IvP 24.8", "ivpc run", "verdict")
    width = [max(len(r[i]) for r in [*rows, head]) for i in range(3)]
    lines = [f"{head[0]:<{width[0]}}  {head[1]:<{width[1]}}  {head[2]:<{width[2]}}  {head[3]}"]
    lines += [f"{m:<{width[0]}}  {r:<{width[1]}}  {i:<{width[2]}}  {a}" for m, r, i, a in rows]
    evaluated = [o for o in outcomes if not o.problem]
    real_refused = [o for o in evaluated if real_verdict(o.mission).startswith("refused")]
    ivpc_refused = [o for o in evaluated if o.run_exit == 1]
    false_ref = [o for o in evaluated if verdict(o) == "FALSE REFUSAL"]
    missed = [o for o in evaluated if verdict(o) == "MISSED REFUSAL"]
    issue13 = [o for o in evaluated if verdict(o).startswith(NEEDS_ISSUE_13)]

    def names(items: list[Outcome]) -> str:
        return f" ({', '.join(o.mission for o in items)})" if items else ""

    lines += [
        "",
        f"missions evaluated: {len(evaluated)} of {len(outcomes)}",
        f"refused by the real helm: {len(real_refused)}; by ivpc run: {len(ivpc_refused)}",
        f"ivpc refuses what the real helm drives: {len(false_ref)}{names(false_ref)}",
        f"ivpc drives what the real helm refuses: {len(missed)}{names(missed)}",
        f"refused by ivpc only for a behavior kind its runtime lacks ({NEEDS_ISSUE_13}): {len(issue13)}"
        f"{names(issue13)}",
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    global IVPC_PATH
    p = argparse.ArgumentParser(description=(__doc__ or "").split("\n\n")[0])
    p.add_argument("folder", help="a folder of distribution missions (e.g. ivp/missions)")
    p.add_argument("--tools", help="a real MOOS-IvP bin folder (nsplug, pickpos) to make the targ files")
    p.add_argument("--duration", type=float, default=120.0, help="seconds of mission time per run (default 120)")
    p.add_argument("--only", action="append", default=[], help="only this mission (repeatable)")
    p.add_argument("--details", action="store_true", help="print each mission's check errors and run refusal")
    p.add_argument("--json", help="also write the outcomes to this JSON file")
    p.add_argument("--ivpc-path", help="run the ivpc package of this checkout instead (e.g. main, for a before table)")
    args = p.parse_args(argv)
    IVPC_PATH = os.path.abspath(args.ivpc_path) if args.ivpc_path else None
    names = sorted(n for n in os.listdir(args.folder)
                   if os.path.isfile(os.path.join(args.folder, n, "launch.sh")) and (not args.only or n in args.only))
    outcomes: list[Outcome] = []
    with tempfile.TemporaryDirectory(prefix="ivpc-dist-") as scratch_root:
        for name in names:
            scratch = os.path.join(scratch_root, name)
            os.makedirs(scratch)
            files, problem = make_targs(os.path.join(args.folder, name), scratch, args.tools)
            outcome = evaluate(name, files, args.duration) if files else Outcome(name, problem=problem)
            outcomes.append(outcome)
            print(f"{name}: {verdict(outcome)}", file=sys.stderr)
            if args.details:
                for line in outcome.check_errors:
                    print(f"    check: {line}", file=sys.stderr)
                for line in outcome.run_refusal:
                    print(f"    run: {line}", file=sys.stderr)
                for line in outcome.allstops + outcome.helm_errors:
                    print(f"    shows: {line}", file=sys.stderr)
    print(table(outcomes))
    if args.json:
        with open(args.json, "w") as f:
            json.dump([o.__dict__ for o in outcomes], f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
