"""`ivpc run mission.moos|plan.json [more.moos ...]`: run a mission in simulated time.

Several `.moos` files run together as one multi-vehicle mission (each vehicle's targ file and,
optionally, the shoreside), with node reports and commands routed between them as pShare and
the uFld brokers do. Each `.moos` file is checked first: a mission that MOOS-IvP would refuse
at launch (the helm's MALCONFIG, an app that exits on its configuration) or that the runtime cannot
run does not run; any other finding, even an error such as a reachable all-stop, is printed and the
mission runs as the real helm would run it.

The mission's pMarineViewer DEPLOY button is poked at t=0 (`--no-deploy` to not), `--poke
T:VAR=VALUE` (or `T:COMMUNITY/VAR=VALUE`) adds or replaces pokes; `--until CONDITION` (a logic
condition, true in any community) and `--duration SECONDS` end the run; by default it ends when
every vehicle is idle and stopped after deploying, or after `--limit` seconds (3600).

A mission that grades itself (pMissionEval) stops once it is evaluated (uMayFinish's rule;
`--keep-running` runs on to --duration/--until/--limit); the summary shows the grade and the
condition that decided it, summary.json its `evaluation`, and the evaluator's report file is
written in the run's folder (`--append-report` also appends the line where the mission says, as
pMissionEval does). `--expect pass|fail` makes the exit code 1 when the grade differs.
`--require [NAME=]STL` prints the robustness of a Signal Temporal Logic requirement over the run
(as `ivpc sweep` computes it; docs/sweep.md).

Outputs go to `--out DIR` (default `run_<mission>`): run.alog, <vehicle>.csv, summary.json,
track.png, track.svg (docs/run.md); `--view` then writes the browser replay view.html and opens
it (docs/view.md). A summary is printed. Ctrl-C stops the run early and still writes what was
recorded (exit 130).

Exit codes: 0 ran (and, with --expect, graded as expected), 1 errors in the mission or (with
--expect) another grade, 2 usage or I/O, 130 interrupted.
"""

from __future__ import annotations

import argparse
import os
import sys
from dataclasses import dataclass
from typing import TYPE_CHECKING

from ivpc.cli import EXIT_INPUT_ERRORS, EXIT_INTERRUPTED, EXIT_OK, EXIT_USAGE
from ivpc.commands._options import add_define_option, parse_args

if TYPE_CHECKING:
    from rich.console import Console

    from ivpc.diagnostics import Diagnostic
    from ivpc.runtime.outputs import OutputStream
    from ivpc.runtime.plan import CompiledPlan
    from ivpc.runtime.runner import Runner, RunOptions, RunResult


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="ivpc run", description="Run a mission in simulated time.",
                                epilog="Exit codes: 0 ran, 1 errors in the mission, 2 usage or I/O error, "
                                       "130 interrupted (outputs kept).")
    p.add_argument("files", nargs="+", help="a plan.json, or .moos files (one per community); or a launch script "
                   "(launch.sh [-- ITS ARGS]), which is RUN under bash with stand-ins (docs/targ.md): the "
                   "communities it would start with pAntler are run")
    add_define_option(p, help="an nsplug macro for template files (repeatable)")
    p.add_argument("--out", help="output directory (default: run_<mission> in the current directory)")
    p.add_argument("--poke", action="append", default=[], metavar="T:VAR=VALUE",
                   help="post VAR=VALUE at T seconds (T:COMMUNITY/VAR=VALUE for one community); repeatable")
    p.add_argument("--no-deploy", action="store_true", help="do not press the viewer's DEPLOY button at t=0")
    p.add_argument("--until", metavar="CONDITION", help="stop when this logic condition holds, e.g. 'RETURN = true'")
    p.add_argument("--duration", type=float, help="run exactly this many seconds of mission time")
    p.add_argument("--limit", type=float, default=3600.0, help="longest run when no --duration (default 3600 s)")
    p.add_argument("--seed", type=int, default=0, help="seed of the random elements (default 0)")
    p.add_argument("--ipf", action="store_true", help="also log the helm's BHV_IPF posts (large)")
    p.add_argument("--logstart", type=float, default=0.0, help="the alog's LOGSTART (UTC seconds; default 0)")
    p.add_argument("--no-plot", action="store_true", help="do not write track.png / track.svg")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress bar and no summary")
    p.add_argument("--require", action="append", default=[], metavar="[NAME=]STL",
                   help="a requirement in Signal Temporal Logic (docs/sweep.md): its robustness is printed")
    p.add_argument("--view", action="store_true", help="then write the run's view.html (ivpc view) and open it")
    p.add_argument("--no-open", action="store_true", help="with --view: write view.html but open no browser")
    p.add_argument("--expect", choices=("pass", "fail"),
                   help="exit 1 unless the mission's evaluator (pMissionEval) grades it so (for CI)")
    p.add_argument("--keep-running", action="store_true",
                   help="do not stop once the mission is evaluated (run to --duration, --until or --limit)")
    p.add_argument("--append-report", action="store_true",
                   help="also append the evaluator's report line to its report_file, relative to the mission's "
                   ".moos file, as pMissionEval does (by default it is written only in the output folder)")
    return p


@dataclass
class Prepared:
    """A checked mission: its plan and runner (both None when it is refused) and every diagnostic.
    `ivpc run` and `ivpc compile` refuse exactly when `runner` is None."""

    plan: CompiledPlan | None
    runner: Runner | None
    diagnostics: list[Diagnostic]


def prepare_plan(files: list[str], defines: dict[str, str], prog: str, options: RunOptions | None = None
                 ) -> int | Prepared:
    """Check the files, load them into a plan (or read a plan file) and build its runner: the one
    place that decides whether a mission is refused (ivpc.diagnostics.refuses_run: what the real
    MOOS-IvP refuses at launch, or what the runtime cannot run, such as a behavior kind it lacks).
    An exit code on usage errors."""
    for path in files:
        if not os.path.isfile(path):
            print(f"{prog}: cannot read '{path}': no such file", file=sys.stderr)
            return EXIT_USAGE
    for path in files:
        if path.lower().endswith(".bhv"):
            from ivpc.checker.engine import find_context_moos

            beside = find_context_moos(path)
            hint = f"run {beside}, whose pHelmIvP block uses it" if beside else "run the .moos file whose pHelmIvP block names it"
            print(f"{prog}: {path}:1:1: a behavior file does not run by itself; {hint}", file=sys.stderr)
            return EXIT_USAGE
    from ivpc.diagnostics import refusals
    from ivpc.runtime.runner import Runner

    plans = [p for p in files if p.lower().endswith(".json")]
    if plans:
        if len(files) != 1:
            print(f"{prog}: a plan file runs alone (it already holds every community)", file=sys.stderr)
            return EXIT_USAGE
        from ivpc.runtime.plan import load_plan

        plan, diagnostics = load_plan(plans[0])
    else:
        from ivpc.checker.engine import CheckOptions, check_paths
        from ivpc.grammar.load import load_mission
        from ivpc.ir.models import Mission
        from ivpc.runtime.plan import compile_plan
        from ivpc.runtime.runner import simulated_app_names

        checked = check_paths(files, CheckOptions(defines=dict(defines)))
        diagnostics = list(checked.diagnostics)
        if refusals(diagnostics):
            return Prepared(None, None, diagnostics)
        missions: list[Mission] = []
        for path in files:
            mission, load_diags = load_mission(path, defines)
            # The checker already reported what loading finds; keep only errors it might not have.
            diagnostics.extend(d for d in load_diags if d.severity.value == "error" and d not in diagnostics)
            if mission is None:
                return Prepared(None, None, diagnostics)
            missions.append(mission)
        if refusals(diagnostics):
            return Prepared(None, None, diagnostics)
        plan, plan_diags = compile_plan(missions, simulated_app_names(), defines)
        diagnostics.extend(plan_diags)
    if plan is None or refusals(diagnostics):
        return Prepared(None, None, diagnostics)
    runner, build_diags = Runner.build(plan, options)
    diagnostics = _one_per_unknown_type([*diagnostics, *build_diags])
    if runner is None or refusals(diagnostics):
        return Prepared(None, None, diagnostics)
    return Prepared(plan, runner, diagnostics)


def _one_per_unknown_type(diagnostics: list[Diagnostic]) -> list[Diagnostic]:
    """A behavior type the checker could only warn about (S004: the real helm may load it from a
    library) is the runtime's error (R001): one diagnostic for it, the error."""
    refused = {(d.span.file, d.span.line) for d in diagnostics if d.code == "R001" and d.span is not None}
    return [d for d in diagnostics
            if not (d.code == "S004" and d.span is not None and (d.span.file, d.span.line) in refused)]


def _run_with_progress(runner: Runner, stream: OutputStream, total: float, console: Console, *, quiet: bool
                       ) -> RunResult:
    """Run, with a progress bar on a terminal."""
    if not sys.stderr.isatty() or quiet:
        return runner.run(sink=stream)
    from rich.progress import BarColumn, Progress, TextColumn

    with Progress(TextColumn("simulating"), BarColumn(), TextColumn("{task.completed:.0f}/{task.total:.0f} s"),
                  console=console, transient=True) as bar:
        task = bar.add_task("run", total=total)

        def progress(now: float, end: float) -> None:
            bar.update(task, completed=now, total=end)

        return runner.run(progress, sink=stream)


def run(argv: list[str]) -> int:
    from ivpc.commands._options import split_script_args

    argv, script_args = split_script_args(argv)
    outcome = parse_args(_parser(), argv)
    if isinstance(outcome, int):
        return outcome
    args = outcome
    defines: dict[str, str] = dict(args.define)
    if args.duration is not None and not args.duration > 0:
        print("ivpc run: --duration must be > 0 seconds", file=sys.stderr)
        return EXIT_USAGE
    if not args.limit > 0:
        print("ivpc run: --limit must be > 0 seconds", file=sys.stderr)
        return EXIT_USAGE

    from ivpc.runtime.runner import Poke, RunOptions, parse_poke

    pokes: list[Poke] = []
    for text in args.poke:
        parsed = parse_poke(text)
        if isinstance(parsed, str):
            print(f"ivpc run: --poke {parsed}", file=sys.stderr)
            return EXIT_USAGE
        pokes.append(parsed)
    until = None
    if args.until:
        from ivpc.grammar.logic import parse_behavior_condition

        until, problems = parse_behavior_condition(args.until)
        if until.root is None:
            why = problems[0].message if problems else "it does not parse"
            print(f"ivpc run: --until '{args.until}': {why}", file=sys.stderr)
            return EXIT_USAGE

    from ivpc.sweep.requirements import Requirement, check_formula, parse_require

    requirements: list[Requirement] = []
    for number, text in enumerate(args.require, 1):
        name, formula = parse_require(text, number)
        problem = check_formula(formula)
        if problem is not None:
            print(f"ivpc run: --require '{formula}' does not parse: {problem}", file=sys.stderr)
            return EXIT_USAGE
        requirements.append(Requirement(name, formula))

    from ivpc.report import make_console, print_diagnostics, summary_line

    console = make_console(sys.stderr)
    if any(f.endswith(".sh") for f in args.files):  # a launch script: trace it, run what it would start
        from ivpc.commands.nsplug import run as nsplug
        from ivpc.diagnostics import refusals
        from ivpc.fleet.launched import for_run

        launched = for_run(args.files, script_args, nsplug)
        if isinstance(launched, int):
            return launched
        if not args.quiet or refusals(launched.diagnostics):
            print_diagnostics(console, launched.diagnostics)
        if refusals(launched.diagnostics) or not launched.paths:
            console.print(f"ivpc run: {args.files[0]} would start no community it made a .moos file for")
            return EXIT_INPUT_ERRORS
        args.files = launched.paths
    options = RunOptions(duration=args.duration, until=until, pokes=tuple(pokes), default_pokes=not args.no_deploy,
                         seed=args.seed, limit=args.limit, post_ipf=args.ipf,
                         finish_on_evaluation=not args.keep_running,
                         # --require reads the whole run (ivpc.sweep.requirements); otherwise the logs are
                         # streamed to disk and memory does not grow with mission time.
                         keep_logs=bool(requirements))
    prepared = prepare_plan(args.files, defines, "ivpc run", options)
    if isinstance(prepared, int):
        return prepared
    plan, runner, diagnostics = prepared.plan, prepared.runner, prepared.diagnostics
    if plan is None or runner is None:
        print_diagnostics(console, diagnostics)
        console.print(summary_line(diagnostics) + ": the mission is refused")
        return EXIT_INPUT_ERRORS
    if diagnostics and not args.quiet:
        print_diagnostics(console, diagnostics)
        if any(d.severity.value == "error" for d in diagnostics):
            console.print(summary_line(diagnostics) + ": MOOS-IvP launches this mission, so it runs; the summary "
                                                      "shows what happens")
    # Named after the mission's first .moos file, also when run from its plan (same log either way).
    mission = os.path.basename(plan.communities[0].source) if plan.communities else os.path.basename(args.files[0])
    out = args.out or f"run_{os.path.splitext(mission)[0]}"

    from ivpc.runtime.outputs import OutputStream, summary_text, write_outputs

    # The logs are streamed to disk as the run goes (memory does not grow with mission time).
    try:
        stream = OutputStream(out, mission, runner.records, logstart=args.logstart)
    except OSError as exc:
        print(f"ivpc run: cannot write to '{out}': {exc.strerror or exc}", file=sys.stderr)
        return EXIT_USAGE
    try:
        result = _run_with_progress(runner, stream, args.duration or args.limit, console, quiet=args.quiet)
        written = write_outputs(result, out, mission, logstart=args.logstart, plots=not args.no_plot, stream=stream)
    except OSError as exc:
        stream.discard()
        print(f"ivpc run: cannot write to '{out}': {exc.strerror or exc}", file=sys.stderr)
        return EXIT_USAGE
    except BaseException:
        stream.discard()
        raise
    if args.append_report:
        from ivpc.runtime.outputs import append_reports

        try:
            appended = append_reports(result, plan)
        except OSError as exc:
            print(f"ivpc run: cannot append the report: {exc.strerror or exc}", file=sys.stderr)
            return EXIT_USAGE
        written.extend(appended)
    if not args.quiet:
        sys.stdout.write(summary_text(result))
        sys.stdout.write(f"wrote {len(written)} files to {out}/\n")
    if requirements:
        from ivpc.sweep.requirements import robustness

        for requirement in requirements:
            value, missing = robustness(result, requirement)
            verdict = missing or ("satisfied" if value >= 0 else "violated")
            sys.stdout.write(f"requirement {requirement.name}: robustness {value!r} ({verdict})\n")
    code = EXIT_INTERRUPTED if result.interrupted else EXIT_OK
    if code == EXIT_OK and args.expect is not None:
        from ivpc.runtime.evaluation import overall_grade

        grade = overall_grade(result.evaluations)
        if grade != args.expect:
            why = ("the mission has no evaluator (pMissionEval)" if grade is None
                   else f"the mission graded {grade}")
            print(f"ivpc run: expected {args.expect}, but {why}", file=sys.stderr)
            code = EXIT_INPUT_ERRORS
    if args.view:
        from ivpc.commands.view import make_view, open_page

        sources = [c.source for c in plan.communities if os.path.isfile(c.source)]
        page = make_view([out], None, sources, quiet=args.quiet, prog="ivpc run")
        if isinstance(page, int):
            return code or page
        open_page(page, serve=False, port=0, no_open=args.no_open, prog="ivpc run")
    return code
