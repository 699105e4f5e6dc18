"""Stem + patch missions: a `.xmoos` / `.xbhv` patch applied to a stem `.moos` / `.bhv`, as today's
nspatch does it (moos-ivp `ivp/src/app_nspatch/`, read for facts; this is our own code).

A test suite keeps one stem mission and many small patch files, one per case. A patch file holds:

* whole blocks (`ProcessConfig = APP { ... }` in a `.xmoos`, `Behavior = TYPE { ... }` in a `.xbhv`):
  each replaces the stem's block of that name (a behavior is named by its type and its `name =`
  line, case-blind), or is appended when the stem has none;
* `APP::param = value` lines (`BHV_Waypoint@waypt_survey::speed = 3` in a `.xbhv`): each replaces
  every `param =` line of that block (keeping its indentation), or is appended to it; in the
  ANTLER block a `Run = X @ ...` line matches the stem's Run line of the same program;
* top-level `param = value` lines: each replaces the stem's top-level line of that name, or is
  appended; in a `.xbhv` an `initialize VAR = value` line replaces the stem's initialisation of VAR
  (or is added), and `set MODE = ...` blocks replace all the stem's mode declarations.

Differences from nspatch, on purpose: the output keeps the stem's layout (comments, blank lines and
the blocks' order; nspatch rewrites `config`/`block` in top-level comments and moves the mode
declarations) and patch lines are applied in the patch's order. The grades of a mission are the
same either way.
"""

from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ["Patch", "apply_patch", "read_patch"]


def _key(line: str) -> str:
    """The parameter a `param = value` line sets (before `=`, blanks removed, case-blind)."""
    return "".join(line.split("=", 1)[0].split()).lower()


def _run_key(line: str) -> str:
    """ANTLER lines match on what comes before `@` (`Run = pHelmIvP`)."""
    return "".join(line.split("@", 1)[0].split()).lower()


@dataclass
class Patch:
    """A parsed patch file: its blocks (by header name), its `X::line` patch lines, its top-level
    lines, and (`.xbhv`) its initialize lines and mode declarations."""

    kind: str  # "moos" or "bhv"
    blocks: list[tuple[str, list[str]]] = field(default_factory=list)
    lines: list[tuple[str, str]] = field(default_factory=list)  # (block name, line)
    top: list[str] = field(default_factory=list)
    inits: list[str] = field(default_factory=list)
    modes: list[str] = field(default_factory=list)


def _header(kind: str, stripped: str) -> str | None:
    """The block a header line opens (`ProcessConfig = X` / `Behavior = X`), or None."""
    word = "processconfig" if kind == "moos" else "behavior"
    low = stripped.lower()
    if low.startswith(word) and "=" in stripped and _key(stripped) == word:
        return stripped.split("=", 1)[1].strip()
    return None


def read_patch(text: str, kind: str) -> Patch:
    """Parse a `.xmoos` (kind `moos`) or `.xbhv` (kind `bhv`) file."""
    patch = Patch(kind)
    block: list[str] | None = None
    name = ""
    in_modes = False
    for raw in text.splitlines():
        stripped = raw.strip()
        if in_modes:
            patch.modes.append(raw)
            if stripped.startswith("}"):
                in_modes = False
            continue
        if block is not None:
            if stripped == "}":
                patch.blocks.append((_block_name(kind, name, block), block))
                block = None
            else:
                block.append(raw)
            continue
        opened = _header(kind, stripped)
        if opened is not None:
            block, name = [], opened
            continue
        if "::" in stripped:
            target, _, line = stripped.partition("::")
            patch.lines.append((target.strip(), line.strip()))
            continue
        if kind == "bhv" and stripped.lower().startswith("initialize"):
            patch.inits.append(stripped)
            continue
        if kind == "bhv" and stripped.lower().startswith("set") and "MODE" in stripped:
            patch.modes.append(raw)
            in_modes = "}" not in stripped
            continue
        if stripped and not stripped.startswith("//"):
            patch.top.append(raw)
    if block is not None:  # an unclosed block still counts (nspatch keeps its lines)
        patch.blocks.append((_block_name(kind, name, block), block))
    return patch


def _block_name(kind: str, header: str, lines: list[str]) -> str:
    """A block's identity: the app name, or for a behavior `TYPE@name` (name case-blind)."""
    if kind == "moos":
        return header
    for line in lines:
        if _key(line) == "name":
            return f"{header}@{line.split('=', 1)[1].strip().lower()}"
    return header


@dataclass
class _Stem:
    """The stem file as a list of items: top-level lines and blocks (header, body lines)."""

    kind: str
    items: list[str | tuple[str, str, list[str]]]  # line, or (name, header line, body incl. "{")

    def block(self, name: str) -> list[str] | None:
        for item in self.items:
            if isinstance(item, tuple) and item[0].lower() == name.lower():
                return item[2]
        return None


def _read_stem(text: str, kind: str) -> _Stem:
    items: list[str | tuple[str, str, list[str]]] = []
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        raw = lines[i]
        opened = _header(kind, raw.strip())
        if opened is None:
            items.append(raw)
            i += 1
            continue
        body: list[str] = []
        i += 1
        while i < len(lines) and lines[i].strip() != "}":
            body.append(lines[i])
            i += 1
        i += 1  # the closing brace
        items.append((_block_name(kind, opened, body), raw, body))
    return _Stem(kind, items)


def _indent(line: str) -> str:
    return line[: len(line) - len(line.lstrip(" "))]


def _apply_line(lines: list[str], line: str, antler: bool) -> None:
    """Replace every line setting the same parameter (keeping its indentation), else append."""
    key = _run_key if antler else _key
    wanted = key(line)
    applied = False
    for index, old in enumerate(lines):
        if old.strip() not in ("{", "}") and key(old.strip()) == wanted:
            lines[index] = _indent(old) + line
            applied = True
    if not applied:
        indent = next((_indent(old) for old in lines if old.strip() not in ("", "{", "}")), "  ")
        lines.append(indent + line)


def apply_patch(stem_text: str, patches: list[Patch]) -> str:
    """The stem with every patch applied in turn (see the module docstring)."""
    if not patches:
        return stem_text
    kind = patches[0].kind
    stem = _read_stem(stem_text, kind)
    for patch in patches:
        if patch.inits:
            _apply_inits(stem, patch.inits)
        if patch.modes:
            _apply_modes(stem, patch.modes)
        for name, body in patch.blocks:
            existing = stem.block(name)
            block = ["{", *[b for b in body if b.strip() != "{"]]
            if existing is None:
                header = "ProcessConfig" if kind == "moos" else "Behavior"
                stem.items += ["", (name, f"{header} = {name.split('@', 1)[0]}", block)]
            else:
                existing[:] = block
        for line in patch.top:
            _apply_top(stem, line.strip())
        for target, line in patch.lines:
            found = stem.block(target)
            if found is None:
                header = "ProcessConfig" if kind == "moos" else "Behavior"
                found = ["{"]
                stem.items += ["", (target, f"{header} = {target.split('@', 1)[0]}", found)]
            _apply_line(found, line, antler=kind == "moos" and target.upper() == "ANTLER")
    out: list[str] = []
    for item in stem.items:
        if isinstance(item, str):
            out.append(item)
        else:
            out += [item[1], *item[2], "}"]
    return "\n".join(out) + "\n"


def _apply_top(stem: _Stem, line: str) -> None:
    wanted = _key(line)
    for index, item in enumerate(stem.items):
        if isinstance(item, str) and item.strip() and not item.strip().startswith("//") and _key(item) == wanted:
            stem.items[index] = _indent(item) + line
            return
    # a new top-level line goes before the first block (where global settings live)
    first = next((i for i, item in enumerate(stem.items) if isinstance(item, tuple)), len(stem.items))
    stem.items.insert(first, line)


def _apply_inits(stem: _Stem, inits: list[str]) -> None:
    def var(line: str) -> str:
        text = line.strip()
        if text.lower().startswith("initialize"):
            text = text[len("initialize"):]
        return _key(text)

    for init in inits:
        wanted = var(init)
        for index, item in enumerate(stem.items):
            if isinstance(item, str) and item.strip().lower().startswith("initialize") and var(item) == wanted:
                stem.items[index] = init
                break
        else:
            stem.items.insert(0, init)


def _apply_modes(stem: _Stem, modes: list[str]) -> None:
    """Remove the stem's `set MODE` declarations and put the patch's where the first one was."""
    kept: list[str | tuple[str, str, list[str]]] = []
    at: int | None = None
    in_modes = False
    for item in stem.items:
        if isinstance(item, str):
            stripped = item.strip()
            if in_modes:
                in_modes = not stripped.startswith("}")
                continue
            if stripped.lower().startswith("set") and "MODE" in stripped:
                at = len(kept) if at is None else at
                in_modes = "}" not in stripped
                continue
        kept.append(item)
    at = len(kept) if at is None else at
    kept[at:at] = list(modes)
    stem.items = kept
