"""`ivpc targ --from-launch launch.sh`: translate a launch script's nsplug lines into a fleet file.

1. `shell.run_script` evaluates the script (defaults only, no arguments) and records each nsplug
   command with its words expanded;
2. each command is read with nsplug's own argument rules (`parse_nsplug_args`);
3. the runs are grouped by community (`targ_<name>.moos/.bhv`; the shoreside by name) and the
   macros factored: shared by every community, defaults of every vehicle, per vehicle, per
   template; vehicle names and evenly spaced ports become derived values;
4. the fleet is resolved again and compared run by run with the script's runs, on every macro
   the template references; any difference is pinned on that template entry (`macros`/`unset`),
   so `ivpc targ` on the result passes nsplug the same values for everything the templates read.

What cannot be translated is reported line by line (F030-F039) and listed at the top of the
generated file.
"""

from __future__ import annotations

import os
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from ivpc.diagnostics import Code, Diagnostic, Severity
from ivpc.fleet.model import DEFAULT_LISTEN_PORTS, Fleet, TargetRun, default_output, resolve
from ivpc.fleet.shell import NsplugCall, Unknown, run_script
from ivpc.grammar.nsplug import DEFINED, referenced_macros
from ivpc.ir.span import Span

NSPLUG_CALL_NOT_TRANSLATED = Code(
    "F036",
    Severity.WARNING,
    "nsplug command not translated",
    doc="""\
## What it detects
An nsplug command in the launch script whose input or output file name cannot be evaluated, that
only prints (`-h`, `-v`, `-m`), writes to the terminal (`-t`), or lacks its output file.

## Why it matters
Its targ file is not in the fleet file.

## Example
```sh
nsplug meta_vehicle.moos $(pick_name).moos -f
```

## Fix
Pin the variables with `--set NAME=VALUE`, or add the file to `[[files]]` by hand.
""",
)

NO_NSPLUG_CALLS = Code(
    "F037",
    Severity.ERROR,
    "launch script runs no nsplug command",
    doc="""\
## What it detects
A launch script in which ivpc found no nsplug command that would run with the script's defaults.

## Why it matters
There is nothing to translate: the fleet file would be empty.

## Example
A script whose nsplug lines are all inside `if [ $1 = build ]`.

## Fix
Translate the script that actually runs nsplug (a `launch_vehicle.sh`), or pin the values that
select the nsplug branch with `--set`.
""",
)

MACRO_VALUE_UNKNOWN = Code(
    "F038",
    Severity.WARNING,
    "macro written empty: its value could not be evaluated",
    doc="""\
## What it detects
A macro passed to nsplug whose value comes from something ivpc does not evaluate (see F031).

## Why it matters
The generated fleet file passes it as an empty value, which is not what the script passes.

## Example
```sh
NUM_TRIALS=$(ls tmp | wc -l)
nsplug meta_shoreside.moos targ_shoreside.moos NUM_TRIALS=$NUM_TRIALS
```

## Fix
Run the translation again with `--set NUM_TRIALS=3`, or set the value in the fleet file.
""",
)

OUTPUT_WRITTEN_TWICE = Code(
    "F039",
    Severity.WARNING,
    "launch script writes the same targ file twice",
    doc="""\
## What it detects
Two nsplug commands of the script with the same output file.

## Why it matters
The second overwrites the first, which is almost always a copy-paste slip (`targ_henry.bhv` for
both vehicles). The fleet keeps the last one, as the script's result does.

## Example
```sh
nsplug meta_vehicle.bhv targ_henry.bhv -f VNAME=henry
nsplug meta_vehicle.bhv targ_henry.bhv -f VNAME=gilda
```

## Fix
Give each run its own output.
""",
)

_TARG = re.compile(r"^targ_(.+)\.(moos|bhv)$")


@dataclass
class Invocation:
    """One nsplug command, read with nsplug's argument rules."""

    call: NsplugCall
    template: str
    output: str
    macros: dict[str, str] = field(default_factory=dict)
    unknown: dict[str, str] = field(default_factory=dict)  # macro -> why its value is unknown
    strict: bool = False
    lenient: bool = False
    paths: list[str] = field(default_factory=list)
    tag: str = ""
    macro_files: list[str] = field(default_factory=list)


def parse_nsplug_args(call: NsplugCall) -> tuple[Invocation | None, str]:
    """nsplug's argv rules (upstream-parsing.md §1.1): options first, then argv[1] is the input,
    argv[2] the output, `NAME=VALUE` (split at the first '=') or a bare `NAME` (= `<defined>`)."""
    words = list(call.words)
    template: str | None = None
    output: str | None = None
    inv = Invocation(call=call, template="", output="")
    for index, word in enumerate(words, start=1):
        if isinstance(word, Unknown):
            if index in (1, 2):
                return None, f"its {'input' if index == 1 else 'output'} file name cannot be evaluated ({word.reason})"
            m = re.match(r"[\"']?([A-Za-z_][A-Za-z0-9_]*)=", word.raw)
            if m is None:
                return None, f"the argument {word.raw} cannot be evaluated ({word.reason})"
            inv.macros[m.group(1)] = ""
            inv.unknown[m.group(1)] = word.reason
            continue
        if word in ("-v", "--version", "-version", "-h", "--help", "-help", "-m", "--manual"):
            return None, f"'{word}' makes nsplug print and exit without writing a file"
        if word in ("-f", "--force", "-i", "--interactive", "-x", "--xfile"):
            if word in ("-x", "--xfile"):
                return None, "'-x' (try <file>x first) is not supported by ivpc targ"
            continue
        if word.startswith("--path="):
            inv.paths += [p.strip() for p in word[len("--path="):].split(":")]
            continue
        if word.startswith("--tag="):
            inv.tag = word[len("--tag="):]
            continue
        if word in ("-p", "--path"):
            following = words[index] if index < len(words) else ""
            if isinstance(following, str) and following:
                inv.paths.append(following)  # and, as in nsplug, it is parsed again as an argument
            continue
        if word in ("-s", "--strict"):
            inv.strict = True
            continue
        if word in ("-l", "--lenient"):
            inv.lenient = True
            continue
        if word in ("-I", "--impatient"):
            continue
        if word.startswith("--macros="):
            inv.macro_files.append(word[len("--macros="):])
            continue
        if word in ("-t", "--terminal"):
            return None, "'-t' prints the result instead of writing a targ file"
        if index == 1:
            template = word
            continue
        if index == 2:
            output = word
            continue
        if "=" in word:
            name, _, value = word.partition("=")
            inv.macros[name.strip(" \t")] = value.strip(" \t")
            inv.unknown.pop(name.strip(" \t"), None)
        else:
            inv.macros[word] = DEFINED
    if template is None:
        return None, "it has no input file (nsplug needs it as the first argument)"
    if output is None:
        return None, "it has no output file (nsplug needs it as the second argument)"
    inv.template, inv.output = template, output
    return inv, ""


# ---- grouping and factoring -------------------------------------------------------------------

@dataclass
class _Run:
    inv: Invocation
    template: str  # relative to the fleet folder
    output: str
    paths: list[str]
    macros: dict[str, str]
    referenced: set[str]
    extra: dict[str, str] = field(default_factory=dict)  # set on this template entry
    unset: list[str] = field(default_factory=list)


@dataclass
class _Community:
    name: str
    role: str  # vehicle | shoreside | file
    runs: list[_Run] = field(default_factory=list)
    macros: dict[str, str] = field(default_factory=dict)

    @property
    def referenced(self) -> set[str]:
        out: set[str] = set()
        for run in self.runs:
            out |= run.referenced
        return out


@dataclass
class Translation:
    toml: str
    fleet: Fleet | None
    invocations: list[Invocation]
    diagnostics: list[Diagnostic]
    mismatches: list[str]  # runs the fleet could not reproduce (should be empty)
    files: list[str]


def _rel(path: str, cwd: str, base: str) -> str:
    absolute = os.path.normpath(os.path.join(cwd, path))
    rel = os.path.relpath(absolute, base)
    return rel


def _common(dicts: Sequence[dict[str, str]]) -> dict[str, str]:
    """The items every dict has with the same value, in the first dict's order."""
    if not dicts:
        return {}
    first = dicts[0]
    return {k: v for k, v in first.items() if all(k in d and d[k] == v for d in dicts[1:])}


def _int_or_str(value: str) -> int | str:
    return int(value) if re.fullmatch(r"-?[1-9][0-9]*|0", value) else value


def _references(template: str, base: str, paths: list[str]) -> set[str]:
    search = tuple(os.path.join(base, p) for p in (".", *paths))
    return referenced_macros(Path(os.path.join(base, template)), paths=search)


def translate(script: str, pinned: dict[str, str] | None = None, fleet_path: str | None = None) -> Translation:
    """Translate `script` into fleet-file text (to be written at `fleet_path`, default next to it)."""
    result = run_script(script, pinned)
    diagnostics = list(result.diagnostics)
    script_dir = os.path.dirname(os.path.abspath(script))
    # paths stay relative to the script's folder, where its nsplug commands run; a fleet file
    # written elsewhere points there with [fleet].directory
    base = script_dir
    fleet_dir = os.path.dirname(os.path.abspath(fleet_path)) if fleet_path else script_dir
    invocations: list[Invocation] = []
    for call in result.calls:
        inv, why = parse_nsplug_args(call)
        span = Span(file=os.path.relpath(call.file, script_dir), line=call.line)
        if inv is None:
            diagnostics.append(
                NSPLUG_CALL_NOT_TRANSLATED(
                    f"nsplug command not translated: {why}", span, hint="pin values with --set, or add it to [[files]] by hand"
                )
            )
            continue
        for name, reason in inv.unknown.items():
            diagnostics.append(
                MACRO_VALUE_UNKNOWN(
                    f"{name} is written empty for {inv.output}: {reason}",
                    span,
                    hint=f"run again with --set {name}=VALUE (the variable the script computes), or edit the fleet file",
                )
            )
        invocations.append(inv)
    if not invocations:
        diagnostics.append(
            NO_NSPLUG_CALLS(
                "no nsplug command runs with the script's defaults; nothing to translate",
                Span(file=os.path.basename(script), line=1),
                hint="translate the script that runs nsplug, or pin the values that select it with --set",
            )
        )
        return Translation("", None, [], diagnostics, [], result.files)

    # one run per output file; the last command writing a file wins, as in the script
    by_output: dict[str, _Run] = {}
    for inv in invocations:
        cwd = inv.call.cwd
        output = _rel(inv.output, cwd, base)
        if output in by_output:
            diagnostics.append(
                OUTPUT_WRITTEN_TWICE(
                    f"{output} is written again here; the fleet keeps this run",
                    Span(file=os.path.relpath(inv.call.file, script_dir), line=inv.call.line),
                    hint="give each run its own output file",
                )
            )
            del by_output[output]
        paths = [_rel(p, cwd, base) if p else p for p in inv.paths]
        template = _rel(inv.template, cwd, base)
        by_output[output] = _Run(
            inv=inv,
            template=template,
            output=output,
            paths=paths,
            macros=dict(inv.macros),
            referenced=_references(template, base, paths),
        )
    communities: dict[str, _Community] = {}
    shoreside: _Community | None = None
    files: list[_Run] = []
    for run in by_output.values():
        m = _TARG.match(run.output)
        if m is None:
            files.append(run)
            continue
        name = m.group(1)
        is_shore = name == "shoreside" or (shoreside is None and "shoreside" in os.path.basename(run.template) and name not in communities)
        if is_shore and (shoreside is None or shoreside.name == name):
            if shoreside is None:
                shoreside = _Community(name=name, role="shoreside")
            shoreside.runs.append(run)
            continue
        communities.setdefault(name, _Community(name=name, role="vehicle")).runs.append(run)
    vehicles = list(communities.values())
    everyone = vehicles + ([shoreside] if shoreside else [])

    # community level: what all of a community's templates get alike
    for community in everyone:
        community.macros = _common([r.macros for r in community.runs])
        for run in community.runs:
            run.extra = {k: v for k, v in run.macros.items() if k not in community.macros}
        # hoist a template-specific macro when the community's other templates never read it
        for run in community.runs:
            for name in list(run.extra):
                others = [o for o in community.runs if o is not run]
                if all(name not in o.macros and name not in o.referenced for o in others):
                    community.macros[name] = run.extra.pop(name)

    vehicle_values = {c.name: dict(c.macros) for c in communities.values()}  # before any hoisting

    # shared: the same value in every community that has it; the others never read it
    shared: dict[str, str] = {}
    if len(everyone) >= 2:
        candidates: dict[str, str] = {}
        for community in everyone:
            for name, value in community.macros.items():
                candidates.setdefault(name, value)
        for name, value in candidates.items():
            having = [c for c in everyone if name in c.macros]
            if len(having) < 2 or any(c.macros[name] != value for c in having):
                continue
            lacking = [c for c in everyone if name not in c.macros]
            if any(name in c.referenced or any(name in r.extra for r in c.runs) for c in lacking):
                continue
            if any(name in r.macros for r in files) and any(r.macros.get(name) != value for r in files):
                continue
            shared[name] = value
        for community in everyone:
            for name in shared:
                community.macros.pop(name, None)

    # derived: NAME1..NAMEn that repeat each vehicle's NAME ([fleet].indexed)
    indexed = _indexed_names(vehicles, vehicle_values, list(by_output.values()))
    for base_name in indexed:
        for i in range(1, len(vehicles) + 1):
            key = f"{base_name}{i}"
            shared.pop(key, None)
            for community in everyone:
                community.macros.pop(key, None)
            for run in by_output.values():
                run.extra.pop(key, None)

    # derived: the vehicle name macro, evenly spaced ports, defaults every vehicle shares
    name_macro = "VNAME"
    derive_names = bool(vehicles) and all(v.macros.get(name_macro) == v.name for v in vehicles)
    if derive_names:
        for vehicle in vehicles:
            vehicle.macros.pop(name_macro)
    ports: dict[str, Any] = {}
    if len(vehicles) >= 2:
        for port_name in DEFAULT_LISTEN_PORTS:
            values = [v.macros.get(port_name, "") for v in vehicles]
            if not all(re.fullmatch(r"[1-9][0-9]*", x) for x in values):
                continue
            numbers = [int(x) for x in values]
            step = numbers[1] - numbers[0]
            if step <= 0 or any(b - a != step for a, b in zip(numbers, numbers[1:], strict=False)):
                continue
            ports[port_name] = {"start": numbers[0], "step": step} if step != 1 else numbers[0]
            for vehicle in vehicles:
                vehicle.macros.pop(port_name)
    vehicle_defaults = _common([v.macros for v in vehicles]) if len(vehicles) >= 2 else {}
    for vehicle in vehicles:
        for name in vehicle_defaults:
            vehicle.macros.pop(name)

    first_run = next(iter(by_output.values()))
    settings = {
        "strict": first_run.inv.strict,
        "lenient": first_run.inv.lenient,
        "paths": first_run.paths,
        "tag": first_run.inv.tag,
        "macro_files": first_run.inv.macro_files,
    }
    warp_value = shared.pop("WARP", None)

    def build(vehicles_templates_default: list[str | dict[str, Any]] | None) -> dict[str, Any]:
        data: dict[str, Any] = {"version": 1}
        fleet_table: dict[str, Any] = {}
        if fleet_dir != base:
            fleet_table["directory"] = os.path.relpath(base, fleet_dir)
        if warp_value is not None:
            fleet_table["warp"] = _int_or_str(warp_value)
        if not derive_names:
            fleet_table["name_macro"] = ""
        if indexed:
            fleet_table["indexed"] = list(indexed)
        if fleet_table:
            data["fleet"] = fleet_table
        nsplug_table = {k: v for k, v in settings.items() if v}
        if nsplug_table:
            data["nsplug"] = nsplug_table
        if shared:
            data["macros"] = dict(shared)
        if ports:
            data["ports"] = dict(ports)
        vehicle_table: dict[str, Any] = {}
        if vehicles_templates_default is not None:
            vehicle_table["templates"] = list(vehicles_templates_default)
        if vehicle_defaults:
            vehicle_table["macros"] = dict(vehicle_defaults)
        if vehicle_table:
            data["vehicle"] = vehicle_table
        if vehicles:
            data["vehicles"] = []
            for vehicle in vehicles:
                entry: dict[str, Any] = {"name": vehicle.name}
                entries = [_entry(r, vehicle.name, settings) for r in vehicle.runs]
                if entries != vehicles_templates_default:
                    entry["templates"] = entries
                if vehicle.macros:
                    entry["macros"] = dict(vehicle.macros)
                data["vehicles"].append(entry)
        if shoreside is not None:
            shore_entry: dict[str, Any] = {"name": shoreside.name}
            shore_entry["templates"] = [_entry(r, shoreside.name, settings) for r in shoreside.runs]
            if shoreside.macros:
                shore_entry["macros"] = dict(shoreside.macros)
            data["shoreside"] = shore_entry
        if files:
            data["files"] = []
            for run in files:
                spec = _entry(run, "", settings, force_table=True)
                assert isinstance(spec, dict)
                spec["output"] = run.output
                data["files"].append(spec)
        return data

    for run in files:
        run.extra = {k: v for k, v in run.macros.items() if k not in shared or shared[k] != v}
        if warp_value is not None and run.macros.get("WARP") == warp_value:
            run.extra.pop("WARP", None)

    mismatches: list[str] = []
    data: dict[str, Any] = {}
    fleet: Fleet | None = None
    for _attempt in range(3):
        plain = [_entry(r, v.name, settings) for v in vehicles[:1] for r in v.runs]
        default_templates = plain if vehicles and all(isinstance(e, str) for e in plain) else None
        data = build(default_templates)
        try:
            fleet = Fleet.model_validate(data)
        except ValidationError as exc:  # a bug in the translation, never the user's fault
            raise AssertionError(f"translation produced an invalid fleet: {exc}") from exc
        mismatches = []
        fixed = False
        resolved = {r.output: r for r in resolve(fleet, base)}
        for output, run in by_output.items():
            target = resolved.get(output)
            if target is None:
                mismatches.append(f"{output}: missing from the fleet")
                continue
            fixes = _differences(target, run)
            if fixes:
                fixed = True
                for name in fixes:
                    if name in run.macros:
                        run.extra[name] = run.macros[name]
                        if name in run.unset:
                            run.unset.remove(name)
                    elif name not in run.unset:
                        run.unset.append(name)
        if not fixed:
            break
    if fleet is not None:
        resolved = {r.output: r for r in resolve(fleet, base)}
        mismatches = [
            f"{output}: {', '.join(sorted(_differences(resolved[output], run)))}"
            for output, run in by_output.items()
            if output in resolved and _differences(resolved[output], run)
        ]
    toml = _header(script, diagnostics, fleet_dir) + dump_toml(data)
    return Translation(toml, fleet, invocations, diagnostics, mismatches, result.files)


def _indexed_names(
    vehicles: list[_Community], values: dict[str, dict[str, str]], runs: list[_Run]
) -> list[str]:
    """Names N for which the script passes N1..Nn, each equal to vehicle i's N, wherever it passes them."""
    if not vehicles:
        return []
    found: list[str] = []
    first = values[vehicles[0].name]
    for name in first:
        keys = [f"{name}{i}" for i in range(1, len(vehicles) + 1)]
        expected = [values[v.name].get(name) for v in vehicles]
        if any(e is None for e in expected):
            continue
        seen = [any(k in r.macros for r in runs) for k in keys]
        if not all(seen):
            continue
        if all(r.macros[k] == e for k, e in zip(keys, expected, strict=True) for r in runs if k in r.macros):
            found.append(name)
    return found


def _differences(target: TargetRun, run: _Run) -> set[str]:
    """Macros the template reads whose value (or presence) differs between fleet and script."""
    names = set(target.macros) | set(run.macros)
    return {
        n
        for n in names
        if n in run.referenced and (target.macros.get(n) != run.macros.get(n) or (n in target.macros) != (n in run.macros))
    }


def _entry(run: _Run, name: str, settings: dict[str, Any], force_table: bool = False) -> str | dict[str, Any]:
    spec: dict[str, Any] = {"template": run.template}
    if name and run.output != default_output(name, run.template):
        spec["output"] = run.output
    if run.extra:
        spec["macros"] = dict(run.extra)
    if run.unset:
        spec["unset"] = list(run.unset)
    if run.inv.strict != settings["strict"]:
        spec["strict"] = run.inv.strict
    if run.inv.lenient != settings["lenient"]:
        spec["lenient"] = run.inv.lenient
    if run.paths != settings["paths"]:
        spec["paths"] = run.paths
    if run.inv.tag != settings["tag"]:
        spec["tag"] = run.inv.tag
    if len(spec) == 1 and not force_table:
        return run.template
    return spec


def _header(script: str, diagnostics: list[Diagnostic], base: str) -> str:
    lines = [
        f"# Fleet file written by `ivpc targ --from-launch {os.path.relpath(os.path.abspath(script), base)}`.",
        "# `ivpc targ fleet.toml` writes the same targ files as the script's nsplug commands.",
        "# Reference: docs/targ.md.",
    ]
    notable = [d for d in diagnostics if d.severity is not Severity.INFO or d.code == "F034"]
    if notable:
        lines.append("#")
        lines.append("# Not translated (check these by hand):")
        for d in notable:
            where = f"{d.span.file}:{d.span.line}" if d.span else ""
            lines.append(f"#   {where}: {d.message} [{d.code}]")
    return "\n".join(lines) + "\n\n"


# ---- a small TOML writer (the standard library reads TOML but does not write it) ---------------

_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")


def _key(key: str) -> str:
    return key if _BARE_KEY.match(key) else _string(key)


def _string(value: str) -> str:
    out = ['"']
    for c in value:
        if c == '"':
            out.append('\\"')
        elif c == "\\":
            out.append("\\\\")
        elif c == "\n":
            out.append("\\n")
        elif c == "\t":
            out.append("\\t")
        elif ord(c) < 0x20 or ord(c) == 0x7F or 0xD800 <= ord(c) <= 0xDFFF:
            out.append(f"\\u{ord(c) & 0xFFFF:04X}" if not 0xD800 <= ord(c) <= 0xDFFF else "\\uFFFD")
        else:
            out.append(c)
    out.append('"')
    return "".join(out)


def _inline(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        text = repr(value)
        return text if any(c in text for c in ".en") else text + ".0"
    if isinstance(value, str):
        return _string(value)
    if isinstance(value, list):
        return "[" + ", ".join(_inline(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{_key(k)} = {_inline(v)}" for k, v in value.items()) + " }"
    raise TypeError(f"cannot write {type(value).__name__} as TOML")


def _table(lines: list[str], header: str, table: dict[str, Any], array: bool = False) -> None:
    simple = {k: v for k, v in table.items() if not isinstance(v, dict)}
    nested = {k: v for k, v in table.items() if isinstance(v, dict)}
    if header:
        lines.append(f"[[{header}]]" if array else f"[{header}]")
    for key, value in simple.items():
        if isinstance(value, list) and value and any(isinstance(v, dict) for v in value):
            lines.append(f"{_key(key)} = [")
            lines += [f"  {_inline(v)}," for v in value]
            lines.append("]")
        else:
            lines.append(f"{_key(key)} = {_inline(value)}")
    lines.append("")
    for key, value in nested.items():
        _table(lines, f"{header}.{_key(key)}" if header else _key(key), value)


def _is_table_array(value: Any) -> bool:
    return isinstance(value, list) and bool(value) and all(isinstance(v, dict) for v in value)


def dump_toml(data: dict[str, Any]) -> str:
    """Write `data` as TOML: scalars first, then tables, arrays of tables as [[...]] sections."""
    lines: list[str] = []
    top = {k: v for k, v in data.items() if not isinstance(v, dict) and not _is_table_array(v)}
    for key, value in top.items():
        lines.append(f"{_key(key)} = {_inline(value)}")
    if top:
        lines.append("")
    for key, value in data.items():
        if isinstance(value, dict):
            _table(lines, _key(key), value)
        elif _is_table_array(value):
            for item in value:
                _table(lines, _key(key), item, array=True)
    while lines and lines[-1] == "":
        lines.pop()
    return "\n".join(lines) + "\n"
