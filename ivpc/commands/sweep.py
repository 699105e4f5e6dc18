"""`ivpc sweep sweep.toml | MISSION.moos... [--vary NAME=VALUES ...]`: many runs of one mission.

Each run is a pure function of the compiled plan, the factors' values and a seed (derived from
the master `--seed`), run in-process in local worker processes (`-j N`, default every core).
Factors: nsplug macros (`-D:NAME`), behavior parameters by behavior name (`waypt_survey.speed`,
applied as an `updates` post and checked by the behavior's schema), app parameters
(`uSimMarine.start_x`) and pokes (`poke:T:VAR`). Designs: grid, random, lhs, sobol, halton.
Results go to `--out DIR` (default `sweep_<mission>`): results.csv, results.parquet,
summary.csv and the journal runs.jsonl that `--resume` reads to skip finished runs.
docs/sweep.md has the sweep file's schema and the metrics.

Exit codes: 0 the sweep ran (failed runs are rows of the results), 1 errors in the sweep file or
the mission, 2 usage or I/O, 130 interrupted (the results so far are written).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from typing import TYPE_CHECKING

from ivpc.cli import EXIT_INPUT_ERRORS, EXIT_INTERRUPTED, EXIT_OK, EXIT_USAGE
from ivpc.commands._options import add_define_option, parse_args

if TYPE_CHECKING:
    from ivpc.ir.condition import Condition
    from ivpc.runtime.plan import CompiledPlan
    from ivpc.sweep.design import RunKey
    from ivpc.sweep.execute import RunSettings, Task
    from ivpc.sweep.spec import SweepError, SweepSpec

PROG = "ivpc sweep"


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog=PROG, description="Run a mission many times: factors, designs, repeats.",
                                epilog="Exit codes: 0 the sweep ran, 1 errors in the sweep or the mission, "
                                       "2 usage or I/O error, 130 interrupted (results so far written).")
    p.add_argument("files", nargs="+", help="a sweep file (.toml), or the mission's .moos files")
    p.add_argument("--vary", action="append", default=[], metavar="NAME=VALUES",
                   help="a factor: NAME=a,b,c | range(lo,hi,step) | uniform(lo,hi) | normal(mean,std[,lo,hi]) | "
                        "choice(a,b); NAME is BEHAVIOR.PARAM, APP.PARAM, -D:MACRO or poke:T:VAR (repeatable)")
    p.add_argument("--design", choices=("grid", "random", "lhs", "sobol", "halton"), help="the design (default grid)")
    p.add_argument("--samples", type=int, help="points of a random/lhs/sobol/halton design (default 10)")
    p.add_argument("--repeats", type=int, help="runs per design point (default 1)")
    p.add_argument("--seed", type=int, help="the master seed (default 0)")
    p.add_argument("--out", help="results folder (default sweep_<mission>)")
    p.add_argument("-j", "--jobs", type=int, default=0, help="local worker processes (default: every core)")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                   help="run on this Dask distributed scheduler instead of local workers (pip install 'ivpc[dask]')")
    p.add_argument("--resume", action="store_true", help="keep the finished runs of --out and run only the rest")
    add_define_option(p, help="a fixed nsplug macro (repeatable)")
    p.add_argument("--duration", type=float, help="run exactly this many seconds of mission time")
    p.add_argument("--until", metavar="CONDITION", help="end each run when this condition holds")
    p.add_argument("--limit", type=float, help="longest run without --duration (default 3600 s)")
    p.add_argument("--wall-limit", type=float, help="real seconds before a run is recorded as failed (default 600)")
    p.add_argument("--poke", action="append", default=[], metavar="T:VAR=VALUE", help="a poke of every run")
    p.add_argument("--no-deploy", action="store_true", help="do not press the viewer's DEPLOY button at t=0")
    p.add_argument("--metric", action="append", default=[], metavar="STAT:VAR",
                   help="a user metric: last|min|max|mean of a variable (STAT:COMMUNITY/VAR for one community)")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress bar and no summary")
    return p


def _join_vary(argv: list[str]) -> list[str]:
    """`--vary -D:X=a,b` as `--vary=-D:X=a,b` (argparse would take `-D:...` for the -D option)."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        if argv[i] == "--vary" and i + 1 < len(argv):
            out.append(f"--vary={argv[i + 1]}")
            i += 2
            continue
        out.append(argv[i])
        i += 1
    return out


def _errors(errors: list[SweepError]) -> int:
    for error in errors:
        print(f"{PROG}: {error}", file=sys.stderr)
    return EXIT_INPUT_ERRORS


def _spec(args: argparse.Namespace) -> SweepSpec | int:
    from ivpc.sweep.spec import SweepSpec, parse_user_metric, parse_vary, read_sweep_file

    tomls = [f for f in args.files if f.lower().endswith(".toml")]
    if tomls:
        if len(args.files) != 1:
            print(f"{PROG}: a sweep file comes alone (its `mission` names the mission)", file=sys.stderr)
            return EXIT_USAGE
        if not os.path.isfile(tomls[0]):
            print(f"{PROG}: cannot read '{tomls[0]}': no such file", file=sys.stderr)
            return EXIT_USAGE
        spec, problems = read_sweep_file(tomls[0])
        if spec is None:
            return _errors(problems)
    else:
        spec = SweepSpec(missions=list(args.files))
    for text in args.vary:
        factor = parse_vary(text)
        if isinstance(factor, str):
            print(f"{PROG}: {factor}", file=sys.stderr)
            return EXIT_USAGE
        spec.factors = [f for f in spec.factors if f.name != factor.name] + [factor]
    for text in args.metric:
        metric = parse_user_metric(text)
        if isinstance(metric, str):
            print(f"{PROG}: --metric {metric}", file=sys.stderr)
            return EXIT_USAGE
        spec.user_metrics.append(metric)
    spec.defines.update(dict(args.define))
    if args.design:
        spec.design = spec.design.model_copy(update={"kind": args.design})
    if args.samples is not None:
        if args.samples < 1:
            print(f"{PROG}: --samples must be >= 1", file=sys.stderr)
            return EXIT_USAGE
        spec.design = spec.design.model_copy(update={"samples": args.samples})
    for name, value, low in (("repeats", args.repeats, 1), ("seed", args.seed, 0)):
        if value is not None:
            if value < low:
                print(f"{PROG}: --{name} must be >= {low}", file=sys.stderr)
                return EXIT_USAGE
            setattr(spec, name, value)
    updates: dict[str, object] = {}
    for name, value in (("duration", args.duration), ("limit", args.limit), ("wall_limit", args.wall_limit)):
        if value is not None:
            if not value > 0:
                print(f"{PROG}: --{name.replace('_', '-')} must be > 0 seconds", file=sys.stderr)
                return EXIT_USAGE
            updates[name] = value
    if args.until:
        updates["until"] = args.until
    if args.poke:
        updates["pokes"] = [*spec.run.pokes, *args.poke]
    if args.no_deploy:
        updates["deploy"] = False
    spec.run = spec.run.model_copy(update=updates)
    return spec


def _condition(text: str, what: str, spec: SweepSpec) -> Condition | SweepError:
    from ivpc.grammar.logic import parse_behavior_condition
    from ivpc.sweep.spec import SweepError

    condition, problems = parse_behavior_condition(text)
    if condition.root is None:
        why = problems[0].message if problems else "it does not parse"
        return SweepError(spec.source, 1, 1, f"{what} '{text}': {why}", "write a logic condition, e.g. RETURN = true")
    return condition


def run(argv: list[str]) -> int:
    outcome = parse_args(_parser(), _join_vary(argv))
    if isinstance(outcome, int):
        return outcome
    args = outcome
    spec = _spec(args)
    if isinstance(spec, int):
        return spec
    for path in spec.missions:
        if not os.path.isfile(path):
            print(f"{PROG}: cannot read the mission '{path}': no such file", file=sys.stderr)
            return EXIT_USAGE
        if path.endswith(".sh"):
            print(f"{PROG}: {path}:1:1: a launch script is not yet a sweep's mission; run it once with "
                  "`ivpc run`, then sweep the .moos files it made", file=sys.stderr)
            return EXIT_USAGE
    from ivpc.sweep.design import design_points, grid_problems, runs_of
    from ivpc.sweep.factors import Target, check_values, macro_name, resolve, value_text
    from ivpc.sweep.spec import SweepError

    if spec.design.kind == "grid":
        for factor in grid_problems(spec.factors):
            where = factor.where
            return _errors([SweepError(where.file, where.line, where.col,
                                       f"factor `{factor.name}` is a continuous distribution; a grid needs levels",
                                       "give a list or a range with a step, or use design random/lhs/sobol/halton")])
    errors: list[SweepError] = []
    until = None
    if spec.run.until:
        found = _condition(spec.run.until, "until", spec)
        if isinstance(found, SweepError):
            errors.append(found)
        else:
            until = found
    conditions: list[tuple[str, Condition]] = []
    for name, text in spec.metrics.conditions.items():
        found = _condition(text, f"metric condition {name}", spec)
        if isinstance(found, SweepError):
            errors.append(found)
        else:
            conditions.append((name, found))
    from ivpc.runtime.runner import Poke, parse_poke

    pokes: list[Poke] = []
    for text in spec.run.pokes:
        parsed = parse_poke(text)
        if isinstance(parsed, str):
            errors.append(SweepError(spec.source, 1, 1, f"poke {parsed}"))
        else:
            pokes.append(parsed)
    if errors:
        return _errors(errors)

    points = design_points(spec.factors, spec.design.kind, spec.design.samples, spec.seed)
    keys = runs_of(points, spec.repeats, spec.seed)
    macros = {f.name: m for f in spec.factors if (m := macro_name(f.name)) is not None}

    def plan_id(key: RunKey) -> str:
        values = key.value_map()
        return json.dumps(sorted((macro, value_text(values[n])) for n, macro in macros.items()))

    plans: dict[str, CompiledPlan] = {}
    for key in keys:
        pid = plan_id(key)
        if pid in plans:
            continue
        defines = {**spec.defines, **dict(json.loads(pid))}
        built = _compile(spec.missions, defines)
        if isinstance(built, int):
            return built
        plans[pid] = built
    first = plans[plan_id(keys[0])]
    targets: list[Target] = []
    for factor in spec.factors:
        target = resolve(factor, first)
        if isinstance(target, SweepError):
            errors.append(target)
            continue
        errors.extend(check_values(target, factor, first))
        targets.append(target)
    if errors:
        return _errors(errors)

    from ivpc.sweep.execute import RunSettings, make_tasks

    settings = RunSettings(targets=tuple(targets), duration=spec.run.duration, until=until, limit=spec.run.limit,
                           deploy=spec.run.deploy, pokes=tuple(pokes), wall_limit=spec.run.wall_limit,
                           metrics=spec.metrics, user_metrics=tuple(spec.user_metrics), conditions=tuple(conditions),
                           source=spec.source or "command line")
    tasks = make_tasks(plans, settings, keys, plan_id)
    mission = os.path.splitext(os.path.basename(spec.missions[0]))[0]
    out = args.out or f"sweep_{mission}"
    return _execute(out, plans, settings, tasks, [f.name for f in spec.factors], args)


def _compile(missions: list[str], defines: dict[str, str]) -> CompiledPlan | int:
    from ivpc.commands.run import prepare_plan
    from ivpc.report import make_console, print_diagnostics, summary_line

    prepared = prepare_plan(missions, defines, PROG)
    if isinstance(prepared, int):
        return prepared
    if prepared.plan is None:
        console = make_console(sys.stderr)
        print_diagnostics(console, prepared.diagnostics)
        shown = ", ".join(f"{k}={v}" for k, v in sorted(defines.items()))
        console.print(summary_line(prepared.diagnostics) + ": the mission is refused"
                      + (f" (with {shown})" if shown else ""))
        return EXIT_INPUT_ERRORS
    return prepared.plan


def _execute(out: str, plans: dict[str, CompiledPlan], settings: RunSettings, tasks: list[Task], factors: list[str],
             args: argparse.Namespace) -> int:
    from ivpc.sweep.execute import run_local
    from ivpc.sweep.metrics import Row
    from ivpc.sweep.results import Journal, full_row, write_results

    try:
        os.makedirs(out, exist_ok=True)
    except OSError as exc:
        print(f"{PROG}: cannot create '{out}': {exc.strerror or exc}", file=sys.stderr)
        return EXIT_USAGE
    journal = Journal(out)
    wanted = {t.hash for t in tasks}
    done: dict[str, dict[str, float | str | int]] = {}
    if args.resume:
        done = {h: r for h, r in journal.read().items() if h in wanted and r.get("status") == "ok"}
    elif os.path.exists(journal.path):
        os.unlink(journal.path)
    todo: list[Task] = []
    rows: list[dict[str, float | str | int]] = []
    for task in tasks:
        previous = done.get(task.hash)
        if previous is not None:
            rows.append({**previous, "run": task.key.index, "point": task.key.point, "repeat": task.key.repeat})
        else:
            todo.append(task)
    failures = 0
    jobs = args.jobs if args.jobs > 0 else (os.cpu_count() or 1)
    show = sys.stderr.isatty() and not args.quiet
    interrupted = False
    progress_update = None
    bar = None
    if show:
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

        from ivpc.report import make_console

        bar = Progress(TextColumn("runs"), BarColumn(), MofNCompleteColumn(), TextColumn("{task.fields[failed]} failed"),
                       TextColumn("ETA"), TimeRemainingColumn(), console=make_console(sys.stderr), transient=True)
        progress_task = bar.add_task("sweep", total=len(todo), failed=0)
        bar.start()

        def progress_update(failed: int) -> None:
            assert bar is not None
            bar.update(progress_task, advance=1, failed=failed)

    def on_result(task: Task, row: Row) -> None:
        nonlocal failures
        full = full_row(task, row)
        journal.append(full)
        rows.append(full)
        if full["status"] != "ok":
            failures += 1
        if progress_update is not None:
            progress_update(failures)

    try:
        if args.scheduler:
            from ivpc.sweep.cluster import ClusterUnavailable, run_dask

            try:
                run_dask(args.scheduler, plans, settings, todo, on_result)
            except ClusterUnavailable as exc:
                print(f"{PROG}: {exc}", file=sys.stderr)
                return EXIT_USAGE
        else:
            run_local(plans, settings, todo, jobs, on_result)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        if bar is not None:
            bar.stop()
        journal.close()
    try:
        written = write_results(out, rows, factors)
    except OSError as exc:
        print(f"{PROG}: cannot write to '{out}': {exc.strerror or exc}", file=sys.stderr)
        return EXIT_USAGE
    if not args.quiet:
        failed = sum(1 for r in rows if r.get("status") != "ok")
        kept = len(tasks) - len(todo)
        resumed = f" ({kept} kept from an earlier sweep)" if kept else ""
        print(f"{len(rows)} of {len(tasks)} runs{resumed}, {failed} failed; wrote {len(written)} files to {out}/")
    if interrupted:
        print(f"{PROG}: interrupted; `--resume` finishes the {len(tasks) - len(rows)} runs left", file=sys.stderr)
        return EXIT_INTERRUPTED
    return EXIT_OK
