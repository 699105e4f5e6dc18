"""What the check rules read: the loaded files (cached), the mission context of a .bhv and the
options. The engine runs the rules over these; the rules import them from here, never the engine.
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

from ivpc import sources
from ivpc.checker.config import CheckConfig
from ivpc.checker.targets import behavior_files_of
from ivpc.diagnostics import Diagnostic
from ivpc.grammar.load import LoadOptions, load_file
from ivpc.ir.models import BehaviorFile, MoosFile, Param
from ivpc.report import source_line


@dataclass(frozen=True)
class MissionContext:
    """What a .bhv is checked against when a .moos file names it: the helm and the other apps."""

    moos: MoosFile


@dataclass
class RuleInput:
    bhv: BehaviorFile
    context: MissionContext | None
    config: CheckConfig
    unknown: Callable[[Param], bool]


BhvRule = Callable[[RuleInput], Iterable[Diagnostic]]
MoosRule = Callable[[MoosFile, CheckConfig, Callable[[Param], bool]], Iterable[Diagnostic]]


@dataclass
class CheckOptions:
    defines: dict[str, str] = field(default_factory=dict)
    vehicle: str | None = None
    expand: bool = True
    include_paths: tuple[str, ...] = ()
    semantic: bool = True
    select: tuple[str, ...] = ()
    ignore: tuple[str, ...] = ()
    config: CheckConfig = field(default_factory=CheckConfig)
    # Polled between rules: when it returns True the check stops with `CheckCancelled` (an editor
    # abandons the check of a text that has been edited since).
    cancelled: Callable[[], bool] | None = None


def _has_macro(value: str) -> bool:
    return "$(" in value or "%(" in value


def unknown_param(p: Param) -> bool:
    """A parameter whose value still holds an unexpanded nsplug macro: not knowable yet."""
    return _has_macro(p.value) or _has_macro(p.raw_value)


_DIRECTIVE = re.compile(r"^\s*#(include|define|ifdef|ifndef|elseifdef|else|endif)\b", re.MULTILINE)
UNDEFINED_MACRO = "N001"


def is_template(path: str) -> bool:
    """Whether a launch script would run nsplug on this file before MOOS reads it.

    `$(X)` alone does not make a template: pMarineViewer expands its own `$(XPOS)` in
    left_context lines and conditions compare with `$(VAR)` at run time. A file is a template
    when it has nsplug directives, is named like one (`meta_*`, `plug_*`), or a shell script next
    to it runs nsplug on it.
    """
    name = os.path.basename(path)
    if name.startswith(("meta_", "plug_")):
        return True
    try:
        if _DIRECTIVE.search(sources.read_text(path)):
            return True
    except OSError:
        return False
    folder = os.path.dirname(path) or "."
    for script in Path(folder).glob("*.sh"):
        try:
            text = sources.read_text(str(script))
        except OSError:
            continue
        if re.search(r"nsplug\s+(\S*/)?" + re.escape(name) + r"\b", text):
            return True
    return False


_LoadResult = tuple[MoosFile | BehaviorFile | None, list[Diagnostic]]
# A check reads the same file several times (a .bhv as a target and with its .moos, a .moos as the
# context of each of its behavior files, a shoreside as a peer). The IR is immutable, so loads are
# shared, keyed by everything that changes the result; an entry is reused while every file the load
# read (the file, its includes, the scripts beside it) is unchanged (`ivpc.sources.stamp`: the
# file's mtime and size, or the digest of the text an editor holds for it).
_LoadKey = tuple[str, tuple[tuple[str, str], ...], bool, bool, tuple[str, ...]]
_LOAD_CACHE: dict[_LoadKey, tuple[dict[str, tuple[str, object]], _LoadResult]] = {}


def clear_load_cache() -> None:
    _LOAD_CACHE.clear()


def load_cached(path: str, defines: Mapping[str, str], options: CheckOptions, unknown_macros: bool) -> _LoadResult:
    key = (
        os.path.normpath(path),  # as given: spans carry the path the way the user named it
        tuple(sorted(defines.items())),
        unknown_macros,
        options.expand,
        tuple(os.path.abspath(p) for p in options.include_paths),
    )
    entry = _LOAD_CACHE.get(key)
    if entry is not None and all(sources.stamp(f) == s for f, s in entry[0].items()):
        cached = entry[1]
    else:
        if len(_LOAD_CACHE) > 512:
            _LOAD_CACHE.clear()
        with sources.recording() as read:
            cached = _load_uncached(path, defines, options, unknown_macros)
        _LOAD_CACHE[key] = ({f: sources.stamp(f) for f in read | {path}}, cached)
    return cached[0], list(cached[1])


def _load_uncached(path: str, defines: Mapping[str, str], options: CheckOptions, unknown_macros: bool) -> _LoadResult:
    expand = options.expand and (bool(defines) and not unknown_macros or is_template(path))
    ir, diags = load_file(
        path,
        defines,
        LoadOptions(
            unknown_macros=unknown_macros,
            expand=None if expand else False,
            include_paths=options.include_paths + options.config.include_paths,
        ),
    )
    if unknown_macros:
        # No defines were given: every macro is unknown on purpose, not a mistake to report, and a
        # condition written with one (`$(PATH_VAR) = true`) cannot be judged until it is expanded.
        diags = [d for d in diags if d.code != UNDEFINED_MACRO and not (_is_condition_code(d.code) and _on_macro_line(d))]
    return ir, diags


def _is_condition_code(code: str) -> bool:
    return code.startswith("P1")  # P100-P149: the logic-condition parser (ivpc.grammar.logic)


def _on_macro_line(d: Diagnostic) -> bool:
    text = source_line(d.span) if d.span else None
    return text is not None and _has_macro(text)


def resolve_behavior_file(moos_path: str, name: str) -> str:
    """The .bhv file a pHelmIvP `behaviors` line names, relative to the .moos file.

    A template .moos names the *generated* file (`targ_$(VNAME).bhv`, or `targ_henry.bhv` once
    expanded); when that is absent, the folder's one `meta_*.bhv` template is what it is made from.
    """
    folder = os.path.dirname(moos_path)
    candidate = name if os.path.isabs(name) else os.path.join(folder, name)
    if os.path.exists(candidate) or not os.path.basename(name).startswith("targ_") or not is_template(moos_path):
        return candidate
    metas = sorted(p for p in os.listdir(folder or ".") if p.startswith("meta_") and p.endswith(".bhv"))
    return os.path.join(folder, metas[0]) if len(metas) == 1 else candidate


def find_context_moos(bhv_path: str) -> str | None:
    """The .moos file in the same folder whose pHelmIvP block uses this .bhv (to check it in context)."""
    folder = Path(bhv_path).parent
    target = os.path.abspath(bhv_path)
    for moos in sorted(folder.glob("*.moos")):
        for name in behavior_files_of(moos):
            if os.path.abspath(resolve_behavior_file(str(moos), name)) == target:
                return str(moos)
    return None


