"""The page's data: typed columns and JSON, each deflated into a numbered blob.

The page carries its data as base64 text in `<script type="application/octet-stream">` tags;
the browser inflates a blob (DecompressionStream, zlib format) when a panel first needs it, so
first paint waits only for the map's blobs. A column descriptor is `[name, kind, bytes, scale]`:

* `d`: int32 deltas of `round(value * scale)` (times in ms, positions in cm): the page takes the
  running sum and divides by the scale; smooth tracks compress to about a byte a sample;
* `f4` / `f8`: float32 / float64 values (NaN where nothing was posted);
* `u1`: uint8 codes (a value's index in a table the JSON carries).
"""

from __future__ import annotations

import json
import zlib
from typing import Any

import numpy as np
import numpy.typing as npt

Column = tuple[str, str, npt.NDArray[Any], float]


class Blobs:
    """The blobs of a page; `early` are those the map's first paint needs (the page puts them
    before its script, the others after it, so the map is drawn while the rest still parses)."""

    def __init__(self) -> None:
        self.items: list[bytes] = []
        self.early: set[int] = set()

    def first_paint(self, descriptor: dict[str, object]) -> dict[str, object]:
        index = descriptor["b"]
        assert isinstance(index, int)
        self.early.add(index)
        return descriptor

    def add_json(self, value: object) -> dict[str, object]:
        text = json.dumps(value, separators=(",", ":"), allow_nan=False)
        self.items.append(zlib.compress(text.encode("utf-8"), 6))
        return {"b": len(self.items) - 1, "json": 1}

    def add_columns(self, columns: list[Column]) -> dict[str, object]:
        parts: list[bytes] = []
        described: list[list[object]] = []
        n = 0
        for name, kind, values, scale in columns:
            data = encode_column(kind, values, scale)
            parts.append(data)
            described.append([name, kind, len(data), scale])
            n = len(values)
        self.items.append(zlib.compress(b"".join(parts), 6))
        return {"b": len(self.items) - 1, "c": described, "n": n}

    @property
    def size(self) -> int:
        return sum(len(b) for b in self.items)


def encode_column(kind: str, values: npt.NDArray[Any], scale: float) -> bytes:
    if kind == "d":
        ints = np.round(np.asarray(values, dtype=np.float64) * scale).astype(np.int64)
        deltas = np.diff(ints, prepend=np.int64(0))
        if len(deltas) and (deltas.max() > 2**31 - 1 or deltas.min() < -(2**31)):
            raise ValueError("delta column out of int32 range")
        return deltas.astype("<i4").tobytes()
    if kind == "f4":
        return np.asarray(values, dtype="<f4").tobytes()
    if kind == "f8":
        return np.asarray(values, dtype="<f8").tobytes()
    if kind == "u1":
        return np.asarray(values, dtype=np.uint8).tobytes()
    if kind == "i4":
        return np.asarray(values, dtype="<i4").tobytes()
    raise ValueError(f"unknown column kind {kind}")


def finite(value: float | None, digits: int = 3) -> float | None:
    """A JSON-safe number (None for NaN/inf)."""
    if value is None or value != value or value in (float("inf"), float("-inf")):
        return None
    return round(value, digits)
