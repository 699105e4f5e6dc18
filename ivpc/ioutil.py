"""File output helpers: every file ivpc writes is written atomically (temp file + rename).

`write_atomic` writes a whole file at once; `AtomicFile` streams a file as a run goes (a
temporary name in the same directory, renamed onto the real name by `commit`, removed by
`discard`), so readers only ever see the old file or the whole new one.
"""

from __future__ import annotations

import os
import tempfile
from typing import IO

# Streamed files are written through a buffer of this many bytes.
STREAM_BUFFER = 1 << 20


def _final_mode(path: str, mode: int | None) -> int:
    if mode is not None:
        return mode
    if os.path.exists(path):
        return os.stat(path).st_mode & 0o7777
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


class AtomicFile:
    """A text file written in pieces under a temporary name beside `path`; `commit()` makes it
    `path` (flushed and synced first), `discard()` removes it. Use as a context manager to
    discard on an exception."""

    def __init__(self, path: str, *, mode: int | None = None) -> None:
        self.path = path
        self._mode = mode
        directory = os.path.dirname(os.path.abspath(path))
        fd, self._tmp = tempfile.mkstemp(prefix=".ivpc-", suffix=".tmp", dir=directory)
        self._file: IO[str] | None = os.fdopen(fd, "w", encoding="utf-8", newline="", buffering=STREAM_BUFFER)
        self.write = self._file.write

    def commit(self) -> None:
        file = self._file
        if file is None:
            return
        self._file = None
        try:
            file.flush()
            os.fsync(file.fileno())
            file.close()
            os.chmod(self._tmp, _final_mode(self.path, self._mode))
            os.replace(self._tmp, self.path)
        except BaseException:
            self._remove()
            raise

    def discard(self) -> None:
        file, self._file = self._file, None
        if file is not None:
            try:
                file.close()
            except OSError:
                pass
            self._remove()

    def _remove(self) -> None:
        try:
            os.unlink(self._tmp)
        except OSError:
            pass

    def __enter__(self) -> AtomicFile:
        return self

    def __exit__(self, kind: object, value: object, traceback: object) -> None:
        if kind is not None:
            self.discard()


def write_atomic(path: str, data: bytes | str, *, mode: int | None = None) -> None:
    """Write `data` to `path` so that readers see either the old file or the whole new one."""
    payload = data.encode("utf-8") if isinstance(data, str) else data
    directory = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix=".ivpc-", suffix=".tmp", dir=directory)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(payload)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, _final_mode(path, mode))
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
