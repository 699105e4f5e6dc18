"""Map each line of an nsplug expansion back to the original file, line and column.

The preprocessor (ivpc.grammar.nsplug) produces one `LineOrigin` per output line; parsers take a
`SourceMap` and turn output positions into `Span`s of the original files. A file that was not
expanded gets `SourceMap.identity(...)`.

Columns: macro substitution changes the length of a line, so `LineOrigin.segments` records, for
each stretch of the output line that was copied verbatim, where it starts in the output and in
the source line. A column inside a substituted macro value maps to the column of the macro
reference (`$(NAME)`) in the source line.
"""

from __future__ import annotations

from bisect import bisect_right

from pydantic import BaseModel, ConfigDict

from ivpc.ir.span import IncludeSite, Span


class Segment(BaseModel):
    """Output columns [out_col, next segment's out_col) came from source columns starting at src_col.

    `verbatim` is false for the text a macro expanded to: every column in it maps to src_col.
    """

    model_config = ConfigDict(frozen=True)

    out_col: int
    src_col: int
    verbatim: bool = True


class LineOrigin(BaseModel):
    model_config = ConfigDict(frozen=True)

    file: str
    line: int
    chain: tuple[IncludeSite, ...] = ()
    macros: tuple[str, ...] = ()
    segments: tuple[Segment, ...] = ()

    def source_col(self, out_col: int) -> int:
        if not self.segments:
            return out_col
        starts = [s.out_col for s in self.segments]
        i = max(bisect_right(starts, out_col) - 1, 0)
        seg = self.segments[i]
        if not seg.verbatim:
            return seg.src_col
        return seg.src_col + (out_col - seg.out_col)


class SourceMap(BaseModel):
    """`origins[i]` is the origin of output line i+1."""

    model_config = ConfigDict(frozen=True)

    origins: tuple[LineOrigin, ...]

    @classmethod
    def identity(cls, file: str, n_lines: int) -> SourceMap:
        return cls(origins=tuple(LineOrigin(file=file, line=i + 1) for i in range(n_lines)))

    def origin(self, out_line: int) -> LineOrigin:
        if not self.origins:
            return LineOrigin(file="<empty>", line=1)
        return self.origins[min(max(out_line, 1), len(self.origins)) - 1]

    def span(self, line: int, col: int = 1, end_line: int | None = None, end_col: int | None = None) -> Span:
        """The original-file span of output positions (1-based lines and columns)."""
        start = self.origin(line)
        end_line = line if end_line is None else end_line
        end = self.origin(end_line)
        same_source = (end.file, end.chain) == (start.file, start.chain) and end.line >= start.line
        return Span(
            file=start.file,
            line=start.line,
            col=start.source_col(col),
            end_line=end.line if same_source else start.line,
            end_col=(end.source_col(end_col) if end_col is not None else None) if same_source else None,
            chain=start.chain,
            macros=start.macros,
        )
