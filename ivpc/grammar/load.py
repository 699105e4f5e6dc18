"""The front door of the grammar stage: read a file, expand it with nsplug when it is a template,
parse it through the source map, and return the IR plus every diagnostic.

`load_file` handles one `.moos` or `.bhv` file; `load_mission` a `.moos` file together with the
behavior files its pHelmIvP block names (`behaviors = file.bhv`). Neither raises for anything in
the user's input or file system: unreadable files are diagnostics too.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal

from ivpc import sources
from ivpc.diagnostics import Code, Diagnostic, Severity
from ivpc.grammar.bhv_parser import parse_bhv
from ivpc.grammar.moos_parser import parse_moos
from ivpc.grammar.moos_vars import expand_moos_variables
from ivpc.ir.models import BehaviorFile, Mission, MoosFile
from ivpc.ir.sourcemap import SourceMap
from ivpc.ir.span import Span

FileKind = Literal["moos", "bhv"]

P017 = Code(
    "P017",
    Severity.ERROR,
    "file could not be read",
    """What it detects: a mission file that does not exist or cannot be read.

Why it matters: nothing in it can be checked; for a behavior file named by pHelmIvP's
`behaviors` parameter, the helm reports `Could not find File` and comes up MALCONFIG.

Example: `behaviors = targ_henry.bhv` before the launch script generated `targ_henry.bhv`.

Fix: check the path (relative paths are resolved next to the .moos file), or generate the file.""",
)
P018 = Code(
    "P018",
    Severity.ERROR,
    "not a .moos or .bhv file",
    """What it detects: a file whose kind ivpc cannot tell: neither a `.moos`/`.bhv` extension nor a
`ProcessConfig` or `Behavior` line.

Why it matters: ivpc does not know which grammar to use.

Example: `ivpc parse notes.txt`

Fix: give the file a `.moos` or `.bhv` extension.""",
)
P021 = Code(
    "P021",
    Severity.ERROR,
    "file is not text",
    """What it detects: a file given as a `.moos` or `.bhv` file that is not text: it contains NUL
bytes, or most of it is not readable characters (a compiled program, an image, a log archive).

Why it matters: MOOS and the helm would read it as garbage lines (every one a warning or worse);
it is almost always the wrong file, so ivpc reports it once instead of parsing it.

Example: `ivpc check pHelmIvP.moos` where `pHelmIvP.moos` is a copy of the helm's binary.

Fix: give the mission's text file; check the path and the extension.""",
)


@dataclass(frozen=True)
class LoadOptions:
    """How to load a file.

    `unknown_macros`: a template's macros that were not given stay as written (`$(VNAME)`) and the
    line is still parsed, instead of nsplug's "line left unexpanded" behaviour; this is what a
    checker wants. `expand`: None expands exactly when the file needs nsplug. `kind`: None decides
    by extension, then by content.
    """

    unknown_macros: bool = True
    expand: bool | None = None
    kind: FileKind | None = None
    # Extra folders searched for `#include` files after the template's own folder (like nsplug -p).
    include_paths: tuple[str, ...] = ()


def file_kind(path: str, text: str = "") -> FileKind | None:
    name = os.path.basename(path).lower()
    if name.endswith((".moos", ".moos++", ".xmoos")):
        return "moos"
    if name.endswith((".bhv", ".xbhv")):
        return "bhv"
    low = text.lower()
    if "processconfig" in low:
        return "moos"
    if "behavior" in low and "{" in low:
        return "bhv"
    return None


def _read(path: str) -> tuple[str | None, Diagnostic | None]:
    try:
        data = sources.read_bytes(path)
    except OSError as exc:
        return None, P017(f"cannot read {path}: {exc.strerror or exc}", Span(file=path, line=1), hint="check the path")
    why = not_text(data)
    if why is not None:
        return None, P021(f"{path} is not a text file ({why}); nothing in it was checked",
                          Span(file=path, line=1, col=1), hint="give the mission's .moos or .bhv text file")
    # MOOS and the helm read bytes; undecodable bytes are kept visible as U+FFFD.
    return data.decode("utf-8", errors="replace"), None


def not_text(data: bytes) -> str | None:
    """Why `data` is not a text file, or None: a NUL byte, or more than a tenth of its characters
    undecodable or control characters (a stray Latin-1 comment in a UTF-8 file stays text)."""
    if b"\0" in data:
        return "it contains NUL bytes"
    try:
        data.decode("utf-8")
        return None
    except UnicodeDecodeError:
        pass
    text = data.decode("utf-8", errors="replace")
    bad = sum(1 for ch in text if ch == "\ufffd" or (ch < " " and ch not in "\t\n\r\f\v"))
    if bad * 10 > len(text):
        return f"{bad} of its {len(text)} characters are not UTF-8 text"
    return None


def load_file(
    path: str, defines: Mapping[str, str] | None = None, options: LoadOptions | None = None
) -> tuple[MoosFile | BehaviorFile | None, list[Diagnostic]]:
    """Read, expand (when needed) and parse one file. None only when there is nothing to parse."""
    opts = options or LoadOptions()
    text, problem = _read(path)
    if text is None:
        return None, [problem] if problem else []
    kind = opts.kind or file_kind(path, text)
    if kind is None:
        return None, [
            P018(f"cannot tell whether {path} is a .moos or a .bhv file", Span(file=path, line=1), hint="rename it")
        ]
    diags: list[Diagnostic] = []
    source_map: SourceMap | None = None
    ends_with_newline: bool | None = None
    if opts.expand is not False:
        expanded = _expand(path, text, defines or {}, opts, force=opts.expand is True)
        if expanded is not None:
            text, source_map, findings = expanded
            diags.extend(findings)
            ends_with_newline = True  # nsplug ends every output line with a newline
    if source_map is None:
        # Spans name files the way nsplug's source map does (normalised), expanded or not.
        source_map = SourceMap.identity(os.path.normpath(path), text.count("\n") + 1)
    if kind == "moos":
        text, variable_diags = expand_moos_variables(text, source_map)
        moos, parse_diags = parse_moos(text, source_map, path=path)
        return moos, diags + variable_diags + parse_diags
    bhv, parse_diags = parse_bhv(text, source_map, path=path, ends_with_newline=ends_with_newline)
    return bhv, diags + parse_diags


def _expand(
    path: str, text: str, defines: Mapping[str, str], opts: LoadOptions, *, force: bool
) -> tuple[str, SourceMap, list[Diagnostic]] | None:
    """nsplug-expand `path` when it needs it; None when it does not or nsplug is unavailable."""
    try:
        from ivpc.grammar import nsplug
    except ImportError:
        return None
    if not force and not nsplug.needs_expansion(text):
        return None
    directory = os.path.dirname(path) or "."
    # Includes resolve next to the template, as when a launch script runs nsplug in its folder.
    expansion = nsplug.expand_file(
        os.path.basename(path),
        dict(defines),
        nsplug.NsplugOptions(
            force=True,
            unknown_macros=opts.unknown_macros,
            cwd=directory,
            paths=tuple(os.path.abspath(p) for p in opts.include_paths),
        ),
    )
    lines = list(expansion.lines)
    return "\n".join(lines) + "\n", expansion.source_map, list(expansion.findings)


def load_mission(
    path: str, defines: Mapping[str, str] | None = None, options: LoadOptions | None = None
) -> tuple[Mission | None, list[Diagnostic]]:
    """A `.moos` file and the behavior files of its pHelmIvP block, each expanded and parsed.

    Behavior files are resolved relative to the .moos file's folder and loaded in lexicographic
    order of their names, the order in which today's helm reads them (§3.1).
    """
    opts = options or LoadOptions()
    moos, diags = load_file(path, defines, LoadOptions(opts.unknown_macros, opts.expand, "moos", opts.include_paths))
    if not isinstance(moos, MoosFile):
        return None, diags
    bhvs: list[BehaviorFile] = []
    helm = moos.block("pHelmIvP")
    by_name = {p.value: p for p in helm.get("behaviors")} if helm else {}
    for name in sorted(by_name):
        target = name if os.path.isabs(name) else os.path.join(os.path.dirname(path), name)
        if not os.path.isfile(target):
            param = by_name[name]
            if "$(" in name or "%(" in name:
                diags.append(
                    P017(
                        f"behavior file name {name} contains a macro that was not defined",
                        param.value_span,
                        hint="pass the macro with -D NAME=VALUE to load the generated behavior file",
                        severity=Severity.WARNING,
                    )
                )
            else:
                diags.append(
                    P017(
                        f"behavior file {name} not found (looked for {target})",
                        param.value_span,
                        hint="generate it first (nsplug) or fix the name; the helm reports `Could not find File`",
                    )
                )
            continue
        bhv, bdiags = load_file(target, defines, LoadOptions(opts.unknown_macros, opts.expand, "bhv", opts.include_paths))
        diags.extend(bdiags)
        if isinstance(bhv, BehaviorFile):
            bhvs.append(bhv)
    return Mission(moos=moos, behavior_files=tuple(bhvs)), diags
