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
    """

    code: str
    severity: Severity
    title: str
    doc: str = ""
    family: str = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "family", self.code[:1])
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


def sort_key(d: Diagnostic) -> tuple[str, int, int, str]:
    if d.span is None:
        return ("", 0, 0, d.code)
    return (d.span.file, d.span.line, d.span.col, d.code)
