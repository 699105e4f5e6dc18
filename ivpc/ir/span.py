"""Where a piece of the IR came from, in the *original* files (before nsplug expansion)."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict


class IncludeSite(BaseModel):
    """One step of an include chain: `file` line `line` holds the `#include` that pulled the text in."""

    model_config = ConfigDict(frozen=True)

    file: str
    line: int


class Span(BaseModel):
    """A region of an original source file. Lines and columns are 1-based; `end_col` is exclusive.

    `chain` lists the `#include` sites that led to `file`, outermost first (empty for a file
    read directly). `macros` names the nsplug macros that were substituted on the line.
    """

    model_config = ConfigDict(frozen=True)

    file: str
    line: int
    col: int = 1
    end_line: int | None = None
    end_col: int | None = None
    chain: tuple[IncludeSite, ...] = ()
    macros: tuple[str, ...] = ()

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.col}"

    @classmethod
    def whole_line(cls, file: str, line: int, text: str) -> Span:
        return cls(file=file, line=line, col=1, end_line=line, end_col=len(text) + 1)
