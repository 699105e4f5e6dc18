"""pEchoVar: republish variables under other names (echo), or fields of them (flip).

Modelled on today's app (moos-ivp `ivp/src/pEchoVar/`; lines in file order):

* `echo = SRC -> DEST` republishes every post of SRC as DEST, a double as a double; `SRC !-> DEST`
  also swaps a string `true`/`false` (any case; `TRUE` gives `FALSE`, `True` gives `False`). A line
  that is not `SRC -> DEST` makes the app exit at start-up. A source may echo to several
  destinations; an echo chain that comes back to its source (`A -> B`, `B -> A`) is a cycle, and
  then the app echoes nothing.
* `flip:KEY = source_variable = SRC`, `flip:KEY = dest_variable = DEST`,
  `flip:KEY = source_separator = ,` / `dest_separator = ,` (both default `,`),
  `flip:KEY = OLD -> NEW` (or `component = OLD -> NEW`) and `flip:KEY = FIELD == VALUE` (or
  `filter = FIELD == VALUE`): a string post of SRC is split at the source separator into
  `field=value` parts; every part whose field has a component becomes `NEW=value` in the post to
  DEST (joined with the destination separator, in the order of the input); a filter whose field is
  present with another value (case-insensitive) drops the whole post, and so does an input with no
  component field.
* `echo_latest_only = true`: of several posts of one variable between two iterations only the
  latest is echoed (by default all are, in order); `hold_messages`: accepted, no effect (it acts
  only while the conditions do not hold, and see below).
* `condition = ...`: parsed and subscribed to, but **no effect in today's app** (the line that
  evaluated the conditions is commented out: echoing never pauses). ivpc check warns about it.

Mail is echoed at the app's next iteration after it arrives (the app holds it in OnNewMail and
releases it in Iterate); a destination that is itself a source is echoed one iteration later.
"""

from __future__ import annotations

import random
from dataclasses import dataclass, field

from ivpc.geometry import GeoOrigin
from ivpc.grammar.logic import parse_condition
from ivpc.ir.condition import variables
from ivpc.ir.models import ProcessConfig
from ivpc.runtime.apps.base import R100, R102, R104, ConfigProblem, ConfigReader, SimApp
from ivpc.runtime.moosdb import Message
from ivpc.schemas.apps import ECHO_VAR


@dataclass(frozen=True)
class Echo:
    source: str
    target: str
    swap_bool: bool = False


@dataclass
class Flipper:
    """One `flip:KEY` rule (EFlipper)."""

    key: str
    source: str = ""
    dest: str = ""
    source_sep: str = ","
    dest_sep: str = ","
    components: dict[str, str] = field(default_factory=dict)
    filters: dict[str, str] = field(default_factory=dict)

    def flip(self, text: str) -> str:
        """The flipped post of `text`, or "" (filtered out, or no component matched)."""
        response: list[str] = []
        filtered = False
        for part in text.split(self.source_sep) if self.source_sep else [text]:
            name, _, value = part.partition("=")
            name, value = name.strip(), value.strip()
            if self.components.get(name):
                response.append(f"{self.components[name]}={value}")
            wanted = self.filters.get(name.lower())
            if wanted and wanted != value.lower():
                filtered = True
        return "" if filtered else self.dest_sep.join(response)

    def set(self, what: str, value: str) -> bool:
        """EFlipper::setParam for the four names."""
        if what == "source_variable":
            if value == self.dest:
                return False
            self.source = value
        elif what == "dest_variable":
            if value == self.source:
                return False
            self.dest = value
        elif what == "source_separator":
            self.source_sep = value
        elif what == "dest_separator":
            self.dest_sep = value
        return True


_SWAP = {"true": "false", "false": "true", "TRUE": "FALSE", "FALSE": "TRUE", "True": "False", "False": "True"}


def swap_bool(text: str) -> str:
    if text in _SWAP:
        return _SWAP[text]
    lowered = text.lower()
    return {"true": "false", "false": "true"}.get(lowered, text)


class EchoVar(SimApp):
    """pEchoVar in simulated time (see the module docstring)."""

    def __init__(self, name: str, echoes: tuple[Echo, ...], flippers: tuple[Flipper, ...], latest_only: bool,
                 condition_vars: tuple[str, ...], app_tick: float, *, active: bool = True) -> None:
        super().__init__(name, app_tick)
        self.echoes = echoes
        self.flippers = flippers
        self.latest_only = latest_only
        self.condition_vars = condition_vars
        self.active = active  # False after an echo cycle: the app does nothing
        self.config = (echoes, flippers, latest_only, condition_vars, app_tick, active)  # what the block configured
        self._held: list[Message] = []

    def on_startup(self) -> None:
        if not self.active:
            return
        names: dict[str, None] = {}
        for echo in self.echoes:
            names.setdefault(echo.source)
        for flipper in self.flippers:
            names.setdefault(flipper.source)
        for var in self.condition_vars:
            names.setdefault(var)
        for var in names:
            if var:
                self.register(var)

    def on_new_mail(self, mail: list[Message]) -> None:
        if not self.active:
            return
        for message in mail:
            if self.latest_only:
                self._held = [m for m in self._held if m.var != message.var]
            self._held.append(message)

    def iterate(self) -> None:
        if not self.active:
            return
        held, self._held = self._held, []
        for message in held:
            for echo in self.echoes:
                if echo.source != message.var:
                    continue
                value = message.value
                if isinstance(value, str) and echo.swap_bool:
                    value = swap_bool(value)
                self.notify(echo.target, value)
            text = message.value if isinstance(message.value, str) else ""
            for flipper in self.flippers:
                if flipper.source == message.var:
                    flipped = flipper.flip(text)
                    if flipped and flipper.dest:
                        self.notify(flipper.dest, flipped)


def _has_cycle(echoes: list[Echo]) -> bool:
    targets: dict[str, list[str]] = {}
    for echo in echoes:
        targets.setdefault(echo.source, []).append(echo.target)
    for start in targets:
        seen: set[str] = set()
        frontier = list(targets[start])
        while frontier:
            var = frontier.pop()
            if var == start:
                return True
            if var not in seen:
                seen.add(var)
                frontier.extend(targets.get(var, ()))
    return False


_FLIP_PARAMS = ("source_variable", "dest_variable", "source_separator", "dest_separator")


def _flip_line(flippers: dict[str, Flipper], key_text: str, value: str) -> bool:
    """EchoVar::handleFlipEntry: False when the line is not understood."""
    parts = key_text.split(":")
    if len(parts) != 2 or parts[0].strip() != "flip":
        return False
    key = parts[1].strip()
    flipper = flippers.setdefault(key, Flipper(key))
    for what in _FLIP_PARAMS:
        if value.startswith(what):
            return flipper.set(what, value.partition("=")[2].strip())
    if value.startswith("filter") or "==" in value:
        text = value.partition("=")[2] if value.startswith("filter") else value
        pieces = text.split("==")
        if len(pieces) != 2:
            return False
        flipper.filters[pieces[0].strip().lower()] = pieces[1].strip().lower()
        return True
    if value.startswith("component") or "->" in value:
        text = value.partition("=")[2] if value.startswith("component") else value
        pieces = text.split("->")
        if len(pieces) != 2:
            return False
        flipper.components[pieces[0].strip()] = pieces[1].strip()
        return True
    return False


def build_echo_var(block: ProcessConfig, community: str, rng: random.Random, *,
                   origin: GeoOrigin | None = None) -> EchoVar | list[ConfigProblem]:
    r = ConfigReader(block, ECHO_VAR)
    echoes: list[Echo] = []
    flippers: dict[str, Flipper] = {}
    condition_vars: dict[str, None] = {}
    for p in block.params:
        key, value = p.key, p.value
        if not value:
            continue
        if key.startswith("flip"):
            if not _flip_line(flippers, key, value):
                r.problem(p, f"`{p.name} = {p.value}` is not a flip rule the app understands; it is ignored",
                          code=R102, hint="write e.g. `flip:1 = source_variable = NODE_REPORT` or `flip:1 = x -> xpos`")
        elif key == "echo":
            swap = "!->" in value
            pieces = value.replace("!->", ">").replace("->", ">").split(">")
            if len(pieces) != 2:
                return [ConfigProblem(p, f"`{p.name} = {p.value}` is not `SOURCE -> DEST`: pEchoVar exits at start-up",
                                      R104, "write e.g. `echo = NAV_X -> X_POS` (or `!->` to swap true/false)")]
            source, target = pieces[0].strip(), pieces[1].strip()
            if not source or not target:
                r.problem(p, f"`{p.name} = {p.value}` has an empty side; it is ignored", code=R102,
                          hint="write e.g. `echo = NAV_X -> X_POS`")
            elif not any(e.source == source and e.target == target for e in echoes):
                echoes.append(Echo(source, target, swap))
        elif key == "condition":
            condition, diagnostics = parse_condition(value, span=p.value_span)
            if condition.root is None:
                why = diagnostics[0].message if diagnostics else "it does not parse"
                r.problem(p, f"condition dropped: {why}", code=R102, hint="write e.g. `condition = DEPLOY = true`")
            else:
                for var in variables(condition.root):
                    condition_vars.setdefault(var)
    latest_only = r.flag("echo_latest_only")
    active = not _has_cycle(echoes)
    if not active:
        r.problem(None, "an echo cycle (a chain of echoes that comes back to its source): pEchoVar echoes nothing",
                  code=R100, hint="remove one echo of the cycle")
    app = EchoVar(block.app, tuple(echoes), tuple(flippers.values()), latest_only, tuple(condition_vars),
                  r.app_tick(), active=active)
    app.config_problems = r.problems
    return app
