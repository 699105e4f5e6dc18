"""Who writes each MOOS variable of a mission, and the values it can therefore hold.

One definition of a variable's *value set*, used by every semantic question (the Z3 encoding
restricts its inputs with it, the witness search keeps to it, the mode analysis takes a mode
variable's previous values from it):

* the writers are the mission's: `initialize` lines, every flag kind and `post_mapping`, the
  apps of the community (viewer buttons and actions, uTimerScript events, app outputs, ...) and
  what other communities of the mission share into it (ivpc.ir.xref lists them);
* the set is *closed* when every writer posts a known constant: `RETURN`, posted only `true` or
  `false` by `initialize`, endflags and viewer buttons, is never `A` nor the empty string;
* it is *free* (any value) when some writer's value is not known before the run: a `$[...]` or
  `$(...)` value, a computed app output (NAV_X), a behavior's `updates` variable (any
  `param=value` text), a variable declared `external` in ivpc.toml, one that an app ivpc does not
  model may post (its configuration names it), one that only `initialize` writes (the mission
  leaves it to an operator's or a launch script's poke, `uPokeDB ... DEPLOY=true`, or to an app
  posting a name of its own, like a planner's PATH_FOUND), or one nothing writes (rule M103
  reports that; the semantic rules claim nothing more about it);
* unset stays possible until a writer runs, except for a variable an `initialize` line posts at
  start-up: the helm has it before its first iteration, and MOOSDB keeps the type of that first
  post, so it never holds a value of the other type.

Without its mission (a `.bhv` checked alone) the apps are unknown, so only what the behavior file
itself decides is closed: its mode variables (nothing but the file writes them) and the start-up
type of each initialized variable.
"""

from __future__ import annotations

import fnmatch
import os
import re
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Literal

from ivpc.checker.inputs import CheckOptions, load_cached
from ivpc.ir.models import BehaviorFile, MoosFile, ProcessConfig
from ivpc.ir.values import atof, helm_is_number
from ivpc.ir.xref import Access, mission_accesses, shared_into_peers, unmodelled_apps, written_by

Value = str | float
Kind = Literal["string", "number"]


@dataclass(frozen=True)
class ValueSet:
    """What a variable can hold when the helm reads it (see the module doc)."""

    strings: frozenset[str] = frozenset()
    numbers: frozenset[float] = frozenset()
    # Some writer's value is unknown: any value (of `kind`, when that is fixed).
    free: bool = False
    # Unset is possible until a writer runs; False for a variable `initialize` posts at start-up.
    unset: bool = True
    # The type of the start-up post, which MOOSDB keeps; None when nothing posts at start-up.
    kind: Kind | None = None
    # The value `initialize` posts (the first line for the variable), None without one.
    initial: Value | None = None

    def allows(self, value: Value | None) -> bool:
        """Whether the variable can hold `value` (None: unset) when the helm reads it."""
        if value is None:
            return self.unset
        if isinstance(value, str):
            return self.kind != "number" and (self.free or value in self.strings)
        return self.kind != "string" and (self.free or value in self.numbers)

    def with_strings(self, extra: Iterable[str]) -> ValueSet:
        """This set and the strings `extra` (the values a mode variable's set blocks assign)."""
        return ValueSet(self.strings | frozenset(extra), self.numbers, self.free, self.unset, self.kind, self.initial)

    def candidates(self) -> list[Value]:
        """The known values, strings first, each in a fixed order (for witnesses)."""
        return [*sorted(self.strings), *sorted(self.numbers)]


FREE = ValueSet(free=True)


@dataclass(frozen=True)
class ValueSets(Mapping[str, ValueSet]):
    """Value sets by variable; a variable without an entry is free (`FREE`)."""

    sets: Mapping[str, ValueSet] = field(default_factory=dict)

    def __getitem__(self, var: str) -> ValueSet:
        return self.sets.get(var, FREE)

    def __contains__(self, var: object) -> bool:
        """Whether `var` has a value set of its own (every other variable is free)."""
        return var in self.sets

    def get(self, var: str, default: ValueSet | None = None) -> ValueSet | None:  # type: ignore[override]
        """The variable's own value set, or `default` (the encoder leaves such a variable free)."""
        return self.sets.get(var, default)

    def __iter__(self) -> Iterator[str]:
        return iter(self.sets)

    def __len__(self) -> int:
        return len(self.sets)

    def start(self) -> dict[str, Value]:
        """The start-up state: what `initialize` posts (every other variable is unset)."""
        return {var: vs.initial for var, vs in sorted(self.sets.items()) if vs.initial is not None}

    def admissible(self, values: Mapping[str, Value]) -> bool:
        """Whether every value of an assignment is one its variable can hold, and no variable that
        cannot be unset is missing from it (an assignment is a situation the helm can read)."""
        for var, value in values.items():
            if not self[var].allows(value):
                return False
        return all(var in values for var, vs in self.sets.items() if not vs.unset)

    def key(self) -> tuple[tuple[str, ValueSet], ...]:
        """A hashable form (for caches keyed by what the analysis assumed)."""
        return tuple(sorted(self.sets.items()))


def _value(text: str) -> Value:
    """A posted constant as the helm posts it: a double when `isNumber`, else the string."""
    return atof(text) if helm_is_number(text) else text


def _closed(writers: Sequence[Access], initial: Value | None, *, free: bool = False) -> ValueSet:
    """The value set of one variable's writers (the module doc's rules)."""
    strings: set[str] = set()
    numbers: set[float] = set()
    for access in writers:
        if access.value is None:
            free = True
            continue
        value = _value(access.value)
        if isinstance(value, str):
            strings.add(value)
        else:
            numbers.add(value)
    kind: Kind | None = None
    if initial is not None:
        kind = "string" if isinstance(initial, str) else "number"
        # MOOSDB refuses a post of the other type once the variable has one.
        if kind == "string":
            numbers.clear()
        else:
            strings.clear()
    return ValueSet(frozenset(strings), frozenset(numbers), free, initial is None, kind, initial)


def _initial_values(bhv: BehaviorFile) -> dict[str, Value]:
    """What `initialize` lines post at start-up (the first line for a variable wins, like MOOSDB's type)."""
    values: dict[str, Value] = {}
    for init in bhv.initializations:
        if "$(" not in init.value and "$[" not in init.value:
            values.setdefault(init.var, atof(init.value) if init.numeric else init.value)
    return values


def _config_names(block: ProcessConfig) -> set[str]:
    """Every name-like word of an app's configuration (what an app ivpc does not model may post)."""
    words: set[str] = set()
    for p in block.params:
        words.update(re.findall(r"[A-Za-z_][A-Za-z0-9_]*", f"{p.key} {p.raw_value}"))
    return words


def _unmodelled_names(moos: MoosFile) -> set[str]:
    unknown = {name.lower() for name in unmodelled_apps(moos)}
    names: set[str] = set()
    for block in moos.blocks:
        if block.app.lower() in unknown:
            names |= _config_names(block)
    return names


def value_sets(
    bhv: BehaviorFile,
    moos: MoosFile | None = None,
    *,
    external: Iterable[str] = (),
    peers: Sequence[MoosFile] = (),
) -> ValueSets:
    """The value set of every variable the behavior file or its mission writes (module doc).

    Mode variables get the values their *other* writers post (the set blocks' own values are the
    mode analysis's business); `peers` are the mission's other communities (`peer_communities`).
    """
    mode_vars = {entry.var for entry in bhv.modes}
    initial = _initial_values(bhv)
    updates = {b.updates for b in bhv.behaviors if b.updates}
    accesses = mission_accesses(bhv, moos) if moos is not None else mission_accesses(bhv, None)
    for peer in peers:
        accesses += _shared_values(peer)
    writers = {var: [a for a in found if a.category != "mode"] for var, found in written_by(accesses).items()}
    unknown_apps = _unmodelled_names(moos) if moos is not None else set()
    for peer in peers:
        unknown_apps |= _unmodelled_names(peer)
    free = set(external) | updates | unknown_apps
    # A variable the mission only initializes is set from outside it: an operator's or a launch
    # script's poke (`uPokeDB ... DEPLOY=true`), or an app's output under a name of its own (the
    # PATH_FOUND of a planner ivpc does not model). Like one nothing writes, it stays free.
    # (Not a mode variable: its set blocks write it too.)
    free |= {
        var
        for var, found in writers.items()
        if var not in mode_vars and found and all(a.category == "initialize" for a in found)
    }
    out: dict[str, ValueSet] = {}
    for var in sorted(set(writers) | mode_vars | set(initial)):
        found = writers.get(var, [])
        if var in mode_vars:
            # Nothing but the behavior file writes a mode variable, unless the mission says otherwise.
            out[var] = _closed(found, initial.get(var), free=var in free)
        elif moos is None or not found or var in free:
            # Free: the apps are unknown, nothing writes it (M103), or a writer's value is unknown.
            start = initial.get(var)
            if start is not None:
                kind: Kind = "string" if isinstance(start, str) else "number"
                out[var] = ValueSet(free=True, unset=False, kind=kind, initial=start)
        else:
            out[var] = _closed(found, initial.get(var))
    # A mode variable keeps its entry even when free: without one, ModeAnalysis takes it as
    # written by its set blocks only.
    return ValueSets({var: vs for var, vs in out.items() if vs != FREE or var in mode_vars})


def _shared_values(peer: MoosFile) -> list[Access]:
    """What another community shares into this one, one write per value it can deliver: the
    constants its own apps post to the shared variables (a shoreside button's `DEPLOY_ALL=true`
    arrives as `DEPLOY = true`), or one write of unknown value when any of them is not known."""
    peer_writers = written_by(mission_accesses(None, peer))
    out: list[Access] = []
    for share in shared_into_peers(peer):
        origins = [var for var in peer_writers if any(fnmatch.fnmatchcase(var, o) for o in share.origin)]
        posted = [a for var in origins for a in peer_writers[var]]
        if not posted or any(a.value is None for a in posted) or any("$" in o for o in share.origin):
            out.append(share)
            continue
        out += [replace(share, value=value) for value in sorted({a.value for a in posted if a.value is not None})]
    return out


def peer_communities(moos: MoosFile) -> list[MoosFile]:
    """The other communities of a multi-community mission: the other .moos files in the folder that
    share variables (uFldShoreBroker, pShare), when this one receives shared variables."""
    if moos.block("uFldNodeBroker") is None and moos.block("pShare") is None:
        return []
    return _find_peers(moos)


def _find_peers(moos: MoosFile) -> list[MoosFile]:
    folder = os.path.dirname(moos.path)
    names = sorted(os.listdir(folder or "."))
    # Beside templates, targ_* files are their outputs; in a folder of generated files they are the mission.
    templates = any(n.startswith("meta_") and n.endswith(".moos") for n in names)
    peers = []
    for name in names:
        path = os.path.join(folder, name)
        if not name.endswith(".moos") or name.startswith("plug_") or (templates and name.startswith("targ_")):
            continue
        if os.path.abspath(path) == os.path.abspath(moos.path):
            continue
        # Read as the checker reads it (cached, so a folder's files are parsed once), never grepped.
        peer, _ = load_cached(path, {}, CheckOptions(), True)
        if isinstance(peer, MoosFile) and (peer.block("uFldShoreBroker") is not None or peer.block("pShare") is not None):
            peers.append(peer)
    return peers


def mission_writers(bhv: BehaviorFile, moos: MoosFile | None) -> dict[str, list[Access]]:
    """Who writes each variable: this community's behaviors and apps, and what other communities of
    the mission share into it."""
    accesses = mission_accesses(bhv, moos)
    if moos is not None:
        for peer in peer_communities(moos):
            accesses += shared_into_peers(peer)
    return written_by(accesses)


def mission_value_sets(bhv: BehaviorFile, moos: MoosFile | None, external: Iterable[str] = ()) -> ValueSets:
    """`value_sets` of a behavior file in its mission (or alone), the other communities included."""
    peers = peer_communities(moos) if moos is not None else []
    return value_sets(bhv, moos, external=external, peers=peers)
