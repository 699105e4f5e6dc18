"""The check pipeline: targets -> (per vehicle) expansion + parse -> rules -> filtering.

Rules are plain functions over the IR, grouped in tuples by what they read (`BHV_RULES` of
ivpc.checker.structural, .semantic and .mission_rules, and the parameter rules of .params), imported
here directly: a missing module or list is an import error, not silently no rules. What the rules
read (the loaded files, the rule input, the options) is in ivpc.checker.inputs. The engine is the only place that
knows the list, runs them, and applies configuration (enable/disable, severity overrides) and
suppression comments. A rule that crashes becomes one internal-error diagnostic (so one bug does
not hide every other finding); with IVPC_DEBUG=1 (set in the test suite) it raises instead.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from ivpc.checker import mission_rules, structural
from ivpc.checker import semantic as semantic_rules
from ivpc.checker.config import CheckConfig
from ivpc.checker.inputs import (
    BhvRule,
    CheckOptions,
    MissionContext,
    MoosRule,
    RuleInput,
    clear_load_cache,
    find_context_moos,
    is_template,
    load_cached,
    resolve_behavior_file,
    unknown_param,
)
from ivpc.checker.params import (
    check_app_params,
    check_behavior_blocks,
    check_globals,
    check_mission_globals,
    is_fragment,
)
from ivpc.checker.suppress import apply_suppressions
from ivpc.checker.targets import collect_targets
from ivpc.diagnostics import Code, Diagnostic, Severity, sort_key
from ivpc.ir.models import BehaviorFile, MoosFile, Param
from ivpc.ir.span import Span

# The check's entry points and what its callers pass (re-exported from ivpc.checker.inputs).
__all__ = [
    "FILE_UNREADABLE", "RULE_CRASHED", "CheckCancelled", "CheckOptions", "CheckResult", "MissionContext",
    "RuleInput", "app_params_rule", "behavior_params_rule", "check_one", "check_paths", "clear_load_cache",
    "define_sets", "find_context_moos", "is_fleet_file", "is_template", "load_cached", "mission_files",
    "missions_of", "resolve_behavior_file", "vehicle_names",
]

RULE_CRASHED = Code(
    "C900",
    Severity.ERROR,
    "internal error in a rule",
    doc="""\
## What it detects
A rule of ivpc itself failed on this input.

## Why it matters
It is a bug in ivpc, not in your mission; the other rules still ran.

## Example
(none: please report the input.)

## Fix
Report it with the file that triggered it. `IVPC_DEBUG=1 ivpc check ...` shows the traceback.
""",
)

FILE_UNREADABLE = Code(
    "C003",
    Severity.ERROR,
    "file cannot be read",
    doc="""\
## What it detects
A file named on the command line (or by a pHelmIvP `behaviors` line) that does not exist or
cannot be read.

## Why it matters
Nothing in it can be checked; a pHelmIvP pointing at a missing behavior file leaves the helm
without behaviors.

## Example
```
behaviors = alpah.bhv
```

## Fix
Correct the path.
""",
)


class CheckCancelled(Exception):
    """Raised by `check_paths` when `CheckOptions.cancelled` said to stop."""


def _stop_if_cancelled(options: CheckOptions) -> None:
    if options.cancelled is not None and options.cancelled():
        raise CheckCancelled


@dataclass
class CheckResult:
    diagnostics: list[Diagnostic]
    files: list[str]


def behavior_params_rule(inp: RuleInput) -> list[Diagnostic]:
    # Every block against its schema, and (in a mission) spawned contact behaviors against the
    # contact manager's alert range (S042).
    return check_behavior_blocks(inp)


def app_params_rule(moos: MoosFile, config: CheckConfig, unknown: Callable[[Param], bool]) -> list[Diagnostic]:
    out: list[Diagnostic] = []
    base_dir = os.path.dirname(os.path.abspath(moos.path))
    for block in moos.blocks:
        found = check_app_params(block.app, block.params, span=block.span, base_dir=base_dir, unknown_values=unknown)
        if block.app.lower() == "phelmivp":
            # A generated targ_*.bhv that is not there yet is fine when its meta_*.bhv template is.
            resolvable = {
                p.value_span for p in block.get("behaviors") if os.path.isfile(resolve_behavior_file(moos.path, p.value))
            }
            found = [d for d in found if not (d.code == "S101" and d.span in resolvable)]
        out += found
    out += check_globals(moos.globals, span=Span(file=moos.path, line=1), unknown_values=unknown)
    out += check_mission_globals(moos, require=not is_fragment(moos))
    return out


def _bhv_rules(semantic: bool) -> list[BhvRule]:
    rules: list[BhvRule] = [behavior_params_rule, *(_wrap_plain(r) for r in structural.BHV_RULES)]
    if semantic:
        rules += [*semantic_rules.BHV_RULES, *mission_rules.BHV_RULES]
    return rules


def _moos_rules() -> list[MoosRule]:
    return [app_params_rule]


def _wrap_plain(rule: Callable[[BehaviorFile], list[Diagnostic]]) -> BhvRule:
    def run(inp: RuleInput) -> Iterable[Diagnostic]:
        return rule(inp.bhv)

    run.__name__ = rule.__name__
    return run


def _guarded(name: str, span: Span | None, thunk: Callable[[], Iterable[Diagnostic]]) -> list[Diagnostic]:
    try:
        return list(thunk())
    except Exception as exc:
        if os.environ.get("IVPC_DEBUG"):
            raise
        return [RULE_CRASHED(f"rule {name} failed: {type(exc).__name__}: {exc}", span)]


def mission_files(target: str, include_paths: Sequence[str] = ()) -> set[str]:
    """The absolute paths of the files a check of `target` reads: the file, what it `#include`s
    (found next to the including file, then in `include_paths`, as nsplug searches), the behavior
    files a .moos file's pHelmIvP block names (resolved as the check resolves them) and their
    includes. Read from the text, without expanding: an include behind an `#ifdef` counts."""
    from ivpc.checker.targets import behavior_files_of, include_arguments

    seen: set[str] = set()
    pending = [os.path.abspath(target)]
    while pending:
        current = pending.pop()
        if current in seen:
            continue
        seen.add(current)
        for name in include_arguments(Path(current)):
            for folder in (os.path.dirname(current), *include_paths):
                candidate = os.path.join(folder, name)
                if os.path.isfile(candidate):
                    pending.append(os.path.abspath(candidate))
                    break
        if current.endswith(".moos"):
            pending += [os.path.abspath(resolve_behavior_file(current, b)) for b in behavior_files_of(Path(current))]
    return seen


def missions_of(path: str, config: CheckConfig | None = None) -> list[str]:
    """What to give `ivpc check` to check `path` as part of the mission(s) it belongs to.

    A fleet file is its own mission; so is a mission file that nothing else pulls in. A file that a
    fleet file in its folder runs (directly, through an `#include`, or as a behavior file of a .moos
    it runs) belongs to that fleet: it is checked with each run's macros. Otherwise a plug file or a
    behavior file belongs to the mission files beside it (or in the folder above) that include or
    name it, the ones `ivpc check FOLDER` would check it through. An `ivpc.toml` configures every
    mission under its folder.
    """
    from ivpc.checker.targets import collect_targets

    config = config or CheckConfig()
    path = os.path.abspath(path)
    if is_fleet_file(path):
        return [path]
    folder = os.path.dirname(path)
    if os.path.basename(path) in ("ivpc.toml", "pyproject.toml"):
        return [str(t) for t in collect_targets([folder])]
    fleets = [str(f) for f in sorted(Path(folder).glob("*.toml")) if is_fleet_file(str(f))]
    owners = [f for f in fleets if path in _fleet_files(f, config)]
    if owners:
        return owners
    for where in (folder, os.path.dirname(folder)):
        if not where or not os.path.isdir(where):
            continue
        owners = [
            str(t) for t in collect_targets([where])
            if path in mission_files(str(t), config.include_paths)
        ]
        if owners:
            return owners
    return [path]


def _fleet_files(fleet: str, config: CheckConfig) -> set[str]:
    from ivpc.fleet.checks import fleet_check_runs

    runs, _ = fleet_check_runs(fleet)
    files = {os.path.abspath(fleet)}
    for run in runs:
        files |= mission_files(run.template, (*run.include_paths, *config.include_paths))
    return files


def _check_bhv(
    bhv: BehaviorFile, context: MissionContext | None, options: CheckOptions
) -> list[Diagnostic]:
    inp = RuleInput(bhv=bhv, context=context, config=options.config, unknown=unknown_param)
    out: list[Diagnostic] = []
    for rule in _bhv_rules(options.semantic):
        _stop_if_cancelled(options)
        out += _guarded(rule.__name__, None, lambda rule=rule: rule(inp))  # type: ignore[misc]
    return out


def check_one(path: str, defines: Mapping[str, str], options: CheckOptions, unknown_macros: bool) -> tuple[
    list[Diagnostic], list[str]
]:
    """Check one file (a .moos with its behavior files, or a .bhv) with one set of defines."""
    if not os.path.isfile(path):
        return [FILE_UNREADABLE(f"{path}: no such file", None, hint="check the path")], []
    ir, diags = load_cached(path, defines, options, unknown_macros)
    files = [path]
    if isinstance(ir, MoosFile):
        for rule in _moos_rules():
            _stop_if_cancelled(options)
            diags += _guarded(
                rule.__name__,
                None,
                lambda rule=rule: rule(ir, options.config, unknown_param),  # type: ignore[misc]
            )
        context = MissionContext(moos=ir)
        for name in ir.behavior_files:
            bhv_path = resolve_behavior_file(path, name)
            if not os.path.isfile(bhv_path):
                continue  # reported by the pHelmIvP parameter check (S101)
            bhv, bdiags = load_cached(bhv_path, defines, options, unknown_macros)
            diags += bdiags
            files.append(bhv_path)
            if isinstance(bhv, BehaviorFile):
                diags += _check_bhv(bhv, context, options)
    elif isinstance(ir, BehaviorFile):
        context_path = find_context_moos(path)
        ctx: MissionContext | None = None
        if context_path is not None:
            moos, _ = load_cached(context_path, defines, options, unknown_macros)
            if isinstance(moos, MoosFile):
                ctx = MissionContext(moos=moos)
        diags += _check_bhv(ir, ctx, options)
    return diags, files


def define_sets(options: CheckOptions) -> list[tuple[str | None, dict[str, str], bool]]:
    """(vehicle name, defines, unknown_macros) for each expansion to check."""
    base = dict(options.config.defines)
    if options.defines:
        return [(None, {**base, **options.defines}, False)]
    vehicles = options.config.vehicles
    if options.vehicle is not None:
        return [(options.vehicle, {**base, **vehicles.get(options.vehicle, {})}, False)]
    if vehicles:
        return [(name, {**base, **defs}, False) for name, defs in vehicles.items()]
    return [(None, base, True)]


def _filtered(diags: Iterable[Diagnostic], options: CheckOptions) -> list[Diagnostic]:
    out = []
    for d in diags:
        if not options.config.is_enabled(d.code):
            continue
        if options.select and not any(d.code.startswith(s) for s in options.select):
            continue
        if any(d.code.startswith(s) for s in options.ignore):
            continue
        severity = options.config.severity_of(d.code, d.severity)
        out.append(d if severity is d.severity else d.model_copy(update={"severity": severity}))
    return out


def _merge_vehicles(per_vehicle: list[tuple[str | None, list[Diagnostic]]]) -> list[Diagnostic]:
    """One diagnostic per (code, span, message); a finding not common to all vehicles names them."""
    seen: dict[tuple[str, str, str], tuple[Diagnostic, list[str]]] = {}
    vehicles = list(dict.fromkeys(v for v, _ in per_vehicle if v is not None))
    for vehicle, diags in per_vehicle:
        for d in diags:
            key = (d.code, repr(d.span), d.message)
            if key not in seen:
                seen[key] = (d, [])
            if vehicle is not None and vehicle not in seen[key][1]:
                seen[key][1].append(vehicle)
    out = []
    for d, names in seen.values():
        if vehicles and names and len(names) < len(vehicles):
            d = d.model_copy(
                update={"message": f"{d.message} (for {', '.join(names)})", "data": {**d.data, "vehicles": names}}
            )
        out.append(d)
    return out


def is_fleet_file(path: str) -> bool:
    name = os.path.basename(path)
    return name.endswith(".toml") and name not in ("pyproject.toml", "ivpc.toml")


def vehicle_names(path: str, config: CheckConfig) -> list[str]:
    """What `--vehicle` may name for this input: a fleet file's communities, else the vehicles of
    the configuration."""
    if is_fleet_file(path):
        from ivpc.fleet.checks import fleet_check_runs

        runs, _ = fleet_check_runs(path)
        return list(dict.fromkeys(run.community for run in runs if run.community))
    return list(config.vehicles)


def _check_fleet(path: str, options: CheckOptions) -> tuple[list[Diagnostic], list[str]]:
    """A fleet file: each template checked with the macros of each run that expands it (only the
    runs of `options.vehicle` when it is set)."""
    from dataclasses import replace

    from ivpc.fleet.checks import fleet_check_runs

    runs, fleet_diags = fleet_check_runs(path)
    files = [path]
    per_run: list[tuple[str | None, list[Diagnostic]]] = []
    for run in runs:
        if options.vehicle is not None and run.community != options.vehicle:
            continue
        run_options = replace(options, include_paths=options.include_paths + run.include_paths)
        diags, used = check_one(run.template, run.macros, run_options, False)
        per_run.append((run.community, diags))
        files += [f for f in used if f not in files]
    return list(fleet_diags) + _merge_vehicles(per_run), files


def check_paths(paths: Sequence[str], options: CheckOptions) -> CheckResult:
    all_diags: list[Diagnostic] = []
    all_files: list[str] = []
    for target in collect_targets(list(paths)):
        path = str(target)
        per_vehicle = []
        files: list[str] = []
        if is_fleet_file(path):
            diags, files = _check_fleet(path, options)
            all_diags += diags
            all_files += [f for f in files if f not in all_files]
            continue
        for vehicle, defines, unknown in define_sets(options):
            _stop_if_cancelled(options)
            diags, used = check_one(path, defines, options, unknown)
            per_vehicle.append((vehicle, diags))
            files += [f for f in used if f not in files]
        all_diags += _merge_vehicles(per_vehicle)
        all_files += [f for f in files if f not in all_files]
    source_files = sorted({*all_files, *(d.span.file for d in all_diags if d.span)})
    kept = apply_suppressions(_filtered(all_diags, options), [f for f in source_files if os.path.isfile(f)])
    return CheckResult(diagnostics=sorted(kept, key=sort_key), files=all_files)
