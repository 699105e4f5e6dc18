"""Parse a `.bhv` file into a `BehaviorFile`, following pHelmIvP's populator line by line.

The Lark grammar (bhv.lark) classifies lines; this module runs the helm's state machine
(shared/notes/upstream-parsing.md §3.2-3.3): brace splitting (`Behavior = X {` and `} ELSE`
work, `{ // comment` does not), the `top` / `*-declared` / `*-defining` / `*-defined-ish` modes,
`initialize` pairs (§3.4), behavior blocks and their generic parameters (§3.5), and mode
declarations with prefix detection and else values (§5.1).

Where the helm stops at its first fatal line, this parser reports it and recovers (closing a block
that a new `Behavior =` line shows to be unterminated, for instance) so that one run reports every
problem and the IR is still built. Every fatal condition of the helm is an error diagnostic here.
"""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass, field

from lark import Lark
from lark.exceptions import LarkError

from ivpc.diagnostics import Code, Diagnostic, Severity
from ivpc.grammar.logic import parse_condition
from ivpc.grammar.moos_parser import LineItem, line_span, scan_lines
from ivpc.ir.condition import Condition
from ivpc.ir.models import (
    FLAG_KINDS,
    Behavior,
    BehaviorFile,
    Flag,
    FlagKind,
    Initialization,
    Param,
    RawLine,
    Templating,
    normalize_behavior_key,
)
from ivpc.ir.modes import ModeEntry
from ivpc.ir.sourcemap import LineOrigin, SourceMap
from ivpc.ir.span import Span
from ivpc.ir.values import Invalid, helm_is_number, parse_templating, split_quoted_at

# ---- diagnostic codes (P050-P099: .bhv) ----------------------------------------------------------

P050 = Code(
    "P050",
    Severity.ERROR,
    "line outside any block that the helm cannot read",
    """What it detects: a top-level line that is not `initialize`, `Behavior`, `set`, a brace, a
comment or blank.

Why it matters: pHelmIvP stops reading the file (`Problem with line N in the BehaviorSet file`)
and the helm comes up MALCONFIG with no behaviors.

Example: `speed = 2` outside a `Behavior` block, or an else value written after a blank line.

Fix: move the line into the block it belongs to, or make it a `//` comment.""",
)
P051 = Code(
    "P051",
    Severity.ERROR,
    "`#` line at the top level of a .bhv file",
    """What it detects: a top-level line starting with `#`, typically an nsplug directive left in a
file that was not expanded.

Why it matters: the helm has no directives and no `#` comments: the line is fatal.

Example: `#include plug_avoid.bhv` in a behavior file handed to the helm directly.

Fix: expand the file with nsplug (`ivpc nsplug meta_vehicle.bhv targ_v.bhv ...`), or use `//`.""",
)
P052 = Code(
    "P052",
    Severity.ERROR,
    "unexpected `{`",
    """What it detects: a `{` that opens nothing: inside a behavior or mode block, or after another `{`.

Why it matters: the helm reports `Unexpected open brace '{'` and stops reading the file.

Example: a `{` inside a behavior block whose previous `}` is missing.

Fix: add the missing `}` or remove the extra `{`.""",
)
P053 = Code(
    "P053",
    Severity.ERROR,
    "unexpected `}`",
    """What it detects: a `}` that closes nothing.

Why it matters: the helm reports `Unexpected close brace '}'` and stops reading the file.

Example: two `}` lines after one behavior block.

Fix: remove the extra `}`.""",
)
P054 = Code(
    "P054",
    Severity.ERROR,
    "declaration not followed by `{`",
    """What it detects: a `Behavior = TYPE` or `set VAR = VALUE` line followed by something other
than `{` (blank and comment lines aside).

Why it matters: the helm requires the block to open right after its declaration; any other line
is fatal.

Example: `Behavior = BHV_Waypoint` followed by `name = wpt`.

Fix: put `{` on the declaration line or on the next line.""",
)
P055 = Code(
    "P055",
    Severity.ERROR,
    "`{` followed by a comment on a declaration line",
    """What it detects: `Behavior = TYPE { // comment` or `set MODE = X { // comment`.

Why it matters: the helm splits off a trailing `{` only when it is the last character of the line,
before it removes comments. Here the `{` stays in the type (or mode value), and the next line is
fatal.

Example: `Behavior = BHV_Loiter {  // the loiter`

Fix: move the comment to its own line, or put `{` on the next line.""",
)
P056 = Code(
    "P056",
    Severity.ERROR,
    "behavior block not closed",
    """What it detects: a behavior block with no `}` before the next `Behavior` line or the end of the file.

Why it matters: at the end of the file the helm drops the behavior silently; before another
`Behavior` line, that line becomes a parameter and its `{` is fatal.

Example: a file whose last behavior block lacks its `}`.

Fix: add the missing `}`.""",
)
P057 = Code(
    "P057",
    Severity.ERROR,
    "mode (set) block not closed",
    """What it detects: a `set VAR = VALUE {` block with no `}` before the next declaration or the end
of the file, or a final `}` with no newline after it.

Why it matters: the helm drops the mode entry silently, so the mode is never declared.

Example: `set MODE = ACTIVE {` / `DEPLOY = true` at the end of the file.

Fix: add the missing `}` (and end the file with a newline).""",
)
P058 = Code(
    "P058",
    Severity.ERROR,
    "malformed initialize pair",
    """What it detects: an `initialize` item that is not `VAR = VALUE` with a non-empty variable
without whitespace and a non-empty value.

Why it matters: the helm stops reading the file.

Example: `initialize DEPLOY`, `initialize = true`, `initialize MY VAR = 1`.

Fix: write `initialize VAR = VALUE[, VAR2 = VALUE2]`.""",
)
P059 = Code(
    "P059",
    Severity.ERROR,
    "malformed set (mode) declaration",
    """What it detects: `set VAR = VALUE` with an empty variable or value, no `=`, or whitespace in the variable.

Why it matters: the helm stops reading the file.

Example: `set MODE ACTIVE {`

Fix: write `set MODE = VALUE {`.""",
)
P060 = Code(
    "P060",
    Severity.ERROR,
    "else value with more than one word",
    """What it detects: the text after a mode block's `}` (or on the next line) is not a single token.

Why it matters: the helm accepts exactly one space-separated token as the else value; anything
else is fatal.

Example: `} NOT ACTIVE`

Fix: use one word such as `INACTIVE`, or move the text to its own line after a blank line.""",
)
P062 = Code(
    "P062",
    Severity.ERROR,
    "behavior parameter without `=`",
    """What it detects: a line inside a behavior block with no `=`.

Why it matters: the helm rejects the line as a bad configuration line and builds no behaviors.

Example: `pwt 100`

Fix: write `pwt = 100`.""",
)
P063 = Code(
    "P063",
    Severity.WARNING,
    "`}` at the end of a parameter line",
    """What it detects: a parameter line inside a block that ends with `}`.

Why it matters: the helm never splits a trailing `}` off: it stays in the value and the block
stays open, so the next declaration becomes a parameter of this block.

Example: `speed = 2 }`

Fix: put the `}` on its own line.""",
)
P064 = Code(
    "P064",
    Severity.ERROR,
    "Behavior declaration without a type",
    """What it detects: a `Behavior` line with nothing after `=` (or no `=`), or a type with spaces.

Why it matters: the helm finds no behavior of that kind and fails to build the behavior set.

Example: `Behavior =`

Fix: write `Behavior = BHV_Waypoint` (the type is case-sensitive).""",
)
P065 = Code(
    "P065",
    Severity.ERROR,
    "line after a top-level `{ }` block",
    """What it detects: a non-keyword line right after a top-level `{ ... }` block that belongs to
no declaration.

Why it matters: today's helm means to ignore such lines but a typo in its state machine makes
them fatal.

Example: `{`, `}`, `speed = 2` at the top level.

Fix: remove the stray block and the line.""",
)
P066 = Code(
    "P066",
    Severity.WARNING,
    "templating value is ignored",
    """What it detects: `templating = X` where X is not exactly `clone`, `spawn` or `disallow`.

Why it matters: the helm silently ignores the line and the behavior is not a template.

Example: `templating = Spawn`

Fix: use the exact lower-case value.""",
)
P068 = Code(
    "P068",
    Severity.WARNING,
    "line continuation at the end of the file",
    """What it detects: the last line of the file ends with `\\`.

Why it matters: the helm joins a line ending in `\\` with the next one; at the end of the file the
line is lost.

Example: `points = 0,0 : 10,0 \\` as the last line.

Fix: remove the `\\` or finish the value on the next line.""",
)
P069 = Code(
    "P069",
    Severity.ERROR,
    "line longer than the helm's 5000-character limit",
    """What it detects: a line longer than 5000 characters.

Why it matters: the helm's line buffer holds 5000 characters; a longer line is split at an
arbitrary place (undefined behaviour upstream).

Example: a generated waypoint list on one line.

Fix: shorten the line.""",
)
P071 = Code(
    "P071",
    Severity.WARNING,
    "`INITIALIZE_` in upper case does not defer",
    """What it detects: `initialize_` written in another case (`INITIALIZE_`, `Initialize_`).

Why it matters: the keyword is accepted in any case, but only the exact `initialize_` defers the
post; any other spelling posts at startup like `initialize`.

Example: `INITIALIZE_ DEPLOY = false`

Fix: write `initialize_` in lower case (or `initialize` if overwriting is intended).""",
)
P072 = Code(
    "P072",
    Severity.ERROR,
    "unparsable text after the last line",
    """What it detects: text the line grammar cannot read (this should not happen; please report it).

Why it matters: the file is not parsed, so nothing in it is checked.

Example: none known.

Fix: report the input to the ivpc developers.""",
)

MAX_BHV_LINE = 5000


@functools.cache
def bhv_grammar() -> Lark:
    """The .bhv grammar, built once per process (LALR, contextual lexer; spans come from tokens)."""
    return Lark.open(
        "bhv.lark",
        rel_to=__file__,
        parser="lalr",
        lexer="contextual",
        propagate_positions=False,
        maybe_placeholders=False,
    )


# ---- the state machine ---------------------------------------------------------------------------


@dataclass(frozen=True)
class _Piece:
    """A piece of a line as `handleLine` sees it: brace-split, comment-stripped, trimmed."""

    item: LineItem
    start: int
    end: int
    # The piece as split, before the comment was removed (for the `{ // c` check).
    raw: str

    @property
    def text(self) -> str:
        return self.item.text[self.start : self.end]


@dataclass
class _OpenBehavior:
    type: str
    span: Span
    params: list[Param] = field(default_factory=list)
    open_span: Span | None = None


@dataclass
class _OpenSet:
    var: str
    value: str
    span: Span
    conditions: list[Condition] = field(default_factory=list)
    modevar: list[int] = field(default_factory=list)
    prefix: str | None = None
    close_span: Span | None = None


def _unbalanced_close(line: str) -> bool:
    """A trailing `}` that closes no `{` of its own line: the author meant to close the block."""
    return line.endswith("}") and line.count("}") > line.count("{")


class _BhvReader:
    def __init__(self, sm: SourceMap, path: str, ends_with_newline: bool) -> None:
        self.sm = sm
        self.path = path
        self.ends_with_newline = ends_with_newline
        self.diags: list[Diagnostic] = []
        self.mode = "top"
        self.inits: list[Initialization] = []
        self.behaviors: list[Behavior] = []
        self.modes: list[ModeEntry] = []
        self.hash_lines: list[RawLine] = []
        self.misc_blocks: list[Span] = []
        self.bhv: _OpenBehavior | None = None
        self.set: _OpenSet | None = None
        self.misc_start: Span | None = None

    # -- spans
    def span(self, piece: _Piece, start: int | None = None, end: int | None = None) -> Span:
        return line_span(self.sm, piece.item, piece.start if start is None else start, piece.end if end is None else end)

    # -- lines
    def feed(self, item: LineItem) -> None:
        if len(item.text) > MAX_BHV_LINE:
            self.diags.append(
                P069(
                    f"line is {len(item.text)} characters long; the helm reads at most {MAX_BHV_LINE}",
                    line_span(self.sm, item, 0, len(item.text)),
                    hint="shorten the line",
                )
            )
        for piece in self._split(item):
            self._handle(piece)

    def _split(self, item: LineItem) -> list[_Piece]:
        """Brace splitting, on the trimmed line *with* its comment (§3.2)."""
        text = item.text
        lead = len(text) - len(text.lstrip())
        tail = len(text.rstrip())
        if lead >= tail:
            return [_Piece(item, lead, lead, "")]
        comment = item.comment_start if item.comment_start is not None else tail

        def piece(a: int, b: int) -> _Piece:
            raw = text[a:b]
            cut = min(b, comment)
            seg = text[a:cut] if cut > a else ""
            s = a + (len(seg) - len(seg.lstrip()))
            e = a + len(seg.rstrip())
            if e < s:
                e = s
            return _Piece(item, s, e, raw)

        trimmed = text[lead:tail]
        if trimmed.startswith("//") or trimmed.startswith("#"):
            return [piece(lead, tail)]
        pieces: list[_Piece] = []
        a, b = lead, tail
        if b - a > 1 and text[a] in "{}":
            pieces.append(piece(a, a + 1))
            a += 1
            a += len(text[a:b]) - len(text[a:b].lstrip())
            last_brace = a < b and text[b - 1] == "{" and b - a > 1
            mid_end = b - 1 if last_brace else b
            if a < mid_end:
                pieces.append(piece(a, mid_end))
            if last_brace:
                pieces.append(piece(b - 1, b))
            return pieces
        if b - a > 1 and text[b - 1] == "{":
            return [piece(a, b - 1), piece(b - 1, b)]
        return [piece(a, b)]

    def _handle(self, p: _Piece) -> None:
        line = p.text
        if not line:
            if self.mode == "misc-defined-ish":
                self.mode = "top"
            elif self.mode == "set-defined-ish":
                self._finish_set(None, None)
                self.mode = "top"
            return
        if line == "{":
            self._open_brace(p)
            return
        if line == "}":
            self._close_brace(p)
            return
        low = line.lower()
        is_init = low.startswith("initialize ") or low.startswith("initialize_ ")
        is_behavior = low.startswith("behavior")
        is_set = low.startswith("set ")
        if line.startswith("#"):
            self.hash_lines.append(RawLine(text=line, span=self.span(p)))
        if self.mode in ("bhv-defining", "set-defining") and (is_behavior and "=" in line or is_set and "=" in line):
            # A new declaration inside an open block: the block's `}` is missing. The helm reads the
            # line as a parameter and then fails on its `{`; report the real cause and recover.
            if self.bhv is not None:
                self.diags.append(
                    P056(
                        f"behavior {self.bhv.type} is not closed before this declaration",
                        self.bhv.span,
                        hint=f"add `}}` before line {self.sm.origin(p.item.number).line}",
                    )
                )
                self._store_behavior(None)
            elif self.set is not None:
                self.diags.append(
                    P057(
                        f"mode block {self.set.var} = {self.set.value} is not closed before this declaration",
                        self.set.span,
                        hint=f"add `}}` before line {self.sm.origin(p.item.number).line}",
                    )
                )
                self._finish_set(None, None, terminated=False)
            self.mode = "top"
        if self.mode in ("top", "misc-defined-ish", "set-defined-ish"):
            if is_init or is_behavior or is_set:
                if self.mode == "set-defined-ish":
                    self._finish_set(None, None)
                self.mode = "top"
                if is_init:
                    self._initialize(p)
                elif is_behavior:
                    self._behavior_head(p)
                else:
                    self._set_head(p)
                return
            if self.mode == "set-defined-ish":
                self._else_value(p)
                self.mode = "top"
                return
            if self.mode == "misc-defined-ish":
                self.diags.append(
                    P065(
                        "the helm stops at a line that follows a top-level `{ }` block",
                        self.span(p),
                        hint="remove the stray `{ }` block and this line",
                    )
                )
                self.mode = "top"
                return
            if line.startswith("#"):
                self.diags.append(
                    P051(
                        "`#` line at the top level: the helm has no directives or `#` comments",
                        self.span(p),
                        hint="expand the file with nsplug, or use `//` for comments",
                    )
                )
            else:
                keyword = re.match(r"(initialize_?|set)[\t\f\v]", line, re.IGNORECASE)
                self.diags.append(
                    P050(
                        f"the helm cannot read this line outside a block: {line!r}",
                        self.span(p),
                        hint=f"the helm needs a space, not a tab, after `{keyword.group(1)}`"
                        if keyword
                        else "move it into a Behavior block, or make it a `//` comment",
                    )
                )
            return
        if self.mode == "misc-defining":
            return
        if self.mode == "bhv-defining":
            self._behavior_param(p)
            return
        if self.mode == "set-defining":
            self._set_condition(p)
            return
        # bhv-declared / set-declared followed by something other than `{`
        what = f"Behavior = {self.bhv.type}" if self.bhv is not None else "set block"
        decl_span = self.bhv.span if self.bhv is not None else (self.set.span if self.set else self.span(p))
        self.diags.append(
            P054(
                f"{what} is not followed by `{{`",
                decl_span,
                hint="put `{` on the declaration line or the next line",
                related=(),
            )
        )
        if is_init or is_behavior or is_set:
            # The next declaration: the declared block never opened. Keep it (unterminated) and go on.
            if self.bhv is not None:
                self._store_behavior(None)
            else:
                self._finish_set(None, None, terminated=False)
            self.mode = "top"
        else:
            # Recover as if the `{` were there.
            self.mode = "bhv-defining" if self.mode == "bhv-declared" else "set-defining"
        self._handle(p)

    def _open_brace(self, p: _Piece) -> None:
        if self.mode == "top":
            self.mode = "misc-defining"
            self.misc_start = self.span(p)
        elif self.mode == "bhv-declared":
            self.mode = "bhv-defining"
            if self.bhv is not None:
                self.bhv.open_span = self.span(p)
        elif self.mode == "set-declared":
            self.mode = "set-defining"
        else:
            self.diags.append(
                P052(
                    "unexpected `{`: the helm stops reading the file here",
                    self.span(p),
                    hint="add the missing `}` before it, or remove it",
                )
            )

    def _close_brace(self, p: _Piece) -> None:
        if self.mode == "misc-defining":
            self.mode = "misc-defined-ish"
            if self.misc_start is not None:
                start = self.misc_start
                self.misc_blocks.append(start.model_copy(update={"end_line": self.span(p).line, "end_col": None}))
        elif self.mode == "bhv-defining":
            self._store_behavior(self.span(p))
            self.mode = "top"
        elif self.mode == "set-defining":
            self.mode = "set-defined-ish"
            if self.set is not None:
                self.set.close_span = self.span(p)
        else:
            self.diags.append(
                P053("unexpected `}`: it closes nothing", self.span(p), hint="remove it")
            )

    # -- initialize
    def _initialize(self, p: _Piece) -> None:
        line = p.text
        space = line.index(" ")
        keyword = line[:space]
        deferred = keyword == "initialize_"
        if keyword.lower() == "initialize_" and not deferred:
            self.diags.append(
                P071(
                    f"`{keyword}` posts at startup; only the exact `initialize_` defers",
                    self.span(p, p.start, p.start + space),
                    hint="write `initialize_` in lower case",
                )
            )
        rest_start = p.start + space + 1
        rest = p.item.text[rest_start : p.end]
        for offset, chunk in split_quoted_at(rest, braces=True):
            a = rest_start + offset
            b = a + len(chunk)
            if "=" in chunk:
                eq = chunk.index("=")
                left, right = chunk[:eq].strip(), chunk[eq + 1 :].strip()
            else:
                left, right, eq = chunk.strip(), "", len(chunk)
            problem = None
            if not left:
                problem = "the variable name is empty"
            elif re.search(r"\s", left):
                problem = f"the variable name {left!r} contains whitespace"
            elif not right:
                problem = f"{left} has no value"
            chunk_span = self._sub_span(p, a, b)
            if problem:
                self.diags.append(
                    P058(f"bad initialize item: {problem}", chunk_span, hint="write `initialize VAR = VALUE`")
                )
                continue
            quoted = len(right) >= 2 and right.startswith('"') and right.endswith('"')
            numeric = helm_is_number(right)
            value = right[1:-1] if quoted and not numeric else right
            var_off = a + (len(chunk[:eq]) - len(chunk[:eq].lstrip()))
            val_off = a + eq + 1 + (len(chunk[eq + 1 :]) - len(chunk[eq + 1 :].lstrip()))
            self.inits.append(
                Initialization(
                    var=left,
                    value=value,
                    numeric=numeric,
                    quoted=quoted,
                    deferred=deferred,
                    keyword=keyword,
                    span=chunk_span,
                    var_span=self._sub_span(p, var_off, var_off + len(left)),
                    value_span=self._sub_span(p, val_off, val_off + len(right)),
                )
            )

    def _sub_span(self, p: _Piece, a: int, b: int) -> Span:
        text = p.item.text
        seg = text[a:b]
        s = a + (len(seg) - len(seg.lstrip()))
        e = a + len(seg.rstrip())
        return line_span(self.sm, p.item, s, max(e, s + 1))

    # -- behaviors
    def _behavior_head(self, p: _Piece) -> None:
        line = p.text
        kind = line.split("=", 1)[1].strip() if "=" in line else ""
        opened = False
        if kind.endswith("{") and not p.raw.rstrip().endswith("{"):
            self.diags.append(
                P055(
                    "`{` followed by a comment is not split off: the type becomes "
                    f"{kind!r} and the next line is fatal",
                    self.span(p),
                    hint="move the comment to its own line",
                )
            )
            kind = kind[:-1].rstrip()
            opened = True
        if not kind or re.search(r"\s", kind):
            self.diags.append(
                P064(
                    "Behavior declaration without a type" if not kind else f"behavior type {kind!r} contains whitespace",
                    self.span(p),
                    hint="write `Behavior = BHV_Waypoint`",
                )
            )
        self.bhv = _OpenBehavior(type=kind, span=self.span(p))
        self.mode = "bhv-defining" if opened else "bhv-declared"

    def _behavior_param(self, p: _Piece) -> None:
        assert self.bhv is not None
        line = p.text
        if "=" in line:
            eq = line.index("=")
            name, raw_value = line[:eq].strip(), line[eq + 1 :].strip()
            val_off = p.start + eq + 1 + (len(line[eq + 1 :]) - len(line[eq + 1 :].lstrip()))
            value_span = self._sub_span(p, val_off, p.end) if raw_value else self.span(p, p.end, p.end + 1)
        else:
            name, raw_value = line, ""
            value_span = self.span(p, p.end, p.end + 1)
            self.diags.append(
                P062(
                    f"parameter line without `=`: {line!r}",
                    self.span(p),
                    hint="write `param = value`",
                )
            )
        if _unbalanced_close(line):
            self.diags.append(
                P063(
                    "the `}` at the end of this line stays in the value; the block is still open",
                    self.span(p, p.end - 1, p.end),
                    hint="put the `}` on its own line",
                )
            )
        self.bhv.params.append(
            Param(name=name, value=raw_value, raw_value=raw_value, span=self.span(p), value_span=value_span)
        )

    def _store_behavior(self, close: Span | None) -> None:
        assert self.bhv is not None
        self.behaviors.append(self._build_behavior(self.bhv, close))
        self.bhv = None

    def _build_behavior(self, ob: _OpenBehavior, close: Span | None) -> Behavior:
        name: str | None = None
        conditions: list[Condition] = []
        flags: list[Flag] = []
        scalars: dict[str, str] = {}
        post_mapping: list[str] = []
        templating: Templating | None = None
        templating_raw: str | None = None
        for param in ob.params:
            key = normalize_behavior_key(param.name)
            if key in ("name", "descriptor"):
                name = param.value
            elif key == "condition":
                # The helm replaces every `,` by `=` before parsing (§3.5); lengths are unchanged,
                # so spans into the original value stay right.
                text = param.value.replace(",", "=")
                cond, cdiags = parse_condition(text, span=param.value_span)
                conditions.append(cond)
                self.diags.extend(cdiags)
            elif key.replace("_flag", "flag") in FLAG_KINDS:
                kind: FlagKind = key.replace("_flag", "flag")  # type: ignore[assignment]
                var, _, value = param.value.partition("=")
                flags.append(
                    Flag(
                        kind=kind,
                        var=var.strip() if "=" in param.value else "",
                        value=value.strip() if "=" in param.value else param.value,
                        text=param.value,
                        span=param.span,
                    )
                )
            elif key == "templating":
                templating_raw = param.value
                verdict = parse_templating(param.value)
                if param.value in ("clone", "spawn", "disallow"):
                    templating = param.value  # type: ignore[assignment]
                elif isinstance(verdict, Invalid):
                    # The helm's BehaviorSpec reads this line for every behavior type, so it is
                    # checked here and not by the per-type parameter schemas.
                    self.diags.append(P066(verdict.message, param.value_span, hint=verdict.hint))
            elif key == "post_mapping":
                post_mapping.append(param.value)
            elif key in ("updates", "duration", "perpetual", "no_starve", "nostarve", "pwt", "priwt", "priority"):
                canonical = {"no_starve": "nostarve", "priwt": "pwt", "priority": "pwt"}.get(key, key)
                scalars[canonical] = param.value
        return Behavior(
            type=ob.type,
            name=name,
            params=tuple(ob.params),
            span=ob.span,
            open_span=ob.open_span,
            close_span=close,
            terminated=close is not None,
            conditions=tuple(conditions),
            flags=tuple(flags),
            updates=scalars.get("updates"),
            duration=scalars.get("duration"),
            perpetual=scalars.get("perpetual", "").lower() == "true",
            templating=templating,
            templating_raw=templating_raw,
            post_mapping=tuple(post_mapping),
            nostarve=scalars.get("nostarve"),
            pwt=scalars.get("pwt"),
        )

    # -- mode blocks
    def _set_head(self, p: _Piece) -> None:
        line = p.text
        head = line[4:]
        if head.rstrip().endswith("{") and not p.raw.rstrip().endswith("{"):
            self.diags.append(
                P055(
                    "`{` followed by a comment is not split off: it becomes part of the mode value "
                    "and the next line is fatal",
                    self.span(p),
                    hint="move the comment to its own line",
                )
            )
            head = head.rstrip()[:-1]
            opened = True
        else:
            opened = False
        var, eq, value = head.partition("=")
        var, value = var.strip(), value.strip()
        problem = None
        if not eq:
            problem = "no `=` between the mode variable and its value"
        elif not var:
            problem = "the mode variable is empty"
        elif not value:
            problem = f"no value for {var}"
        elif re.search(r"\s", var):
            problem = f"the mode variable {var!r} contains whitespace"
        if problem:
            self.diags.append(P059(f"bad set declaration: {problem}", self.span(p), hint="write `set MODE = VALUE {`"))
        self.set = _OpenSet(var=var, value=value, span=self.span(p))
        self.mode = "set-defining" if opened else "set-declared"

    def _set_condition(self, p: _Piece) -> None:
        assert self.set is not None
        line = p.text
        if _unbalanced_close(line):
            self.diags.append(
                P063(
                    "the `}` at the end of this line stays in the condition; the block is still open",
                    self.span(p, p.end - 1, p.end),
                    hint="put the `}` on its own line",
                )
            )
        cond, cdiags = parse_condition(line, span=self.span(p), allow_root_double_equals=False)
        self.diags.extend(cdiags)
        index = len(self.set.conditions)
        self.set.conditions.append(cond)
        # Prefix detection (§5.1): the raw text split at the first `=`, left side exactly the mode var.
        if self.set.prefix is None and "=" in line:
            left, _, right = line.partition("=")
            if left.strip() == self.set.var:
                self.set.prefix = right.strip()
                self.set.modevar.append(index)

    def _else_value(self, p: _Piece) -> None:
        token = p.text
        if len(token.split()) != 1:
            self.diags.append(
                P060(
                    f"else value {token!r} is not a single word",
                    self.span(p),
                    hint="use one word, or separate this line from the block with a blank line",
                )
            )
        self._finish_set(token, self.span(p))

    def _finish_set(self, else_value: str | None, else_span: Span | None, *, terminated: bool = True) -> None:
        if self.set is None:
            return
        s = self.set
        self.modes.append(
            ModeEntry(
                var=s.var,
                value=s.value,
                conditions=tuple(s.conditions),
                modevar_conditions=tuple(s.modevar),
                else_value=else_value,
                prefix=s.prefix,
                span=s.span,
                else_span=else_span,
                close_span=s.close_span,
                terminated=terminated,
            )
        )
        self.set = None

    def finish(self) -> BehaviorFile:
        if self.mode in ("bhv-defining", "bhv-declared") and self.bhv is not None:
            self.diags.append(
                P056(
                    f"behavior {self.bhv.type} is not closed at the end of the file: the helm drops it silently",
                    self.bhv.span,
                    hint="add the missing `}`",
                )
            )
            self._store_behavior(None)
        elif self.mode in ("set-defining", "set-declared") and self.set is not None:
            self.diags.append(
                P057(
                    f"mode block {self.set.var} = {self.set.value} is not closed at the end of the file: "
                    "the helm drops it silently",
                    self.set.span,
                    hint="add the missing `}`",
                )
            )
            self._finish_set(None, None, terminated=False)
        elif self.mode == "set-defined-ish" and self.set is not None:
            if not self.ends_with_newline:
                self.diags.append(
                    P057(
                        f"mode block {self.set.var} = {self.set.value} ends the file without a newline: "
                        "the helm drops it",
                        self.set.close_span or self.set.span,
                        hint="end the file with a newline",
                    )
                )
                self._finish_set(None, None, terminated=False)
            else:
                self._finish_set(None, None)
        return BehaviorFile(
            path=self.path,
            initializations=tuple(self.inits),
            behaviors=tuple(self.behaviors),
            modes=tuple(self.modes),
            hash_lines=tuple(self.hash_lines),
            misc_blocks=tuple(self.misc_blocks),
        )


def _join_continuations(text: str, sm: SourceMap) -> tuple[str, SourceMap, list[Diagnostic]]:
    """The helm joins a line whose last non-blank character is `\\` with the next (§3.1)."""
    lines = text.split("\n")
    if not any(line.rstrip().endswith("\\") for line in lines):
        return text, sm, []
    diags: list[Diagnostic] = []
    out: list[str] = []
    origins: list[LineOrigin] = []
    i = 0
    while i < len(lines):
        first = i
        acc = lines[i]
        while acc.rstrip().endswith("\\"):
            acc = acc.rstrip()[:-1]
            i += 1
            if i >= len(lines) or (i == len(lines) - 1 and lines[i] == ""):
                diags.append(
                    P068("the last line ends with `\\` and is lost", sm.span(first + 1), hint="remove the `\\`")
                )
                acc = ""
                break
            acc += lines[i]
        out.append(acc)
        origins.append(sm.origin(first + 1))
        i += 1
    return "\n".join(out), SourceMap(origins=tuple(origins)), diags


def parse_bhv(
    text: str, source_map: SourceMap | None = None, *, path: str = "<text>", ends_with_newline: bool | None = None
) -> tuple[BehaviorFile, list[Diagnostic]]:
    """Parse .bhv text. Never raises for any input: problems come back as diagnostics."""
    sm = source_map or SourceMap.identity(path, text.count("\n") + 1)
    newline = text.endswith("\n") if ends_with_newline is None else ends_with_newline
    text, sm, diags = _join_continuations(text, sm)
    reader = _BhvReader(sm, path, newline)
    reader.diags.extend(diags)
    try:
        items = scan_lines(bhv_grammar(), text)
    except LarkError as exc:
        reader.diags.append(P072(f"internal tokenizer failure: {type(exc).__name__}", sm.span(1)))
        return BehaviorFile(path=path), reader.diags
    for item in items:
        reader.feed(item)
    return reader.finish(), reader.diags
