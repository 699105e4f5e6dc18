"""Hierarchical mode declarations: `set VAR = VALUE { conditions } ELSE` blocks of a .bhv file.

Field meanings follow today's helm (shared/notes/upstream-parsing.md §5.1): `prefix` is the
right-hand side of the first condition of the exact form `VAR = X` (the parent's full mode
string), and the produced value is `prefix:value` when there is a prefix.
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict

from ivpc.ir.condition import Condition
from ivpc.ir.span import Span


class ModeEntry(BaseModel):
    model_config = ConfigDict(frozen=True)

    var: str
    value: str
    conditions: tuple[Condition, ...] = ()
    # Indices into `conditions` of the "modevar" conditions (today: at most one, the prefix one).
    modevar_conditions: tuple[int, ...] = ()
    else_value: str | None = None
    prefix: str | None = None
    span: Span | None = None
    else_span: Span | None = None
    # The `}` that closed the block; `terminated` is false when the file ended inside the block
    # (today's helm then drops the entry silently).
    close_span: Span | None = None
    terminated: bool = True

    @property
    def full_value(self) -> str:
        return f"{self.prefix}:{self.value}" if self.prefix else self.value

    @property
    def full_else_value(self) -> str | None:
        if not self.else_value:
            return None
        return f"{self.prefix}:{self.else_value}" if self.prefix else self.else_value

    @property
    def parent(self) -> str | None:
        """The parent mode's own name: the last `:` component of the prefix (`getModeParent`)."""
        return self.prefix.split(":")[-1].strip() if self.prefix else None
