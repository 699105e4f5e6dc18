"""A small, safe evaluator for the part of bash that launch scripts use to build targ files.

It never runs anything. It follows variable assignments (with defaults, `${X:-d}`, `$((...))`,
`$(dirname ...)`), `source`d files, `if`/`[ ... ]` tests it can decide, `for` loops over words or
`((...))` counters, `&&`/`||` chains and shell functions, and records every `nsplug` command
with its words expanded as bash would (quotes removed, unquoted expansions split on blanks).
Whatever it cannot evaluate is reported line by line (F030-F039) and never guessed silently:
an unknown value stays unknown (`Unknown`), so the translation can say which macro it affects.

The script runs as `./launch.sh` with no arguments, in its own folder, in an empty environment
(an unset variable expands to ""), except for the values pinned with `pinned` (`--set NAME=VALUE`),
which win over every assignment in the script.
"""

from __future__ import annotations

import ast
import fnmatch
import os
import re
from collections.abc import Callable
from dataclasses import dataclass, field

from ivpc.diagnostics import Code, Diagnostic, Severity
from ivpc.ir.span import Span

SCRIPT_UNREADABLE = Code(
    "F030",
    Severity.ERROR,
    "launch script (or a file it sources) cannot be read",
    doc="""\
## What it detects
`ivpc targ --from-launch` was given a script that does not exist, or the script `source`s a file
that cannot be found (after expanding the variables of its name).

## Why it matters
The variables or nsplug commands in that file are missing from the translation.

## Example
```sh
source ${MISSIONS_DIR}/run_benchmark.sh     # MISSIONS_DIR not set
```

## Fix
Give the missing value with `--set MISSIONS_DIR=...`, or run the translation on the right script.
""",
)

VALUE_NOT_EVALUATED = Code(
    "F031",
    Severity.WARNING,
    "launch script value cannot be evaluated",
    doc="""\
## What it detects
An assignment or nsplug argument whose value depends on something ivpc does not run: a command
substitution such as `$(ls tmp | wc -l)`, backquotes, `$$`, `$RANDOM`, an unsupported `${...}`
form.

## Why it matters
The macro that uses it cannot be written into the fleet file; it is written empty and listed
at the top of the generated file.

## Example
```sh
NUM_TRIALS=$(ls tmp | wc -l)
```

## Fix
Pin the value: `ivpc targ --from-launch launch.sh --set NUM_TRIALS=3`, or edit the fleet file.
""",
)

CONSTRUCT_NOT_TRANSLATED = Code(
    "F032",
    Severity.WARNING,
    "launch script construct not translated",
    doc="""\
## What it detects
A subshell, a `case` statement ivpc cannot read, a `[[ ... =~ ... ]]` test, or a `while`/`until`
loop still running after 1000 rounds: ivpc does not evaluate these (`case`, `while` and `until`
are evaluated).

## Why it matters
Assignments or nsplug commands inside it are not in the translation.

## Example
```sh
( cd sub && nsplug meta_vehicle.moos targ_a.moos )
```

## Fix
Check the generated fleet file for the values it sets, or pin them with `--set`.
""",
)

CONDITION_NOT_DECIDED = Code(
    "F033",
    Severity.WARNING,
    "launch script condition cannot be decided",
    doc="""\
## What it detects
An `if` or `&&`/`||` whose condition depends on a value ivpc cannot evaluate, or is a command
rather than a `[ ... ]` test.

## Why it matters
ivpc takes neither branch; assignments or nsplug commands in them are not translated.

## Example
```sh
if ping -c1 $SHORE_IP; then SHORE_IP=localhost; fi
```

## Fix
Pin the values the branch would set with `--set NAME=VALUE`.
""",
)

COMMAND_NOT_TRANSLATED = Code(
    "F034",
    Severity.INFO,
    "launch script command not translated",
    doc="""\
## What it detects
A command in the launch script that is neither an assignment, a test, nor nsplug, and is not a
known launch-only command (pAntler, uMAC, echo, sleep, ...): for example a generator such as
`gen_obstacles`.

## Why it matters
`ivpc targ` only runs nsplug; files such a command writes must still be made by the script.

## Example
```sh
gen_obstacles --poly=$REGION > targ_obstacles.txt
```

## Fix
Keep running that command yourself (or from a smaller script) before launching.
""",
)

ENVIRONMENT_VALUE = Code(
    "F035",
    Severity.INFO,
    "launch script reads a variable it never sets",
    doc="""\
## What it detects
A variable passed to nsplug that the script never assigns, so bash takes it from the environment
(or expands it to nothing).

## Why it matters
The translation assumes it is empty, as it is in a clean shell; on your machine it may not be.

## Example
```sh
nsplug meta_vehicle.moos targ_$VNAME.moos -f XMODE=$XMODE
```

## Fix
If the environment sets it, pin it: `--set XMODE=SIM`.
""",
)

MAX_LOOP_ITERATIONS = 1000
MAX_CALL_DEPTH = 50

# Commands that only launch or report things; they never influence the targ files.
LAUNCH_ONLY = frozenset(
    {
        "echo", "printf", "sleep", "pAntler", "uMAC", "kill", "wait", "true", ":", "false", "mkdir",
        "rm", "unzip", "ktm", "uPokeDB", "pkill", "antler", "mykill", "clear", "read", "trap", "set",
        "shift", "return", "cp", "mv", "touch", "cat", "ls", "chmod", "uMayFinish", "pMarineViewer",
        "MOOSDB", "xterm", "nohup", "date", "usage", "help", "vehicle_launch", "uQueryDB",
    }
)


@dataclass(frozen=True)
class Unknown:
    """A value the evaluator could not compute, and why (for the user)."""

    reason: str
    raw: str = ""  # the word as written in the script, when known


@dataclass(frozen=True)
class Token:
    kind: str  # "word" | "op"
    text: str
    line: int


@dataclass(frozen=True)
class NsplugCall:
    """One nsplug command as bash would run it: its argument words (None = not evaluated)."""

    file: str
    line: int
    cwd: str
    words: tuple[str | Unknown, ...]
    text: str  # the command as written, for messages


# ---- tokenizer --------------------------------------------------------------------------------

_OPS = ("&&", "||", ";;", ";", "&", "|", "(", ")", "\n")
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def _matching(text: str, start: int, open_: str, close: str) -> int:
    """Index just past the `close` that balances the `open_` at text[start] (quotes respected)."""
    depth = 0
    i = start
    while i < len(text):
        c = text[i]
        if c == "\\":
            i += 2
            continue
        if c == "'" and open_ != "{":
            j = text.find("'", i + 1)
            i = len(text) if j < 0 else j + 1
            continue
        if c == '"':
            i = _skip_double(text, i)
            continue
        if text.startswith(open_, i):
            depth += 1
            i += len(open_)
            continue
        if text.startswith(close, i):
            depth -= 1
            i += len(close)
            if depth == 0:
                return i
            continue
        i += 1
    return len(text)


def _skip_double(text: str, start: int) -> int:
    """Index just past the `"` closing the double-quoted string opened at text[start]."""
    i = start + 1
    while i < len(text):
        c = text[i]
        if c == "\\":
            i += 2
            continue
        if c == '"':
            return i + 1
        if text.startswith("$(", i):
            i = _matching(text, i + 1, "(", ")")
            continue
        if text.startswith("${", i):
            i = _matching(text, i + 1, "{", "}")
            continue
        if c == "`":
            j = text.find("`", i + 1)
            i = len(text) if j < 0 else j + 1
            continue
        i += 1
    return len(text)


def tokenize(text: str) -> list[Token]:
    """Split a script into words and operators, keeping each word's quoting for expansion."""
    tokens: list[Token] = []
    i, line = 0, 1
    n = len(text)
    word_start = -1
    word_line = 1

    def end_word(at: int) -> None:
        nonlocal word_start
        if word_start >= 0:
            tokens.append(Token("word", text[word_start:at], word_line))
            word_start = -1

    while i < n:
        c = text[i]
        if c == "\\" and i + 1 < n and text[i + 1] == "\n":  # line continuation
            end_word(i)
            i += 2
            line += 1
            continue
        if c in " \t\r":
            end_word(i)
            i += 1
            continue
        if c == "#" and word_start < 0:
            j = text.find("\n", i)
            i = n if j < 0 else j
            continue
        if word_start < 0 and text.startswith("((", i):
            j = _matching(text, i, "((", "))")
            tokens.append(Token("word", text[i:j], line))
            line += text.count("\n", i, j)
            i = j
            continue
        if c in "<>" or (c.isdigit() and word_start < 0 and i + 1 < n and text[i + 1] in "<>"):
            end_word(i)
            j = i
            while j < n and text[j] in "0123456789<>&":
                j += 1
            tokens.append(Token("op", "redirect", line))
            i = j
            continue
        op = next((o for o in _OPS if text.startswith(o, i)), None)
        if op is not None and not (op == "(" and word_start >= 0 and text[i - 1] == "="):
            end_word(i)
            if op == "&" and text.startswith("&>", i):
                tokens.append(Token("op", "redirect", line))
                i += 2
                continue
            tokens.append(Token("op", op, line))
            if op == "\n":
                line += 1
            i += len(op)
            continue
        if word_start < 0:
            word_start, word_line = i, line
        if c == "\\":
            i += 2
        elif c == "'":
            j = text.find("'", i + 1)
            j = n if j < 0 else j + 1
            line += text.count("\n", i, j)
            i = j
        elif c == '"':
            j = _skip_double(text, i)
            line += text.count("\n", i, j)
            i = j
        elif text.startswith("$((", i):
            j = _matching(text, i + 1, "((", "))")
            i = j
        elif text.startswith("$(", i):
            j = _matching(text, i + 1, "(", ")")
            line += text.count("\n", i, j)
            i = j
        elif text.startswith("${", i):
            i = _matching(text, i + 1, "{", "}")
        elif c == "`":
            j = text.find("`", i + 1)
            i = n if j < 0 else j + 1
        elif c == "(" and text[i - 1] == "=":  # NAME=(array elements)
            j = _matching(text, i, "(", ")")
            line += text.count("\n", i, j)
            i = j
        else:
            i += 1
    end_word(n)
    return tokens


# ---- parser -----------------------------------------------------------------------------------

@dataclass
class Simple:
    words: list[Token]
    line: int


@dataclass
class AndOr:
    first: Node
    rest: list[tuple[str, Node]]  # ("&&" | "||", node)
    line: int


@dataclass
class If:
    branches: list[tuple[list[Node], list[Node]]]  # (condition, body)
    otherwise: list[Node] | None
    line: int


@dataclass
class For:
    name: str
    items: list[Token] | None  # None: `for X; do` (the positional parameters)
    arith: str | None  # for ((init; cond; step))
    body: list[Node]
    line: int


@dataclass
class While:
    condition: list[Node]
    body: list[Node]
    until: bool  # `until`: the body runs while the condition fails
    line: int


@dataclass
class Case:
    subject: Token
    arms: list[tuple[list[Token], list[Node]]]  # (patterns, body)
    line: int


@dataclass
class FunctionDef:
    name: str
    body: list[Node]
    line: int


@dataclass
class Unsupported:
    what: str
    line: int
    body: list[Node] = field(default_factory=list)


Node = Simple | AndOr | If | For | While | Case | FunctionDef | Unsupported

_SEPARATORS = (";", "\n", "&")
_RESERVED = ("then", "do", "done", "fi", "else", "elif", "esac", "}", "in")


class _Parser:
    def __init__(self, tokens: list[Token]) -> None:
        self.tokens = tokens
        self.i = 0

    def peek(self) -> Token | None:
        return self.tokens[self.i] if self.i < len(self.tokens) else None

    def next(self) -> Token:
        token = self.tokens[self.i]
        self.i += 1
        return token

    def at_word(self, *words: str) -> bool:
        token = self.peek()
        return token is not None and token.kind == "word" and token.text in words

    def skip_separators(self) -> None:
        while (t := self.peek()) is not None and t.kind == "op" and t.text in _SEPARATORS:
            self.i += 1

    def expect_word(self, word: str) -> None:
        self.skip_separators()
        if self.at_word(word):
            self.i += 1

    def parse_list(self, stops: tuple[str, ...]) -> list[Node]:
        nodes: list[Node] = []
        while True:
            self.skip_separators()
            token = self.peek()
            if token is None:
                return nodes
            if token.kind == "word" and token.text in stops:
                return nodes
            if token.kind == "op" and token.text in (")", ";;") and token.text in stops:
                return nodes
            node = self.parse_and_or()
            if node is not None:
                nodes.append(node)

    def parse_and_or(self) -> Node | None:
        first = self.parse_command()
        if first is None:
            return None
        rest: list[tuple[str, Node]] = []
        while (t := self.peek()) is not None and t.kind == "op" and t.text in ("&&", "||", "|"):
            self.i += 1
            while (n := self.peek()) is not None and n.kind == "op" and n.text == "\n":
                self.i += 1
            node = self.parse_command()
            if node is not None:
                rest.append((t.text, node))
        if not rest:
            return first
        return AndOr(first=first, rest=rest, line=_line_of(first))

    def parse_command(self) -> Node | None:
        token = self.peek()
        if token is None:
            return None
        if token.kind == "op":
            self.i += 1
            if token.text == "(":
                body = self.parse_list((")",))
                if (t := self.peek()) is not None and t.text == ")":
                    self.i += 1
                return Unsupported("a subshell ( ... )", token.line, body)
            return None
        word = token.text
        if word == "if":
            return self.parse_if()
        if word == "for":
            return self.parse_for()
        if word in ("while", "until"):
            self.i += 1
            condition = self.parse_list(("do",))
            self.expect_word("do")
            body = self.parse_list(("done",))
            self.expect_word("done")
            return While(condition=condition, body=body, until=word == "until", line=token.line)
        if word == "case":
            return self.parse_case()
        if word == "{":
            self.i += 1
            body = self.parse_list(("}",))
            self.expect_word("}")
            return If(branches=[([], body)], otherwise=None, line=token.line)
        if word == "function" or (
            self.i + 2 < len(self.tokens)
            and self.tokens[self.i + 1].text == "("
            and self.tokens[self.i + 2].text == ")"
        ):
            return self.parse_function()
        if word in _RESERVED:
            self.i += 1  # a stray keyword: skip it rather than loop forever
            return None
        words: list[Token] = []
        while (t := self.peek()) is not None:
            if t.kind == "op":
                if t.text == "redirect":
                    self.i += 1
                    if (target := self.peek()) is not None and target.kind == "word":
                        self.i += 1
                    continue
                break
            words.append(t)
            self.i += 1
        return Simple(words=words, line=token.line)

    def parse_if(self) -> Node:
        start = self.next()
        branches: list[tuple[list[Node], list[Node]]] = []
        otherwise: list[Node] | None = None
        condition = self.parse_list(("then",))
        self.expect_word("then")
        body = self.parse_list(("elif", "else", "fi"))
        branches.append((condition, body))
        while True:
            self.skip_separators()
            if self.at_word("elif"):
                self.i += 1
                condition = self.parse_list(("then",))
                self.expect_word("then")
                body = self.parse_list(("elif", "else", "fi"))
                branches.append((condition, body))
            elif self.at_word("else"):
                self.i += 1
                otherwise = self.parse_list(("fi",))
            else:
                self.expect_word("fi")
                break
        return If(branches=branches, otherwise=otherwise, line=start.line)

    def parse_for(self) -> Node:
        start = self.next()
        token = self.peek()
        if token is not None and token.kind == "word" and token.text.startswith("(("):
            self.i += 1
            self.expect_word("do")
            body = self.parse_list(("done",))
            self.expect_word("done")
            return For(name="", items=None, arith=token.text[2:-2], body=body, line=start.line)
        name = self.next().text if token is not None else ""
        items: list[Token] | None = None
        while (t := self.peek()) is not None and t.kind == "op" and t.text == "\n":
            self.i += 1
        if self.at_word("in"):
            self.i += 1
            items = []
            while (t := self.peek()) is not None and t.kind == "word":
                items.append(t)
                self.i += 1
        self.expect_word("do")
        body = self.parse_list(("done",))
        self.expect_word("done")
        return For(name=name, items=items, arith=None, body=body, line=start.line)

    def parse_case(self) -> Node:
        """`case WORD in [(]PATTERN[|PATTERN]...) LIST ;; ... esac`."""
        start = self.next()
        subject = self.peek()
        if subject is None or subject.kind != "word":
            return Unsupported("a case statement", start.line)
        self.i += 1
        self.expect_word("in")
        arms: list[tuple[list[Token], list[Node]]] = []
        while True:
            self.skip_separators()
            token = self.peek()
            if token is None:
                break
            if token.kind == "word" and token.text == "esac":
                self.i += 1
                break
            if token.kind == "op" and token.text == "(":
                self.i += 1
            patterns: list[Token] = []
            closed = False
            while (t := self.peek()) is not None:
                self.i += 1
                if t.kind == "word":
                    patterns.append(t)
                elif t.text == ")":
                    closed = True
                    break
                elif t.text != "|":
                    break
            if not closed or not patterns:
                return Unsupported("a case statement", start.line)
            body = self.parse_list(("esac", ";;"))
            if (t := self.peek()) is not None and t.kind == "op" and t.text == ";;":
                self.i += 1
            arms.append((patterns, body))
        return Case(subject=subject, arms=arms, line=start.line)

    def parse_function(self) -> Node:
        start = self.next()
        name = start.text
        if name == "function":
            name = self.next().text
        if (t := self.peek()) is not None and t.text == "(":
            self.i += 2
        self.skip_separators()
        if self.at_word("{"):
            self.i += 1
            body = self.parse_list(("}",))
            self.expect_word("}")
        else:
            node = self.parse_command()
            body = [node] if node is not None else []
        return FunctionDef(name=name.removesuffix("()"), body=body, line=start.line)


def _line_of(node: Node) -> int:
    return node.line


def parse(text: str) -> list[Node]:
    return _Parser(tokenize(text)).parse_list(())


# ---- evaluation -------------------------------------------------------------------------------

class _Stop(Exception):
    """`exit` in the script: nothing after it runs."""


class _Return(Exception):
    """`return` inside a function."""


Value = str | Unknown


@dataclass
class _Piece:
    text: str
    quoted: bool  # inside quotes (no field splitting)
    # The text as a glob pattern (a `case` arm): quoted or escaped characters match literally.
    pattern: str | None = None


def _literal_glob(text: str) -> str:
    return re.sub(r"([*?\[])", r"[\1]", text)


@dataclass
class ScriptResult:
    calls: list[NsplugCall] = field(default_factory=list)
    diagnostics: list[Diagnostic] = field(default_factory=list)
    variables: dict[str, Value] = field(default_factory=dict)
    files: list[str] = field(default_factory=list)  # the script and every file it sourced


class Interpreter:
    def __init__(self, script: str, pinned: dict[str, str] | None = None) -> None:
        self.script = os.path.abspath(script)
        self.cwd = os.path.dirname(self.script)
        self.pinned = dict(pinned or {})
        self.vars: dict[str, Value] = dict(self.pinned)
        self.assigned: set[str] = set(self.pinned)
        self.positional: list[str] = []
        self.functions: dict[str, list[Node]] = {}
        self.result = ScriptResult()
        self.file = self.script
        self.depth = 0
        self.reported: set[tuple[str, int, str]] = set()
        self.environment_reads: dict[str, int] = {}
        self.unknown_assignments: list[tuple[str, Diagnostic]] = []

    # ---- reporting ----------------------------------------------------------------------
    def report(self, code: Code, line: int, message: str, hint: str) -> None:
        key = (self.file, line, code.code + message)
        if key in self.reported:
            return
        self.reported.add(key)
        self.result.diagnostics.append(code(message, Span(file=self.display(self.file), line=line), hint=hint))

    def display(self, path: str) -> str:
        return os.path.relpath(path, os.path.dirname(self.script))

    # ---- entry ----------------------------------------------------------------------------
    def run(self) -> ScriptResult:
        try:
            self.run_file(self.script, 0)
        except _Stop:
            pass
        self.result.variables = dict(self.vars)
        return self.result

    def run_file(self, path: str, line: int) -> None:
        try:
            with open(path, encoding="utf-8", errors="surrogateescape") as f:
                text = f.read()
        except OSError as exc:
            self.report(
                SCRIPT_UNREADABLE,
                line or 1,
                f"cannot read {path}: {exc.strerror or exc}",
                "give the variables its name uses with --set NAME=VALUE",
            )
            return
        self.result.files.append(path)
        previous = self.file
        self.file = path
        try:
            self.run_nodes(parse(text))
        finally:
            self.file = previous

    def run_nodes(self, nodes: list[Node]) -> None:
        for node in nodes:
            self.run_node(node)

    def run_node(self, node: Node) -> int | None:
        """Run one node; returns its exit status when known (0 = true), None when unknown."""
        if isinstance(node, Simple):
            return self.run_simple(node)
        if isinstance(node, AndOr):
            status = self.run_node(node.first)
            for op, right in node.rest:
                if op == "|":
                    status = self.run_node(right)
                    continue
                if status is None:
                    if _has_effects(right):
                        self.report(
                            CONDITION_NOT_DECIDED,
                            right.line,
                            f"cannot decide whether the command after '{op}' runs; it is not translated",
                            "pin the values the condition reads with --set NAME=VALUE",
                        )
                    continue
                if (op == "&&" and status == 0) or (op == "||" and status != 0):
                    status = self.run_node(right)
            return status
        if isinstance(node, If):
            for condition, body in node.branches:
                status = self.run_condition(condition)
                if status is None:
                    if any(_has_effects(n) for n in body) or node.otherwise:
                        self.report(
                            CONDITION_NOT_DECIDED,
                            condition[0].line if condition else node.line,
                            "cannot decide this condition; neither branch is translated",
                            "pin the values the condition reads with --set NAME=VALUE",
                        )
                    return None
                if status == 0:
                    self.run_nodes(body)
                    return 0
            if node.otherwise is not None:
                self.run_nodes(node.otherwise)
            return 0
        if isinstance(node, For):
            self.run_for(node)
            return 0
        if isinstance(node, Case):
            return self.run_case(node)
        if isinstance(node, While):
            return self.run_while(node)
        if isinstance(node, FunctionDef):
            self.functions[node.name] = node.body
            return 0
        if _has_effects(node) or node.what != "a subshell ( ... )":
            self.report(
                CONSTRUCT_NOT_TRANSLATED,
                node.line,
                f"{node.what} is not evaluated; what it sets or runs is not translated",
                "check the generated fleet file and pin values with --set NAME=VALUE",
            )
        return None

    def run_while(self, node: While) -> int | None:
        """Run the loop as bash would, at most MAX_LOOP_ITERATIONS times; a condition that cannot
        be decided (`while read LINE`, a value ivpc does not evaluate) stops it, reported when the
        loop would change the translation."""
        keyword = "until" if node.until else "while"
        for _ in range(MAX_LOOP_ITERATIONS):
            status = self.run_condition(node.condition)
            if status is None:
                if any(_has_effects(n) for n in node.body):
                    self.report(
                        CONDITION_NOT_DECIDED,
                        node.line,
                        f"cannot decide whether this {keyword} loop runs (again); what it sets or runs from "
                        "here on is not translated",
                        "pin the values the condition reads with --set NAME=VALUE",
                    )
                return None
            if (status == 0) == node.until:
                return 0
            self.run_nodes(node.body)
        self.report(
            CONSTRUCT_NOT_TRANSLATED,
            node.line,
            f"this {keyword} loop is still running after {MAX_LOOP_ITERATIONS} rounds; it is translated that far",
            "check the loop's condition",
        )
        return None

    def run_case(self, node: Case) -> int | None:
        """The first arm with a pattern that matches the word runs (bash's glob matching; quoted
        parts of a pattern match literally). A word or pattern that cannot be evaluated stops
        the statement, reported when an arm would have changed the translation."""
        subject = self.expand_word(node.subject)
        for patterns, body in node.arms:
            for token in patterns:
                pattern = self.case_pattern(token)
                if isinstance(subject, Unknown) or isinstance(pattern, Unknown):
                    if any(_has_effects(n) for _, arm in node.arms for n in arm):
                        self.report(
                            CONDITION_NOT_DECIDED,
                            node.line if isinstance(subject, Unknown) else token.line,
                            "cannot decide which branch of this case statement runs; none is translated",
                            "pin the values the case word and patterns read with --set NAME=VALUE",
                        )
                    return None
                if fnmatch.fnmatchcase(subject, pattern):
                    self.run_nodes(body)
                    return 0
        return 0

    def case_pattern(self, token: Token) -> str | Unknown:
        pieces = self.expand_pieces(token.text, token.line)
        if isinstance(pieces, Unknown):
            return pieces
        return "".join(p.text if p.pattern is None else p.pattern for p in pieces)

    def run_condition(self, condition: list[Node]) -> int | None:
        status: int | None = 0
        for node in condition:
            status = self.run_node(node)
        return status

    def run_for(self, node: For) -> None:
        if node.arith is not None:
            parts = node.arith.split(";")
            if len(parts) != 3:
                self.report(CONSTRUCT_NOT_TRANSLATED, node.line, "this for ((...)) loop is not understood", "")
                return
            init, cond, step = parts
            if init.strip() and self.arith_statement(init, node.line) is None:
                return
            for _ in range(MAX_LOOP_ITERATIONS):
                value = self.arith(cond, node.line) if cond.strip() else 1
                if value is None:
                    return
                if value == 0:
                    return
                self.run_nodes(node.body)
                if step.strip() and self.arith_statement(step, node.line) is None:
                    return
            return
        if node.items is None:
            items: list[str] = list(self.positional)
        else:
            items = []
            for token in node.items:
                fields = self.expand_fields(token)
                if isinstance(fields, Unknown):
                    self.report(
                        VALUE_NOT_EVALUATED,
                        token.line,
                        f"the loop list {token.text} cannot be evaluated ({fields.reason}); the loop is not translated",
                        "pin the list with --set NAME=VALUE",
                    )
                    return
                items += fields
        for item in items[:MAX_LOOP_ITERATIONS]:
            self.assign(node.name, item, node.line)
            self.run_nodes(node.body)

    # ---- simple commands --------------------------------------------------------------------
    def assign(self, name: str, value: Value, line: int) -> None:
        if name in self.pinned:
            return
        self.vars[name] = value
        self.assigned.add(name)

    def run_simple(self, node: Simple) -> int | None:
        words = list(node.words)
        assignments: list[tuple[str, Token]] = []
        while words and (m := re.match(r"([A-Za-z_][A-Za-z0-9_]*)(\+?)=", words[0].text)):
            assignments.append((m.group(1) + m.group(2), words.pop(0)))
        leading: list[str] = []  # words the command word itself expanded to, after the first
        command = ""
        # bash: a command word that expands to nothing is dropped; the next word is the command
        while words:
            command = words[0].text
            if not any(c in command for c in "$`'\""):
                break
            expanded_command = self.expand_fields(words[0])
            if isinstance(expanded_command, Unknown):
                self.report(
                    VALUE_NOT_EVALUATED,
                    node.line,
                    f"the command {command} cannot be evaluated; the line is not translated",
                    "pin the variable with --set NAME=VALUE",
                )
                return None
            if expanded_command:
                command, leading = expanded_command[0], expanded_command[1:]
                break
            words.pop(0)
        if not words:  # only assignments (or words that expanded to nothing): they set variables
            for name, token in assignments:
                self.do_assignment(name, token)
            return 0
        if command == "ivpc" and leading[:1] == ["nsplug"]:
            command, leading = "nsplug", leading[1:]
        elif command == "ivpc" and len(words) > 1 and words[1].text == "nsplug":
            command, words = "nsplug", words[1:]
        if command in ("export", "local", "declare", "readonly", "typeset"):
            for token in words[1:]:
                m = re.match(r"([A-Za-z_][A-Za-z0-9_]*)=", token.text)
                if m:
                    self.do_assignment(m.group(1), token)
            return 0
        if command.startswith("(("):
            value = self.arith_statement(command[2:-2], node.line)
            return None if value is None else (0 if value != 0 else 1)
        if command in ("[", "test", "[["):
            return self.run_test(words, node.line)
        if command == "exit":
            raise _Stop()
        if command == "return" and self.depth > 0:
            raise _Return()
        if command in ("source", "."):
            if len(words) < 2:
                return 1
            source_name = self.expand_word(words[1])
            if isinstance(source_name, Unknown):
                self.report(
                    VALUE_NOT_EVALUATED,
                    node.line,
                    f"the sourced file name {words[1].text} cannot be evaluated ({source_name.reason})",
                    "pin the variables it uses with --set NAME=VALUE",
                )
                return None
            self.run_file(os.path.join(self.cwd, source_name), node.line)
            return 0
        if command == "cd":
            target = self.expand_word(words[1]) if len(words) > 1 else ""
            if isinstance(target, Unknown) or target == "":
                self.report(
                    VALUE_NOT_EVALUATED, node.line, "cannot follow this cd; later paths may be wrong", "avoid cd"
                )
                return None
            self.cwd = os.path.normpath(os.path.join(self.cwd, target))
            return 0
        if command in ("command", "which", "type", "hash") and len(words) > 1:
            # "is nsplug installed?": the translation is what the script does when it is
            asked = words[-1].text
            return 0 if asked in ("nsplug", "ivpc") else None
        if command == "nsplug" or command.endswith("/nsplug"):
            fields: list[str | Unknown] = list(leading)
            for token in words[1:]:
                expanded = self.expand_fields(token)
                if isinstance(expanded, Unknown):
                    fields.append(Unknown(expanded.reason, token.text))
                else:
                    fields += expanded
            text = " ".join(t.text for t in node.words)
            self.result.calls.append(
                NsplugCall(file=self.file, line=node.line, cwd=self.cwd, words=tuple(fields), text=text)
            )
            return 0
        if command in self.functions:
            if self.depth >= MAX_CALL_DEPTH:
                return None
            args: list[str] = []
            for token in words[1:]:
                expanded = self.expand_fields(token)
                if not isinstance(expanded, Unknown):
                    args += expanded
            saved = self.positional
            self.positional = args
            self.depth += 1
            try:
                self.run_nodes(self.functions[command])
            except _Return:
                pass
            finally:
                self.depth -= 1
                self.positional = saved
            return 0
        if command == "false":
            return 1
        if command == "read":
            return None  # what it reads (and whether input has ended) is not known
        if command in LAUNCH_ONLY or os.path.basename(command) in LAUNCH_ONLY:
            return 0
        self.report(
            COMMAND_NOT_TRANSLATED,
            node.line,
            f"'{command}' is not translated (ivpc targ only runs nsplug)",
            "keep running it from a script if the mission needs what it writes",
        )
        return None

    def do_assignment(self, name: str, token: Token) -> None:
        append = name.endswith("+")
        name = name.rstrip("+")
        if name in self.pinned:
            return  # pinned with --set: the script's value (evaluable or not) does not matter
        raw = token.text.split("=", 1)[1]
        if raw.startswith("("):  # an array: never a macro value in the corpus; keep it opaque
            self.assign(name, Unknown(f"the array {name}=(...)"), token.line)
            return
        value = self.expand_word(Token("word", raw, token.line), split=False)
        if isinstance(value, Unknown):
            # reported at the end, and only when an nsplug command reads the variable
            self.unknown_assignments.append(
                (name, VALUE_NOT_EVALUATED(
                    f"{name}={raw} cannot be evaluated ({value.reason})",
                    Span(file=self.display(self.file), line=token.line),
                    hint=f"pin it: --set {name}=VALUE",
                ))
            )
        if append:
            old = self.vars.get(name, "")
            if isinstance(old, Unknown) or isinstance(value, Unknown):
                value = old if isinstance(old, Unknown) else value
            else:
                value = old + value
        self.assign(name, value, token.line)

    # ---- tests ------------------------------------------------------------------------------
    def run_test(self, words: list[Token], line: int) -> int | None:
        args: list[str] = []
        for token in words[1:]:
            expanded = self.expand_fields(token)
            if isinstance(expanded, Unknown):
                return None
            args += expanded
        if words[0].text in ("[", "[[") and args and args[-1] in ("]", "]]"):
            args = args[:-1]
        if "=~" in args:
            self.report(CONSTRUCT_NOT_TRANSLATED, line, "a regular-expression test =~ is not evaluated", "")
            return None
        result = self.test_expr(args)
        return None if result is None else (0 if result else 1)

    def test_expr(self, args: list[str]) -> bool | None:
        for op in ("-o", "||"):
            if op in args:
                i = args.index(op)
                either = self.test_expr(args[:i]), self.test_expr(args[i + 1 :])
                if True in either:
                    return True
                return None if None in either else False
        for op in ("-a", "&&"):
            if op in args:
                i = args.index(op)
                both = self.test_expr(args[:i]), self.test_expr(args[i + 1 :])
                if False in both:
                    return False
                return None if None in both else True
        if args and args[0] == "!":
            inner = self.test_expr(args[1:])
            return None if inner is None else not inner
        if len(args) == 0:
            return False
        if len(args) == 1:
            return args[0] != ""
        if len(args) == 2:
            op, operand = args
            if op == "-z":
                return operand == ""
            if op == "-n":
                return operand != ""
            path = os.path.join(self.cwd, operand)
            if op == "-f":
                return os.path.isfile(path)
            if op == "-d":
                return os.path.isdir(path)
            if op in ("-e", "-a"):
                return os.path.exists(path)
            return None
        if len(args) == 3:
            left, relation, right = args
            if relation in ("=", "=="):
                return fnmatch.fnmatchcase(left, right) if "*" in right else left == right
            if relation == "!=":
                return left != right
            numeric = {"-eq": int.__eq__, "-ne": int.__ne__, "-lt": int.__lt__, "-le": int.__le__,
                       "-gt": int.__gt__, "-ge": int.__ge__}
            if relation in numeric:
                try:
                    return bool(numeric[relation](int(left), int(right)))
                except ValueError:
                    return None
        return None

    # ---- arithmetic -------------------------------------------------------------------------
    def arith(self, expr: str, line: int) -> int | None:
        text = self.expand_word(Token("word", f'"{expr}"', line), split=False)
        if isinstance(text, Unknown):
            return None
        return _arith_eval(text, self._int_var)

    def _int_var(self, name: str) -> int | None:
        value = self.vars.get(name, "")
        if isinstance(value, Unknown):
            return None
        try:
            return int(value or "0")
        except ValueError:
            return None

    def arith_statement(self, expr: str, line: int) -> int | None:
        """`i=1`, `i++`, `i+=2`, `i<=N`: assignments change variables; returns the value."""
        expr = expr.strip()
        m = re.fullmatch(r"([A-Za-z_]\w*)\s*(\+\+|--)", expr) or re.fullmatch(r"(\+\+|--)\s*([A-Za-z_]\w*)", expr)
        if m:
            name = m.group(1) if m.group(1)[0] not in "+-" else m.group(2)
            old = self._int_var(name)
            if old is None:
                return None
            self.assign(name, str(old + (1 if "++" in expr else -1)), line)
            return old
        m = re.fullmatch(r"([A-Za-z_]\w*)\s*([-+*/%]?)=(?!=)\s*(.+)", expr)
        if m:
            value = self.arith(m.group(3), line)
            if value is None:
                return None
            if m.group(2):
                old = self._int_var(m.group(1))
                if old is None:
                    return None
                value = _arith_eval(f"{old}{m.group(2)}({value})", self._int_var)
                if value is None:
                    return None
            self.assign(m.group(1), str(value), line)
            return value
        return self.arith(expr, line)

    # ---- word expansion ----------------------------------------------------------------------
    def expand_word(self, token: Token, split: bool = False) -> Value:
        pieces = self.expand_pieces(token.text, token.line)
        if isinstance(pieces, Unknown):
            return pieces
        return "".join(p.text for p in pieces)

    def expand_fields(self, token: Token) -> list[str] | Unknown:
        """The fields a word becomes: unquoted expansions split on blanks, quotes removed."""
        pieces = self.expand_pieces(token.text, token.line)
        if isinstance(pieces, Unknown):
            return pieces
        fields: list[str] = []
        current = ""
        has_field = False
        for piece in pieces:
            if piece.quoted:
                current += piece.text
                has_field = True
                continue
            parts = re.split(r"[ \t\n]+", piece.text)
            for k, part in enumerate(parts):
                if k > 0:
                    if has_field or current:
                        fields.append(current)
                    current, has_field = "", False
                if part:
                    current += part
                    has_field = True
        if has_field or current:
            fields.append(current)
        return fields

    def expand_pieces(self, raw: str, line: int) -> list[_Piece] | Unknown:
        pieces: list[_Piece] = []
        i = 0
        n = len(raw)
        literal = ""
        literal_pattern = ""

        def flush(quoted: bool = False) -> None:
            nonlocal literal, literal_pattern
            if literal:
                pieces.append(_Piece(literal, True, literal_pattern))
                literal = literal_pattern = ""

        while i < n:
            c = raw[i]
            if c == "\\" and i + 1 < n:
                literal += raw[i + 1]
                literal_pattern += _literal_glob(raw[i + 1])
                i += 2
                continue
            if c == "'":
                j = raw.find("'", i + 1)
                j = n if j < 0 else j
                literal += raw[i + 1 : j]
                literal_pattern += _literal_glob(raw[i + 1 : j])
                i = j + 1
                continue
            if c == '"':
                j = _skip_double(raw, i)
                inner = raw[i + 1 : j - 1] if j <= n and raw[j - 1] == '"' else raw[i + 1 : j]
                flush()
                expanded = self.expand_double(inner, line)
                if isinstance(expanded, Unknown):
                    return expanded
                pieces.append(_Piece(expanded, True, _literal_glob(expanded)))
                i = j
                continue
            if c == "$" or c == "`":
                flush()
                value, i = self.expand_dollar(raw, i, line)
                if isinstance(value, Unknown):
                    return value
                pieces.append(_Piece(value, False))
                continue
            if c == "~" and i == 0:
                return Unknown("a ~ home folder")
            literal += c
            literal_pattern += c
            i += 1
        flush()
        return pieces

    def expand_double(self, inner: str, line: int) -> Value:
        out = ""
        i = 0
        while i < len(inner):
            c = inner[i]
            if c == "\\" and i + 1 < len(inner) and inner[i + 1] in '$`"\\\n':
                out += inner[i + 1]
                i += 2
                continue
            if c in "$`":
                value, i = self.expand_dollar(inner, i, line)
                if isinstance(value, Unknown):
                    return value
                out += value
                continue
            out += c
            i += 1
        return out

    def expand_dollar(self, raw: str, i: int, line: int) -> tuple[Value, int]:
        """Expand the `$...` (or backquote) form at raw[i]; returns (value, index after it)."""
        if raw[i] == "`":
            j = raw.find("`", i + 1)
            j = len(raw) if j < 0 else j + 1
            return Unknown(f"the command substitution {raw[i:j]}"), j
        if raw.startswith("$((", i):
            j = _matching(raw, i + 1, "((", "))")
            value = self.arith(raw[i + 3 : j - 2], line)
            if value is None:
                return Unknown(f"the arithmetic {raw[i:j]}"), j
            return str(value), j
        if raw.startswith("$(", i):
            j = _matching(raw, i + 1, "(", ")")
            return self.command_substitution(raw[i + 2 : j - 1], line, raw[i:j]), j
        if raw.startswith("${", i):
            j = _matching(raw, i + 1, "{", "}")
            return self.parameter(raw[i + 2 : j - 1], line, raw[i:j]), j
        m = _NAME.match(raw, i + 1)
        if m:
            return self.variable(m.group(0), line), m.end()
        if i + 1 < len(raw):
            special = raw[i + 1]
            if special == "0":
                return self.script, i + 2
            if special.isdigit():
                k = int(special)
                return (self.positional[k - 1] if 0 < k <= len(self.positional) else ""), i + 2
            if special == "#":
                return str(len(self.positional)), i + 2
            if special in "@*":
                return " ".join(self.positional), i + 2
            if special in "$!?-":
                return Unknown(f"${special}"), i + 2
        return "$", i + 1

    def variable(self, name: str, line: int) -> Value:
        if name in self.vars:
            return self.vars[name]
        if name == "PWD":
            return self.cwd
        if name in ("RANDOM", "HOSTNAME", "USER", "HOME", "SECONDS"):
            return Unknown(f"${name}")
        if name not in self.environment_reads:
            self.environment_reads[name] = line
        return ""

    def parameter(self, body: str, line: int, text: str) -> Value:
        if body.startswith("#"):
            measured = self.variable(body[1:], line)
            return measured if isinstance(measured, Unknown) else str(len(measured))
        m = _NAME.match(body) or re.match(r"[0-9@*#]", body)
        if m is None:
            return Unknown(f"the expansion {text}")
        name = m.group(0)
        rest = body[m.end() :]
        value: Value
        if name.isdigit() or name in "@*#":
            value = self.expand_dollar("$" + name, 0, line)[0]
            unset = name.isdigit() and int(name) > len(self.positional)
        else:
            unset = name not in self.vars and name != "PWD"
            value = self.variable(name, line)
        if rest == "":
            return value
        if isinstance(value, Unknown):
            return value
        for op in (":-", ":=", ":+", "-", "=", "+"):
            if rest.startswith(op):
                word = self.expand_double(rest[len(op) :], line)
                if isinstance(word, Unknown):
                    return word
                empty = value == "" if op.startswith(":") else unset
                if op.endswith("+"):
                    return "" if empty else word
                if empty:
                    if op.endswith("="):
                        self.assign(name, word, line)
                    return word
                return value
        if rest == ",,":
            return value.lower()
        if rest == "^^":
            return value.upper()
        for op in ("##", "#", "%%", "%"):
            if rest.startswith(op):
                pattern = self.expand_double(rest[len(op) :], line)
                if isinstance(pattern, Unknown):
                    return pattern
                return _strip_pattern(value, pattern, op)
        return Unknown(f"the expansion {text}")

    def command_substitution(self, inner: str, line: int, text: str) -> Value:
        nodes = parse(inner)
        if len(nodes) != 1 or not isinstance(nodes[0], Simple) or not nodes[0].words:
            return Unknown(f"the command substitution {text}")
        words: list[str] = []
        for token in nodes[0].words:
            expanded = self.expand_fields(token)
            if isinstance(expanded, Unknown):
                return expanded
            words += expanded
        if not words:  # every word expanded to nothing, as in $( $UNSET ): the shell prints nothing
            return ""
        command, args = words[0], words[1:]
        if command == "dirname" and len(args) == 1:
            return os.path.dirname(args[0].rstrip("/")) or "."
        if command == "basename" and args:
            name = os.path.basename(args[0].rstrip("/"))
            return name[: -len(args[1])] if len(args) > 1 and name.endswith(args[1]) and name != args[1] else name
        if command == "pwd" and not args:
            return self.cwd
        if command == "echo":
            return " ".join(a for a in args if a not in ("-n", "-e"))
        if command == "seq" and 1 <= len(args) <= 3:
            try:
                numbers = [int(a) for a in args]
            except ValueError:
                return Unknown(f"the command substitution {text}")
            first, step, last = (1, 1, numbers[0]) if len(numbers) == 1 else (
                (numbers[0], 1, numbers[1]) if len(numbers) == 2 else (numbers[0], numbers[1], numbers[2])
            )
            if step == 0:
                return Unknown(f"the command substitution {text}")
            return "\n".join(str(v) for v in range(first, last + (1 if step > 0 else -1), step)[:MAX_LOOP_ITERATIONS])
        return Unknown(f"the command substitution {text}")


def _strip_pattern(value: str, pattern: str, op: str) -> str:
    candidates = range(len(value) + 1)
    if op in ("#", "##"):
        order = list(candidates) if op == "#" else list(reversed(candidates))
        for k in order:
            if fnmatch.fnmatchcase(value[:k], pattern):
                return value[k:]
        return value
    order = list(reversed(candidates)) if op == "%" else list(candidates)
    for k in order:
        if fnmatch.fnmatchcase(value[k:], pattern):
            return value[:k]
    return value


def _arith_eval(text: str, lookup: Callable[[str], int | None]) -> int | None:
    """Integer arithmetic as bash does it (`/` truncates toward zero); None when not evaluable."""
    text = text.replace("&&", " and ").replace("||", " or ")
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError:
        return None

    def ev(node: ast.AST) -> int | None:
        if isinstance(node, ast.Expression):
            return ev(node.body)
        if isinstance(node, ast.Constant) and isinstance(node.value, int) and not isinstance(node.value, bool):
            return node.value
        if isinstance(node, ast.Name):
            return lookup(node.id)
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd, ast.Not)):
            v = ev(node.operand)
            if v is None:
                return None
            return -v if isinstance(node.op, ast.USub) else (v if isinstance(node.op, ast.UAdd) else int(not v))
        if isinstance(node, ast.BinOp):
            a, b = ev(node.left), ev(node.right)
            if a is None or b is None:
                return None
            if isinstance(node.op, ast.Add):
                return a + b
            if isinstance(node.op, ast.Sub):
                return a - b
            if isinstance(node.op, ast.Mult):
                return a * b
            if isinstance(node.op, (ast.Div, ast.FloorDiv)):
                return None if b == 0 else int(a / b)
            if isinstance(node.op, ast.Mod):
                return None if b == 0 else a - b * int(a / b)
            return None
        if isinstance(node, ast.Compare) and len(node.ops) == 1:
            a, b = ev(node.left), ev(node.comparators[0])
            if a is None or b is None:
                return None
            op = node.ops[0]
            table = {ast.Lt: a < b, ast.LtE: a <= b, ast.Gt: a > b, ast.GtE: a >= b, ast.Eq: a == b, ast.NotEq: a != b}
            for kind, outcome in table.items():
                if isinstance(op, kind):
                    return int(outcome)
            return None
        if isinstance(node, ast.BoolOp):
            values = [ev(v) for v in node.values]
            if any(v is None for v in values):
                return None
            if isinstance(node.op, ast.And):
                return int(all(values))
            return int(any(values))
        return None

    return ev(tree)


def _has_effects(node: Node) -> bool:
    """Whether a node assigns variables or runs nsplug (so skipping it changes the translation)."""
    if isinstance(node, Simple):
        if not node.words:
            return False
        first = node.words[0].text
        return "=" in first.split("$")[0] or first in ("nsplug", "source", ".", "export", "cd") or first.startswith("((")
    if isinstance(node, AndOr):
        return _has_effects(node.first) or any(_has_effects(n) for _, n in node.rest)
    if isinstance(node, If):
        return any(_has_effects(n) for c, b in node.branches for n in (*c, *b)) or any(
            _has_effects(n) for n in node.otherwise or []
        )
    if isinstance(node, (For, FunctionDef)):
        return any(_has_effects(n) for n in node.body)
    if isinstance(node, Case):
        return any(_has_effects(n) for _, body in node.arms for n in body)
    if isinstance(node, While):
        return any(_has_effects(n) for n in (*node.condition, *node.body))
    return any(_has_effects(n) for n in node.body)


def run_script(script: str, pinned: dict[str, str] | None = None) -> ScriptResult:
    """Evaluate a launch script (see the module doc); never raises for the script's content."""
    interpreter = Interpreter(script, pinned)
    result = interpreter.run()
    used_in_nsplug = set()
    for call in result.calls:
        used_in_nsplug.update(re.findall(r"\$\{?([A-Za-z_][A-Za-z0-9_]*)", call.text))
    result.diagnostics += [d for name, d in interpreter.unknown_assignments if name in used_in_nsplug]
    for name, line in sorted(interpreter.environment_reads.items()):
        if name in used_in_nsplug and name not in interpreter.assigned:
            result.diagnostics.append(
                ENVIRONMENT_VALUE(
                    f"${name} is never set by the script; translated as empty (bash would take it from the environment)",
                    Span(file=interpreter.display(interpreter.script), line=line),
                    hint=f"if your environment sets it, pin it: --set {name}=VALUE",
                )
            )
    return result
