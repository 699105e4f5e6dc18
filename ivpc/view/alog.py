"""Reading `.alog` files for the view: ivpc's own and real pLogger logs, streamed.

The format (what pLogger writes, ivpc.runtime.alog's doc): `%%` header lines, among them
`%% LOGSTART <utc seconds>`, then one row per logged message `<time> <VAR> <source> <value>`
separated by runs of blanks: the time in seconds since LOGSTART (pLogger prints five decimals,
ivpc three; rows logged before pLogger started are negative), the source `app` or `app:aux`
(with `@community` when pLogger marks mail from another community, or in ivpc's merged
multi-community log), and the value as the rest of the line. pLogger's `DATATYPE MARKING ON`
prefixes values with `D:` / `S:`; a `.alog.gz` is read through gzip.

The view reads a log as it is, without the runtime: every row is routed to a `Series` per
variable while the file streams, numbers kept as doubles for as long as every value of the
variable is a number. BHV_IPF packets are kept for a subset of helm iterations only, chosen while
reading so that a four-hour log with functions does not fill the memory (`IpfKeeper`).

Nothing here raises for what a file contains: a cut last line, rows that do not parse and a
missing LOGSTART become `LogProblem`s; an unreadable file, or one with no row at all, is an
`AlogError` with a one-line reason.
"""

from __future__ import annotations

import gzip
import io
import os
from array import array
from dataclasses import dataclass, field

import numpy as np

# Raw BHV_IPF text kept per log while reading; past it the kept iterations thin out (every 2nd,
# 4th, ... iteration). The page then holds at most this much function text per community.
IPF_BUDGET_BYTES = 3_000_000


class AlogError(Exception):
    """A log the view cannot use at all; the message is one line: `path: what is wrong; what to do`."""


@dataclass(frozen=True)
class LogProblem:
    """Something the reader worked around; shown on the terminal and in the page."""

    path: str
    line: int
    message: str

    def __str__(self) -> str:
        return f"{self.path}:{self.line}:1: {self.message}"


class Series:
    """Every post of one variable in one log, in file order: times, source index, and values
    (doubles while all values are numbers, strings from the first one that is not)."""

    __slots__ = ("name", "times", "sources", "numbers", "texts")

    def __init__(self, name: str) -> None:
        self.name = name
        self.times = array("d")
        self.sources = array("I")
        self.numbers: array[float] | None = array("d")
        self.texts: list[str] | None = None

    def __len__(self) -> int:
        return len(self.times)

    @property
    def numeric(self) -> bool:
        return self.numbers is not None

    def add(self, time: float, source: int, value: str) -> None:
        self.times.append(time)
        self.sources.append(source)
        numbers = self.numbers
        if numbers is not None:
            try:
                numbers.append(float(value))
                return
            except ValueError:
                self.texts = [_number_text(v) for v in numbers]
                self.numbers = None
        assert self.texts is not None
        self.texts.append(value)

    def sort(self) -> None:
        """Put the posts in time order (pLogger writes mail in the order it arrives, which can be
        a few milliseconds out of time order); posts of equal time keep their file order."""
        if len(self.times) < 2:
            return
        times = np.frombuffer(self.times, dtype=np.float64)
        if bool(np.all(times[1:] >= times[:-1])):
            return
        order = np.argsort(times, kind="stable")
        self.times = array("d", times[order].tobytes())
        self.sources = array("I", np.frombuffer(self.sources, dtype=np.uint32)[order].tobytes())
        if self.numbers is not None:
            self.numbers = array("d", np.frombuffer(self.numbers, dtype=np.float64)[order].tobytes())
        if self.texts is not None:
            texts = self.texts
            self.texts = [texts[i] for i in order.tolist()]

    def text(self, index: int) -> str:
        if self.texts is not None:
            return self.texts[index]
        assert self.numbers is not None
        return _number_text(self.numbers[index])

    def value(self, index: int) -> str | float:
        if self.numbers is not None:
            return self.numbers[index]
        assert self.texts is not None
        return self.texts[index]


def _number_text(value: float) -> str:
    return str(int(value)) if value == int(value) and abs(value) < 1e15 else repr(value)


@dataclass
class IpfKeeper:
    """BHV_IPF packets kept for every `stride`-th helm iteration; the stride doubles whenever the
    kept text passes the budget (so the kept iterations stay evenly spread over the log)."""

    budget: int = IPF_BUDGET_BYTES
    stride: int = 1
    size: int = 0
    packets: list[tuple[float, int, str]] = field(default_factory=list)  # (time, iteration, packet)
    seen: int = 0

    def add(self, time: float, value: str) -> None:
        self.seen += 1
        iteration = _packet_iteration(value)
        if iteration is None or iteration % self.stride:
            return
        self.packets.append((time, iteration, value))
        self.size += len(value)
        while self.size > self.budget and len(self.packets) > 1:
            self.stride *= 2
            self.packets = [p for p in self.packets if p[1] % self.stride == 0]
            self.size = sum(len(p[2]) for p in self.packets)


def _packet_iteration(packet: str) -> int | None:
    """The helm iteration of a `P,<descriptor>^<iteration>,<total>,<n>,<chunk>` packet."""
    if not packet.startswith("P,"):
        return None
    end = packet.find(",", 2)
    ident = packet[2:end] if end > 0 else ""
    _, caret, number = ident.rpartition("^")
    return int(number) if caret and number.isdigit() else None


@dataclass
class AlogFile:
    """One log, read: its header facts and its rows by variable."""

    path: str
    logstart: float | None
    header: dict[str, str]
    series: dict[str, Series]
    sources: list[str]
    rows: int
    first_time: float
    last_time: float
    ipf: IpfKeeper
    problems: list[LogProblem]

    @property
    def generator(self) -> str:
        return self.header.get("GENERATED BY", "pLogger")

    def get(self, name: str) -> Series | None:
        return self.series.get(name)


def _open_text(path: str) -> io.TextIOBase:
    with open(path, "rb") as probe:
        magic = probe.read(2)
    if magic == b"\x1f\x8b":
        return io.TextIOWrapper(gzip.open(path, "rb"), encoding="utf-8", errors="replace", newline="")
    return open(path, encoding="utf-8", errors="replace", newline="")


def _header_fact(line: str, header: dict[str, str]) -> None:
    body = line.lstrip("%").strip()
    if not body or set(body) <= {"%"}:
        return
    if ":" in body:
        key, _, value = body.partition(":")
        header[key.strip().upper()] = value.strip()
        return
    parts = body.split(None, 1)
    header[parts[0].upper()] = parts[1].strip() if len(parts) > 1 else ""
    # pLogger writes `%% LOG FILE:  path` and `%% LOGSTART   12345.6` (no colon)


def read_alog(path: str, *, ipf_budget: int = IPF_BUDGET_BYTES) -> AlogFile:
    """Read one log. Raises AlogError for a file that cannot be read or holds no row."""
    if not os.path.isfile(path):
        raise AlogError(f"{path}: no such file")
    header: dict[str, str] = {}
    series: dict[str, Series] = {}
    sources: list[str] = []
    source_index: dict[str, int] = {}
    problems: list[LogProblem] = []
    ipf = IpfKeeper(budget=ipf_budget)
    rows = 0
    bad = 0
    first_bad = 0
    marked = False
    first_time = float("inf")
    last_time = float("-inf")
    line_no = 0
    truncated = False
    try:
        with _open_text(path) as handle:
            for raw in handle:
                line_no += 1
                if not raw.endswith(("\n", "\r")):
                    truncated = bool(raw.strip())
                    break
                if raw.startswith("%"):
                    if rows == 0:
                        _header_fact(raw, header)
                        if "DATATYPE MARKING" in raw.upper():
                            marked = True
                    continue
                parts = raw.split(None, 3)
                if len(parts) < 3:
                    if raw.strip():
                        bad += 1
                        first_bad = first_bad or line_no
                    continue
                try:
                    time = float(parts[0])
                except ValueError:
                    bad += 1
                    first_bad = first_bad or line_no
                    continue
                var = parts[1]
                value = parts[3].rstrip("\r\n") if len(parts) > 3 else ""
                if value.endswith(" "):
                    value = value[:-1]  # pLogger ends every value with one blank
                if marked and value[:2] in ("D:", "S:"):
                    value = value[2:]
                rows += 1
                if time < first_time:
                    first_time = time
                if time > last_time:
                    last_time = time
                if var == "BHV_IPF":
                    ipf.add(time, value)
                    continue
                src = parts[2]
                index = source_index.get(src)
                if index is None:
                    index = source_index[src] = len(sources)
                    sources.append(src)
                entry = series.get(var)
                if entry is None:
                    entry = series[var] = Series(var)
                entry.add(time, index, value)
    except (OSError, EOFError, gzip.BadGzipFile) as exc:
        if rows == 0:
            raise AlogError(f"{path}: cannot read the log: {getattr(exc, 'strerror', None) or exc}") from None
        problems.append(LogProblem(path, line_no, f"the file ends abruptly ({exc}); showing the {rows} rows read"))
    if rows == 0 and bad == 0:
        what = "is empty" if line_no == 0 else "has no log rows `<time> <VAR> <source> <value>`"
        raise AlogError(f"{path}: the file {what}: is it an .alog written by pLogger or ivpc run?")
    if bad > rows:
        raise AlogError(f"{path}:{first_bad}:1: this is not an alog: most lines are not "
                        "`<time> <VAR> <source> <value>` rows")
    if truncated:
        problems.append(LogProblem(path, line_no, "the log was cut short: its last line has no line end "
                                   "(pLogger stopped while writing?) and was left out"))
    if bad:
        problems.append(LogProblem(path, first_bad, f"{bad} line(s) are not log rows and were skipped"))
    for entry in series.values():
        entry.sort()
    logstart = _float(header.get("LOGSTART", ""))
    if logstart is None:
        problems.append(LogProblem(path, 1, "no `%% LOGSTART` line: times are taken as they are "
                                   "(several logs cannot be aligned on their start)"))
    return AlogFile(path=path, logstart=logstart, header=header, series=series, sources=sources, rows=rows,
                    first_time=first_time, last_time=last_time, ipf=ipf, problems=problems)


def _float(text: str) -> float | None:
    try:
        return float(text.split()[0]) if text.split() else None
    except ValueError:
        return None
