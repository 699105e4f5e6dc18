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
from collections.abc import Callable
from typing import TYPE_CHECKING

from ivpc.cli import EXIT_INPUT_ERRORS, EXIT_INTERRUPTED, EXIT_OK, EXIT_USAGE
from ivpc.commands._options import add_define_option, parse_args

if TYPE_CHECKING:
    from ivpc.ir.condition import Condition
    from ivpc.runtime.plan import CompiledPlan
    from ivpc.sweep.cluster import DaskExecutor
    from ivpc.sweep.design import RunKey
    from ivpc.sweep.execute import LocalExecutor, RunSettings, Task, TaskMaker
    from ivpc.sweep.metrics import Row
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
    p.add_argument("--search", choices=("falsify",),
                   help="instead of a design, search the factors for runs that violate a requirement")
    p.add_argument("--method", choices=("ce", "anneal", "tpe", "cmaes", "random"), default="ce",
                   help="the search: cross-entropy (default), simulated annealing, Optuna's TPE or CMA-ES, random")
    p.add_argument("--budget", type=int, default=50, help="runs a search may spend (default 50)")
    p.add_argument("--batch", type=int, default=0, help="runs a search sends at once (default: twice the workers)")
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
    p.add_argument("--require", action="append", default=[], metavar="[NAME=]STL",
                   help="a requirement in Signal Temporal Logic, e.g. 'safe=always (min_range >= 10)' (repeatable)")
    p.add_argument("--no-plots", action="store_true", help="do not write plots/")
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
    from ivpc.sweep.requirements import parse_require

    for text in args.require:
        name, formula = parse_require(text, len(spec.requirements) + 1)
        spec.requirements[name] = formula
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


def _condition(text: str, what: str, spec: SweepSpec, key: tuple[str, ...]) -> Condition | SweepError:
    from ivpc.grammar.logic import parse_behavior_condition

    condition, problems = parse_behavior_condition(text)
    if condition.root is None:
        why = problems[0].message if problems else "it does not parse"
        return spec.error(key, f"{what} '{text}': {why}", "write a logic condition, e.g. RETURN = true")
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

    if args.search:
        problem = _search_problem(spec, args)
        if problem is not None:
            return _errors([problem])
    elif spec.design.kind == "grid":
        for factor in grid_problems(spec.factors):
            where = factor.where
            return _errors([SweepError(where.file, where.line, where.col,
                                       f"factor `{factor.name}` is a continuous distribution; a grid needs levels",
                                       "give a list or a range with a step, or use design random/lhs/sobol/halton")])
    errors: list[SweepError] = []
    until = None
    if spec.run.until:
        found = _condition(spec.run.until, "until", spec, ("run", "until"))
        if isinstance(found, SweepError):
            errors.append(found)
        else:
            until = found
    conditions: list[tuple[str, Condition]] = []
    for name, text in spec.metrics.conditions.items():
        found = _condition(text, f"metric condition {name}", spec, ("metrics", "conditions", name))
        if isinstance(found, SweepError):
            errors.append(found)
        else:
            conditions.append((name, found))
    from ivpc.sweep.requirements import Requirement, check_formula

    requirements: list[Requirement] = []
    for name, formula in spec.requirements.items():
        why = check_formula(formula)
        if why is not None:
            errors.append(spec.error(("requirements", name), f"requirement {name} '{formula}' does not parse: {why}",
                                     "write STL such as: always (min_range >= 10)"))
        requirements.append(Requirement(name, formula))
    from ivpc.runtime.runner import Poke, parse_poke

    pokes: list[Poke] = []
    for text in spec.run.pokes:
        parsed = parse_poke(text)
        if isinstance(parsed, str):
            errors.append(spec.error(("run", "pokes"), f"poke {parsed}", "write T:VAR=VALUE"))
        else:
            pokes.append(parsed)
    if errors:
        return _errors(errors)

    points = [()] if args.search else design_points(spec.factors, spec.design.kind, spec.design.samples, spec.seed)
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

    from ivpc.sweep.execute import RunSettings, TaskMaker

    settings = RunSettings(targets=tuple(targets), duration=spec.run.duration, until=until, limit=spec.run.limit,
                           deploy=spec.run.deploy, pokes=tuple(pokes), wall_limit=spec.run.wall_limit,
                           metrics=spec.metrics, user_metrics=tuple(spec.user_metrics), conditions=tuple(conditions),
                           requirements=tuple(requirements), source=spec.source or "command line")
    maker = TaskMaker(plans, settings)
    tasks = [] if args.search else [maker.task(key, plan_id(key)) for key in keys]
    mission = os.path.splitext(os.path.basename(spec.missions[0]))[0]
    out = args.out or f"sweep_{mission}"
    return _execute(out, plans, settings, tasks, spec, args, maker)


def _search_problem(spec: SweepSpec, args: argparse.Namespace) -> SweepError | None:
    from ivpc.sweep.factors import macro_name
    from ivpc.sweep.spec import SweepError

    if not spec.requirements:
        return spec.error((), "--search falsify needs a requirement to falsify",
                          "add --require 'always (min_range >= 10)' or a [requirements] table")
    if not spec.factors:
        return spec.error((), "--search falsify needs a factor to search", "add --vary NAME=uniform(lo,hi)")
    for factor in spec.factors:
        if macro_name(factor.name) is not None:
            return SweepError(factor.where.file, factor.where.line, factor.where.col,
                              f"factor `{factor.name}`: a macro cannot be searched (each value is another mission)",
                              "sweep the macro with a design, or search each macro value separately")
    if args.budget < 1 or args.batch < 0:
        return SweepError("", 0, 0, "--budget must be >= 1 and --batch >= 0")
    return None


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


def _execute(out: str, plans: dict[str, CompiledPlan], settings: RunSettings, tasks: list[Task], spec: SweepSpec,
             args: argparse.Namespace, maker: TaskMaker) -> int:
    from ivpc.sweep.cluster import ClusterUnavailable, DaskExecutor
    from ivpc.sweep.execute import LocalExecutor
    from ivpc.sweep.falsify import SearchUnavailable
    from ivpc.sweep.results import Journal, full_row, write_counterexamples, write_results

    factors = [f.name for f in spec.factors]
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as exc:
        print(f"{PROG}: cannot create '{out}': {exc.strerror or exc}", file=sys.stderr)
        return EXIT_USAGE
    journal = Journal(out)
    wanted = {t.hash for t in tasks}
    done: dict[str, dict[str, float | str | int]] = {}
    if args.resume:
        done = {h: r for h, r in journal.read().items() if (h in wanted or args.search) and r.get("status") == "ok"}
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
    kept = len(rows)
    failures = 0
    jobs = args.jobs if args.jobs > 0 else (os.cpu_count() or 1)
    total = args.budget if args.search else len(todo)
    show = sys.stderr.isatty() and not args.quiet
    interrupted = False
    bar = None
    if show:
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

        from ivpc.report import make_console

        bar = Progress(TextColumn("runs"), BarColumn(), MofNCompleteColumn(), TextColumn("{task.fields[failed]} failed"),
                       TextColumn("ETA"), TimeRemainingColumn(), console=make_console(sys.stderr), transient=True)
        progress_task = bar.add_task("sweep", total=total, failed=0)
        bar.start()
    by_index: dict[int, Task] = {t.key.index: t for t in tasks}

    def on_result(task: Task, row: Row) -> None:
        nonlocal failures
        full = full_row(task, row)
        journal.append(full)
        rows.append(full)
        by_index[task.key.index] = task
        if full["status"] != "ok":
            failures += 1
        if bar is not None:
            bar.update(progress_task, advance=1, failed=failures)

    executor: LocalExecutor | DaskExecutor
    try:
        try:
            executor = (DaskExecutor(args.scheduler, plans, settings) if args.scheduler
                        else LocalExecutor(plans, settings, jobs))
        except ClusterUnavailable as exc:
            print(f"{PROG}: {exc}", file=sys.stderr)
            return EXIT_USAGE
        with executor:
            if args.search:
                _falsify(spec, args, maker, executor, on_result, rows, done, jobs, by_index)
            else:
                executor.run(todo, on_result)
    except SearchUnavailable as exc:
        print(f"{PROG}: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        interrupted = True
    finally:
        if bar is not None:
            bar.stop()
        journal.close()
    try:
        written = write_results(out, rows, factors)
        examples = write_counterexamples(out, rows, by_index, plans, settings, spec.requirements)
        if not args.no_plots and rows:
            written += _plots(out, rows, factors, by_index, plans, settings)
    except OSError as exc:
        print(f"{PROG}: cannot write to '{out}': {exc.strerror or exc}", file=sys.stderr)
        return EXIT_USAGE
    if not args.quiet:
        failed = sum(1 for r in rows if r.get("status") != "ok")
        resumed = f" ({kept} kept from an earlier sweep)" if kept else ""
        planned = args.budget if args.search else len(tasks)
        print(f"{len(rows)} of {planned} runs{resumed}, {failed} failed; wrote {len(written)} files to {out}/")
        if spec.requirements:
            violated = sum(1 for r in rows if r.get("satisfied") == 0.0)
            where = f"; counterexamples in {out}/counterexamples/" if examples else ""
            print(f"{violated} runs violate a requirement{where}")
    if interrupted:
        print(f"{PROG}: interrupted; `--resume` finishes the runs left", file=sys.stderr)
        return EXIT_INTERRUPTED
    return EXIT_OK


def _plots(out: str, rows: list[dict[str, float | str | int]], factors: list[str], by_index: dict[int, Task],
           plans: dict[str, CompiledPlan], settings: RunSettings) -> list[str]:
    from ivpc.runtime.runner import RunResult
    from ivpc.sweep.execute import replay
    from ivpc.sweep.plots import write_plots
    from ivpc.sweep.results import columns_of, metric_columns, summary_rows

    ordered = sorted(rows, key=lambda r: int(r["run"]))
    columns = columns_of(ordered, factors)
    summary, _ = summary_rows(ordered, columns, factors)

    def again(index: int) -> RunResult | None:
        task = by_index.get(index)
        return None if task is None else replay(plans[task.plan_id], settings, task.key)

    score = "robustness" if settings.requirements else "mission_time"
    return write_plots(out, ordered, factors, metric_columns(ordered, columns, factors), summary, again, score)


def _falsify(spec: SweepSpec, args: argparse.Namespace, maker: TaskMaker, executor: LocalExecutor | DaskExecutor,
             on_result: Callable[[Task, Row], None], rows: list[dict[str, float | str | int]],
             done: dict[str, dict[str, float | str | int]], jobs: int, by_index: dict[int, Task]) -> None:
    """The active search: each batch of points becomes runs on the executor; the objective of a
    run is its least robustness (inf when it failed)."""
    from ivpc.sweep.design import RunKey, run_seed
    from ivpc.sweep.falsify import Point, search

    def evaluate(points: list[Point]) -> list[float]:
        start = len(rows)
        batch: list[Task] = []
        scores: dict[int, float] = {}
        for offset, point in enumerate(points):
            index = start + offset
            task = maker.task(RunKey(index, index, 0, run_seed(spec.seed, index, 0), point), "[]")
            previous = done.get(task.hash)
            if previous is not None:
                rows.append({**previous, "run": index, "point": index, "repeat": 0})
                by_index[index] = task
                scores[index] = _objective(previous, spec)
            else:
                batch.append(task)

        def collect(task: Task, row: Row) -> None:
            on_result(task, row)
            scores[task.key.index] = _objective(rows[-1], spec)

        executor.run(batch, collect)
        return [scores[start + i] for i in range(len(points))]

    search(spec.factors, evaluate, method=args.method, budget=args.budget, batch=args.batch or 2 * jobs,
           seed=spec.seed)


def _objective(row: dict[str, float | str | int], spec: SweepSpec) -> float:
    import math

    value = row.get("robustness")
    if row.get("status") != "ok" or not isinstance(value, float) or math.isnan(value):
        return math.inf
    return value
