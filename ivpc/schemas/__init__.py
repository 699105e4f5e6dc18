"""Parameter schemas of behaviors and apps: data, one declaration per parameter, and the one reader
of parameter text.

The tables (`behaviors.py`, `apps.py`) import only `ivpc.ir`, `ivpc.geometry` and this package.
They live outside `ivpc.checker` because both the checker and the runtime read them (the runtime
never imports the checker). `Schema.read(params)` reads a block's lines into typed values (the
configured ones, else the schema's defaults) and the problems of the lines it could not read:
`ivpc.checker.params` reports the problems as diagnostics, the runtime apps are built from the
values, and a behavior parses an `updates` post with the same schema and the same message as the
checker (`parse_behavior_param`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Generic, Literal, Protocol, TypeVar

from ivpc.ir.span import Span
from ivpc.ir.values import Invalid
from ivpc.schemas.kinds import ConditionText, Kind


@dataclass(frozen=True)
class ParamSpec:
    """One parameter: its canonical name, other accepted names, value kind, default and docs.

    `aliases` are names today's tools accept as equivalent; `deprecated` names are accepted too but
    draw a warning that names the canonical spelling. `mandatory` is None,
    "error" (the tool refuses to run without it) or "warning" (it runs but does nothing useful);
    `missing_why` explains. `helm` records what today's helm does with values beyond what the kind
    says (`kind.helm()`), e.g. a clip to the helm's domain. `domain_var` with `domain_rule` ties the
    value to a helm decision variable: "needs" (the helm refuses the line when its domain lacks the
    variable), "clip-high" (it clips the value to the variable's upper end), "summit" (a ZAIC summit: outside the domain it warns and cuts nothing off) or "ignore-high" (it
    ignores a value at or above the upper end), several joined by `+`; ivpc check reports them
    (M102) when the mission's helm domain is known.
    """

    name: str
    kind: Kind
    doc: str
    seed: str = ""
    aliases: tuple[str, ...] = ()
    deprecated: tuple[str, ...] = ()
    default: str | None = None
    mandatory: str | None = None
    missing_why: str = ""
    repeatable: bool = False
    helm: str = ""
    domain_var: str = ""
    domain_rule: str = ""
    # Which line wins when set twice, when it differs from the schema's (`Schema.winner`): the
    # CMOOSApp keys read with GetConfigurationParam (AppTick, CommsTick) take the first line.
    winner: Literal["first", "last"] | None = None

    @property
    def all_names(self) -> tuple[str, ...]:
        return (self.name, *self.aliases, *self.deprecated)


class Line(Protocol):
    """One `name = value` line with the spans of the line and of the value (`ivpc.ir.models.Param`
    is one)."""

    @property
    def name(self) -> str: ...
    @property
    def value(self) -> str: ...
    @property
    def span(self) -> Span: ...
    @property
    def value_span(self) -> Span: ...


LineT = TypeVar("LineT", bound=Line)


@dataclass(frozen=True)
class Problem:
    """Why a line (or, with `line` None, the block) cannot be read as written.

    `reason` is the parser's stable tag (`Invalid.reason`: "number", "range", ...), or
    "mandatory" for a missing mandatory parameter, or a constraint's kind ("order", "no-effect",
    "missing"). `warning_only`: the tool reads the line anyway, differently from what it says (a
    clipped value, a boolean read as false); `severity` is the schema's for mandatory parameters and
    constraints.
    """

    line: Line | None
    spec: ParamSpec | None
    message: str
    reason: str
    hint: str | None = None
    warning_only: bool = False
    severity: str | None = None
    # With `warning_only`: the value the tool uses instead (`Invalid.value`).
    value: object = None


# Reads every line of one (repeatable) parameter together, as an app that merges them does
# (pBasicContactMgr's `alert` lines with one `id`): the combined value and the lines' problems.
Combine = Callable[[Sequence[Line]], tuple[object, list[Problem]]]


# The values a constraint sees: canonical name -> parsed value (configured or default); a name is
# absent when it was neither configured nor has a default, or when its value was not checkable.
Values = Mapping[str, object]


@dataclass(frozen=True)
class Constraint:
    """A rule over several parameters of one block.

    `check` returns None when satisfied, else the message. `kind` picks the diagnostic code
    ("order": a min/max pair is reversed; "no-effect": a setting that does nothing;
    "missing": a parameter whose absence makes the block useless). `anchor` is the parameter the
    diagnostic points at when it is configured; with `later_of`, it points at whichever of those
    parameters is set last in the block (the line a tool that reads top-down refuses).
    """

    kind: str
    check: Callable[[Values, frozenset[str]], str | None]
    anchor: str
    hint: str
    severity: str = "warning"
    doc: str = ""
    later_of: tuple[str, ...] = ()


@dataclass(frozen=True)
class Schema:
    """The parameters of one behavior type or one app."""

    name: str
    params: tuple[ParamSpec, ...]
    doc: str = ""
    seed: str = ""
    constraints: tuple[Constraint, ...] = ()
    aliases: tuple[str, ...] = ()
    # Why an unknown parameter stops this app (None: the app ignores it with a warning).
    unknown_is_fatal: str | None = None
    # Names of the 2009 manual (or of `retired_from`) that today's tool refuses, each with what to
    # write instead.
    retired: tuple[tuple[str, str], ...] = ()
    # Which line of a parameter set twice the tool uses: behaviors and uTimerScript end with the
    # last line of the file, the apps that walk their block from the end with the first.
    winner: Literal["first", "last"] = "last"
    # MOOS drops a `name =` line with no value before an app sees it (GetConfiguration), so the
    # app keeps its default; the helm reads its .bhv lines itself and sees them.
    drops_empty: bool = False
    combine: Mapping[str, Combine] = field(default_factory=dict)
    retired_from: str = "the 2009 manual"
    _index: dict[str, ParamSpec] = field(default_factory=dict, compare=False, repr=False)
    _spelling: dict[str, str] = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self) -> None:
        for spec in self.params:
            for name in spec.all_names:
                self._index[name.lower()] = spec
                self._spelling.setdefault(name.lower(), name)

    def lookup(self, name: str) -> ParamSpec | None:
        """The parameter named `name`; a spec whose name ends with `:` (pEchoVar's `flip:`) is a
        family: it matches every name that starts with it (`flip:1`, `flip:home`)."""
        lowered = name.lower()
        spec = self._index.get(lowered)
        if spec is None and ":" in lowered:
            spec = self._index.get(lowered[:lowered.index(":") + 1])
        return spec

    def retired_hint(self, name: str) -> str | None:
        """What to write instead of `name` when it is a parameter name of the 2009 manual that
        today's tool refuses (`retired`), else None."""
        lowered = name.lower()
        return next((instead for old, instead in self.retired if old.lower() == lowered), None)

    def known_names(self) -> list[str]:
        """Every accepted name (canonical, aliases, old names), lower-cased."""
        return sorted(self._index)

    def spelled(self, lowered: str) -> str:
        """A known name as the tables spell it (`START_ENGAGED`, `acquire_dist`)."""
        return self._spelling.get(lowered, lowered)

    def read(self, params: Sequence[LineT], *, unknown_values: Callable[[LineT], bool] | None = None) -> Reading[LineT]:
        """The block's parameters as typed values, and the problems of the lines that do not read.

        Each known line is parsed by its kind; the value of a parameter set twice is the winning
        line's (`winner`); a parameter not configured has its default. A line whose value
        `unknown_values` says is not knowable yet (an unexpanded macro) is neither judged nor
        replaced by a default. Condition text is left to the logic rules (its raw text is the
        value). Then the mandatory parameters and the constraints are checked.
        """
        reading: Reading[LineT] = Reading()
        unknown = unknown_values or _nothing_unknown
        for line in params:
            spec = self.lookup(line.name.strip().removeprefix("_"))
            if spec is None:
                continue
            if self.drops_empty and moos_drops(line):
                continue  # MOOS drops it before the app sees it (the .moos parser says so: P008)
            reading.lines.setdefault(spec.name, []).append(line)
            entries = reading.entries.setdefault(spec.name, [])
            if unknown(line):
                entries.append(_UNKNOWN)
            elif isinstance(spec.kind, ConditionText) or spec.name in self.combine:
                entries.append(line.value.strip())
            else:
                result = spec.kind.parse(line.value)
                if isinstance(result, Invalid):
                    reading.problems.append(Problem(line, spec, result.message, result.reason, result.hint,
                                                    result.warning_only, value=result.value))
                    # A value read anyway (clipped, or read differently): what the tool uses, or the text.
                    if not result.warning_only:
                        entries.append(_INVALID)
                    else:
                        entries.append(result.value if result.value is not None else line.value.strip())
                else:
                    entries.append(result.value)
        for name, combine in self.combine.items():
            lines = [line for line in reading.lines.get(name, []) if not unknown(line)]
            if lines:
                combined, problems = combine(lines)
                reading.combined[name] = combined
                reading.problems.extend(problems)
        reading.configured = frozenset(reading.lines)
        for spec in self.params:
            if spec.mandatory and spec.name not in reading.configured:
                why = f": {spec.missing_why}" if spec.missing_why else ""
                reading.problems.append(Problem(None, spec, f"has no `{spec.name}`{why}", "mandatory",
                                                hint=f"add `{spec.name} = ...`", severity=spec.mandatory))
        for spec in self.params:
            if spec.default is not None and spec.name not in reading.configured:
                default = spec.kind.parse(spec.default)
                if not isinstance(default, Invalid):
                    reading.values[spec.name] = default.value
        for name, entries in reading.entries.items():
            spec = self._index[name.lower()]
            winner = spec.winner or self.winner
            value = entries[0] if winner == "first" else entries[-1]
            if value is not _UNKNOWN and value is not _INVALID:
                reading.values[name] = value
        for constraint in self.constraints:
            message = constraint.check(reading.values, reading.configured)
            if message is not None:
                anchor = reading.line(constraint.anchor, self.winner)
                # `later_of`: the line read last among them, the one a top-down reader refuses.
                later = [found[-1] for name in constraint.later_of if (found := reading.lines.get(name))]
                if later:
                    anchor = max(later, key=lambda line: (line.span.line, line.span.col))
                reading.problems.append(Problem(anchor, None, message, constraint.kind,
                                                hint=constraint.hint, severity=constraint.severity))
        return reading


def moos_drops(line: Line) -> bool:
    """A block line MOOS's mission reader drops (GetConfiguration): an empty value, with no `[` or
    `]` on the line."""
    raw = str(getattr(line, "raw_value", line.value))
    return not raw.strip() and "[" not in line.name and "]" not in line.name


def _nothing_unknown(_line: object) -> bool:
    return False


_UNKNOWN = object()  # a line whose value is not knowable yet (an unexpanded macro)
_INVALID = object()  # a line whose value does not read


@dataclass
class Reading(Generic[LineT]):
    """What `Schema.read` found in one block.

    `values`: canonical name -> typed value (the winning configured line's, else the default);
    a parameter whose winning line is unknowable, or whose every line is invalid, has no value
    unless it has a default. `lines`: every line of each configured parameter, in file order.
    `combined`: the value of each parameter the schema combines across its lines.
    """

    values: dict[str, object] = field(default_factory=dict)
    lines: dict[str, list[LineT]] = field(default_factory=dict)
    combined: dict[str, object] = field(default_factory=dict)
    problems: list[Problem] = field(default_factory=list)
    configured: frozenset[str] = frozenset()
    # Per configured parameter, each line's value in file order (or a marker: unknowable, invalid).
    entries: dict[str, list[object]] = field(default_factory=dict)

    def line(self, name: str, winner: Literal["first", "last"] = "last") -> LineT | None:
        """The line of `name` the tool uses (by default the last), or None."""
        found = self.lines.get(name)
        if not found:
            return None
        return found[0] if winner == "first" else found[-1]

    def each(self, name: str) -> list[tuple[LineT, object | None]]:
        """Every line of `name` with its value (None when the line does not read), in file order."""
        pairs: list[tuple[LineT, object | None]] = []
        for line, value in zip(self.lines.get(name, []), self.entries.get(name, []), strict=True):
            pairs.append((line, None if value is _UNKNOWN or value is _INVALID else value))
        return pairs

    def all(self, name: str) -> list[object]:
        """Every readable value of a repeatable parameter, in file order."""
        return [v for v in self.entries.get(name, []) if v is not _UNKNOWN and v is not _INVALID]
