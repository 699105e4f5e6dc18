"""The nsplug-compatible preprocessor: expand `meta_*` templates into `targ_*` files.

`expand_file` / `expand_text` reproduce today's nsplug (shared/notes/upstream-parsing.md §1)
byte for byte, quirks included, and additionally return

* a `SourceMap`: for every output line, the original file, line and columns, the include chain and
  the macros substituted on it;
* findings (`Diagnostic`s with N-codes, see `nsplug_codes`) with spans in the original files;
* `console`: the text nsplug prints on stdout (warnings, errors), so `ivpc nsplug` can print it.

The one deliberate difference from nsplug: an include loop stops with an error (N006) instead of
recursing until the process crashes.

Checker mode (`NsplugOptions(unknown_macros=True)`): undefined macros never fail the expansion;
defined macros on such a line are still substituted, the unknown references stay in place and
`Expansion.unknown_by_line` says which names were unknown on which output line. Fatal errors
(missing include, dangling `#else`, ...) are reported and skipped, so the rest of the template is
still expanded for the checker.
"""

from __future__ import annotations

import difflib
import os
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

from ivpc import sources
from ivpc.diagnostics import Diagnostic, Severity
from ivpc.grammar import nsplug_codes as codes
from ivpc.grammar.nsplug_macros import DEFINED, LineExpansion, expand_line, find_refs, has_macro_syntax
from ivpc.ir.sourcemap import LineOrigin, Segment, SourceMap
from ivpc.ir.span import IncludeSite, Span

DIRECTIVES = ("#include", "#define", "#ifdef", "#ifndef", "#elseifdef", "#else", "#endif")
# Directive-like words people write that nsplug does not support (its own test data lists some).
_UNSUPPORTED = ("#undef", "#if", "#elif", "#elseifndef", "#elsif", "#elifdef", "#elifndef", "#error")
MAX_INCLUDE_DEPTH = 100

_MAGENTA = "\033[35m"
_BLUE = "\033[34m"
_RED = "\033[31m"
_RESET = "\033[0m"

# Modes of the conditional stack (nsplug's names, kept so the notes can be followed line by line).
_TOP = "top"
_SKIPPING_MODES = frozenset({"ifdefno", "ifdefnomore", "elseno", "ifndefno"})


@dataclass(frozen=True)
class NsplugOptions:
    force: bool = False  # -f: overwrite without asking, no "...successfully completed"
    strict: bool = False  # -s: the first undefined macro (or mixed &&/||) exits 1
    lenient: bool = False  # -l: a line with an undefined macro still gets its defined macros
    interactive: bool = False  # -i: ask "Continue?" on each undefined-macro line
    impatient: bool = False  # -I: like -i, but any answer other than y/Y/Enter exits 1
    paths: tuple[str, ...] = ()  # --path / -p directories, searched after "."
    tag: str = ""  # --tag=T: expand only section <T> of the top file
    xfile: bool = False  # -x: try "<infile>x" first
    terminal: bool = False  # -t: the CLI prints the result instead of writing the file
    unknown_macros: bool = False  # checker mode (see the module doc)
    cwd: str | None = None  # directory includes are resolved in; None = the process CWD (as nsplug)
    outfile: str = ""  # the output file name, as named in nsplug's warnings "(creating ...)"
    infile_label: str | None = None  # how the input is named in messages; default: the path as given


@dataclass(frozen=True)
class Expansion:
    lines: list[str]  # output lines exactly as nsplug would write them (no newlines)
    source_map: SourceMap  # one LineOrigin per output line
    findings: list[Diagnostic]  # N-codes, spans in the ORIGINAL files
    output: bytes  # the exact bytes nsplug would write (b"" when it writes nothing)
    ok: bool  # whether nsplug would succeed (exit 0 and write the output)
    console: str = ""  # what nsplug prints on stdout while expanding
    exit_code: int = 0  # nsplug's exit status for the expansion (0 or 1)
    unknown_by_line: dict[int, tuple[str, ...]] = field(default_factory=dict)  # output line -> names
    macros: dict[str, str] = field(default_factory=dict)  # the macro table at the end (#defines applied)

    def text(self) -> str:
        return self.output.decode("utf-8", errors="surrogateescape")


Ask = Callable[[], str]  # reads one key from the user ("" at end of input)
Echo = Callable[[str], None]  # receives console text as it is produced


@dataclass
class _ActiveInclude:
    """An include being expanded: its (file, macros, tag), the conditional stack when it started,
    and the lowest stack index an #else/#elseifdef/#endif has changed since (for loop detection)."""

    key: tuple[str, tuple[tuple[str, str], ...], str]
    modes: tuple[str, ...]
    lowest_touched: int


class _Exit(Exception):
    """nsplug calls exit() here (strict mode, a "no" at the interactive prompt)."""

    def __init__(self, code: int) -> None:
        super().__init__(code)
        self.code = code


class _Fatal(Exception):
    """A fatal error in a file: unwinds the include recursion (each level adds its message)."""


def decode(data: bytes) -> str:
    # surrogateescape keeps any byte sequence intact, so the output is byte-identical.
    return data.decode("utf-8", errors="surrogateescape")


def encode_lines(lines: Iterable[str]) -> bytes:
    return "".join(line + "\n" for line in lines).encode("utf-8", errors="surrogateescape")


def split_lines(text: str) -> list[str]:
    """nsplug's line model: split on '\\n' only; a final newline yields one more empty line."""
    return text.split("\n")


def _strip_ends(text: str) -> str:
    # nsplug trims spaces/tabs at the front and spaces, tabs, CR, LF and NUL at the back.
    return text.lstrip(" \t").rstrip(" \t\r\n\x00")


def _is_chevroned(text: str) -> bool:
    return len(text) >= 2 and text.startswith("<") and text.endswith(">")


def _strip_chevrons(text: str) -> str:
    return text[1:-1] if _is_chevroned(text) else text


def _is_quoted(text: str) -> bool:
    return len(text) >= 2 and text.startswith('"') and text.endswith('"')


def _find(raw: str, needle: str) -> int:
    """The 0-based column of `needle` (found in the tab-normalised line) in the raw line."""
    return raw.replace("\t", " ").find(needle.replace("\t", " "))


def directive_of(line: str) -> tuple[str, str]:
    """(first token, trimmed rest) of a line as nsplug sees it: tabs as spaces, ends trimmed."""
    norm = _strip_ends(line.replace("\t", " "))
    left, _, rest = norm.partition(" ")
    return left, rest.lstrip(" ")


def suggest_directive(word: str) -> str | None:
    """The directive a `#word` was probably meant to be, for N002; None when it is not directive-like."""
    if not word.startswith("#") or word in DIRECTIVES:
        return None
    lowered = word.lower()
    for directive in sorted(DIRECTIVES, key=len, reverse=True):
        if lowered.startswith(directive) and len(word) > len(directive) and not word[len(directive)].isalnum():
            return directive  # `#ifdef(X)`: a directive glued to its argument
        if lowered == directive:
            return directive  # `#INCLUDE`: nsplug is case-sensitive
    if lowered in _UNSUPPORTED:
        return ""
    letters = word[1:]
    if not letters.isalpha() or not letters.islower():
        return None  # `#BUTTON_FOUR = ...` is a MOOS parameter that happens to start with '#'
    near = difflib.get_close_matches(lowered, DIRECTIVES, n=1, cutoff=0.75)
    return near[0] if near else None


class _Engine:
    def __init__(
        self,
        macros: Mapping[str, str],
        options: NsplugOptions,
        infile_label: str,
        echo: Echo | None,
        ask: Ask | None,
    ) -> None:
        self.macros: dict[str, str] = dict(macros)
        self.options = options
        self.recover = options.unknown_macros
        self.infile_label = infile_label
        self.echo = echo
        self.ask = ask
        self.console: list[str] = []
        self.findings: list[Diagnostic] = []
        self.lines: list[str] = []
        self.origins: list[LineOrigin] = []
        self.unknown_by_line: dict[int, tuple[str, ...]] = {}
        self.modes: list[str] = [_TOP]
        # Where each open conditional was opened: (display file, line, chain), parallel to modes[1:].
        self.openers: list[tuple[str, int, tuple[IncludeSite, ...]]] = []
        self.active_includes: list[_ActiveInclude] = []
        self.ref_values: dict[str, str] = {}  # expansion of one reference alone; cleared by #define
        self.reported_open: set[tuple[str, int, tuple[IncludeSite, ...]]] = set()
        self.failed = False  # a fatal error was recorded (checker mode keeps going)
        self.strict_failure = False  # strict mode would have exited (checker mode keeps going)

    # ---- output channels -------------------------------------------------------------------
    def say(self, text: str) -> None:
        self.console.append(text)
        if self.echo is not None:
            self.echo(text)

    def find(self, diagnostic: Diagnostic) -> None:
        self.findings.append(diagnostic)

    def display(self, fname: str) -> str:
        """The name of a file in spans and the source map: normalised, openable from the CWD."""
        if self.options.cwd is not None:
            fname = os.path.join(self.options.cwd, fname)
        return os.path.normpath(fname)

    def locate(self, name: str) -> str:
        return name if self.options.cwd is None else os.path.join(self.options.cwd, name)

    # ---- conditional stack ------------------------------------------------------------------
    def mode(self) -> str:
        return self.modes[-1]

    def set_mode(self, mode: str) -> None:
        if len(self.modes) > 1:
            self.modes[-1] = mode

    def pop_mode(self) -> None:
        if len(self.modes) > 1:
            self.modes.pop()
            self.openers.pop()

    def skipping(self) -> bool:
        return any(m in _SKIPPING_MODES for m in self.modes)

    # ---- errors -----------------------------------------------------------------------------
    def fatal(self, fname: str, n: int, message_lines: list[str], diagnostic: Diagnostic) -> None:
        """Report an nsplug error; in nsplug mode it aborts the run, in checker mode we go on."""
        self.find(diagnostic)
        self.failed = True
        if self.recover:
            return
        self.say(f"#  Error in file {fname} line:{n}\n")
        for line in message_lines:
            self.say(f"#  {line}\n")
        raise _Fatal()

    def span(
        self, display: str, n: int, raw: str, col0: int, length: int, chain: tuple[IncludeSite, ...]
    ) -> Span:
        col0 = max(col0, 0)
        return Span(file=display, line=n, col=col0 + 1, end_line=n, end_col=col0 + 1 + max(length, 1), chain=chain)

    # ---- conditions -------------------------------------------------------------------------
    def check_ifdef(
        self, entry: str, n: int, raw: str, display: str, chain: tuple[IncludeSite, ...], *, decides: bool
    ) -> bool:
        """Evaluate an #ifdef/#elseifdef condition; `decides` is false when the result cannot
        select a branch (inside a skipped region, or an #elseifdef after a taken branch), so
        the quirk findings are only reported where they change the output."""
        col0 = _find(raw, entry) if entry else 0
        if "||" in entry and "&&" in entry:
            sev = Severity.ERROR if self.options.strict else Severity.WARNING
            self.find(
                codes.MIXED_LOGIC(
                    "this condition mixes && and ||; nsplug evaluates it as false"
                    + (" and, with --strict, exits" if self.options.strict else ""),
                    self.span(display, n, raw, col0, len(entry), chain),
                    hint="split it into nested #ifdef blocks or #ifdef/#elseifdef branches",
                    severity=sev,
                )
            )
            self.say(
                f"{_RED}Warning: The following line of {self.infile_label}  (creating {self.options.outfile})\n"
                f"  contains a mixed-logic #ifdef on line: {n}\n"
                f"> #ifdef {entry}{_RESET}\n"
            )
            if self.options.strict:
                self.say("Since strict==true, exiting now...\n")
                self.strict_failure = True
                if not self.recover:
                    raise _Exit(1)
                return False
            self.say("Since strict==false, this line simply evaluates to false.\n")
            return False
        if "//" in entry:
            self.find(
                codes.TRAILING_COMMENT(
                    "the comment is part of the condition: nsplug compares against the text including '//'",
                    self.span(display, n, raw, _find(raw, "//"), len(raw) - _find(raw, "//"), chain),
                    hint="put the comment on its own line",
                )
            )
        # A by-value copy of the macro map: looking up a missing name inserts "" (std::map []).
        table = dict(self.macros)
        if "&&" in entry:
            return self._conjunction(entry, table)
        return self._disjunction(entry, table, n, raw, display, chain, decides)

    @staticmethod
    def _term(term: str) -> tuple[str, str]:
        term = term.strip(" ")
        name, _, value = term.partition(" ")
        return name, value.strip(" ")

    def _disjunction(
        self,
        entry: str,
        table: dict[str, str],
        n: int,
        raw: str,
        display: str,
        chain: tuple[IncludeSite, ...],
        decides: bool,
    ) -> bool:
        for term in entry.split("||"):
            name, value = self._term(term)
            if name not in table:
                continue
            current = table[name]
            if value == "":
                if current != "":
                    return True
                continue
            if current == value:
                return True
            if current == table.setdefault(value, ""):
                if current == "" and decides:
                    self.find(
                        codes.EMPTY_VALUE_MATCH(
                            f"branch taken because macro {name!r} is defined but empty; "
                            f"nsplug treats an empty macro as equal to {value!r}",
                            self.span(display, n, raw, _find(raw, term.strip(" ")), len(term.strip(" ")), chain),
                            hint=f"give {name} a value (an unset shell variable passes {name}=)",
                        )
                    )
                return True
        return False

    @staticmethod
    def _conjunction(entry: str, table: dict[str, str]) -> bool:
        for term in entry.split("&&"):
            name, value = _Engine._term(term)
            if value == "":
                if name not in table:
                    return False
                continue
            current = table.setdefault(name, "")
            if current != value and current != table.setdefault(value, ""):
                return False
        return True

    def check_ifndef(self, entry: str) -> bool:
        if entry == "":
            return False
        return all(self.macros.get(token, "") == "" for token in entry.split(" "))

    # ---- macros -----------------------------------------------------------------------------
    def expand_macros(
        self,
        text: str,
        n: int,
        raw: str,
        display: str,
        chain: tuple[IncludeSite, ...],
        *,
        text_col0: int = 0,
    ) -> tuple[str, LineExpansion]:
        """Apply macros to `text` (a whole line or an #include argument) with nsplug's
        undefined-macro handling; return what nsplug emits and the raw expansion."""
        expansion = expand_line(text, self.macros)
        if expansion.defined:
            return expansion.text, expansion
        commented = text.lstrip(" \t").startswith("//")
        if commented:
            return (expansion.text if self.lenient_output else text), expansion
        severity = Severity.ERROR if self.options.strict else Severity.WARNING
        note = (
            "nsplug --strict stops here and writes nothing"
            if self.options.strict
            else ("nsplug -l keeps the rest of the line expanded" if self.options.lenient else
                  "nsplug then leaves the whole line unexpanded, defined macros included")
        )
        if expansion.capped:
            self.find(
                codes.SUBSTITUTION_CAP(
                    "macro substitution on this line hit nsplug's cap of 100 substitutions",
                    self.span(display, n, raw, text_col0, len(text), chain),
                    hint="a macro's value refers to itself",
                )
            )
        for name in expansion.unknown:
            col0, length = text_col0, 2
            for ref in find_refs(text):
                if ref.name == name:
                    col0, length = text_col0 + ref.start, ref.end - ref.start
                    break
            else:
                # The name came from a macro's value, or the reference is unclosed: point at the
                # first reference on the line.
                stray = min((i for i in (text.find("$("), text.find("%(")) if i >= 0), default=0)
                col0 = text_col0 + stray
            label = f"macro {name!r} is not defined" if name else "unclosed macro reference '$(' or '%('"
            self.find(
                codes.UNDEFINED_MACRO(
                    f"{label}; {note}",
                    self.span(display, n, raw, col0, length, chain),
                    hint=(f"pass {name}=VALUE on the command line, #define it, or write $({name}:=default)"
                          if name else "close the reference with ')'"),
                    severity=severity,
                    data={"macro": name},
                )
            )
        self.say(
            f"{_MAGENTA}Warning: The following line of {self.infile_label}  (creating {self.options.outfile})\n"
            f"  may contain an undefined macro on Line: {n}\n"
            f"> {expansion.text}{_RESET}\n"
        )
        if (self.options.interactive or self.options.impatient) and not self.recover:
            self.say("Continue? [Y/n]\n")
            key = self.ask() if self.ask is not None else "\n"
            if key in ("n", "N", "\x03") or (
                self.options.impatient and key not in ("y", "Y", "\n", "\r")
            ):
                raise _Exit(1)
        if self.options.strict:
            self.strict_failure = True
            if not self.recover:
                raise _Exit(1)
        return (expansion.text if self.lenient_output else text), expansion

    @property
    def lenient_output(self) -> bool:
        return self.options.lenient or self.recover

    # ---- source map -------------------------------------------------------------------------
    def emit(
        self,
        text: str,
        raw: str,
        display: str,
        n: int,
        chain: tuple[IncludeSite, ...],
        expansion: LineExpansion | None,
    ) -> None:
        self.lines.append(text)
        macros: tuple[str, ...] = ()
        segments: tuple[Segment, ...] = ()
        if expansion is not None:
            if expansion.unknown:
                self.unknown_by_line[len(self.lines)] = expansion.unknown
            if text != raw:
                # In the order they appear on the line (nsplug substitutes in name order).
                macros = tuple(sorted(expansion.substituted, key=lambda m: (_find(raw, "(" + m), m)))
                segments = self.segments(raw, text)
        self.origins.append(LineOrigin(file=display, line=n, chain=chain, macros=macros, segments=segments))

    def segments(self, raw: str, out: str) -> tuple[Segment, ...]:
        """Columns of `out` (the expanded line) back to `raw`: verbatim stretches and macro values."""
        refs = find_refs(raw)
        pieces: list[Segment] = []
        built: list[str] = []
        out_len = 0
        src = 0
        for ref in refs:
            if ref.start > src:
                pieces.append(Segment(out_col=out_len + 1, src_col=src + 1))
                built.append(raw[src : ref.start])
                out_len += ref.start - src
            value = self.ref_values.get(ref.text)
            if value is None:
                value = self.ref_values[ref.text] = expand_line(ref.text, self.macros).text
            if value:
                # An unknown reference left in place is verbatim text; a substituted one is not.
                verbatim = value == ref.text
                pieces.append(Segment(out_col=out_len + 1, src_col=ref.start + 1, verbatim=verbatim))
                built.append(value)
                out_len += len(value)
            src = ref.end
        if src < len(raw):
            pieces.append(Segment(out_col=out_len + 1, src_col=src + 1))
            built.append(raw[src:])
        if "".join(built) == out:
            return tuple(pieces)
        # A value that formed a new reference with its neighbours: map what we can trust, the
        # text before the first reference, and send everything after it to that reference.
        first = refs[0].start if refs else 0
        return (Segment(out_col=1, src_col=1), Segment(out_col=first + 1, src_col=first + 1, verbatim=False))

    # ---- files ------------------------------------------------------------------------------
    def find_in_path(self, name: str) -> str | None:
        for directory in (".", *self.options.paths):
            candidate = f"{directory}/{name}"
            target = self.locate(candidate)
            try:
                if os.path.exists(target) and os.access(target, os.R_OK):
                    return candidate
            except (OSError, ValueError):  # a NUL byte or an over-long name: fopen() fails too
                continue
        return None

    def read_lines(self, fname: str) -> list[str]:
        target = self.locate(fname)
        if os.path.isdir(target):
            return [""]  # fopen() of a directory succeeds and reads nothing
        return split_lines(decode(sources.read_bytes(target)))

    def expand_file(self, lines: list[str], fname: str, inctag: str, chain: tuple[IncludeSite, ...]) -> None:
        display = self.display(fname)
        entry_depth = len(self.modes)
        curr_tag = ""
        for index, raw in enumerate(lines):
            n = index + 1
            norm = _strip_ends(raw.replace("\t", " "))
            if norm.startswith("<tag>"):
                curr_tag = _strip_chevrons(norm[5:].strip(" "))
                continue
            left, _, rest = norm.partition(" ")
            rest = rest.lstrip(" ")
            if inctag:
                if curr_tag != inctag:
                    continue
                if norm.startswith("#"):
                    if left in DIRECTIVES:
                        self.find(
                            codes.DIRECTIVE_IN_TAG_SECTION(
                                f"{left} has no effect: nsplug drops lines starting with '#' in an included tag section",
                                self.span(display, n, raw, _find(raw, left), len(left), chain),
                                hint="move it out of the <tag> section or include the file without a tag",
                            )
                        )
                    continue
            if left == "#ifdef":
                result = self.check_ifdef(rest, n, raw, display, chain, decides=not self.skipping())
                self.modes.append("ifdefyes" if result else "ifdefno")
                self.openers.append((display, n, chain))
            elif left == "#elseifdef":
                self.do_elseifdef(rest, n, raw, fname, display, chain, entry_depth)
            elif left == "#else":
                self.do_else(n, raw, fname, display, chain, entry_depth)
            elif left == "#ifndef":
                self.modes.append("ifndefyes" if self.check_ifndef(rest) else "ifndefno")
                self.openers.append((display, n, chain))
            elif left == "#endif":
                self.do_endif(n, raw, fname, display, chain, entry_depth)
            elif left == "#include":
                if not self.skipping():
                    self.do_include(rest, n, raw, fname, display, chain)
            elif left == "#define":
                if not self.skipping():
                    self.do_define(rest, n, raw, fname, display, chain)
            else:
                if left.startswith("#"):  # also in skipped regions: a typo there is still a typo
                    self.check_unknown_directive(left, n, raw, display, chain)
                if self.skipping():
                    continue
                text, expansion = self.expand_macros(raw, n, raw, display, chain)
                self.emit(text, raw, display, n, chain, expansion)
        for opened_at in self.openers[max(entry_depth - 1, 0) :]:
            if opened_at in self.reported_open:
                continue
            self.reported_open.add(opened_at)
            where, line, where_chain = opened_at
            self.find(
                codes.UNBALANCED_CONDITIONAL(
                    f"this conditional is still open at the end of {display}"
                    + ("; it stays open in the including file" if chain else "; nsplug closes it silently"),
                    Span(file=where, line=line, col=1, chain=where_chain),
                    hint="add the missing #endif",
                )
            )

    def note_foreign_close(
        self, directive: str, n: int, raw: str, display: str, chain: tuple[IncludeSite, ...], entry_depth: int
    ) -> None:
        if len(self.modes) - 1 < entry_depth:
            self.find(
                codes.UNBALANCED_CONDITIONAL(
                    f"this {directive} belongs to a conditional opened by the file that includes this one",
                    self.span(display, n, raw, _find(raw, directive), len(directive), chain),
                    hint="close every conditional in the file that opens it",
                )
            )

    def do_elseifdef(
        self, rest: str, n: int, raw: str, fname: str, display: str, chain: tuple[IncludeSite, ...], depth: int
    ) -> None:
        mode = self.mode()
        if mode not in ("ifdefyes", "ifdefno", "ifdefnomore"):
            self.fatal(
                fname,
                n,
                ["Dangling #elseifdef"],
                codes.DANGLING_CONDITIONAL(
                    "#elseifdef without an #ifdef branch before it"
                    + (" (it follows #else)" if mode.startswith("else") else "")
                    + (" (it follows #ifndef)" if mode.startswith("ifndef") else ""),
                    self.span(display, n, raw, _find(raw, "#elseifdef"), len("#elseifdef"), chain),
                    hint="an #elseifdef must follow #ifdef or another #elseifdef",
                ),
            )
            return
        self.note_foreign_close("#elseifdef", n, raw, display, chain, depth)
        self.touch_top()
        decides = mode == "ifdefno" and not any(m in _SKIPPING_MODES for m in self.modes[:-1])
        result = self.check_ifdef(rest, n, raw, display, chain, decides=decides)
        if mode == "ifdefyes":
            self.set_mode("ifdefnomore")
        elif mode == "ifdefno" and result:
            self.set_mode("ifdefyes")

    def do_else(
        self, n: int, raw: str, fname: str, display: str, chain: tuple[IncludeSite, ...], depth: int
    ) -> None:
        mode = self.mode()
        if mode == _TOP:
            self.fatal(
                fname,
                n,
                ["Dangling #else"],
                codes.DANGLING_CONDITIONAL(
                    "#else without an open #ifdef or #ifndef",
                    self.span(display, n, raw, _find(raw, "#else"), len("#else"), chain),
                    hint="remove it or add the #ifdef it belongs to",
                ),
            )
            return
        self.note_foreign_close("#else", n, raw, display, chain, depth)
        self.touch_top()
        if mode in ("ifdefyes", "ifndefyes"):
            self.set_mode("elseno")
        elif mode in ("ifdefno", "ifndefno"):
            self.set_mode("elseyes")

    def do_endif(
        self, n: int, raw: str, fname: str, display: str, chain: tuple[IncludeSite, ...], depth: int
    ) -> None:
        if self.mode() == _TOP:
            self.fatal(
                fname,
                n,
                ["#endif detected with no open #ifdef or #ifndef"],
                codes.DANGLING_CONDITIONAL(
                    "#endif without an open #ifdef or #ifndef",
                    self.span(display, n, raw, _find(raw, "#endif"), len("#endif"), chain),
                    hint="remove it or add the #ifdef it belongs to",
                ),
            )
            return
        self.note_foreign_close("#endif", n, raw, display, chain, depth)
        self.touch_top()
        self.pop_mode()

    def do_define(
        self, rest: str, n: int, raw: str, fname: str, display: str, chain: tuple[IncludeSite, ...]
    ) -> None:
        compact = " ".join(part for part in rest.split(" ") if part)
        name, _, value = compact.partition(" ")
        if name.startswith("$(") and name.endswith(")"):
            name = name[2:-1]
        if name == "":
            self.fatal(
                fname,
                n,
                ["A #define line must have an argument"],
                codes.DEFINE_WITHOUT_NAME(
                    "#define needs a macro name",
                    self.span(display, n, raw, _find(raw, "#define"), len("#define"), chain),
                    hint="write '#define NAME value'",
                ),
            )
            return
        if "//" in value:
            self.find(
                codes.TRAILING_COMMENT(
                    "the comment becomes part of the macro's value",
                    self.span(display, n, raw, _find(raw, "//"), len(raw) - _find(raw, "//"), chain),
                    hint="put the comment on its own line",
                )
            )
        if value == "":
            value = DEFINED
        if name in self.macros:
            old = self.macros[name]
            self.say(f'{_BLUE}Warning: "{name}" redefined from "{old}" to "{value}". Line #{n} in file: {fname}{_RESET}\n')
            self.find(
                codes.MACRO_REDEFINED(
                    f"macro {name!r} redefined from {old!r} to {value!r}",
                    self.span(display, n, raw, _find(raw, name), len(name), chain),
                    hint="drop one of the definitions, or use a default $(NAME:=value)",
                )
            )
        self.macros[name] = value
        self.ref_values.clear()

    def do_include(
        self, rest: str, n: int, raw: str, fname: str, display: str, chain: tuple[IncludeSite, ...]
    ) -> None:
        rest_col0 = _find(raw, rest) if rest else len(raw)
        expanded, _ = self.expand_macros(rest, n, raw, display, chain, text_col0=rest_col0)
        file_str = _strip_ends(expanded)
        tag = ""
        head, _, last = file_str.rpartition(" ")
        if _is_chevroned(last):
            tag = last
            file_str = _strip_ends(head)
        if _is_quoted(file_str):
            file_str = file_str[1:-1]
        arg_span = self.span(display, n, raw, rest_col0, len(rest), chain)
        if "//" in file_str:
            self.find(
                codes.TRAILING_COMMENT(
                    f"nsplug looks for a file named {file_str!r}, comment included",
                    self.span(display, n, raw, _find(raw, "//"), len(raw) - _find(raw, "//"), chain),
                    hint="put the comment on its own line",
                )
            )
        if file_str == "" and tag:
            self.find(
                codes.CHEVRON_INCLUDE(
                    f"'#include {tag}' includes nothing: nsplug reads {tag} as a tag of an unnamed file",
                    arg_span,
                    hint=f"write '#include {_strip_chevrons(tag)}'",
                )
            )
        resolved = self.find_in_path(file_str)
        if resolved is None:
            hint = "run nsplug in the directory that holds it, or add --path=DIR"
            if file_str.startswith("/"):
                hint = "nsplug cannot include absolute paths; use a relative name and --path=DIR"
            self.fatal(
                fname,
                n,
                [f'The #include file "{file_str}" not found.'],
                codes.INCLUDE_NOT_FOUND(
                    f"#include file {file_str!r} not found (searched: {', '.join(('.', *self.options.paths))})",
                    arg_span,
                    hint=hint,
                    data={"file": file_str},
                ),
            )
            return
        inctag = _strip_chevrons(tag)
        key = (os.path.realpath(self.locate(resolved)), tuple(sorted(self.macros.items())), inctag)
        site = IncludeSite(file=display, line=n)
        looping = any(self.repeats(active, key) for active in self.active_includes)
        if looping or len(self.active_includes) >= MAX_INCLUDE_DEPTH:
            code = codes.INCLUDE_LOOP if looping else codes.INCLUDE_TOO_DEEP
            message = (
                f"#include loop: {file_str!r} is already being included (nsplug would recurse until it crashes)"
                if looping
                else f"#include nesting deeper than {MAX_INCLUDE_DEPTH} levels while including {file_str!r}: "
                "almost certainly an include cycle (nsplug would recurse until it crashes)"
            )
            lines = (
                ["A #include LOOP was detected - ", f"trying to #include file {resolved}"]
                if looping
                else [f"#include nesting deeper than {MAX_INCLUDE_DEPTH} levels - ", f"trying to #include file {resolved}"]
            )
            self.fatal(fname, n, lines, code(message, arg_span, hint="break the include cycle", data={"file": resolved}))
            return
        try:
            lines_in = self.read_lines(resolved)
        except (OSError, ValueError) as exc:
            self.fatal(
                fname,
                n,
                [f'The #include file "{file_str}" not found.'],
                codes.UNREADABLE_FILE(f"cannot read {resolved}: {exc}", arg_span),
            )
            return
        self.active_includes.append(_ActiveInclude(key, tuple(self.modes), len(self.modes)))
        try:
            self.expand_file(lines_in, resolved, inctag, (*chain, site))
        except _Fatal:
            self.say(f"#  (Included from file {fname})\n")
            raise
        finally:
            self.active_includes.pop()

    def repeats(self, active: _ActiveInclude, key: tuple[str, tuple[tuple[str, str], ...], str]) -> bool:
        """Whether including `key` now provably repeats the round that started at `active`, forever.

        Same file, macros and tag as then, and since then the conditional stack was only changed
        above the level it had then (so `active.modes` is still its bottom, and what was pushed
        on top is not skipping, or we would not be including). The new round then sees exactly
        what the old one saw and reaches this include again, with one more level: nsplug would
        recurse without bound. A self-include guarded by `#ifndef X` / `#define X` changes the
        macros and is not a loop.
        """
        if active.key != key:
            return False
        if tuple(self.modes) == active.modes:
            return True  # exactly the same state: a deterministic repeat
        return active.lowest_touched >= len(active.modes) and tuple(self.modes[: len(active.modes)]) == active.modes

    def touch_top(self) -> None:
        """Record that #else/#elseifdef/#endif changes the top of the conditional stack."""
        index = len(self.modes) - 1
        for active in self.active_includes:
            active.lowest_touched = min(active.lowest_touched, index)

    def check_unknown_directive(
        self, left: str, n: int, raw: str, display: str, chain: tuple[IncludeSite, ...]
    ) -> None:
        suggestion = suggest_directive(left)
        if suggestion is None:
            return
        hint = (
            f"did you mean '{suggestion}'?" + (" (separate it from its argument with a space)" if left.lower().startswith(suggestion) else "")
            if suggestion
            else "nsplug supports only #include, #define, #ifdef, #ifndef, #elseifdef, #else and #endif"
        )
        self.find(
            codes.UNKNOWN_DIRECTIVE(
                f"{left!r} is not an nsplug directive; the line is copied into the output as it is",
                self.span(display, n, raw, _find(raw, left), len(left), chain),
                hint=hint,
            )
        )


def _finish(engine: _Engine, ok: bool, exit_code: int) -> Expansion:
    ok = ok and not engine.failed and not engine.strict_failure
    if ok:
        lines = engine.lines
        origins = engine.origins
    elif engine.recover:
        lines, origins = engine.lines, engine.origins
    else:
        lines, origins = [], []
    # A plug included twice from the same place reports its problems once.
    findings = list({(d.code, d.span, d.message): d for d in engine.findings}.values())
    return Expansion(
        lines=list(lines),
        source_map=SourceMap(origins=tuple(origins)),
        findings=findings,
        output=encode_lines(lines) if ok else b"",
        ok=ok,
        console="".join(engine.console),
        exit_code=0 if ok else (exit_code or 1),
        unknown_by_line=dict(engine.unknown_by_line) if ok or engine.recover else {},
        macros=dict(engine.macros),
    )


def _run(
    engine: _Engine, lines: list[str], fname: str
) -> Expansion:
    try:
        engine.expand_file(lines, fname, _strip_chevrons(engine.options.tag), ())
    except _Fatal:
        engine.say("#  Aborting without writing the new file.\n")
        return _finish(engine, False, 1)
    except _Exit as exc:
        return _finish(engine, False, exc.code)
    except RecursionError:
        # Only reachable with a pathological MAX_INCLUDE_DEPTH; never let it reach the user.
        engine.find(codes.INCLUDE_TOO_DEEP("#include nesting too deep", Span(file=engine.display(fname), line=1)))
        engine.say("#  Aborting without writing the new file.\n")
        return _finish(engine, False, 1)
    return _finish(engine, True, 0)


def expand_text(
    text: str,
    filename: str = "<text>",
    macros: Mapping[str, str] | None = None,
    options: NsplugOptions | None = None,
    *,
    echo: Echo | None = None,
    ask: Ask | None = None,
) -> Expansion:
    """Expand `text` as if it were the content of the top file `filename`."""
    options = options or NsplugOptions()
    label = options.infile_label if options.infile_label is not None else filename
    engine = _Engine(macros or {}, options, label, echo, ask)
    return _run(engine, split_lines(text), filename)


def expand_file(
    path: str,
    macros: Mapping[str, str] | None = None,
    options: NsplugOptions | None = None,
    *,
    echo: Echo | None = None,
    ask: Ask | None = None,
) -> Expansion:
    """Expand the template `path` (relative to `options.cwd`, or the process CWD, as nsplug)."""
    options = options or NsplugOptions()
    label = options.infile_label if options.infile_label is not None else path
    engine = _Engine(macros or {}, options, label, echo, ask)
    fname = path
    if options.xfile:
        engine.say(f"Looking for:{path}x\n")
        candidate = engine.locate(path + "x")
        if os.path.isfile(candidate) and os.access(candidate, os.R_OK):
            fname = path + "x"
    target = engine.locate(fname)
    try:
        if "\0" in target or not os.path.exists(target):
            raise FileNotFoundError(2, "No such file or directory")
        lines = engine.read_lines(fname)
    except (OSError, ValueError) as exc:
        engine.say(f"Aborted: {path} cannot be opened. \n")
        engine.find(
            codes.UNREADABLE_FILE(
                f"{path} cannot be opened: {getattr(exc, 'strerror', None) or exc}",
                Span(file=engine.display(path), line=1),
                hint="check the file name and that it is readable",
            )
        )
        engine.failed = True
        return _finish(engine, False, 1)
    return _run(engine, lines, fname)


def read_macro_file(path: str, macros: Mapping[str, str]) -> tuple[dict[str, str], str, list[Diagnostic]]:
    """Read a `--macros=FILE` file as nsplug does: `(macros to merge, console text, findings)`.

    Blank lines and lines starting with `#` or `//` are skipped; every other line is
    `NAME=value` (split at the first `=`, a quoted value unquoted). A missing file is ignored
    silently. On a bad line nsplug prints `Err in macro file around line <i>Line:[<line>]`
    (0-based i) and ignores the whole file. Values are expanded with the macros given so far.
    """
    try:
        with open(path, "rb") as f:
            lines = split_lines(decode(f.read()))
    except OSError:
        return {}, "", []
    found: dict[str, str] = {}
    for index, raw in enumerate(lines):
        line = _strip_ends(raw)
        if line == "" or line.startswith("#") or line.startswith("//"):
            continue
        name, _, value = line.partition("=")
        name, value = name.strip(" \t"), value.strip(" \t")
        if _is_quoted(value):
            value = value[1:-1]
        reason = ""
        if name == "" or value == "":
            reason = "null param or value"
        elif (name in macros and macros[name] != value) or (name in found and found[name] != value):
            reason = "ambiguous macro"
        if reason:
            finding = codes.MACRO_FILE_ERROR(
                f"{reason}: {line!r}; nsplug ignores the whole macro file",
                Span(file=os.path.normpath(path), line=index + 1, col=1),
                hint="one NAME=value per line, each NAME once",
            )
            return {}, f"Err in macro file around line {index}Line:[{line}]\n", [finding]
        found[name] = value
    table = dict(macros)
    return {name: expand_line(value, table).text for name, value in found.items()}, "", []


# ---- queries for other stages ---------------------------------------------------------------

def needs_expansion(text: str) -> bool:
    """Whether nsplug would change `text`: it has directives, `<tag>` lines or macro references."""
    for line in text.split("\n"):
        if has_macro_syntax(line):
            return True
        left, _ = directive_of(line)
        if left in DIRECTIVES or left.startswith("<tag>"):
            return True
    return False


def _referenced_in_text(text: str) -> tuple[set[str], list[str]]:
    names: set[str] = set()
    includes: list[str] = []
    for line in text.split("\n"):
        left, rest = directive_of(line)
        if left in ("#ifdef", "#elseifdef"):
            separator = "&&" if "&&" in rest else "||"
            for term in rest.split(separator):
                name = term.strip(" ").partition(" ")[0]
                if name and name not in ("||", "&&"):
                    names.add(name)
            continue
        if left == "#ifndef":
            names.update(t for t in rest.split(" ") if t and t not in ("||", "&&"))
            continue
        if left == "#define":
            continue
        for ref in find_refs(line):
            if ref.name:
                names.add(ref.name)
        if left == "#include" and not has_macro_syntax(rest):
            head, _, last = rest.rpartition(" ")
            file_str = _strip_ends(head) if _is_chevroned(last) else rest
            if _is_quoted(file_str):
                file_str = file_str[1:-1]
            if file_str:
                includes.append(file_str)
    return names, includes


def referenced_macros(
    path_or_text: str | Path, *, follow_includes: bool = True, paths: tuple[str, ...] = ()
) -> set[str]:
    """Every macro name a template references: `$(X)`/`%(X)` (with or without default) and the
    names tested by `#ifdef`/`#elseifdef`/`#ifndef`.

    A `Path`, or a `str` naming an existing file, is read as a file, and (with `follow_includes`)
    the files it includes are searched too, resolved next to it and in `paths`. Any other `str`
    is template text.
    """
    is_file = isinstance(path_or_text, Path) or ("\n" not in path_or_text and os.path.isfile(path_or_text))
    if not is_file:
        return _referenced_in_text(str(path_or_text))[0]
    names: set[str] = set()
    seen: set[str] = set()
    pending = [os.path.realpath(str(path_or_text))]
    while pending:
        current = pending.pop()
        if current in seen:
            continue
        seen.add(current)
        try:
            text = decode(sources.read_bytes(current))
        except OSError:
            continue
        found, includes = _referenced_in_text(text)
        names |= found
        if not follow_includes:
            break
        for name in includes:
            for directory in (os.path.dirname(current), *paths):
                candidate = os.path.join(directory, name)
                if os.path.isfile(candidate):
                    pending.append(os.path.realpath(candidate))
                    break
    return names


__all__ = [
    "DEFINED",
    "DIRECTIVES",
    "Expansion",
    "NsplugOptions",
    "decode",
    "directive_of",
    "encode_lines",
    "expand_file",
    "expand_text",
    "needs_expansion",
    "read_macro_file",
    "referenced_macros",
    "split_lines",
    "suggest_directive",
]
