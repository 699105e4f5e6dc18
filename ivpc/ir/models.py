"""The typed IR of a mission: `.moos` files, `.bhv` files and what they declare.

Every model is a frozen pydantic v2 model and every node that came from a line carries a `Span`
into the *original* file (through the nsplug source map). The parsers (ivpc.grammar) build these;
the checker, codegen and runtime consume them and never re-read text.

Two rules hold throughout:

* Nothing is thrown away. Raw parameters keep their order and their duplicates; the typed views
  (`Behavior.conditions`, `Behavior.flags`, `MoosFile.helm_domain`, ...) are computed from them and
  never replace them, so a checker can report the duplicate the typed view chose to ignore.
* Values are what today's tools see (shared/notes/upstream-parsing.md): see `Param.value`.
"""

from __future__ import annotations

import posixpath
from typing import Literal, get_args

from pydantic import BaseModel, ConfigDict

from ivpc.ir.condition import Condition
from ivpc.ir.modes import ModeEntry
from ivpc.ir.span import Span

IR_VERSION = 1


class _Frozen(BaseModel):
    model_config = ConfigDict(frozen=True)


class RawLine(_Frozen):
    """A line kept verbatim because a consumer cares about it (a `#` line left after expansion)."""

    text: str
    span: Span


class Param(_Frozen):
    """One `name = value` line, exactly where it was written.

    `name` is the text before the first `=`, trimmed, as written (case kept). `value` is the text
    after the first `=` *as the consumer sees it*:

    * in a `.moos` ProcessConfig block or a global: every space and tab removed from the value
      (MOOS's `GetConfiguration` strips all whitespace before an app sees the line, §2.3), so
      `polygon = 0, 0 : 10, 0` has value `0,0:10,0`;
    * in a `.bhv` behavior block: trimmed at both ends, internal whitespace kept (the helm's
      `addBehaviorConfig`, §3.5).

    `raw_value` is always the trimmed text as written (what `GetConfigurationParam` and the
    behavior parser see). `span` covers the whole line (without a trailing comment), `value_span`
    just the value as written.
    """

    name: str
    value: str
    raw_value: str
    span: Span
    value_span: Span

    @property
    def key(self) -> str:
        """The name as consumers match it: lower-cased (apps and the helm compare case-insensitively)."""
        return self.name.lower()


class GlobalParam(Param):
    """A `.moos` line outside any ProcessConfig block. Consumers look globals up by case-insensitive
    name; the first matching line in the *whole* file wins (lines inside blocks included, §2.2)."""


class ProcessConfig(_Frozen):
    """A `ProcessConfig = APP` block. `app` is the name as written; consumers match it case-insensitively.

    `params` holds every line that the app would receive, in file order, duplicates kept (MOOS hands
    most apps the reversed list; the IR keeps file order and the checker models the reversal).
    `terminated` is false when no `}` closed the block before the next header or the end of file.
    """

    app: str
    params: tuple[Param, ...] = ()
    span: Span
    open_span: Span | None = None
    close_span: Span | None = None
    terminated: bool = True

    def get(self, key: str) -> tuple[Param, ...]:
        """Every parameter whose name matches `key` case-insensitively, in file order."""
        k = key.lower()
        return tuple(p for p in self.params if p.key == k)


class RunOption(_Frozen):
    """One `name=value` launch option of a `Run` line (e.g. `NewConsole=false`)."""

    name: str
    value: str


class RunEntry(_Frozen):
    """`Run = program @ options ~ MOOSName` in the ANTLER block (§2.5). Values are whitespace-stripped."""

    program: str
    options: tuple[RunOption, ...] = ()
    alias: str | None = None
    span: Span

    @property
    def moos_name(self) -> str:
        """The name the launched app connects with, and the ProcessConfig block it reads."""
        return self.alias or posixpath.basename(self.program)


class Antler(_Frozen):
    """The ANTLER block: the community's process manifest, in launch order (duplicates launch twice)."""

    runs: tuple[RunEntry, ...] = ()
    ms_between_launches: str | None = None
    span: Span


class Domain(_Frozen):
    """One helm decision variable from a pHelmIvP `domain = ...` line (§6.1).

    Both forms are accepted: `name:low:high:points[:optional]` and `name:low:high:delta=D`
    (`points = floor((high-low)/D)+1`). `,` separates fields like `:` does.
    """

    name: str
    low: float
    high: float
    points: int
    optional: bool = False
    delta_form: bool = False
    span: Span

    @property
    def delta(self) -> float:
        return 0.0 if self.points <= 1 else (self.high - self.low) / (self.points - 1)


class MoosFile(_Frozen):
    """A parsed `.moos` file (after nsplug expansion when it was a template)."""

    path: str
    globals: tuple[GlobalParam, ...] = ()
    blocks: tuple[ProcessConfig, ...] = ()
    antler: Antler | None = None
    helm_domain: tuple[Domain, ...] = ()
    behavior_files: tuple[str, ...] = ()
    hash_lines: tuple[RawLine, ...] = ()

    def block(self, app: str) -> ProcessConfig | None:
        """The block an app named `app` reads: the first whose name matches case-insensitively."""
        a = app.lower()
        return next((b for b in self.blocks if b.app.lower() == a), None)

    def global_value(self, name: str) -> GlobalParam | None:
        n = name.lower()
        return next((g for g in self.globals if g.key == n), None)


class Initialization(_Frozen):
    """One `VAR = VALUE` pair of an `initialize` / `initialize_` line (§3.4).

    `value` is what the helm posts: surrounding quotes removed. `numeric` tells whether the helm
    posts a double (`isNumber`). `deferred` is true only for the exact keyword `initialize_`.
    """

    var: str
    value: str
    numeric: bool
    quoted: bool = False
    deferred: bool = False
    keyword: str = "initialize"
    span: Span
    var_span: Span
    value_span: Span


FlagKind = Literal[
    "idleflag",
    "runflag",
    "activeflag",
    "inactiveflag",
    "endflag",
    "runxflag",
    "spawnflag",
    "spawnxflag",
    "configflag",
]
FLAG_KINDS: tuple[str, ...] = get_args(FlagKind)  # the same names, for membership tests


class Flag(_Frozen):
    """A flag parameter (`endflag = RETURN = true`): post `var = value` when the event happens.

    `value` keeps any post tag, `#dest` tag or `[if]` clause as written; `var` is empty and `value`
    is the whole text when the flag has no `=` (e.g. `clearall`).
    """

    kind: FlagKind
    var: str
    value: str
    text: str
    span: Span


Templating = Literal["clone", "spawn", "disallow"]


class Behavior(_Frozen):
    """A `Behavior = TYPE { ... }` block.

    `type` is the kind as written (`BHV_Waypoint`); `name` the last `name`/`descriptor` value
    (None if absent). `params` keeps every line in order, duplicates included. The typed views
    follow the helm's generic `setParam` (§3.5): parameter names are lower-cased and one leading
    `_` ignored; flags and conditions accumulate; scalar views take the last occurrence.
    """

    type: str
    name: str | None = None
    params: tuple[Param, ...] = ()
    span: Span
    open_span: Span | None = None
    close_span: Span | None = None
    terminated: bool = True
    conditions: tuple[Condition, ...] = ()
    flags: tuple[Flag, ...] = ()
    updates: str | None = None
    duration: str | None = None
    perpetual: bool = False
    templating: Templating | None = None
    templating_raw: str | None = None
    post_mapping: tuple[str, ...] = ()
    nostarve: str | None = None
    pwt: str | None = None

    def get(self, key: str) -> tuple[Param, ...]:
        """Every parameter named `key` (compared like the helm does), in file order."""
        k = normalize_behavior_key(key)
        return tuple(p for p in self.params if normalize_behavior_key(p.name) == k)

    def flags_of(self, kind: FlagKind) -> tuple[Flag, ...]:
        return tuple(f for f in self.flags if f.kind == kind)


def normalize_behavior_key(name: str) -> str:
    """How the helm matches a behavior parameter name: lower-case, one leading `_` dropped."""
    key = name.strip().lower()
    return key[1:] if key.startswith("_") else key


class BehaviorFile(_Frozen):
    """A parsed `.bhv` file (after nsplug expansion when it was a template).

    Lists are in declaration order. `hash_lines` are `#` lines left after expansion (fatal at top
    level for the helm; the parser also reports them). `misc_blocks` are top-level `{ ... }` blocks
    attached to nothing, which the helm ignores.
    """

    path: str
    initializations: tuple[Initialization, ...] = ()
    behaviors: tuple[Behavior, ...] = ()
    modes: tuple[ModeEntry, ...] = ()
    hash_lines: tuple[RawLine, ...] = ()
    misc_blocks: tuple[Span, ...] = ()


class Mission(_Frozen):
    """A `.moos` file with the behavior files its pHelmIvP block names, each parsed."""

    ir_version: int = IR_VERSION
    moos: MoosFile
    behavior_files: tuple[BehaviorFile, ...] = ()
