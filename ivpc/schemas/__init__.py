"""Parameter schemas of behaviors and apps: data, one declaration per parameter.

The tables (`behaviors.py`, `apps.py`) import only `ivpc.ir.values`, `ivpc.geometry` and this
package. They live outside `ivpc.checker` because both the checker and the runtime read them (the
runtime never imports the checker): a behavior parses an `updates` post with the same schema and
the same message as the checker (`parse_behavior_param`). `ivpc.checker.params` turns them into
diagnostics.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

from ivpc.schemas.kinds import Kind


@dataclass(frozen=True)
class ParamSpec:
    """One parameter: its canonical name, other accepted names, value kind, default and docs.

    `aliases` are names today's tools accept as equivalent; `deprecated` names are accepted too but
    draw a warning that names the canonical spelling. `mandatory` is None,
    "error" (the tool refuses to run without it) or "warning" (it runs but does nothing useful);
    `missing_why` explains. `helm` records what today's helm does with values beyond what the kind
    says (`kind.helm()`), e.g. a clip to the helm's domain. `domain_var` with `domain_rule` ties the
    value to a helm decision variable: "needs" (the helm refuses the line when its domain lacks the
    variable), "clip-high" (it clips the value to the variable's upper end) or "ignore-high" (it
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

    @property
    def all_names(self) -> tuple[str, ...]:
        return (self.name, *self.aliases, *self.deprecated)


# The values a constraint sees: canonical name -> parsed value (configured or default); a name is
# absent when it was neither configured nor has a default, or when its value was not checkable.
Values = Mapping[str, object]


@dataclass(frozen=True)
class Constraint:
    """A rule over several parameters of one block.

    `check` returns None when satisfied, else the message. `kind` picks the diagnostic code
    ("order": a min/max pair is reversed; "no-effect": a setting that does nothing;
    "missing": a parameter whose absence makes the block useless). `anchor` is the parameter the
    diagnostic points at when it is configured.
    """

    kind: str
    check: Callable[[Values, frozenset[str]], str | None]
    anchor: str
    hint: str
    severity: str = "warning"
    doc: str = ""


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
    # Names of the 2009 manual that today's tool refuses, each with what to write instead.
    retired: tuple[tuple[str, str], ...] = ()
    _index: dict[str, ParamSpec] = field(default_factory=dict, compare=False, repr=False)
    _spelling: dict[str, str] = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self) -> None:
        for spec in self.params:
            for name in spec.all_names:
                self._index[name.lower()] = spec
                self._spelling.setdefault(name.lower(), name)

    def lookup(self, name: str) -> ParamSpec | None:
        return self._index.get(name.lower())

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
