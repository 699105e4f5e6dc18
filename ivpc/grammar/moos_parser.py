"""Parse a `.moos` file into a `MoosFile`: the MOOS reader's rules, as diagnostics and an IR.

The Lark grammar (moos.lark) classifies each line; this module walks the lines with the state
machine of MOOS's `CProcessConfigReader` (shared/notes/upstream-parsing.md §2):

* `ProcessConfig = APP` (keyword and name in any case) must be followed by a line starting with
  `{`; a `{` on the header line makes the block unfindable for the app (P001).
* A block ends at the first line starting with `}`; text after a brace is ignored (P006).
* A block left open absorbs the next one in MOOS; here it is reported (P003) and closed at the
  next header so the IR stays usable.
* `//` starts a comment anywhere (IvP apps read with verbatim quoting off); `#` is not a comment.

Parsers take the text to parse plus a `SourceMap` so that every Span names the original
file:line:col even when the text came out of nsplug.
"""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass

from lark import Lark, Token, Tree
from lark.exceptions import LarkError

from ivpc.diagnostics import Code, Diagnostic, Related, Severity
from ivpc.ir.models import (
    Antler,
    Domain,
    GlobalParam,
    MoosFile,
    Param,
    ProcessConfig,
    RawLine,
    RunEntry,
    RunOption,
)
from ivpc.ir.sourcemap import SourceMap
from ivpc.ir.span import Span
from ivpc.ir.values import atof

# ---- diagnostic codes (P001-P049: .moos) ---------------------------------------------------------

P001 = Code(
    "P001",
    Severity.ERROR,
    "`{` on the ProcessConfig line",
    """What it detects: a `ProcessConfig = APP {` header with the opening brace on the same line.

Why it matters: MOOS looks for a line equal to `ProcessConfig=APP` (whitespace removed) and then
for a line starting with `{`. With the brace on the header line neither matches: the app reports
that its configuration block is missing and runs with defaults.

Example: `ProcessConfig = pHelmIvP {`

Fix: put the `{` on its own line after the header.""",
)
P002 = Code(
    "P002",
    Severity.ERROR,
    "ProcessConfig without `{` on the next line",
    """What it detects: a `ProcessConfig = APP` header whose next non-blank, non-comment line does
not start with `{`.

Why it matters: MOOS requires the block's `{` to be the first character of the next valid line;
otherwise the app does not find its configuration.

Example: `ProcessConfig = pLogger` followed directly by `AppTick = 4`.

Fix: add a line with `{` right after the header.""",
)
P003 = Code(
    "P003",
    Severity.ERROR,
    "ProcessConfig block not closed",
    """What it detects: a block with no `}` before the next `ProcessConfig` header or the end of the file.

Why it matters: MOOS keeps reading into the next block: the app of the unclosed block receives
the next block's parameters too (and a `ProcessConfig = Y` parameter); at the end of the file the
read fails.

Example: `ProcessConfig = A`, `{`, `x = 1`, then `ProcessConfig = B` with no `}` in between.

Fix: add the missing `}`.""",
)
P004 = Code(
    "P004",
    Severity.ERROR,
    "`{` inside a ProcessConfig block",
    """What it detects: a line starting with `{` inside a block that is already open.

Why it matters: MOOS prints `missing "}" syntax error in mission file` and drops the line; it
usually means the previous block's `}` is missing.

Example: two `{` lines after one header.

Fix: close the previous block with `}` or remove the extra `{`.""",
)
P005 = Code(
    "P005",
    Severity.WARNING,
    "brace outside any block",
    """What it detects: a line starting with `{` or `}` that belongs to no ProcessConfig block.

Why it matters: MOOS ignores it, so whatever it was meant to delimit is not a block.

Example: a `}` after a block that was already closed.

Fix: remove the brace, or add the missing `ProcessConfig = APP` header.""",
)
P006 = Code(
    "P006",
    Severity.WARNING,
    "text after a block brace is ignored",
    """What it detects: text after the `{` or `}` that opens or closes a block.

Why it matters: MOOS discards the rest of a brace line, so a parameter written there is lost.

Example: `{ AppTick = 4`

Fix: move the text to its own line.""",
)
P007 = Code(
    "P007",
    Severity.WARNING,
    "line without `=` is ignored",
    """What it detects: a non-comment line with no `=` (outside a `ProcessConfig` header).

Why it matters: MOOS reads only `name = value` lines; this one has no effect, which is rarely
what the author meant (a missing `=`, or a stray word).

Example: `AppTick 4`

Fix: write `name = value`, or make the line a `//` comment.""",
)
P008 = Code(
    "P008",
    Severity.WARNING,
    "parameter with an empty value is dropped",
    """What it detects: `name =` with nothing after the `=` inside a block.

Why it matters: MOOS drops such lines (unless they contain `[` or `]`), so the app never sees the
parameter.

Example: `behaviors =`

Fix: give the parameter a value or remove the line.""",
)
P009 = Code(
    "P009",
    Severity.ERROR,
    "line longer than MOOS's 1999-character limit",
    """What it detects: a line longer than 1999 characters.

Why it matters: MOOS reads lines into a 2000-byte buffer; a longer line sets the stream's fail
bit and the reader loops without ending.

Example: a generated polygon with thousands of vertices on one line.

Fix: shorten the line (split the value over several parameters if the app allows it).""",
)
P010 = Code(
    "P010",
    Severity.WARNING,
    "`#` line in a .moos file",
    """What it detects: a line starting with `#` in the parsed (expanded) file.

Why it matters: `#` is not a comment for MOOS. A leftover nsplug directive is silently dropped,
and `# foo = 1` becomes a parameter named `#foo`.

Example: `#include plug_pShare.moos` in a file that was not run through nsplug.

Fix: run the file through nsplug (`ivpc nsplug`) or use `//` for comments.""",
)
P011 = Code(
    "P011",
    Severity.ERROR,
    "malformed ANTLER Run line",
    """What it detects: a `Run = ...` line of the ANTLER block that names no program or whose
options do not read as `name=value` pairs.

Why it matters: pAntler prints `no process specified - RUN=???` and launches nothing for it.

Example: `Run = @ NewConsole = false`

Fix: write `Run = program @ NewConsole = false [~ MOOSName]`.""",
)
P012 = Code(
    "P012",
    Severity.ERROR,
    "helm domain line rejected",
    """What it detects: a pHelmIvP `domain` value that today's helm rejects: not 4 or 5 fields
(`name:low:high:points[:optional]` or `name:low:high:delta=D`), `high < low`, a point count
below 1, `high == low` with more than one point, a bad delta, or a duplicate name.

Why it matters: the helm reports `Unhandled config line: domain=...`, goes MALCONFIG and builds
no behaviors.

Example: `domain = speed:0:4` (no point count).

Fix: write `domain = speed:0:4:21` (or add `:optional`).""",
)
P013 = Code(
    "P013",
    Severity.WARNING,
    "second ProcessConfig block for the same app",
    """What it detects: two blocks whose names match case-insensitively.

Why it matters: MOOS uses the first block only; every parameter of the later one is ignored.

Example: two `ProcessConfig = pHelmIvP` blocks in one file.

Fix: merge the blocks.""",
)
P014 = Code(
    "P014",
    Severity.ERROR,
    "ProcessConfig with no app name",
    """What it detects: `ProcessConfig =` with nothing after the `=`.

Why it matters: no app reads a block without a name.

Example: `ProcessConfig =`

Fix: name the app (or its `~` alias) after the `=`.""",
)
P015 = Code(
    "P015",
    Severity.WARNING,
    "parameter with an empty name",
    """What it detects: a line that starts with `=`.

Why it matters: MOOS keeps it as a parameter with an empty name, which no app handles; apps that
report unhandled lines flag it at run time.

Example: `= 4`

Fix: write the parameter's name before the `=`.""",
)
P016 = Code(
    "P016",
    Severity.ERROR,
    "file could not be tokenized",
    """What it detects: text the line grammar cannot read (this should not happen; please report it).

Why it matters: the file is not parsed, so nothing in it is checked.

Example: none known.

Fix: report the input to the ivpc developers.""",
)

# ---- the line scanner shared with the .bhv parser --------------------------------------------------


@dataclass(frozen=True)
class LineItem:
    """One line of the parsed text, classified by a grammar.

    `kind` is the grammar's item name (None for a blank or comment-only line). `code_start` and
    `code_end` are 0-based offsets into `text` of the line's content without indentation, trailing
    whitespace or comment. `number` is the 1-based line number in the parsed text.
    """

    number: int
    text: str
    kind: str | None
    code_start: int
    code_end: int
    comment_start: int | None

    @property
    def code(self) -> str:
        return self.text[self.code_start : self.code_end]


def scan_lines(parser: Lark, text: str) -> list[LineItem]:
    """Classify every line of `text` with `parser` (raises LarkError only on a grammar bug)."""
    if not text.endswith("\n"):
        text += "\n"
    tree = parser.parse(text, start="start")
    raw_lines = text.split("\n")
    offsets = [0]
    for raw in raw_lines[:-1]:
        offsets.append(offsets[-1] + len(raw) + 1)
    items: list[LineItem] = []
    for index, line_tree in enumerate(tree.children):
        assert isinstance(line_tree, Tree)
        line_text = raw_lines[index]
        base = offsets[index]
        kind: str | None = None
        code_start = code_end = 0
        comment_start: int | None = None
        for child in line_tree.children:
            if isinstance(child, Tree):
                # An item's children are all tokens; their positions give its extent (cheaper
                # than Lark's propagate_positions, which doubles the parse time).
                kind = str(child.data)
                tokens = [t for t in child.children if isinstance(t, Token)]
                assert tokens and tokens[0].start_pos is not None and tokens[-1].end_pos is not None
                code_start = tokens[0].start_pos - base
                code_end = tokens[-1].end_pos - base
            elif isinstance(child, Token) and child.type == "COMMENT":
                assert child.start_pos is not None
                comment_start = child.start_pos - base
        if kind is not None:
            code_end = code_start + len(line_text[code_start:code_end].rstrip())
        items.append(LineItem(index + 1, line_text, kind, code_start, code_end, comment_start))
    return items


def line_span(source_map: SourceMap, item: LineItem, start: int | None = None, end: int | None = None) -> Span:
    """The original-file span of 0-based columns [start, end) of a parsed line (default: its code)."""
    s = item.code_start if start is None else start
    e = item.code_end if end is None else end
    if e <= s:
        e = s + 1
    return source_map.span(item.number, s + 1, item.number, e + 1)


_WHITESPACE = re.compile(r"[ \t\r\f\v]+")


def strip_all_whitespace(text: str) -> str:
    return _WHITESPACE.sub("", text)


@functools.cache
def moos_grammar() -> Lark:
    """The .moos grammar, built once per process (LALR, contextual lexer; spans come from tokens)."""
    return Lark.open(
        "moos.lark",
        rel_to=__file__,
        parser="lalr",
        lexer="contextual",
        propagate_positions=False,
        maybe_placeholders=False,
        start=["start", "run_spec"],
    )


MAX_MOOS_LINE = 1999


# ---- the parser ------------------------------------------------------------------------------------


@dataclass
class _OpenBlock:
    app: str
    header: LineItem
    span: Span
    params: list[Param]
    open_span: Span | None = None


def parse_moos(text: str, source_map: SourceMap | None = None, *, path: str = "<text>") -> tuple[MoosFile, list[Diagnostic]]:
    """Parse .moos text. Never raises for any input: problems come back as diagnostics."""
    sm = source_map or SourceMap.identity(path, text.count("\n") + 1)
    diags: list[Diagnostic] = []
    try:
        items = scan_lines(moos_grammar(), text)
    except LarkError as exc:  # a grammar bug, not a user error; still a value, never a traceback
        diags.append(P016(f"internal tokenizer failure: {type(exc).__name__}", sm.span(1)))
        return MoosFile(path=path), diags

    globals_: list[GlobalParam] = []
    blocks: list[ProcessConfig] = []
    hash_lines: list[RawLine] = []
    pending: LineItem | None = None  # a header waiting for its `{`
    pending_app = ""
    block: _OpenBlock | None = None

    def close(blk: _OpenBlock, close_item: LineItem | None) -> None:
        blocks.append(
            ProcessConfig(
                app=blk.app,
                params=tuple(blk.params),
                span=blk.span,
                open_span=blk.open_span,
                close_span=line_span(sm, close_item) if close_item else None,
                terminated=close_item is not None,
            )
        )

    def make_param(item: LineItem, cls: type[Param]) -> Param:
        code = item.code
        eq = code.index("=")
        name = code[:eq].strip()
        raw_value = code[eq + 1 :].strip()
        value_start = item.code_start + eq + 1
        value_start += len(code[eq + 1 :]) - len(code[eq + 1 :].lstrip())
        if not name:
            diags.append(
                P015("parameter with an empty name", line_span(sm, item), hint="write the parameter name before `=`")
            )
        return cls(
            name=name,
            value=strip_all_whitespace(raw_value),
            raw_value=raw_value,
            span=line_span(sm, item),
            value_span=line_span(sm, item, value_start, item.code_end) if raw_value else line_span(sm, item, item.code_end),
        )

    for item in items:
        if len(item.text) > MAX_MOOS_LINE:
            diags.append(
                P009(
                    f"line is {len(item.text)} characters long; MOOS reads at most {MAX_MOOS_LINE}",
                    line_span(sm, item, 0, len(item.text)),
                    hint="shorten the line",
                )
            )
        if item.kind is None:
            continue
        code = item.code
        if code.startswith("#"):
            hash_lines.append(RawLine(text=code, span=line_span(sm, item)))
            diags.append(
                P010(
                    "`#` is not a comment in a .moos file"
                    + (": this nsplug directive was not expanded" if _looks_like_directive(code) else ""),
                    line_span(sm, item),
                    hint="run the file through nsplug, or use `//` for comments",
                )
            )

        if pending is not None:
            if item.kind == "open_line":
                block = _OpenBlock(pending_app, pending, line_span(sm, pending), [], line_span(sm, item, item.code_start, item.code_start + 1))
                pending = None
                _warn_brace_tail(item, sm, diags, "{")
                continue
            diags.append(
                P002(
                    f"ProcessConfig = {pending_app} is not followed by a line starting with `{{`",
                    line_span(sm, pending),
                    hint="put `{` on the line after the header",
                )
            )
            pending = None

        if item.kind == "header":
            if block is not None:
                diags.append(
                    P003(
                        f"ProcessConfig = {block.app} is not closed before ProcessConfig = {_header_app(code)}",
                        block.span,
                        hint=f"add `}}` before line {sm.origin(item.number).line}; MOOS gives block {block.app} the "
                        "parameters of the next block as well",
                        data={"absorbs": _header_app(code)},
                    )
                )
                close(block, None)
                block = None
            app = _header_app(code)
            if "{" in app:
                diags.append(
                    P001(
                        f"`{{` on the header line: MOOS will not find the block of {app.split('{')[0]}",
                        line_span(sm, item, item.code_start + code.index("{"), item.code_start + code.index("{") + 1),
                        hint="move the `{` to its own line",
                    )
                )
                app = app.split("{", 1)[0]
                after = code[code.index("{") + 1 :].strip()
                if not app:
                    diags.append(P014("ProcessConfig names no app", line_span(sm, item), hint="name the app after `=`"))
                block = _OpenBlock(app, item, line_span(sm, item), [], None)
                if after:
                    diags.append(P006("text after `{` is ignored", line_span(sm, item), hint="move it to its own line"))
                continue
            if not app:
                diags.append(P014("ProcessConfig names no app", line_span(sm, item), hint="name the app after `=`"))
            pending, pending_app = item, app
            continue

        if block is None:
            if item.kind in ("open_line", "close_line"):
                diags.append(
                    P005(
                        f"`{code[0]}` outside any ProcessConfig block is ignored",
                        line_span(sm, item, item.code_start, item.code_start + 1),
                        hint="remove it, or add the missing `ProcessConfig = APP` header",
                    )
                )
            elif item.kind == "assignment":
                param = make_param(item, GlobalParam)
                assert isinstance(param, GlobalParam)
                globals_.append(param)
            elif not code.startswith("#"):
                diags.append(P007(f"line without `=` is ignored: {code!r}", line_span(sm, item), hint="write `name = value`"))
            continue

        # inside a block
        if item.kind == "close_line":
            _warn_brace_tail(item, sm, diags, "}")
            close(block, item)
            block = None
        elif item.kind == "open_line":
            diags.append(
                P004(
                    f"`{{` inside ProcessConfig = {block.app}: is the previous `}}` missing?",
                    line_span(sm, item, item.code_start, item.code_start + 1),
                    hint="close the block with `}` or remove this line",
                )
            )
        elif item.kind == "assignment":
            param = make_param(item, Param)
            if not param.raw_value and "[" not in code and "]" not in code:
                diags.append(
                    P008(f"`{param.name}` has an empty value; MOOS drops the line", param.span, hint="give it a value")
                )
            block.params.append(param)
        elif not code.startswith("#"):
            diags.append(P007(f"line without `=` is ignored: {code!r}", line_span(sm, item), hint="write `name = value`"))

    if pending is not None:
        diags.append(
            P002(
                f"ProcessConfig = {pending_app} is not followed by a `{{` line",
                line_span(sm, pending),
                hint="put `{` on the line after the header",
            )
        )
    if block is not None:
        diags.append(
            P003(
                f"ProcessConfig = {block.app} is not closed before the end of the file",
                block.span,
                hint="add the missing `}`",
            )
        )
        close(block, None)

    seen: dict[str, ProcessConfig] = {}
    for blk in blocks:
        key = blk.app.lower()
        if key in seen:
            diags.append(
                P013(
                    f"second block for {blk.app}: MOOS reads only the first one",
                    blk.span,
                    hint="merge the two blocks",
                    related=(Related(span=seen[key].span, message=f"the block {seen[key].app} that MOOS reads"),),
                )
            )
        else:
            seen[key] = blk

    antler = _antler(seen.get("antler"), diags)
    helm = seen.get("phelmivp")
    domains = _helm_domain(helm, diags) if helm else ()
    behavior_files = tuple(p.value for p in helm.get("behaviors")) if helm else ()
    return (
        MoosFile(
            path=path,
            globals=tuple(globals_),
            blocks=tuple(blocks),
            antler=antler,
            helm_domain=domains,
            behavior_files=behavior_files,
            hash_lines=tuple(hash_lines),
        ),
        diags,
    )


_DIRECTIVES = ("#include", "#ifdef", "#ifndef", "#elseifdef", "#else", "#endif", "#define")


def _looks_like_directive(code: str) -> bool:
    first = code.split(None, 1)[0].lower() if code.split() else ""
    return first in _DIRECTIVES


def _header_app(code: str) -> str:
    return strip_all_whitespace(code.split("=", 1)[1]) if "=" in code else ""


def _warn_brace_tail(item: LineItem, sm: SourceMap, diags: list[Diagnostic], brace: str) -> None:
    tail = item.code[1:].strip()
    if tail:
        diags.append(
            P006(
                f"text after `{brace}` is ignored by MOOS: {tail!r}",
                line_span(sm, item, item.code_start + 1 + (len(item.code[1:]) - len(item.code[1:].lstrip())), item.code_end),
                hint="move it to its own line",
            )
        )


def _antler(block: ProcessConfig | None, diags: list[Diagnostic]) -> Antler | None:
    if block is None:
        return None
    runs: list[RunEntry] = []
    ms: str | None = None
    for param in block.params:
        if param.key == "msbetweenlaunches" and ms is None:
            ms = param.value
        if param.key != "run":
            continue
        entry = parse_run_value(param.value, param.span)
        if entry is None:
            diags.append(
                P011(
                    f"cannot read Run line value {param.raw_value!r}",
                    param.value_span,
                    hint="write `Run = program @ NewConsole = false [~ MOOSName]`",
                )
            )
        elif not entry.program:
            diags.append(
                P011("Run line names no program", param.value_span, hint="write the program name before `@`")
            )
        else:
            runs.append(entry)
    return Antler(runs=tuple(runs), ms_between_launches=ms, span=block.span)


def parse_run_value(value: str, span: Span) -> RunEntry | None:
    """`program [@ opt=val, ...] [~ alias]` (whitespace already stripped); None if unreadable."""
    try:
        tree = moos_grammar().parse(value, start="run_spec")
    except LarkError:
        return None
    program = ""
    options: list[RunOption] = []
    alias: str | None = None
    for child in tree.children:
        if not isinstance(child, Tree):
            continue
        if child.data == "program":
            program = "".join(str(t) for t in child.children)
        elif child.data == "options":
            for opt in child.children:
                if isinstance(opt, Tree):
                    parts = [str(t) for t in opt.children]
                    options.append(RunOption(name=parts[0], value=parts[1] if len(parts) > 1 else ""))
        elif child.data == "alias":
            alias = "".join(str(t) for t in child.children) or None
    return RunEntry(program=program, options=tuple(options), alias=alias, span=span)


def _helm_domain(helm: ProcessConfig, diags: list[Diagnostic]) -> tuple[Domain, ...]:
    out: list[Domain] = []
    names: set[str] = set()
    for param in helm.get("domain"):
        domain, problem = parse_domain_value(param.value, param.span)
        if domain is not None and domain.name in names:
            problem = f"duplicate domain variable {domain.name!r}"
            domain = None
        if domain is None:
            diags.append(
                P012(
                    f"helm domain rejected: {problem}",
                    param.value_span,
                    hint="write `domain = name:low:high:points[:optional]`",
                )
            )
            continue
        names.add(domain.name)
        out.append(domain)
    return tuple(out)


def _atoi(text: str) -> int:
    m = re.match(r"\s*[+-]?\d+", text)
    return int(m.group(0)) if m else 0


def parse_domain_value(value: str, span: Span) -> tuple[Domain | None, str]:
    """Read a helm `domain` value the way pHelmIvP does (§6.1); (None, reason) when it rejects it."""
    fields = strip_all_whitespace(value).replace(",", ":").split(":")
    if len(fields) not in (4, 5):
        return None, f"{len(fields)} fields, expected name:low:high:points[:optional]"
    name = fields[0]
    if not name:
        return None, "empty variable name"
    low, high = atof(fields[1]), atof(fields[2])
    delta_form = fields[3].lower().startswith("delta=")
    if delta_form:
        delta = atof(fields[3][6:])
        if not (0 < delta <= high - low):
            return None, f"delta {fields[3][6:]!r} must be positive and at most high-low"
        points = int((high - low) // delta) + 1
    else:
        points = _atoi(fields[3])
    if high < low:
        return None, f"high {fields[2]} is below low {fields[1]}"
    if points < 1:
        return None, f"point count {fields[3]!r} is below 1"
    if high == low and points != 1:
        return None, "low equals high, so the point count must be 1"
    if points == 1 and high != low:
        return None, "a single point needs low equal to high"
    optional = len(fields) == 5 and fields[4].lower() == "optional"
    return Domain(name=name, low=low, high=high, points=points, optional=optional, delta_form=delta_form, span=span), ""
