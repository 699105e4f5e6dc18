"""Behaviors from elsewhere: the plugin interface (docs/plugins.md).

A Python package declares a behavior under the entry-point group `ivpc.behaviors`: the entry
point's name is the behavior type as written after `Behavior =` (`BHV_Pulse`), its value an object
`BehaviorPlugin` (or a function of no arguments returning one):

    [project.entry-points."ivpc.behaviors"]
    BHV_Pulse = "ivpc_pulse:PLUGIN"

`BehaviorPlugin.schema` is the behavior's own parameters (an `ivpc.schemas.Schema` named like the
entry point; the general IvPBehavior parameters are added by ivpc), `runtime` the class `ivpc
run` builds (a subclass of `ivpc.runtime.behavior.Behavior` whose `KIND` is the type; without one
the behavior is checked but does not run). `ivpc check` then checks the block's parameters and
`ivpc run` runs it like a built-in behavior.

Plugins are found once per process, through `importlib.metadata` (the distributions on
`sys.path`), and never replace a built-in behavior. A plugin that fails to load (an import error,
a wrong object, a clash) is not used: its problem is kept, and reported wherever its type is used.
This module imports only `ivpc.schemas` (the runtime class is kept as an object and judged by the
runtime), so the checker and the runtime can both use it.
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import metadata

from ivpc.schemas import Schema

GROUP = "ivpc.behaviors"
DOC = "docs/plugins.md"


@dataclass(frozen=True)
class BehaviorPlugin:
    """One behavior a plugin declares: its parameter schema and (optionally) its runtime class."""

    schema: Schema
    runtime: object = None
    doc: str = ""


@dataclass(frozen=True)
class LoadedPlugin:
    """A plugin that loaded: the declaration and where it came from (`package:object`)."""

    kind: str
    plugin: BehaviorPlugin
    source: str


@dataclass(frozen=True)
class Plugins:
    """The plugins found: the usable ones by behavior type, and why the others are not used."""

    loaded: dict[str, LoadedPlugin]
    problems: dict[str, str]


_cache: Plugins | None = None


def plugins(builtin: frozenset[str] = frozenset()) -> Plugins:
    """The installed behavior plugins (found once; `reset()` forgets them). `builtin` are the
    types ivpc already has: a plugin may not replace one."""
    global _cache
    if _cache is None:
        _cache = _discover(builtin)
    return _cache


def reset() -> None:
    """Forget the plugins found (tests, or after installing one in a running process)."""
    global _cache
    _cache = None


def _discover(builtin: frozenset[str]) -> Plugins:
    loaded: dict[str, LoadedPlugin] = {}
    problems: dict[str, str] = {}
    try:
        points = sorted(metadata.entry_points(group=GROUP), key=lambda p: (p.name, p.value))
    except Exception as exc:  # a broken distribution on sys.path must not stop ivpc
        return Plugins({}, {"*": f"the installed packages could not be read ({type(exc).__name__}: {exc})"})
    for point in points:
        kind, source = point.name, point.value
        if kind in builtin:
            problems[kind] = f"the plugin `{source}` declares {kind}, which is a built-in behavior: it is not used"
            continue
        if kind in loaded or kind in problems:
            first = loaded[kind].source if kind in loaded else "another plugin"
            problems[kind] = f"two plugins declare {kind} (`{first}` and `{source}`): neither is used"
            loaded.pop(kind, None)
            continue
        try:
            found: object = point.load()
            if callable(found) and not isinstance(found, BehaviorPlugin):
                found = found()
        except Exception as exc:  # the plugin's own code failed: say so, do not crash
            problems[kind] = f"the plugin `{source}` for {kind} failed to load: {type(exc).__name__}: {exc}"
            continue
        problem = _judge(kind, source, found)
        if problem is not None:
            problems[kind] = problem
            continue
        assert isinstance(found, BehaviorPlugin)
        loaded[kind] = LoadedPlugin(kind, found, source)
    return Plugins(loaded, problems)


def _judge(kind: str, source: str, found: object) -> str | None:
    if not isinstance(found, BehaviorPlugin):
        return (f"the plugin `{source}` for {kind} gives a {type(found).__name__}, not an "
                f"ivpc.schemas.plugins.BehaviorPlugin ({DOC})")
    if not isinstance(found.schema, Schema):
        return f"the plugin `{source}` for {kind} has no ivpc.schemas.Schema as its `schema` ({DOC})"
    if found.schema.name != kind:
        return (f"the plugin `{source}` declares {kind} but its schema is named {found.schema.name}: the entry "
                f"point's name and the schema's name must be the behavior type")
    return None
