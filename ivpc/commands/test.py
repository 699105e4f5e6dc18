"""`ivpc test [PATH ...]`: run every self-grading mission under PATH and check its grade.

A self-grading mission is a `.moos` file that launches pMissionEval (or a fleet file or launch
script beside a template that does), or a case of an `ivpc.toml` `[[test.cases]]` table: a stem mission, its
`.xmoos` / `.xbhv` patches (applied as nspatch does, ivpc.grammar.nspatch), macros, pokes and the
grade it must get (`expect`, default pass). Each case is an `ivpc run` of its own in a worker
process (`-j N`, default the number of cores): no ports and no shared files, so runs never
interfere; its outputs go to `--out DIR/<case>/` (kept) or a temporary folder (removed).

The table shows each case's mission, variation, grade, expected grade, mission time and wall time;
`--junit FILE` writes JUnit XML for CI. Exit codes: 0 every grade as expected, 1 a grade differs
(or a case is refused), 2 usage or I/O (no case found), 130 interrupted.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import re
import shutil
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import dataclass, field, replace
from pathlib import Path
from xml.etree import ElementTree

from ivpc.cli import EXIT_INPUT_ERRORS, EXIT_INTERRUPTED, EXIT_OK, EXIT_USAGE
from ivpc.commands._options import add_define_option, parse_args

_EVALUATOR = re.compile(r"^\s*ProcessConfig\s*=\s*pMissionEval\b", re.IGNORECASE | re.MULTILINE)
_SKIP_DIRS = {".git", ".venv", "node_modules", "__pycache__"}


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="ivpc test", description="Run self-grading missions and check their grades.",
                                epilog="Exit codes: 0 every grade as expected, 1 a grade differs or a case is "
                                       "refused, 2 usage or I/O error (or no case found), 130 interrupted.")
    p.add_argument("paths", nargs="*", default=["."], metavar="PATH",
                   help="folders to search, .moos files, launch scripts or ivpc.toml files (default: .)")
    p.add_argument("-j", "--jobs", type=int, default=os.cpu_count() or 1,
                   help="cases run at once (default: the number of cores)")
    p.add_argument("--junit", metavar="FILE", help="also write the results as JUnit XML")
    p.add_argument("--out", metavar="DIR", help="keep each case's outputs in DIR/<case>/ (default: not kept)")
    p.add_argument("--seed", type=int, help="seed of every case (default: each case's own, 0)")
    p.add_argument("--limit", type=float, default=3600.0,
                   help="longest run of a case without a grade (default 3600 s of mission time)")
    add_define_option(p, help="an nsplug macro for every case (repeatable)")
    p.add_argument("-k", metavar="TEXT", dest="select", help="run only the cases whose label contains TEXT")
    p.add_argument("--list", action="store_true", help="list the cases found and run none")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress bar; print only the cases not as expected")
    return p


@dataclass(frozen=True)
class Case:
    """One mission to run and the grade it must get."""

    mission: str  # a .moos file, a launch script or a fleet file (.toml)
    expect: str = "pass"
    name: str | None = None
    patches: tuple[str, ...] = ()
    defines: tuple[tuple[str, str], ...] = ()
    pokes: tuple[str, ...] = ()
    args: tuple[str, ...] = ()
    seed: int = 0
    duration: float | None = None
    limit: float | None = None

    @property
    def label(self) -> str:
        return self.name or _relative(self.mission)

    @property
    def variation(self) -> str:
        parts = [os.path.basename(p) for p in self.patches] + [f"{k}={v}" for k, v in self.defines]
        parts += list(self.args)
        return " ".join(parts) or "-"

    @property
    def slug(self) -> str:
        text = f"{self.label}_{self.variation}" if self.variation != "-" else self.label
        return re.sub(r"[^A-Za-z0-9_.-]+", "_", text).strip("_.") or "case"


@dataclass(frozen=True)
class CaseResult:
    """What a case gave: `grade` (pass, fail, pending; None without an evaluator, or refused),
    `ok` when it is the expected one, `detail` (the deciding condition or why it did not run)."""

    case: Case
    grade: str | None
    ok: bool
    detail: str
    mission_time: float = 0.0
    wall_time: float = 0.0
    report_lines: tuple[str, ...] = ()
    refused: bool = False
    evaluation: dict[str, object] = field(default_factory=dict)


def _relative(path: str) -> str:
    try:
        rel = os.path.relpath(path)
    except ValueError:
        return path
    return path if rel.startswith("../..") else rel


# ----------------------------------------------------------------------------------------- discovery


def _has_evaluator(path: str) -> bool:
    try:
        with open(path, encoding="utf-8", errors="replace") as handle:
            return bool(_EVALUATOR.search(handle.read()))
    except OSError:
        return False


def _toml_cases(path: str) -> list[Case] | str:
    """The `[[test.cases]]` of an ivpc.toml, paths made absolute; or the error text."""
    from ivpc.checker.config import load_config_file
    config, diags = load_config_file(Path(path))
    if diags:
        return "\n".join(f"ivpc test: {d}" for d in diags)
    if config is None:
        return []
    folder = os.path.dirname(os.path.abspath(path))
    cases: list[Case] = []
    for spec in config.test.cases:
        cases.append(Case(
            mission=os.path.join(folder, spec.mission), expect=spec.expect, name=spec.name,
            patches=tuple(os.path.join(folder, p) for p in spec.patches),
            defines=tuple(sorted(spec.defines.items())), pokes=spec.pokes, args=spec.args, seed=spec.seed,
            duration=spec.duration, limit=spec.limit))
    return cases


def _folder_cases(folder: str) -> list[Case] | str:
    """The cases of one folder: its ivpc.toml's, then every .moos with an evaluator that no case
    names (a template's evaluator is run through the folder's fleet file, else its launch script)."""
    cases: list[Case] = []
    toml = os.path.join(folder, "ivpc.toml")
    if os.path.isfile(toml):
        found = _toml_cases(toml)
        if isinstance(found, str):
            return found
        cases += found
    named = {os.path.abspath(c.mission) for c in cases} | {os.path.abspath(p) for c in cases for p in c.patches}
    try:
        names = sorted(os.listdir(folder))
    except OSError as exc:
        return f"ivpc test: cannot read '{folder}': {exc.strerror}"
    launch = os.path.join(folder, "launch.sh")
    templates = False
    for name in names:
        path = os.path.abspath(os.path.join(folder, name))
        if not name.endswith(".moos") or path in named or not os.path.isfile(path) or not _has_evaluator(path):
            continue
        if name.startswith(("meta_", "plug_", "targ_")):
            templates = True
            continue
        cases.append(Case(path))
    fleet = os.path.join(folder, "fleet.toml")
    runner = fleet if os.path.isfile(fleet) else launch
    if templates and os.path.isfile(runner) and os.path.abspath(runner) not in named:
        cases.append(Case(os.path.abspath(runner)))
    return cases


def discover(paths: list[str]) -> list[Case] | str:
    """Every case under the paths, in path order then folder order; or an error text."""
    cases: list[Case] = []
    for path in paths:
        if os.path.isdir(path):
            for folder, dirs, _files in os.walk(path):
                dirs[:] = sorted(d for d in dirs if d not in _SKIP_DIRS and not d.startswith((".", "run_")))
                found = _folder_cases(folder)
                if isinstance(found, str):
                    return found
                cases += found
        elif os.path.isfile(path):
            if os.path.basename(path) == "ivpc.toml":
                found = _toml_cases(path)
                if isinstance(found, str):
                    return found
                cases += found
            elif path.endswith((".moos", ".sh", ".toml")):
                cases.append(Case(os.path.abspath(path)))
            else:
                return f"ivpc test: {path}:1:1: not a .moos file, a launch script, a fleet file or an ivpc.toml"
        else:
            return f"ivpc test: cannot read '{path}': no such file or folder"
    unique: dict[Case, None] = dict.fromkeys(cases)
    return list(unique)


# ------------------------------------------------------------------------------------------- running


def _patched(case: Case, into: str) -> str:
    """Copy the stem's folder into `into`, apply the case's patches there; the mission to run.
    Raises OSError."""
    from ivpc.grammar.nspatch import apply_patch, read_patch

    stem_dir = os.path.dirname(case.mission)
    for name in os.listdir(stem_dir):
        source = os.path.join(stem_dir, name)
        if os.path.isfile(source) and os.path.getsize(source) < 4_000_000:
            shutil.copy2(source, os.path.join(into, name))
    mission = os.path.join(into, os.path.basename(case.mission))
    by_kind: dict[str, list[str]] = {"moos": [], "bhv": []}
    for patch in case.patches:
        by_kind["moos" if patch.endswith(".xmoos") else "bhv"].append(patch)
    for kind, patches in by_kind.items():
        if not patches:
            continue
        stem = mission if kind == "moos" else _stem_bhv(mission)
        with open(stem, encoding="utf-8") as handle:
            text = handle.read()
        parsed = []
        for patch in patches:
            with open(patch, encoding="utf-8") as handle:
                parsed.append(read_patch(handle.read(), kind))
        with open(stem, "w", encoding="utf-8") as handle:
            handle.write(apply_patch(text, parsed))
    return mission


def _stem_bhv(mission: str) -> str:
    """The behavior file a .xbhv patch applies to: the one of the mission's name, else the only one."""
    folder = os.path.dirname(mission)
    same = os.path.splitext(mission)[0] + ".bhv"
    if os.path.isfile(same):
        return same
    found = sorted(n for n in os.listdir(folder) if n.endswith(".bhv"))
    if len(found) == 1:
        return os.path.join(folder, found[0])
    raise OSError(2, f"no behavior file named {os.path.basename(same)} for the .xbhv patches")


def run_case(case: Case, out: str | None, limit: float) -> CaseResult:
    """Run one case (in a worker process) and read its grade from its summary.json."""
    from ivpc.commands.run import run as ivpc_run

    start = time.perf_counter()
    scratch = tempfile.mkdtemp(prefix="ivpc-test-")
    try:
        target = os.path.join(out, case.slug) if out else os.path.join(scratch, "out")
        missions = [case.mission]
        if case.mission.endswith(".toml"):  # a fleet file: its targ files, made in the scratch folder
            made = _fleet_targets(case, os.path.join(scratch, "targ"))
            if isinstance(made, str):
                return CaseResult(case, None, False, made, refused=True, wall_time=time.perf_counter() - start)
            missions = made
        elif case.patches:
            os.makedirs(os.path.join(scratch, "mission"))
            try:
                missions = [_patched(case, os.path.join(scratch, "mission"))]
            except (OSError, UnicodeDecodeError) as exc:
                return CaseResult(case, None, False, f"cannot apply the patches: {exc}", refused=True,
                                  wall_time=time.perf_counter() - start)
        argv = [*missions, "--quiet", "--no-plot", "--out", target, "--seed", str(case.seed),
                "--limit", str(case.limit or limit)]
        if case.duration is not None:
            argv += ["--duration", str(case.duration)]
        for name, value in case.defines:
            argv += ["-D", f"{name}={value}"]
        for poke in case.pokes:
            argv += ["--poke", poke]
        if case.args:
            argv += ["--", *case.args]
        errors = io.StringIO()
        with contextlib.redirect_stderr(errors), contextlib.redirect_stdout(io.StringIO()):
            code = ivpc_run(argv)
        wall = time.perf_counter() - start
        if code not in (EXIT_OK, EXIT_INTERRUPTED):
            lines = [line for line in errors.getvalue().splitlines() if line.strip()]
            why = next((line for line in lines if ": error:" in line), lines[-1] if lines else f"exit {code}")
            return CaseResult(case, None, False, f"refused: {why.strip()}", wall_time=wall, refused=True)
        return _read_result(case, os.path.join(target, "summary.json"), wall)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def _fleet_targets(case: Case, into: str) -> list[str] | str:
    """`ivpc targ FLEET --out INTO` for a fleet case: the .moos files it made, or why not."""
    from ivpc.commands.targ import run as ivpc_targ

    if case.patches:
        return "refused: patches apply to a stem .moos, not to a fleet file"
    argv = [case.mission, "--out", into, *(f"-D{name}={value}" for name, value in case.defines)]
    errors = io.StringIO()
    with contextlib.redirect_stderr(errors), contextlib.redirect_stdout(io.StringIO()):
        code = ivpc_targ(argv)
    made = sorted(os.path.join(into, n) for n in os.listdir(into) if n.endswith(".moos")) if os.path.isdir(into) else []
    if code != EXIT_OK or not made:
        lines = [line for line in errors.getvalue().splitlines() if line.strip()]
        return f"refused: ivpc targ: {lines[-1].strip() if lines else f'exit {code}, no .moos file made'}"
    return made


def _read_result(case: Case, summary: str, wall: float) -> CaseResult:
    with open(summary, encoding="utf-8") as handle:
        data = json.load(handle)
    grade = data.get("grade")
    evaluation: dict[str, object] = data.get("evaluation", {})
    details, lines = [], []
    for community, item in evaluation.items():
        if not isinstance(item, dict):
            continue
        decided = item.get("deciding_condition")
        if isinstance(decided, dict):
            details.append(f"{community}: {decided.get('kind')} {decided.get('condition')}")
        if item.get("report_line"):
            lines.append(str(item["report_line"]))
    detail = "; ".join(details) if grade is not None else "no evaluator (pMissionEval) in the run"
    if grade == "pending":
        detail = f"not evaluated when the run stopped ({data.get('stop_reason')}); {detail}"
    return CaseResult(case, grade, grade == case.expect, detail, float(data.get("end_time", 0.0)), wall,
                      tuple(lines), evaluation=evaluation)


def run_cases(cases: list[Case], jobs: int, out: str | None, limit: float,
              done: Callable[[CaseResult], None] | None = None) -> list[CaseResult]:
    """Run the cases, `jobs` at a time (in-process for one job), in their order; `done` is called
    as each one finishes."""
    results: dict[int, CaseResult] = {}
    if jobs <= 1 or len(cases) <= 1:
        for index, case in enumerate(cases):
            results[index] = run_case(case, out, limit)
            if done is not None:
                done(results[index])
        return [results[i] for i in range(len(cases))]
    with ProcessPoolExecutor(max_workers=min(jobs, len(cases))) as pool:
        futures: dict[Future[CaseResult], int] = {pool.submit(run_case, c, out, limit): i for i, c in enumerate(cases)}
        try:
            for future in _as_completed(futures):
                results[futures[future]] = future.result()
                if done is not None:
                    done(results[futures[future]])
        except BaseException:
            pool.shutdown(wait=False, cancel_futures=True)
            raise
    return [results[i] for i in range(len(cases))]


def _as_completed(futures: dict[Future[CaseResult], int]) -> Iterator[Future[CaseResult]]:
    from concurrent.futures import as_completed

    yield from as_completed(futures)


# ------------------------------------------------------------------------------------------ reporting


def table(results: list[CaseResult]) -> str:
    """The results as aligned text columns."""
    head = ("mission", "variation", "grade", "expected", "mission time", "wall time", "")
    rows = [head]
    for r in results:
        mark = "ok" if r.ok else ("REFUSED" if r.refused else "WRONG GRADE")
        rows.append((r.case.label, r.case.variation, r.grade or "-", r.case.expect, f"{r.mission_time:.1f} s",
                     f"{r.wall_time:.1f} s", mark))
    widths = [max(len(row[i]) for row in rows) for i in range(len(head))]
    lines = ["  ".join(cell.ljust(widths[i]) for i, cell in enumerate(row)).rstrip() for row in rows]
    for r in results:
        if not r.ok:
            lines.append(f"{r.case.label} [{r.case.variation}]: expected {r.case.expect}, got {r.grade or 'no grade'}: "
                         f"{r.detail}")
    return "\n".join(lines) + "\n"


def junit_xml(results: list[CaseResult]) -> str:
    """The results as a JUnit XML document (one testsuite; a testcase per case)."""
    failures = sum(1 for r in results if not r.ok and not r.refused)
    errors = sum(1 for r in results if r.refused)
    suite = ElementTree.Element("testsuite", {
        "name": "ivpc test", "tests": str(len(results)), "failures": str(failures), "errors": str(errors),
        "time": f"{sum(r.wall_time for r in results):.3f}"})
    for r in results:
        name = r.case.label if r.case.variation == "-" else f"{r.case.label} [{r.case.variation}]"
        item = ElementTree.SubElement(suite, "testcase", {
            "classname": os.path.dirname(_relative(r.case.mission)).replace(os.sep, ".") or "missions",
            "name": name, "time": f"{r.wall_time:.3f}"})
        if r.refused:
            ElementTree.SubElement(item, "error", {"message": r.detail}).text = r.detail
        elif not r.ok:
            message = f"expected {r.case.expect}, got {r.grade or 'no grade'}"
            ElementTree.SubElement(item, "failure", {"message": message}).text = f"{message}: {r.detail}"
        out = [f"grade: {r.grade or '-'} at {r.mission_time:.1f} s of mission time; {r.detail}", *r.report_lines]
        ElementTree.SubElement(item, "system-out").text = "\n".join(out)
    ElementTree.indent(suite)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ElementTree.tostring(suite, encoding="unicode") + "\n"


def run(argv: list[str]) -> int:
    outcome = parse_args(_parser(), argv)
    if isinstance(outcome, int):
        return outcome
    args = outcome
    if args.jobs < 1:
        print("ivpc test: -j must be at least 1", file=sys.stderr)
        return EXIT_USAGE
    if not args.limit > 0:
        print("ivpc test: --limit must be > 0 seconds", file=sys.stderr)
        return EXIT_USAGE
    found = discover(args.paths)
    if isinstance(found, str):
        print(found, file=sys.stderr)
        return EXIT_USAGE
    cases = [c for c in found if args.select is None or args.select in f"{c.label} {c.variation}"]
    if args.seed is not None:
        cases = [replace(c, seed=args.seed) for c in cases]
    if args.define:
        cases = [replace(c, defines=tuple(sorted({**dict(c.defines), **dict(args.define)}.items()))) for c in cases]
    if not cases:
        where = " ".join(args.paths)
        print(f"ivpc test: no self-grading mission (a .moos with pMissionEval, or [[test.cases]] in an ivpc.toml) "
              f"under {where}", file=sys.stderr)
        return EXIT_USAGE
    if args.list:
        for case in cases:
            print(f"{case.label}  {case.variation}  expect {case.expect}")
        return EXIT_OK
    if args.out:
        try:
            os.makedirs(args.out, exist_ok=True)
        except OSError as exc:
            print(f"ivpc test: cannot write to '{args.out}': {exc.strerror or exc}", file=sys.stderr)
            return EXIT_USAGE
    start = time.perf_counter()
    try:
        results = _run_with_progress(cases, args)
    except KeyboardInterrupt:
        print("ivpc test: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    wall = time.perf_counter() - start
    bad = [r for r in results if not r.ok]
    if args.quiet:
        if bad:
            sys.stdout.write(table(bad))
    else:
        sys.stdout.write(table(results))
        print(f"{len(results)} cases in {wall:.1f} s with {min(args.jobs, len(cases))} jobs: "
              f"{len(results) - len(bad)} as expected, {len(bad)} not")
    if args.junit:
        from ivpc.ioutil import write_atomic

        try:
            write_atomic(args.junit, junit_xml(results))
        except OSError as exc:
            print(f"ivpc test: cannot write '{args.junit}': {exc.strerror or exc}", file=sys.stderr)
            return EXIT_USAGE
    return EXIT_INPUT_ERRORS if bad else EXIT_OK


def _run_with_progress(cases: list[Case], args: argparse.Namespace) -> list[CaseResult]:
    if args.quiet or not sys.stderr.isatty():
        return run_cases(cases, args.jobs, args.out, args.limit)
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn

    from ivpc.report import make_console

    with Progress(TextColumn("testing"), BarColumn(), MofNCompleteColumn(), TextColumn("{task.description}"),
                  console=make_console(sys.stderr), transient=True) as bar:
        task = bar.add_task("", total=len(cases))

        def done(result: CaseResult) -> None:
            bar.update(task, advance=1, description=f"{result.case.label}: {result.grade or '-'}")

        return run_cases(cases, args.jobs, args.out, args.limit, done)
