"""Where mission text is read from: the file system, or the text an editor holds for a file.

A language server checks what is in the editor's buffers, saved or not. Inside
`with overlay({path: text, ...}):` every reader of mission text (the grammar's loader and nsplug
includes, the checker's suppression comments and target discovery, the fleet reader) sees `text`
for `path` instead of the file's bytes; every other path is read from disk as usual. The overlay
belongs to the current thread (a `ContextVar`), so a checker thread and a request thread each see
the texts they were given.

`stamp(path)` changes whenever what `read_bytes(path)` returns may have changed: caches key on it.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from contextvars import ContextVar
from types import MappingProxyType

_OVERLAY: ContextVar[Mapping[str, bytes]] = ContextVar("ivpc_source_overlay", default=MappingProxyType({}))


def _key(path: str) -> str:
    return os.path.normcase(os.path.abspath(path))


@contextmanager
def overlay(texts: Mapping[str, str]) -> Iterator[None]:
    """Read `texts[path]` for each path (any spelling of it) instead of the file, in this context."""
    token = _OVERLAY.set({**_OVERLAY.get(), **{_key(p): t.encode("utf-8") for p, t in texts.items()}})
    try:
        yield
    finally:
        _OVERLAY.reset(token)


def overlaid(path: str) -> bool:
    """Whether `path` is read from an overlay rather than from disk."""
    return _key(path) in _OVERLAY.get()


def read_bytes(path: str) -> bytes:
    """The bytes of `path`: its overlay text when it has one, else the file (OSError as `open`)."""
    _record(path)
    data = _OVERLAY.get().get(_key(path))
    if data is not None:
        return data
    with open(path, "rb") as f:
        return f.read()


def read_text(path: str, errors: str = "replace") -> str:
    """`read_bytes` decoded as UTF-8 (undecodable bytes handled by `errors`)."""
    return read_bytes(path).decode("utf-8", errors=errors)


def stamp(path: str) -> tuple[str, object]:
    """A value that changes when `read_bytes(path)` may change: the overlay text's digest, else the
    file's modification time and size (("missing", None) when it cannot be stat'ed)."""
    data = _OVERLAY.get().get(_key(path))
    if data is not None:
        return ("text", hashlib.blake2b(data, digest_size=16).hexdigest())
    try:
        st = os.stat(path)
    except (OSError, ValueError):
        return ("missing", None)
    return ("file", (st.st_mtime_ns, st.st_size))


_RECORDING: ContextVar[tuple[set[str], ...]] = ContextVar("ivpc_source_recording", default=())


@contextmanager
def recording() -> Iterator[set[str]]:
    """Collect the paths read through `read_bytes` in this context (nested recordings see the
    paths of their inner ones too), for a cache to know what its entry depends on."""
    paths: set[str] = set()
    token = _RECORDING.set((*_RECORDING.get(), paths))
    try:
        yield paths
    finally:
        _RECORDING.reset(token)


def _record(path: str) -> None:
    for paths in _RECORDING.get():
        paths.add(path)
