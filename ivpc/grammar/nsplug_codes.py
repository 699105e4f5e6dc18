"""Diagnostic codes of the nsplug preprocessor (N001-N099).

Each finding points at the ORIGINAL file (the template or plug file), line and column, and carries
the include chain in its span. Codes that correspond to a fatal nsplug error are errors; behaviour
that nsplug accepts but that rarely means what the author intended is a warning.
"""

from __future__ import annotations

from ivpc.diagnostics import Code, Severity

UNDEFINED_MACRO = Code(
    "N001",
    Severity.WARNING,
    "undefined macro",
    """\
**What it detects.** A `$(NAME)` or `%(NAME)` reference whose macro is not defined (not on the
command line, not by a `#define`, no usable default), or a stray `$(` / `%(`.

**Why it matters.** nsplug then leaves the *whole line* unexpanded, including the macros on it that
*are* defined (`a=$(X) b=$(Y)` stays exactly as written unless `-l` is given), and the MOOS app or
the helm later reads a literal `$(NAME)`. With `--strict` nsplug stops and writes nothing.

**Example.** `ServerPort = $(VPORT)` run without `VPORT=9001`.

**Fix.** Pass the macro (`VPORT=9001`), `#define` it, or give it a default: `$(VPORT:=9001)`.""",
)

UNKNOWN_DIRECTIVE = Code(
    "N002",
    Severity.WARNING,
    "unknown nsplug directive",
    """\
**What it detects.** A line whose first word looks like an nsplug directive but is not one:
a misspelling (`#inlcude`), an unsupported form (`#undef`, `#if`, `#elif`, `#elseifndef`), or a
directive glued to its argument (`#ifdef(X)`).

**Why it matters.** nsplug does not recognise it, so the line is copied into the output verbatim
and the intended include or condition silently does not happen.

**Example.** `#inlcude plug_pHelmIvP.moos`

**Fix.** Spell the directive as nsplug knows it (`#include`, `#define`, `#ifdef`, `#ifndef`,
`#elseifdef`, `#else`, `#endif`) and separate it from its argument with a space.""",
)

DANGLING_CONDITIONAL = Code(
    "N003",
    Severity.ERROR,
    "dangling #else, #elseifdef or #endif",
    """\
**What it detects.** An `#else` or `#endif` with no open `#ifdef`/`#ifndef`, or an `#elseifdef`
that does not follow an `#ifdef` branch (at top level, after `#ifndef` or after `#else`).

**Why it matters.** nsplug aborts (`Dangling #else`) and writes no output file.

**Example.** An `#endif` left behind after deleting its `#ifdef`.

**Fix.** Remove the stray directive or add the `#ifdef` it belongs to.""",
)

UNBALANCED_CONDITIONAL = Code(
    "N004",
    Severity.WARNING,
    "unbalanced #ifdef/#endif",
    """\
**What it detects.** An `#ifdef`/`#ifndef` that is still open at the end of the file that opened
it, or an `#else`/`#endif` in an included file that closes a conditional of the file including it.

**Why it matters.** nsplug accepts both: the conditional stack is shared across includes and an
open `#ifdef` at the end of the input is silently closed. Lines after the missing `#endif` are then
kept or dropped by a condition the author did not mean to cover them.

**Example.** `#ifdef XMODE SIM` with no `#endif` in `plug_uSimMarine.moos`.

**Fix.** Close every conditional with `#endif` in the same file that opens it.""",
)

INCLUDE_NOT_FOUND = Code(
    "N005",
    Severity.ERROR,
    "#include file not found",
    """\
**What it detects.** An `#include` whose file is found neither in the current directory nor in a
`--path` directory.

**Why it matters.** nsplug aborts and writes no output. It resolves includes against the directory
nsplug runs in, not the directory of the including file, and absolute paths never work.

**Example.** `#include plug_pShare.moos` when the plug lives in `../plugs/`.

**Fix.** Run nsplug from the mission directory, or add `--path=../plugs`.""",
)

INCLUDE_LOOP = Code(
    "N006",
    Severity.ERROR,
    "#include loop",
    """\
**What it detects.** A file that includes itself, directly or through other files, in a way that
never stops (the same file is entered again with the same macros and conditional state).

**Why it matters.** nsplug's loop guard does not work: it recurses until it crashes. `ivpc nsplug`
stops with this error instead.

**Example.** `plug_a.moos` contains `#include plug_b.moos` and `plug_b.moos` contains
`#include plug_a.moos`.

**Fix.** Remove one of the includes, or guard it with `#ifndef`/`#define`.""",
)

MIXED_LOGIC = Code(
    "N007",
    Severity.WARNING,
    "#ifdef mixes && and ||",
    """\
**What it detects.** An `#ifdef` or `#elseifdef` condition that contains both `&&` and `||`.

**Why it matters.** nsplug has no precedence or parentheses: such a condition is always false
(with a warning), and with `--strict` nsplug exits with an error.

**Example.** `#ifdef VNAME henry || VNAME gilda && XMODE SIM`

**Fix.** Nest two conditionals, or split the condition into `#ifdef` / `#elseifdef` branches.""",
)

DEFINE_WITHOUT_NAME = Code(
    "N008",
    Severity.ERROR,
    "#define without a name",
    """\
**What it detects.** A `#define` line with nothing after it.

**Why it matters.** nsplug aborts (`A #define line must have an argument`) and writes no output.

**Example.** `#define`

**Fix.** Write `#define NAME value` (the value may be omitted: `#define NAME`).""",
)

MACRO_REDEFINED = Code(
    "N009",
    Severity.INFO,
    "macro redefined",
    """\
**What it detects.** A `#define` of a macro that is already defined, on the command line or by an
earlier `#define` (possibly in an included file).

**Why it matters.** The new value wins from this line on, which overrides what the launch script
passed. nsplug prints a warning and continues.

**Example.** `nsplug meta.moos targ.moos GUI=yes` with `#define GUI no` in the template.

**Fix.** Drop one of the definitions, or use a default (`$(GUI:=no)`) instead of `#define`.""",
)

CHEVRON_INCLUDE = Code(
    "N010",
    Severity.WARNING,
    "#include <file> includes nothing",
    """\
**What it detects.** A C-style `#include <file>` (chevrons and no file name).

**Why it matters.** nsplug reads the chevrons as a tag of an unnamed file and silently includes
nothing: no error, no text.

**Example.** `#include <plug_pHelmIvP.moos>`

**Fix.** `#include plug_pHelmIvP.moos` (or `#include plugs.moos <tag>` for a tagged section).""",
)

TRAILING_COMMENT = Code(
    "N011",
    Severity.WARNING,
    "comment inside a directive argument",
    """\
**What it detects.** A `//` comment after the argument of `#include`, `#ifdef`, `#elseifdef` or
`#define`.

**Why it matters.** nsplug has no comments in directives: `#include a.moos // x` looks for a file
named `a.moos // x`, and `#ifdef A 1 // c` compares `A` with `1 // c`.

**Example.** `#ifdef XMODE SIM   // simulation only`

**Fix.** Put the comment on its own line.""",
)

EMPTY_VALUE_MATCH = Code(
    "N012",
    Severity.WARNING,
    "#ifdef value matched because the macro is empty",
    """\
**What it detects.** An `#ifdef NAME value` branch taken only because `NAME` is defined with an
empty value (`XMODE=` on the command line, typically an unset shell variable).

**Why it matters.** nsplug compares the macro's value with the *value of a macro named like the
test value*, which is also empty, so an empty macro matches every `#ifdef NAME value`: the first
branch of an `#ifdef`/`#elseifdef` chain wins.

**Example.** `nsplug meta.moos targ.moos XMODE=$XMODE` with `XMODE` unset selects
`#ifdef XMODE SIM`.

**Fix.** Give the macro a value, or test `#ifdef NAME` (which is false for an empty macro) first.""",
)

INCLUDE_TOO_DEEP = Code(
    "N013",
    Severity.ERROR,
    "#include nesting too deep",
    """\
**What it detects.** Includes nested more than 100 levels deep (typically a loop whose macros
change on every round, so it is not recognised as the same state).

**Why it matters.** nsplug would recurse until it crashes; `ivpc nsplug` stops.

**Example.** A file that `#define`s a new macro and then includes itself.

**Fix.** Break the include cycle.""",
)

SUBSTITUTION_CAP = Code(
    "N014",
    Severity.WARNING,
    "macro substitution does not terminate",
    """\
**What it detects.** A line on which macro substitution hit nsplug's cap of 100 substitutions,
which happens when a macro's value refers to itself (`X=a$(X)`).

**Why it matters.** nsplug gives up and treats the line as having an undefined macro.

**Example.** `nsplug meta.moos targ.moos 'PATH=$(PATH):x'`

**Fix.** Make macro values free of references to themselves.""",
)

UNREADABLE_FILE = Code(
    "N015",
    Severity.ERROR,
    "file cannot be read",
    """\
**What it detects.** The template (or a macro file) cannot be opened for reading.

**Why it matters.** nsplug aborts (`Aborted: <file> cannot be opened.`).

**Example.** `nsplug meta_vehicel.moos targ.moos`

**Fix.** Check the file name and permissions.""",
)

DIRECTIVE_IN_TAG_SECTION = Code(
    "N016",
    Severity.WARNING,
    "directive ignored inside an included tag section",
    """\
**What it detects.** A line starting with `#` (for example `#include` or `#ifdef`) inside a
`<tag>` section that is included with `#include file <tag>` or `--tag=`.

**Why it matters.** In tag mode nsplug drops every line that starts with `#`, so the directive has
no effect at all.

**Example.** `<tag><pShare>` followed by `#include plug_pShare.moos`, included as
`#include plugs.moos <pShare>`.

**Fix.** Move the directive out of the tag section, or include the file without a tag.""",
)

MACRO_FILE_ERROR = Code(
    "N017",
    Severity.ERROR,
    "bad line in a --macros file",
    """\
**What it detects.** A line of a `--macros=FILE` file that is not `NAME=value`, has an empty name
or value, or gives a macro a second, different value.

**Why it matters.** nsplug prints `Err in macro file around line N` and ignores the whole file, so
none of its macros are defined.

**Example.** `AA=` in `fld_base.opf`.

**Fix.** Write one `NAME=value` per line, each name once.""",
)

ALL_CODES = (
    UNDEFINED_MACRO,
    UNKNOWN_DIRECTIVE,
    DANGLING_CONDITIONAL,
    UNBALANCED_CONDITIONAL,
    INCLUDE_NOT_FOUND,
    INCLUDE_LOOP,
    MIXED_LOGIC,
    DEFINE_WITHOUT_NAME,
    MACRO_REDEFINED,
    CHEVRON_INCLUDE,
    TRAILING_COMMENT,
    EMPTY_VALUE_MATCH,
    INCLUDE_TOO_DEEP,
    SUBSTITUTION_CAP,
    UNREADABLE_FILE,
    DIRECTIVE_IN_TAG_SECTION,
    MACRO_FILE_ERROR,
)
