"""`ivpc targ --from-launch launch.sh`: translate a launch script into a fleet file, by running it.

1. `trace.trace_script` runs the script under bash in a scratch copy of its folder, with recording
   stand-ins (nsplug really expands through `ivpc nsplug`; pickpos is `ivpc pickpos`; MOOS-IvP
   programs are inert) and adds the script's "only make the targ files" option when it has one;
2. each recorded nsplug call is read with nsplug's own argument rules (`parse_nsplug_args`), every
   option kept (`-x`, `-i`, `--path=`, `--macros=`, ...);
3. the runs are grouped by community (`targ_<name>.moos/.bhv`; the shoreside by name; any other
   output is a `[[files]]` entry) and the macros factored: shared by every community, defaults of
   every vehicle, per vehicle, per template; vehicle names and evenly spaced ports become derived
   values;
4. the fleet is resolved again and compared run by run with the recorded runs, on every macro the
   template references; any difference is pinned on that template entry (`macros`/`unset`), so
   `ivpc targ` on the result passes nsplug the same values for everything the templates read.

Values that came from a stand-in (pickpos, ipaddrs.sh), from a file the script wrote, or from a
default in the script's own text are marked with a comment in the fleet file.
"""

from __future__ import annotations

import os
import re
import shlex
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from ivpc.diagnostics import Diagnostic, Severity
from ivpc.fleet.launch_codes import (
    COMMAND_NOT_FOUND,
    NO_NSPLUG_CALLS,
    NSPATCH_NOT_REPRODUCED,
    NSPLUG_CALL_NOT_TRANSLATED,
    OUTPUT_WRITTEN_TWICE,
    SCRIPT_ASKED_FOR_INPUT,
    SCRIPT_FAILED,
    SCRIPT_NOT_RUN,
    SCRIPT_TIMED_OUT,
    WOULD_LAUNCH,
    WRITE_OUTSIDE,
)
from ivpc.fleet.model import DEFAULT_LISTEN_PORTS, Fleet, TargetRun, default_output, resolve
from ivpc.fleet.trace import DEFAULT_TIME_LIMIT, Call, NsplugCommand, Trace, script_options, trace_script
from ivpc.grammar.nsplug import DEFINED, referenced_macros
from ivpc.ir.span import Span

_TARG = re.compile(r"^targ_(.+)\.(moos|bhv)$")


@dataclass
class Invocation:
    """One nsplug command the script ran, read with nsplug's argument rules."""

    call: Call
    template: str
    output: str
    macros: dict[str, str] = field(default_factory=dict)
    strict: bool = False
    lenient: bool = False
    paths: list[str] = field(default_factory=list)
    tag: str = ""
    macro_files: list[str] = field(default_factory=list)
    xfile: bool = False
    interactive: bool = False
    impatient: bool = False


_FLAGS = {
    "-x": "xfile", "--xfile": "xfile", "-i": "interactive", "--interactive": "interactive",
    "-I": "impatient", "--impatient": "impatient", "-s": "strict", "--strict": "strict",
    "-l": "lenient", "--lenient": "lenient",
}


def parse_nsplug_args(call: Call) -> tuple[Invocation | None, str]:
    """nsplug's argv rules (upstream-parsing.md §1.1): options anywhere, argv[1] is the input,
    argv[2] the output, `NAME=VALUE` (split at the first '=') or a bare `NAME` (= `<defined>`)."""
    words = list(call.argv)
    template: str | None = None
    output: str | None = None
    inv = Invocation(call=call, template="", output="")
    for index, word in enumerate(words, start=1):
        if word in ("-v", "--version", "-version", "-h", "--help", "-help", "-m", "--manual"):
            return None, f"'{word}' makes nsplug print and exit without writing a file"
        if word in ("-f", "--force", "--json"):
            continue
        if word in _FLAGS:
            setattr(inv, _FLAGS[word], True)
            continue
        if word.startswith("--path="):
            inv.paths += [p.strip(" \t") for p in word[len("--path="):].split(":")]
            continue
        if word.startswith("--tag="):
            inv.tag = word[len("--tag="):]
            continue
        if word in ("-p", "--path"):
            following = words[index] if index < len(words) else ""
            if following:
                inv.paths.append(following.strip(" \t"))  # and, as in nsplug, it is read again as an argument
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
        else:
            inv.macros[word] = DEFINED
    if template is None:
        return None, "it has no input file (nsplug needs it as the first argument)"
    if output is None:
        return None, "it has no output file (nsplug needs it as the second argument)"
    inv.template, inv.output = template, output
    return inv, ""


# ---- what the trace tells the user ---------------------------------------------------------------

def _script_texts(trace: Trace) -> list[tuple[str, list[str]]]:
    """(path, lines) of the script and the other shell scripts of its folder and the copied root."""
    seen: list[str] = [trace.script]
    for folder in (os.path.dirname(trace.script), trace.root):
        try:
            names = sorted(os.listdir(folder))
        except OSError:
            continue
        seen += [os.path.join(folder, n) for n in names if n.endswith(".sh") and os.path.join(folder, n) not in seen]
    out = []
    for path in seen:
        try:
            out.append((path, Path(path).read_text(errors="replace").splitlines()))
        except OSError:
            continue
    return out


def _call_span(trace: Trace, call: Call) -> Span:
    """Best-effort file:line of the command that made `call`: the first line of the script (or a
    script beside it) naming the program and the basename of its first argument."""
    script_dir = os.path.dirname(trace.script)
    file, _, line = call.where.rpartition(":")
    if file and line.isdigit() and int(line) > 0:
        return Span(file=os.path.relpath(file, script_dir), line=int(line))
    first = os.path.basename(call.argv[0]) if call.argv else ""
    for path, lines in _script_texts(trace):
        for number, line in enumerate(lines, start=1):
            if re.search(rf"(^|[\s;&|(`]){re.escape(call.program)}\b", line) and (not first or first in line):
                return Span(file=os.path.relpath(path, script_dir), line=number)
    return Span(file=os.path.basename(trace.script), line=1)


def _last_message(trace: Trace) -> str:
    for text in (trace.stderr, trace.stdout):
        lines = [line.strip() for line in text.splitlines() if line.strip()]
        if lines:
            return lines[-1][:200]
    return ""


def trace_diagnostics(trace: Trace) -> list[Diagnostic]:
    """What the run itself tells: could not run, stopped, wrote outside, asked for input, would
    launch, failed, ran unknown commands or nspatch."""
    here = Span(file=os.path.basename(trace.script), line=1)
    out: list[Diagnostic] = []
    if trace.error:
        out.append(SCRIPT_NOT_RUN(trace.error, here, hint="check the path; a script in a large tree needs --root"))
        return out
    last = _last_message(trace)
    if trace.timed_out:
        out.append(
            SCRIPT_TIMED_OUT(
                "the script was still running at the time limit; it was stopped, with everything it started"
                + (f" (its last message: {last})" if last else ""),
                here,
                hint="pass the arguments that only build the files after `--`, or raise --time-limit",
            )
        )
    for where in trace.outside[:10]:
        out.append(
            WRITE_OUTSIDE(
                f"the script wrote outside its scratch copy: {where}"
                + (" (blocked)" if trace.isolated or "outside the scratch copy" in where else " (detected after the run)"),
                here,
                hint="keep what the script writes inside its mission folder",
            )
        )
    for call in trace.calls:
        if call.kind == "read":
            span = _call_span(trace, call) if call.where else here
            out.append(
                SCRIPT_ASKED_FOR_INPUT(
                    f"the script asked for input (read {' '.join(call.argv)}); the trace gave none (end of input)",
                    span,
                    hint="trace it without the option that makes it ask (often --verbose)",
                )
            )
    launched = trace.launches()
    if launched:
        out.append(
            WOULD_LAUNCH(
                "would have started (inert stand-ins, nothing ran): " + "; ".join(c.command() for c in launched[:12])
                + (f"; and {len(launched) - 12} more" if len(launched) > 12 else ""),
                _call_span(trace, launched[0]),
            )
        )
    signalled = trace.status is not None and (trace.status < 0 or trace.status > 128)
    if not trace.timed_out and trace.status not in (0, None) and not (signalled and trace.killed_its_group()):
        out.append(
            SCRIPT_FAILED(
                f"the script exited with status {trace.status}" + (f": {last}" if last else ""),
                here,
                hint="read the script's message; pass the arguments it needs after `--`",
            )
        )
    for program in dict.fromkeys(c.program for c in trace.calls if c.kind == "notfound"):
        call = next(c for c in trace.calls if c.program == program and c.kind == "notfound")
        out.append(
            COMMAND_NOT_FOUND(
                f"the script ran `{call.command()}`, which the trace does not have (command not found)",
                _call_span(trace, call),
                hint="put the helper script in the mission folder, or pass arguments that avoid it",
            )
        )
    for call in trace.calls:
        if call.kind == "nspatch":
            out.append(
                NSPATCH_NOT_REPRODUCED(
                    f"`{call.command()}`: ivpc does not reproduce nspatch; its target file was not made",
                    _call_span(trace, call),
                    hint="write the patched file into the mission by hand, or add it to the fleet file as a template",
                )
            )
    return out


_ASSIGN = re.compile(r"""^\s*(?:export\s+|local\s+)?([A-Za-z_][A-Za-z0-9_]*)=(?:"([^"$`\\]*)"|'([^']*)'|([^\s"'$`;&|()<>\\]*))\s*(?:;|#|$)""")
_PASS = re.compile(r"""(?:^|\s)["']?([A-Za-z_][A-Za-z0-9_]*)=["']?\$\{?([A-Za-z_][A-Za-z0-9_]*)\}?["']?(?=\s|\\|$)""")


def _command_text(call: Call) -> str:
    """The source text of the command that made `call` (its line and the `\\`-continued ones)."""
    file, _, line = call.where.rpartition(":")
    if not file or not line.isdigit():
        return ""
    try:
        lines = Path(file).read_text(errors="replace").splitlines()
    except OSError:
        return ""
    index = int(line) - 1
    text = []
    while 0 <= index < len(lines):
        text.append(lines[index])
        if not lines[index].rstrip().endswith("\\"):
            break
        index += 1
    return "\n".join(text)


def value_notes(trace: Trace, runs: Sequence[tuple[dict[str, str], Call]]) -> dict[tuple[str, str], str]:
    """(macro, value) -> where the value came from, for the values worth pinning: a line a
    stand-in printed (pickpos, ipaddrs.sh), a line of a file the script wrote (vpositions.txt),
    or the default a script assigns to the variable its nsplug line passes (`VNAME=$VNAME`)."""
    printed: dict[str, tuple[str, str, int]] = {}  # line -> (where it was printed, what, line number)
    for call in trace.calls:
        if call.kind in ("pickpos", "helper"):
            for number, line in enumerate(call.output.splitlines(), start=1):
                printed.setdefault(line.strip(), (call.command(), " (a stand-in)", number))
    for name, lines in trace.written_lines.items():
        for number, line in enumerate(lines, start=1):
            printed.setdefault(line.strip(), (name, ", written by the script", number))
    defaults: dict[str, dict[str, tuple[str, int, str]]] = {}  # script -> variable -> first assignment
    script_dir = os.path.dirname(trace.script)
    for path, lines in _script_texts(trace):
        for number, line in enumerate(lines, start=1):
            match = _ASSIGN.match(line)
            if match:
                value = next((g for g in match.groups()[1:] if g is not None), "")
                defaults.setdefault(path, {}).setdefault(match.group(1), (os.path.relpath(path, script_dir), number, value))

    def from_printed(parts: list[str]) -> str:
        sources: dict[tuple[str, str], list[str]] = {}
        for part in parts:
            label, suffix, number = printed[part]
            sources.setdefault((label, suffix), []).append(str(number))
        return "; ".join(
            f"{label} line{'s' if len(numbers) > 1 else ''} {', '.join(numbers)}{suffix}"
            for (label, suffix), numbers in sources.items()
        )

    notes: dict[tuple[str, str], str] = {}
    for macros, call in runs:
        # which variable the command passes each macro from (`VNAME=$VNAME1`), and its first assignment
        # in that script (else in any script of the folder)
        passes = dict(_PASS.findall(_command_text(call)))
        in_file = defaults.get(call.where.rpartition(":")[0], {})
        for name, value in macros.items():
            key = (name, value)
            if key in notes or not value:
                continue
            variable = passes.get(name)
            default = None
            if variable:
                default = in_file.get(variable) or next((d[variable] for d in defaults.values() if variable in d), None)
            parts = [p for p in re.split(r"[:,]", value) if p]
            source = ""
            if value in printed:
                source = from_printed([value])
            elif len(parts) > 1 and all(p in printed for p in parts):
                source = from_printed(parts)
            if default is not None and default[2] == value:
                notes[key] = f"the default of {variable} ({default[0]}:{default[1]})" + (f"; also {source}" if source else "")
            elif source:
                notes[key] = source
            elif default is not None:
                notes[key] = f"{variable}: default {default[2]!r} at {default[0]}:{default[1]}, changed by an argument or a later step"
            if name == "VNAME" and key in notes:
                notes.setdefault(("name", value), notes[key])
    return notes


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
    files: list[str]  # what the script wrote in its folder (targ files included)
    trace: Trace | None = None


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


def translate(
    script: str,
    args: Sequence[str] = (),
    fleet_path: str | None = None,
    *,
    time_limit: float = DEFAULT_TIME_LIMIT,
    root: str | None = None,
    add_just_make: bool = True,
    env: dict[str, str] | None = None,
    trace: Trace | None = None,
    nsplug: NsplugCommand | None = None,
) -> Translation:
    """Trace `script` with `args` and translate what it ran into fleet-file text (to be written
    at `fleet_path`, default next to the script). A `trace` already made is used as it is."""
    if trace is None:
        trace = trace_script(
            script, list(args), time_limit=time_limit, root=root, add_just_make=add_just_make, env=env, nsplug=nsplug
        )
    script_dir = os.path.dirname(os.path.abspath(script))
    diagnostics = trace_diagnostics(trace)
    # paths stay relative to the script's folder, where its nsplug commands run; a fleet file
    # written elsewhere points there with [fleet].directory
    base = script_dir
    fleet_dir = os.path.dirname(os.path.abspath(fleet_path)) if fleet_path else script_dir
    invocations: list[Invocation] = []
    for call in trace.nsplug_calls():
        inv, why = parse_nsplug_args(call)
        if inv is None:
            diagnostics.append(
                NSPLUG_CALL_NOT_TRANSLATED(
                    f"nsplug command not translated ({call.command()}): {why}",
                    _call_span(trace, call),
                    hint="give it an output file, or add the file to [[files]] by hand",
                )
            )
            continue
        invocations.append(inv)
    if not invocations:
        if not trace.error:
            ran = " ".join([os.path.basename(script), *trace.args])
            last = _last_message(trace)
            diagnostics.append(
                NO_NSPLUG_CALLS(
                    f"`{ran}` ran no nsplug command; nothing to translate" + (f" (its last message: {last})" if last else ""),
                    Span(file=os.path.basename(script), line=1),
                    hint="pass the script the arguments that make it run nsplug after `--`, or translate the script that runs nsplug",
                )
            )
        return Translation("", None, [], diagnostics, [], trace.written, trace)

    # one run per output file; the last command writing a file wins, as in the script
    by_output: dict[str, _Run] = {}
    for inv in invocations:
        cwd = inv.call.cwd
        output = _rel(inv.output, cwd, base)
        if output in by_output:
            diagnostics.append(
                OUTPUT_WRITTEN_TWICE(
                    f"{output} is written again ({inv.call.command()}); the fleet keeps this run",
                    _call_span(trace, inv.call),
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
        "xfile": first_run.inv.xfile,
        "interactive": first_run.inv.interactive,
        "impatient": first_run.inv.impatient,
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
    comments = value_notes(trace, [(r.macros, r.inv.call) for r in by_output.values()])
    body = dump_toml(data, comments)
    toml = _header(script, diagnostics, fleet_dir, trace, marked="  # " in body) + body
    return Translation(toml, fleet, invocations, diagnostics, mismatches, trace.written, trace)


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
    for option in ("xfile", "interactive", "impatient"):
        if getattr(run.inv, option) != settings[option]:
            spec[option] = getattr(run.inv, option)
    if run.inv.macro_files:
        spec["macro_files"] = list(run.inv.macro_files)
    if len(spec) == 1 and not force_table:
        return run.template
    return spec


def _header(script: str, diagnostics: list[Diagnostic], base: str, trace: Trace, marked: bool) -> str:
    lines = [
        f"# Fleet file written by `ivpc targ --from-launch {os.path.relpath(os.path.abspath(script), base)}`, which",
        f"# ran `{' '.join(shlex.quote(a) for a in [os.path.basename(trace.script), *trace.args])}` under bash "
        "in a scratch copy of its folder, with recording stand-ins.",
        "# `ivpc targ fleet.toml` writes the same targ files as the script's nsplug commands did.",
        "# Reference: docs/targ.md.",
    ]
    accepted = _accepted_options(trace)
    if accepted:
        lines.append(f"# The script accepts: {' '.join(accepted)} (pass them after `--` to trace another variant).")
    launched = [c.command() for c in trace.launches()]
    lines.append("# It would have started: " + ("; ".join(launched) if launched else "nothing (it only made its files)") + ".")
    made = [f for f in trace.written if not _TARG.match(os.path.basename(f))]
    if made:
        lines.append(f"# It also wrote: {', '.join(made)} (in the scratch copy; ivpc targ does not write them).")
    notable = [d for d in diagnostics if d.severity is not Severity.INFO]
    if notable:
        lines.append("#")
        lines.append("# Check these by hand:")
        for d in notable:
            where = f"{d.span.file}:{d.span.line}: " if d.span else ""
            lines.append(f"#   {where}{d.message} [{d.code}]")
    if marked:
        lines.append("# Values marked `#` below came from a stand-in, a file the script wrote, or a default in its")
        lines.append("# text: pin them here (or change the script's arguments) when a real launch gives others.")
    return "\n".join(lines) + "\n\n"


def _accepted_options(trace: Trace) -> list[str]:
    try:
        return script_options(Path(trace.script).read_text(errors="replace"))
    except OSError:
        return []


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


def _table(
    lines: list[str], header: str, table: dict[str, Any], array: bool = False,
    comments: dict[tuple[str, str], str] | None = None,
) -> None:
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
            line = f"{_key(key)} = {_inline(value)}"
            note = None
            if header.endswith("macros") or (header == "vehicles" and key == "name"):
                note = (comments or {}).get((key, _text(value)))
            lines.append(f"{line}  # {note}" if note else line)
    lines.append("")
    for key, value in nested.items():
        _table(lines, f"{header}.{_key(key)}" if header else _key(key), value, comments=comments)


def _text(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)


def _is_table_array(value: Any) -> bool:
    return isinstance(value, list) and bool(value) and all(isinstance(v, dict) for v in value)


def dump_toml(data: dict[str, Any], comments: dict[tuple[str, str], str] | None = None) -> str:
    """Write `data` as TOML: scalars first, then tables, arrays of tables as [[...]] sections;
    `comments[(key, value)]` is written after each `key = value` line of a macros table."""
    lines: list[str] = []
    top = {k: v for k, v in data.items() if not isinstance(v, dict) and not _is_table_array(v)}
    for key, value in top.items():
        lines.append(f"{_key(key)} = {_inline(value)}")
    if top:
        lines.append("")
    for key, value in data.items():
        if isinstance(value, dict):
            _table(lines, _key(key), value, comments=comments)
        elif _is_table_array(value):
            for item in value:
                _table(lines, _key(key), item, array=True, comments=comments)
    while lines and lines[-1] == "":
        lines.pop()
    return "\n".join(lines) + "\n"
