"""Diagnostics as values, shared by every stage, and the catalogue of diagnostic codes.

A stage never prints or raises for a problem in the user's input: it returns `Diagnostic`s.
Every code is declared once with `Code(...)`, which registers it in `CODES`; the rule reference
(`ivpc rules`, `ivpc explain`, docs/rules/) is generated from that catalogue. Codes are stable:
a code is never reused for another meaning.

Code families: N nsplug, P parse, S schema, M modes/semantics, R runtime, F fleet.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

from pydantic import BaseModel, ConfigDict

from ivpc.ir.span import Span


class Severity(enum.StrEnum):
    ERROR = "error"
    WARNING = "warning"
    INFO = "info"

    @property
    def rank(self) -> int:
        return {"error": 2, "warning": 1, "info": 0}[self.value]


@dataclass(frozen=True)
class Code:
    """A diagnostic code with its documentation.

    `doc` is Markdown with the sections "What it detects", "Why it matters", "Example" and "Fix"
    (see docs/rules/); keep it to a paragraph or two each.

    `removed`: a code no stage reports any more keeps its entry, with why it went, so that it is
    never given another meaning (a tombstone, as long-lived linters keep them); making a
    diagnostic of it is a bug.
    """

    code: str
    severity: Severity
    title: str
    doc: str = ""
    # Whether an error of this code is something the real MOOS-IvP refuses at launch (the helm's
    # MALCONFIG, an app that exits on its configuration), or that ivpc cannot build a run from:
    # `ivpc run` and `ivpc compile` refuse exactly those (refuses_run). None: by family, every
    # family but M (the modes and run-time findings: the real helm launches and then misbehaves).
    refuses_launch: bool | None = None
    removed: str | None = None
    family: str = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "family", self.code[:1])
        if self.refuses_launch is None:
            object.__setattr__(self, "refuses_launch", self.family not in RUNTIME_FAMILIES)
        existing = CODES.get(self.code)
        if existing is not None and existing != self:
            raise ValueError(f"diagnostic code {self.code} declared twice")
        CODES[self.code] = self

    def __call__(
        self,
        message: str,
        span: Span | None = None,
        *,
        hint: str | None = None,
        related: tuple[Related, ...] = (),
        severity: Severity | None = None,
        data: dict[str, object] | None = None,
    ) -> Diagnostic:
        """Make a diagnostic of this code; the only way stages create diagnostics."""
        if self.removed is not None:
            raise ValueError(f"diagnostic code {self.code} was removed ({self.removed}); it is never reported")
        return Diagnostic(
            code=self.code,
            severity=severity or self.severity,
            message=message,
            span=span,
            hint=hint,
            related=related,
            data=data or {},
        )


CODES: dict[str, Code] = {}
# Families whose errors are findings about how a mission runs, not refusals at launch.
RUNTIME_FAMILIES = frozenset({"M"})


class Related(BaseModel):
    """A secondary location that explains a diagnostic ("declared here", "overwritten by")."""

    model_config = ConfigDict(frozen=True)

    span: Span
    message: str


class Diagnostic(BaseModel):
    model_config = ConfigDict(frozen=True)

    code: str
    severity: Severity
    message: str
    span: Span | None = None
    hint: str | None = None
    related: tuple[Related, ...] = ()
    # Machine-readable facts behind the message (a witness assignment, the include chain, ...).
    data: dict[str, object] = {}

    def __str__(self) -> str:
        where = f"{self.span}: " if self.span else ""
        return f"{where}{self.severity.value}: {self.message} [{self.code}]"


def has_errors(diagnostics: list[Diagnostic]) -> bool:
    return any(d.severity is Severity.ERROR for d in diagnostics)


def refuses_run(d: Diagnostic) -> bool:
    """Whether `d` makes `ivpc run` and `ivpc compile` refuse the mission: an error that the real
    MOOS-IvP refuses at launch (or that ivpc cannot build a run from). An error that is a finding
    about the run (a reachable all-stop, a behavior that can never run) is printed and the mission
    runs, as the real helm would run it; its summary shows what happened."""
    if d.severity is not Severity.ERROR:
        return False
    code = CODES.get(d.code)
    return code is None or bool(code.refuses_launch)


def refusals(diagnostics: list[Diagnostic]) -> list[Diagnostic]:
    return [d for d in diagnostics if refuses_run(d)]


def sort_key(d: Diagnostic) -> tuple[str, int, int, str]:
    if d.span is None:
        return ("", 0, 0, d.code)
    return (d.span.file, d.span.line, d.span.col, d.code)
