"""Which files `ivpc check PATH` checks.

A file named on the command line is always checked. A folder is searched recursively for `.moos`
and `.bhv` files (hidden folders skipped), and then two kinds of files are left out because they
are checked through another file:
- include fragments: a file that another found file pulls in with `#include` (plug files);
- generated files: `targ_*` outputs of a launch script when their `meta_*` template is there too.
A `.bhv` file named by a `.moos` file's pHelmIvP `behaviors = ...` line is checked together with
that `.moos` (the engine does that) and is not a separate target either.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

from ivpc import sources

_INCLUDE = re.compile(r"^\s*#include\s+(?:\"([^\"]+)\"|(\S+))")
_BEHAVIORS = re.compile(r"^\s*behaviors\s*=\s*(\S+)", re.IGNORECASE)
MISSION_SUFFIXES = (".moos", ".bhv")


def _read(path: Path) -> str:
    try:
        return sources.read_text(str(path))
    except OSError:
        return ""


def include_arguments(path: Path) -> list[str]:
    """The file names of the `#include` lines of `path`, as written (macros left as written)."""
    names = []
    for line in _read(path).split("\n"):
        m = _INCLUDE.match(line.replace("\t", " "))
        if m:
            names.append(m.group(1) or m.group(2))
    return names


def included_names(path: Path) -> set[str]:
    """Base names of the files `path` #includes (tags and macros left as written)."""
    return {os.path.basename(name) for name in include_arguments(path)}


def behavior_files_of(moos: Path) -> set[str]:
    """Base names of the .bhv files a .moos file's pHelmIvP block names."""
    names = set()
    for line in _read(moos).split("\n"):
        m = _BEHAVIORS.match(line.split("//", 1)[0])
        if m:
            names.add(os.path.basename(m.group(1)))
    return names


def _find(folder: Path) -> list[Path]:
    found = []
    for root, dirs, files in os.walk(folder):
        dirs[:] = sorted(d for d in dirs if not d.startswith(".") and d not in ("__pycache__", "node_modules"))
        found += [Path(root) / f for f in sorted(files) if f.endswith(MISSION_SUFFIXES)]
    return found


def collect_targets(paths: list[str]) -> list[Path]:
    targets: list[Path] = []
    for p in paths:
        path = Path(p)
        if not path.is_dir():
            targets.append(path)
            continue
        found = _find(path)
        by_dir: dict[Path, list[Path]] = {}
        for f in found:
            by_dir.setdefault(f.parent, []).append(f)
        skip: set[Path] = set()
        for folder, files in by_dir.items():
            names = {f.name for f in files}
            for f in files:
                for inc in included_names(f):
                    skip.add(folder / inc)
                if f.suffix == ".moos":
                    named = behavior_files_of(f)
                    skip |= {folder / b for b in named if b in names}
                    metas = [n for n in names if n.startswith("meta_") and n.endswith(".bhv")]
                    if len(metas) == 1 and any(b.startswith("targ_") and b not in names for b in named):
                        skip.add(folder / metas[0])  # the template the generated targ_*.bhv comes from
                if f.name.startswith("targ_"):
                    if any(n.startswith("meta_") and n.endswith(f.suffix) for n in names):
                        skip.add(f)
        targets += [f for f in found if f not in skip]
    unique: dict[str, Path] = {}
    for t in targets:
        unique.setdefault(os.path.abspath(t), t)
    return list(unique.values())
