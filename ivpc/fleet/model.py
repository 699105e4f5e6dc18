"""The fleet file (`fleet.toml`): schema, loading, and resolution into one run per targ file.

A fleet describes what a launch script's nsplug lines say, as data: the templates, the macros all
targ files share, one entry per vehicle (its name and macros) and the shoreside. `resolve` turns it
into `TargetRun`s, each the exact macro table one nsplug invocation would get, in a documented
order of precedence (docs/targ.md):

1. macros read from `[nsplug].macro_files`;
2. the shared `[macros]`, `[fleet].warp` as the warp macro, and the `[fleet].indexed` macros
   (`VNAME1`, `VNAME2`, ... from the vehicles, in file order);
3. derived per vehicle: the name macro (`VNAME = name`), then ports allocated from `[ports]`;
4. `[vehicle].macros` (defaults for every vehicle), then the vehicle's (or shoreside's) `macros`;
5. the template entry's own `macros`; finally its `unset` names are removed.

Paths in the file (templates, include paths, outputs) are relative to the fleet file's folder
(or to `[fleet].directory`, itself relative to that folder), which is also the folder nsplug runs
in (includes are resolved there, as nsplug resolves them relative to its working directory).
"""

from __future__ import annotations

import os
import re
import tomllib
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from ivpc import sources
from ivpc.diagnostics import Code, Diagnostic, Severity
from ivpc.ir.span import Span

MacroValue = str | int | float | bool

DEFAULT_LISTEN_PORTS: tuple[str, ...] = (
    "VPORT",
    "PSHARE_PORT",
    "SHARE_LISTEN",
    "MOOS_PORT",
    "V_MOOSDB",
    "SHORE_MOOSDB",
)

FLEET_UNREADABLE = Code(
    "F001",
    Severity.ERROR,
    "fleet file cannot be read or is not valid TOML",
    doc="""\
## What it detects
A fleet file that does not exist, cannot be read, or is not valid TOML.

## Why it matters
Nothing can be generated or checked from it.

## Example
```toml
[[vehicles]
name = "henry"
```

## Fix
Correct the path or the TOML syntax at the reported line (here: `[[vehicles]]`).
""",
)

FLEET_SCHEMA = Code(
    "F002",
    Severity.ERROR,
    "fleet file does not match the schema",
    doc="""\
## What it detects
A key the fleet schema does not know (often a typo), a value of the wrong type, or a missing
required key such as a vehicle's `name`.

## Why it matters
A misspelt key would otherwise be ignored silently and the targ files would lack what it meant to
set.

## Example
```toml
[[vehicles]]
nmae = "henry"
```

## Fix
Use the keys of the reference in docs/targ.md (`name`, `macros`, `templates`, ...).
""",
)

FLEET_BAD_MACRO_NAME = Code(
    "F003",
    Severity.ERROR,
    "macro name nsplug cannot receive",
    doc="""\
## What it detects
A macro name that is empty or contains `=`, whitespace, `$`, `%`, `(` or `)`.

## Why it matters
nsplug splits `NAME=VALUE` at the first `=` and templates reference `$(NAME)`; such a name can
never be referenced and would be passed to nsplug as something else.

## Example
```toml
[macros]
"START POS" = "0,0"
```

## Fix
Use the name the template references, e.g. `START_POS`.
""",
)

FLEET_NO_TARGETS = Code(
    "F004",
    Severity.WARNING,
    "fleet produces no targ files",
    doc="""\
## What it detects
A fleet with no vehicle, shoreside or file that has a template.

## Why it matters
`ivpc targ` would write nothing, which is rarely what was meant.

## Example
```toml
[[vehicles]]
name = "henry"
```
(and no `[vehicle].templates`)

## Fix
Give the vehicles templates, e.g. `[vehicle] templates = ["meta_vehicle.moos", "meta_vehicle.bhv"]`.
""",
)


class _Frozen(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class TemplateSpec(_Frozen):
    """One template of a community (or one extra file), with what is specific to that run."""

    template: str
    output: str | None = None  # default: targ_{name}<suffix of the template>
    macros: dict[str, MacroValue] = Field(default_factory=dict)
    unset: list[str] = Field(default_factory=list)  # names not passed to this run
    strict: bool | None = None
    lenient: bool | None = None
    paths: list[str] | None = None
    tag: str | None = None
    xfile: bool | None = None  # nsplug -x: use <template>x when it exists
    interactive: bool | None = None  # nsplug -i (answered as a run with no input: continue)
    impatient: bool | None = None  # nsplug -I (no input: the first undefined macro fails the run)
    macro_files: list[str] | None = None  # nsplug --macros=FILE for this run, after [nsplug]'s


TemplateEntry = str | TemplateSpec


class PortAllocation(_Frozen):
    start: int
    step: int = 1


class FleetSettings(_Frozen):
    name: str = ""
    directory: str = "."  # where nsplug runs and paths start, relative to the fleet file
    warp: MacroValue | None = None  # sets the warp macro in every targ file
    warp_macro: str = "WARP"
    name_macro: str = "VNAME"  # the macro derived from each vehicle's name ("" = none)
    listen_ports: list[str] = Field(default_factory=lambda: list(DEFAULT_LISTEN_PORTS))
    runtime_macros: list[str] = Field(default_factory=list)  # $(X) left for apps at run time
    indexed: list[str] = Field(default_factory=list)  # NAME -> NAME1..NAMEn from the vehicles, everywhere


class NsplugSettings(_Frozen):
    strict: bool = False
    lenient: bool = False
    paths: list[str] = Field(default_factory=list)
    tag: str = ""
    macro_files: list[str] = Field(default_factory=list)
    xfile: bool = False
    interactive: bool = False
    impatient: bool = False


class VehicleDefaults(_Frozen):
    templates: list[TemplateEntry] = Field(default_factory=list)
    macros: dict[str, MacroValue] = Field(default_factory=dict)


class Vehicle(_Frozen):
    name: str = Field(min_length=1)
    templates: list[TemplateEntry] | None = None  # default: [vehicle].templates
    macros: dict[str, MacroValue] = Field(default_factory=dict)
    name_macro: str | None = None  # default: [fleet].name_macro


class Shoreside(_Frozen):
    name: str = Field(default="shoreside", min_length=1)
    templates: list[TemplateEntry] = Field(default_factory=list)
    macros: dict[str, MacroValue] = Field(default_factory=dict)
    name_macro: str = ""  # no derived name macro unless asked for


class ExtraFile(TemplateSpec):
    """A targ file outside the vehicle/shoreside pattern (an obstacle file, ...)."""

    output: str  # required here


class Fleet(_Frozen):
    version: Literal[1] = 1
    fleet: FleetSettings = Field(default_factory=FleetSettings)
    nsplug: NsplugSettings = Field(default_factory=NsplugSettings)
    macros: dict[str, MacroValue] = Field(default_factory=dict)
    ports: dict[str, int | PortAllocation] = Field(default_factory=dict)
    vehicle: VehicleDefaults = Field(default_factory=VehicleDefaults)
    vehicles: list[Vehicle] = Field(default_factory=list)
    shoreside: Shoreside | None = None
    files: list[ExtraFile] = Field(default_factory=list)


Role = Literal["vehicle", "shoreside", "file"]
Where = tuple[str | int, ...]  # a key path in the fleet file, e.g. ("vehicles", 0, "macros", "VPORT")


@dataclass(frozen=True)
class TargetRun:
    """One nsplug run: `template` -> `output` with exactly `macros` (paths relative to `base`)."""

    role: Role
    community: str  # vehicle or shoreside name; "" for extra files
    template: str
    output: str
    macros: dict[str, str]
    strict: bool = False
    lenient: bool = False
    paths: tuple[str, ...] = ()
    tag: str = ""
    xfile: bool = False
    interactive: bool = False
    impatient: bool = False
    where: Where = ()  # the template entry in the fleet file
    # where each macro was set (for diagnostics): name -> key path
    macro_origin: dict[str, Where] = field(default_factory=dict)


@dataclass(frozen=True)
class LoadedFleet:
    fleet: Fleet
    path: str
    text: str

    @property
    def base(self) -> str:
        """The folder paths are relative to, and nsplug runs in: the fleet file's folder, or
        `[fleet].directory` relative to it."""
        return os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(self.path)), self.fleet.fleet.directory))

    def span(self, where: Where) -> Span:
        line, col = locate(self.text, where)
        return Span(file=self.path, line=line, col=col)


def macro_text(value: MacroValue) -> str:
    """A TOML value as the text nsplug receives (`true`, `9001`, `0.65`)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)


_BAD_NAME = re.compile(r"[=\s$%()]")


def valid_macro_name(name: str) -> bool:
    return name != "" and _BAD_NAME.search(name) is None


# ---- loading ----------------------------------------------------------------------------------

def load_fleet(path: str) -> tuple[LoadedFleet | None, list[Diagnostic]]:
    """Read and validate a fleet file; problems are F001-F004 diagnostics, never exceptions."""
    try:
        text = sources.read_bytes(path).decode("utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        return None, [
            FLEET_UNREADABLE(
                f"cannot read fleet file {path}: {reason}",
                Span(file=path, line=1),
                hint="check the path; a fleet file is UTF-8 TOML",
            )
        ]
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        match = re.search(r"line (\d+), column (\d+)", str(exc))
        line, col = (int(match.group(1)), int(match.group(2))) if match else (1, 1)
        return None, [
            FLEET_UNREADABLE(
                f"{path} is not valid TOML: {exc}",
                Span(file=path, line=line, col=col),
                hint="fix the TOML syntax at this line",
            )
        ]
    try:
        fleet = Fleet.model_validate(data)
    except ValidationError as exc:
        diags = []
        for error in exc.errors():
            loc = tuple(p for p in error["loc"] if isinstance(p, (str, int)))
            # pydantic reports union members ("str", "TemplateSpec") as path parts; drop them
            loc = tuple(p for p in loc if p not in ("str", "TemplateSpec", "int", "PortAllocation"))
            line, col = locate(text, loc)
            dotted = ".".join(str(p) for p in loc) or "(top level)"
            diags.append(
                FLEET_SCHEMA(
                    f"{dotted}: {error['msg']}",
                    Span(file=path, line=line, col=col),
                    hint="see the fleet file reference in docs/targ.md",
                )
            )
        return None, diags
    loaded = LoadedFleet(fleet=fleet, path=path, text=text)
    return loaded, _validate_names(loaded)


def _validate_names(loaded: LoadedFleet) -> list[Diagnostic]:
    fleet = loaded.fleet
    diags: list[Diagnostic] = []

    def check(macros: dict[str, MacroValue], where: Where) -> None:
        for name in macros:
            if not valid_macro_name(name):
                diags.append(
                    FLEET_BAD_MACRO_NAME(
                        f"macro name {name!r} cannot be passed to nsplug",
                        loaded.span((*where, name)),
                        hint="macro names have no spaces, '=', '$', '%' or parentheses",
                    )
                )

    def check_entries(entries: Sequence[TemplateEntry] | None, where: Where) -> None:
        for i, entry in enumerate(entries or ()):
            if isinstance(entry, TemplateSpec):
                check(entry.macros, (*where, i, "macros"))

    check(fleet.macros, ("macros",))
    check(fleet.vehicle.macros, ("vehicle", "macros"))
    check_entries(fleet.vehicle.templates, ("vehicle", "templates"))
    for i, vehicle in enumerate(fleet.vehicles):
        check(vehicle.macros, ("vehicles", i, "macros"))
        check_entries(vehicle.templates, ("vehicles", i, "templates"))
    if fleet.shoreside is not None:
        check(fleet.shoreside.macros, ("shoreside", "macros"))
        check_entries(fleet.shoreside.templates, ("shoreside", "templates"))
    for i, extra in enumerate(fleet.files):
        check(extra.macros, ("files", i, "macros"))
    if not resolve(loaded.fleet, loaded.base):
        diags.append(
            FLEET_NO_TARGETS(
                "this fleet produces no targ files",
                Span(file=loaded.path, line=1),
                hint='give the vehicles templates: [vehicle] templates = ["meta_vehicle.moos", "meta_vehicle.bhv"]',
            )
        )
    return diags


# ---- locating keys in the TOML text (pydantic and tomllib keep no positions) -------------------

_HEADER = re.compile(r"^\s*\[(\[)?\s*([^\]]+?)\s*\]\]?\s*(#.*)?$")


def _header_name(line: str) -> tuple[str, bool] | None:
    match = _HEADER.match(line)
    if match is None:
        return None
    name = ".".join(part.strip().strip('"') for part in match.group(2).split("."))
    return name, match.group(1) is not None


def locate(text: str, where: Where) -> tuple[int, int]:
    """Best-effort (line, column) of a key path in a fleet file, for diagnostics.

    Finds the table the path lives in (the n-th `[[vehicles]]` for ("vehicles", n, ...)), then the
    deepest key of the path written as `KEY =` in that table, inline tables included.
    """
    lines = text.split("\n")
    keys = [p for p in where if isinstance(p, str)]
    # the table section: the first string key, and the index after it for arrays of tables
    start, end = 0, len(lines)
    if where:
        top = str(where[0])
        index = where[1] if len(where) > 1 and isinstance(where[1], int) else None
        seen = -1
        found = False
        for number, line in enumerate(lines):
            header = _header_name(line)
            if header is None:
                continue
            name, is_array = header
            if found and not name.startswith(top + "."):
                end = number
                break
            if name == top and (index is None or is_array):
                seen += 1
                if index is None or seen == index:
                    start, found = number, True
        if not found:
            start, end = 0, len(lines)
    for key in reversed(keys):
        pattern = re.compile(r'(^|[{,\s])"?' + re.escape(key) + r'"?\s*=')
        for number in range(start, end):
            match = pattern.search(lines[number])
            if match:
                return number + 1, match.start() + len(match.group(1)) + 1
        # a sub-table header such as [vehicles.macros]
        for number in range(start, end):
            header = _header_name(lines[number])
            if header and header[0].endswith("." + key):
                return number + 1, 1
    return start + 1, 1


# ---- resolution -------------------------------------------------------------------------------

def _spec(entry: TemplateEntry) -> TemplateSpec:
    return entry if isinstance(entry, TemplateSpec) else TemplateSpec(template=entry)


def default_output(name: str, template: str) -> str:
    suffix = os.path.splitext(template)[1]
    return f"targ_{name}{suffix}"


def allocate_ports(fleet: Fleet) -> list[dict[str, str]]:
    """Per vehicle, the ports `[ports]` gives it: vehicle i gets start + i*step, skipping any port
    already given explicitly anywhere in the fleet or allocated before (so no two clash)."""
    listen = set(fleet.fleet.listen_ports) | set(fleet.ports)
    taken: set[int] = set()

    def note(macros: dict[str, MacroValue]) -> None:
        for name, value in macros.items():
            if name in listen:
                try:
                    taken.add(int(macro_text(value)))
                except ValueError:
                    pass

    note(fleet.macros)
    note(fleet.vehicle.macros)
    for vehicle in fleet.vehicles:
        note(vehicle.macros)
    if fleet.shoreside is not None:
        note(fleet.shoreside.macros)
    result: list[dict[str, str]] = [{} for _ in fleet.vehicles]
    for name, rule in fleet.ports.items():
        allocation = rule if isinstance(rule, PortAllocation) else PortAllocation(start=rule)
        step = allocation.step if allocation.step != 0 else 1
        for index, vehicle in enumerate(fleet.vehicles):
            if name in vehicle.macros:
                continue
            port = allocation.start + index * step
            while port in taken:
                port += step
            taken.add(port)
            result[index][name] = str(port)
    return result


def _shared(fleet: Fleet, base: str) -> tuple[dict[str, str], dict[str, Where]]:
    macros: dict[str, str] = {}
    origin: dict[str, Where] = {}
    for index, macro_file in enumerate(fleet.nsplug.macro_files):
        from ivpc.grammar.nsplug import read_macro_file

        values, _, _ = read_macro_file(os.path.join(base, macro_file), macros)
        for name, value in values.items():
            macros[name] = value
            origin[name] = ("nsplug", "macro_files", index)
    for name, shared_value in fleet.macros.items():
        macros[name] = macro_text(shared_value)
        origin[name] = ("macros", name)
    if fleet.fleet.warp is not None and fleet.fleet.warp_macro:
        macros[fleet.fleet.warp_macro] = macro_text(fleet.fleet.warp)
        origin[fleet.fleet.warp_macro] = ("fleet", "warp")
    return macros, origin


def _run(
    fleet: Fleet,
    base: str,
    role: Role,
    community: str,
    entry: TemplateEntry,
    where: Where,
    base_macros: dict[str, str],
    base_origin: dict[str, Where],
) -> TargetRun:
    spec = _spec(entry)
    macros = dict(base_macros)
    origin = dict(base_origin)
    for index, macro_file in enumerate(spec.macro_files or ()):
        from ivpc.grammar.nsplug import read_macro_file

        values, _, _ = read_macro_file(os.path.join(base, macro_file), macros)
        for name, text in values.items():
            macros[name] = text
            origin[name] = (*where, "macro_files", index)
    for name, value in spec.macros.items():
        macros[name] = macro_text(value)
        origin[name] = (*where, "macros", name)
    for name in spec.unset:
        macros.pop(name, None)
        origin.pop(name, None)
    settings = fleet.nsplug
    return TargetRun(
        role=role,
        community=community,
        template=spec.template,
        output=spec.output.replace("{name}", community) if spec.output else default_output(community, spec.template),
        macros=macros,
        strict=settings.strict if spec.strict is None else spec.strict,
        lenient=settings.lenient if spec.lenient is None else spec.lenient,
        paths=tuple(settings.paths if spec.paths is None else spec.paths),
        tag=settings.tag if spec.tag is None else spec.tag,
        xfile=settings.xfile if spec.xfile is None else spec.xfile,
        interactive=settings.interactive if spec.interactive is None else spec.interactive,
        impatient=settings.impatient if spec.impatient is None else spec.impatient,
        where=where,
        macro_origin=origin,
    )


def _vehicle_macros(
    fleet: Fleet, index: int, ports: dict[str, str], shared: dict[str, str], shared_origin: dict[str, Where]
) -> tuple[dict[str, str], dict[str, Where]]:
    vehicle = fleet.vehicles[index]
    macros, origin = dict(shared), dict(shared_origin)
    name_macro = fleet.fleet.name_macro if vehicle.name_macro is None else vehicle.name_macro
    if name_macro:
        macros[name_macro] = vehicle.name
        origin[name_macro] = ("vehicles", index, "name")
    for name, value in ports.items():
        macros[name] = value
        origin[name] = ("ports", name)
    for name, mvalue in fleet.vehicle.macros.items():
        macros[name] = macro_text(mvalue)
        origin[name] = ("vehicle", "macros", name)
    for name, mvalue in vehicle.macros.items():
        macros[name] = macro_text(mvalue)
        origin[name] = ("vehicles", index, "macros", name)
    return macros, origin


def indexed_macros(fleet: Fleet, base: str = ".") -> dict[str, str]:
    """`[fleet].indexed`: for each listed NAME and vehicle i (1-based, file order), NAME<i> = that
    vehicle's value of NAME (`VNAME1 = "henry"`), given to every targ file."""
    if not fleet.fleet.indexed:
        return {}
    shared, shared_origin = _shared(fleet, base)
    ports = allocate_ports(fleet)
    out: dict[str, str] = {}
    for index in range(len(fleet.vehicles)):
        macros, _ = _vehicle_macros(fleet, index, ports[index], shared, shared_origin)
        for name in fleet.fleet.indexed:
            if name in macros:
                out[f"{name}{index + 1}"] = macros[name]
    return out


def resolve(fleet: Fleet, base: str = ".") -> list[TargetRun]:
    """Every targ file the fleet describes, in file order: vehicles, shoreside, extra files."""
    shared, shared_origin = _shared(fleet, base)
    for name, value in indexed_macros(fleet, base).items():
        shared[name] = value
        shared_origin[name] = ("fleet", "indexed")
    ports = allocate_ports(fleet)
    runs: list[TargetRun] = []
    for index, vehicle in enumerate(fleet.vehicles):
        macros, origin = _vehicle_macros(fleet, index, ports[index], shared, shared_origin)
        where: Where
        if vehicle.templates is None:
            entries, where = fleet.vehicle.templates, ("vehicle", "templates")
        else:
            entries, where = vehicle.templates, ("vehicles", index, "templates")
        for i, entry in enumerate(entries):
            runs.append(_run(fleet, base, "vehicle", vehicle.name, entry, (*where, i), macros, origin))
    if fleet.shoreside is not None:
        shore = fleet.shoreside
        macros, origin = dict(shared), dict(shared_origin)
        if shore.name_macro:
            macros[shore.name_macro] = shore.name
            origin[shore.name_macro] = ("shoreside", "name")
        for name, mvalue in shore.macros.items():
            macros[name] = macro_text(mvalue)
            origin[name] = ("shoreside", "macros", name)
        for i, entry in enumerate(shore.templates):
            runs.append(_run(fleet, base, "shoreside", shore.name, entry, ("shoreside", "templates", i), macros, origin))
    for i, extra in enumerate(fleet.files):
        runs.append(_run(fleet, base, "file", "", extra, ("files", i), shared, shared_origin))
    return runs
