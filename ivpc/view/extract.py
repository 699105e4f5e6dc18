"""From logs to what the page shows: tracks, helm scope, functions, geometry, events, variables.

Everything comes from the logs' rows (plus, when given, the mission's behavior files for the
conditions); nothing is guessed. What a log lacks is absent from the result and the page says so:
a log without IVPHELM_SUMMARY has no helm scope, one without BHV_IPF no objective functions.

* A community is one log (`read_alog`); its name is the one ivpc wrote in the header, else the
  vehicle name of its own NODE_REPORT_LOCAL, else the MOOSDB's source name `MOOSDB_<name>`, else
  the file's name. Logs are aligned on their LOGSTART: time 0 of the view is the earliest one.
* A vehicle's track is its own NAV_X/NAV_Y (with NAV_HEADING, NAV_SPEED, NAV_DEPTH as last posted
  up to 10 ms after the NAV_X post, the same simulator or sensor cycle), else its own
  NODE_REPORT_LOCAL, else the NODE_REPORTs that another community (a shoreside) received.
* The helm scope replays the journaled IVPHELM_SUMMARY (only changed fields are posted, the first
  summary is complete): per iteration the modes, the decision, and each behavior's state.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from ivpc.ir.values import helm_split_quoted
from ivpc.view.alog import AlogFile, LogProblem, Series
from ivpc.view.shapes import KINDS, Shape, parse_view

Floats = npt.NDArray[np.float64]

# How long after a NAV_X post the other NAV_* of the same cycle may be stamped.
NAV_CYCLE = 0.01
# A variable whose value changes more often than this (per minute of log, and at least 100 times)
# is telemetry (a range, a closing speed), not events.
MAX_EVENT_CHANGES_PER_MINUTE = 6.0
# Apps whose posts are pokes (a person, or ivpc run's scripted pokes).
POKE_APPS = frozenset({"uPokeDB", "pMarineViewer", "uMACView", "uTermCommand", "iRemote", "uFldPokeDB"})
# The helm's own bookkeeping: telemetry, not flags.
HELM_BOOKKEEPING = re.compile(
    r"^(IVPHELM_.*|DESIRED_.*|BHV_IPF|VIEW_.*|PWT_.*|STATE_.*|LOOP_CPU|CREATE_CPU|HELM_IPF_COUNT|PLOGGER_CMD|"
    r"MODE|BHV_WARNING|BHV_ERROR|BHV_EVENT|HELM_MAP_CLEAR|.*_STATUS|APPCAST.*|.*_ITER_GAP|.*_ITER_LEN)$")
WARNING_VARS = re.compile(r"^(BHV_WARNING|BHV_ERROR|.*_WARNING|.*_ERROR|RUN_WARNING|IVPHELM_WARNING)$")
QUIET_VARS = re.compile(r"^(NAV_.*|DB_.*|APPCAST.*|.*_STATUS|NODE_REPORT.*|DESIRED_.*|MOOS_DEBUG|PROC_WATCH_.*)$")


@dataclass
class Track:
    """One vehicle's positions; `source` says where they come from."""

    source: str
    t: Floats
    x: Floats
    y: Floats
    heading: Floats
    speed: Floats
    depth: Floats


@dataclass
class HelmIteration:
    t: float
    iteration: int
    modes: str
    decision: dict[str, float]
    states: dict[str, tuple[str, float | None]]  # behavior -> (state, pwt when active)


@dataclass
class ConditionCheck:
    text: str
    holds: bool
    values: dict[str, str | None]


@dataclass
class StateChange:
    t: float
    iteration: int
    state: str  # idle | running | active | completed | gone
    pwt: float | None
    conditions: list[ConditionCheck] | None = None


@dataclass
class IpfRecord:
    t: float
    iteration: int
    functions: list[tuple[str, str]]  # (behavior, function string)


@dataclass
class Event:
    t: float
    community: str
    kind: str  # mode | helm | all-stop | behavior | flag | warning | poke | post | init
    text: str
    var: str = ""


@dataclass
class Community:
    name: str
    log: AlogFile
    offset: float
    track: Track | None = None
    domain: list[tuple[str, float, float, int]] = field(default_factory=list)
    iterations: list[HelmIteration] = field(default_factory=list)
    behaviors: dict[str, list[StateChange]] = field(default_factory=dict)
    behavior_types: dict[str, str] = field(default_factory=dict)
    modes: list[tuple[float, str]] = field(default_factory=list)
    helm_state: list[tuple[float, str]] = field(default_factory=list)
    allstop: list[tuple[float, str]] = field(default_factory=list)
    engaged: list[tuple[float, str]] = field(default_factory=list)
    ipf: list[IpfRecord] = field(default_factory=list)
    ipf_stride: int = 1
    ipf_seen: int = 0
    shapes: list[tuple[float, Shape]] = field(default_factory=list)
    events: list[Event] = field(default_factory=list)
    conditions_from: str = ""


def community_name(log: AlogFile) -> str:
    named = log.header.get("COMMUNITIES", "").split()
    if len(named) == 1:
        return named[0]
    report = log.get("NODE_REPORT_LOCAL")
    if report is not None and len(report):
        name = report_fields(report.text(0)).get("NAME")
        if name:
            return name
    for source in log.sources:
        if source.startswith("MOOSDB_"):
            return source[len("MOOSDB_"):]
    stem = os.path.basename(log.path).split(".")[0]
    return stem or log.path


def report_fields(text: str) -> dict[str, str]:
    out: dict[str, str] = {}
    for part in text.split(","):
        key, eq, value = part.partition("=")
        if eq:
            out[key.strip().upper()] = value.strip()
    return out


def _arrays(series: Series) -> tuple[Floats, Floats]:
    t = np.frombuffer(series.times, dtype=np.float64) if len(series) else np.zeros(0)
    assert series.numbers is not None
    v = np.frombuffer(series.numbers, dtype=np.float64) if len(series) else np.zeros(0)
    order = np.argsort(t, kind="stable")
    if len(t) > 1 and not np.all(order[:-1] < order[1:]):
        return t[order], v[order]
    return t, v


def _sampled(series: Series | None, at: Floats, slack: float = NAV_CYCLE) -> Floats:
    """The value last posted at or before each time (+slack); NaN before the first post."""
    if series is None or not series.numeric or not len(series):
        return np.full(len(at), np.nan)
    t, v = _arrays(series)
    index = np.searchsorted(t, at + slack, side="right") - 1
    out = np.where(index >= 0, v[np.clip(index, 0, None)], np.nan)
    return out.astype(np.float64)


def nav_track(log: AlogFile, offset: float) -> Track | None:
    nx, ny = log.get("NAV_X"), log.get("NAV_Y")
    if nx is None or ny is None or not nx.numeric or not ny.numeric or not len(nx) or not len(ny):
        return None
    t, x = _arrays(nx)
    y = _sampled(ny, t)
    keep = ~np.isnan(y)
    t, x, y = t[keep], x[keep], y[keep]
    if not len(t):
        return None
    return Track(source="NAV_X, NAV_Y", t=t + offset, x=x, y=y, heading=_sampled(log.get("NAV_HEADING"), t),
                 speed=_sampled(log.get("NAV_SPEED"), t), depth=_sampled(log.get("NAV_DEPTH"), t))


def report_tracks(log: AlogFile, offset: float, var: str) -> dict[str, Track]:
    """Tracks of every vehicle named in `var` (NODE_REPORT or NODE_REPORT_LOCAL) posts."""
    series = log.get(var)
    if series is None or series.numeric:
        return {}
    rows: dict[str, list[tuple[float, float, float, float, float, float]]] = {}
    for i in range(len(series)):
        fields = report_fields(series.text(i))
        name = fields.get("NAME")
        try:
            x, y = float(fields["X"]), float(fields["Y"])
        except (KeyError, ValueError):
            continue
        if not name:
            continue
        rows.setdefault(name.lower(), []).append((
            series.times[i], x, y, _field_float(fields, "HDG", "HEADING"), _field_float(fields, "SPD", "SPEED"),
            _field_float(fields, "DEPTH", "DEP")))
    tracks: dict[str, Track] = {}
    for name, samples in rows.items():
        samples.sort(key=lambda r: r[0])
        a = np.array(samples, dtype=np.float64)
        tracks[name] = Track(source=f"{var} ({os.path.basename(log.path)})", t=a[:, 0] + offset, x=a[:, 1],
                             y=a[:, 2], heading=a[:, 3], speed=a[:, 4], depth=a[:, 5])
    return tracks


def _field_float(fields: dict[str, str], *keys: str) -> float:
    for key in keys:
        if key in fields:
            try:
                return float(fields[key])
            except ValueError:
                return math.nan
    return math.nan


# ---------------------------------------------------------------------------------------------
# The helm


def parse_domain(text: str) -> list[tuple[str, float, float, int]]:
    """IVPHELM_DOMAIN `speed,0,4,21:course,0,359,360`."""
    out: list[tuple[str, float, float, int]] = []
    for part in text.split(":"):
        fields = part.split(",")
        if len(fields) == 4:
            try:
                out.append((fields[0].strip(), float(fields[1]), float(fields[2]), int(float(fields[3]))))
            except ValueError:
                continue
    return out


def _behavior_list(text: str, active: bool) -> dict[str, tuple[str, float | None]]:
    out: dict[str, tuple[str, float | None]] = {}
    if not text or text == "none":
        return out
    for entry in text.split(":"):
        parts = entry.split("$")
        if not parts[0]:
            continue
        pwt: float | None = None
        if active and len(parts) > 2:
            try:
                pwt = float(parts[2])
            except ValueError:
                pwt = None
        out[parts[0]] = ("", pwt)
    return out


_LISTS = (("active_bhvs", "active"), ("running_bhvs", "running"), ("idle_bhvs", "idle"),
          ("disabled_bhvs", "disabled"), ("completed_bhvs", "completed"))


def summary_fields(text: str) -> list[tuple[str, str]]:
    """`key=value` fields split on commas outside double quotes (`ivpdomain="a,0,1,2:..."`)."""
    out: list[tuple[str, str]] = []
    for part in text.split(",") if '"' not in text else helm_split_quoted(text, ","):
        key, eq, value = part.partition("=")
        if eq:
            out.append((key.strip(), value.strip().strip('"')))
    return out


def helm_iterations(series: Series, offset: float) -> list[HelmIteration]:
    """Replay the journaled IVPHELM_SUMMARY posts into one full record per helm iteration."""
    current: dict[str, str] = {}
    decision: dict[str, float] = {}
    out: list[HelmIteration] = []
    for i in range(len(series)):
        for key, value in summary_fields(series.text(i)):
            if key == "var":
                name, _, number = value.partition(":")
                try:
                    decision[name] = float(number)
                except ValueError:
                    decision[name] = math.nan
            else:
                current[key] = value
        try:
            iteration = int(current.get("iter", "-1"))
        except ValueError:
            iteration = -1
        states: dict[str, tuple[str, float | None]] = {}
        for key, state in _LISTS:
            if key in current:
                for name, (_, pwt) in _behavior_list(current[key], state == "active").items():
                    states[name] = (state, pwt)
        out.append(HelmIteration(t=series.times[i] + offset, iteration=iteration, modes=current.get("modes", ""),
                                 decision=dict(decision), states=states))
    out.sort(key=lambda r: r.t)
    return out


def state_changes(iterations: Sequence[HelmIteration]) -> dict[str, list[StateChange]]:
    changes: dict[str, list[StateChange]] = {}
    last: dict[str, tuple[str, float | None]] = {}
    for record in iterations:
        for name, now in record.states.items():
            if last.get(name) != now:
                changes.setdefault(name, []).append(StateChange(record.t, record.iteration, now[0], now[1]))
                last[name] = now
        for name in list(last):
            if name not in record.states and last[name][0] != "gone":
                changes[name].append(StateChange(record.t, record.iteration, "gone", None))
                last[name] = ("gone", None)
    return changes


def mode_label(modes: str) -> str:
    """`MODE@ACTIVE:LOITERING` -> `ACTIVE:LOITERING`; several mode variables (`#`-separated in
    the summary) joined by ` / `."""
    if not modes or modes == "none":
        return ""
    parts = [p.partition("@")[2] or p for p in modes.split("#") if p]
    return " / ".join(parts)


def changes_of(series: Series | None, offset: float) -> list[tuple[float, str]]:
    if series is None:
        return []
    out: list[tuple[float, str]] = []
    previous: str | None = None
    for i in sorted(range(len(series)), key=lambda k: series.times[k]):
        value = series.text(i)
        if value != previous:
            out.append((series.times[i] + offset, value))
            previous = value
    return out


# ---------------------------------------------------------------------------------------------
# Objective functions


def ipf_records(community_log: AlogFile, offset: float) -> list[IpfRecord]:
    """Reassemble the kept BHV_IPF packets (`P,<bhv>^<iter>,<total>,<n>,<chunk>`) per iteration."""
    parts: dict[str, dict[int, str]] = {}
    totals: dict[str, int] = {}
    first_time: dict[str, float] = {}
    for time, _, packet in community_log.ipf.packets:
        fields = packet.split(",", 4)
        if len(fields) < 5:
            continue
        ident = fields[1]
        try:
            total, number = int(fields[2]), int(fields[3])
        except ValueError:
            continue
        parts.setdefault(ident, {})[number] = fields[4]
        totals[ident] = total
        first_time.setdefault(ident, time)
    by_iteration: dict[int, IpfRecord] = {}
    for ident, chunks in parts.items():
        if len(chunks) != totals[ident]:
            continue  # a packet is missing: the function cannot be read
        behavior, _, digits = ident.rpartition("^")
        iteration = int(digits)
        text = "".join(chunks[k] for k in sorted(chunks))
        record = by_iteration.get(iteration)
        if record is None:
            record = by_iteration[iteration] = IpfRecord(first_time[ident] + offset, iteration, [])
        record.functions.append((behavior, text))
    return sorted(by_iteration.values(), key=lambda r: r.t)


# ---------------------------------------------------------------------------------------------
# Geometry and events


def view_shapes(log: AlogFile, offset: float) -> list[tuple[float, Shape]]:
    """Every VIEW_* post that changes the picture (a repeat of the same object is dropped)."""
    posts: list[tuple[float, Shape]] = []
    for var in KINDS:
        series = log.get(var)
        if series is None:
            continue
        last: dict[str, str] = {}
        for i in range(len(series)):
            text = series.text(i)
            shape = parse_view(var, text)
            if shape is None:
                continue
            key = shape.kind + "\0" + shape.label
            if last.get(key) == text:
                continue
            last[key] = text
            posts.append((series.times[i] + offset, shape))
    posts.sort(key=lambda p: p[0])
    return posts


def _app(source: str) -> str:
    return source.split(":", 1)[0].split("@", 1)[0]


def log_events(c: Community, log: AlogFile) -> list[Event]:
    """Mode changes, helm state and all-stop changes, behavior state changes, life events,
    warnings, pokes, helm flags and other rarely changing posts."""
    events: list[Event] = []
    name = c.name
    off = c.offset
    most = max(100.0, MAX_EVENT_CHANGES_PER_MINUTE * (log.last_time - log.first_time) / 60.0)
    for t, mode in c.modes:
        events.append(Event(t, name, "mode", f"mode {mode or '(none)'}", "MODE"))
    for t, value in c.helm_state:
        events.append(Event(t, name, "helm", f"helm {value}", "IVPHELM_STATE"))
    for t, value in c.engaged:
        events.append(Event(t, name, "helm", f"helm {value}", "IVPHELM_ENGAGED"))
    for t, value in c.allstop:
        events.append(Event(t, name, "all-stop", f"all-stop: {value}", "IVPHELM_ALLSTOP"))
    for behavior, changes in c.behaviors.items():
        for change in changes:
            events.append(Event(change.t, name, "behavior", f"{behavior} {change.state}"))
    for var, series in log.series.items():
        if var in ("IVPHELM_SUMMARY", "IVPHELM_STATE", "IVPHELM_ALLSTOP", "IVPHELM_ENGAGED", "MODE") or var in KINDS:
            continue
        if var == "IVPHELM_LIFE_EVENT":
            for i in range(len(series)):
                f = report_fields(series.text(i))
                what = f"{f.get('BNAME', '?')} {f.get('EVENT', '?')}" + (f" ({f['SEED']})" if f.get("SEED") else "")
                events.append(Event(series.times[i] + off, name, "behavior", what, var))
            continue
        warning = bool(WARNING_VARS.match(var))
        quiet = bool(QUIET_VARS.match(var))
        if quiet and not warning:
            continue
        previous: str | None = None
        found: list[Event] = []
        for i in range(len(series)):
            value = series.text(i)
            source = log.sources[series.sources[i]]
            app = _app(source)
            if app in POKE_APPS:
                kind = "poke"
            elif warning:
                kind = "warning"
            elif source.endswith(":HELM_VAR_INIT"):
                kind = "init"
            elif value == previous:
                continue
            elif app == "pHelmIvP" and not HELM_BOOKKEEPING.match(var):
                kind = "flag"
            elif app == "pHelmIvP":
                continue
            else:
                kind = "post"
            previous = value
            found.append(Event(series.times[i] + off, name, kind, f"{var} = {value}", var))
        if sum(1 for e in found if e.kind in ("flag", "post")) > most:
            found = [e for e in found if e.kind not in ("flag", "post")]
        events.extend(found)
    events.sort(key=lambda e: e.t)
    return events


# ---------------------------------------------------------------------------------------------
# Conditions from the mission's behavior files


# (behavior, log time, the mode variables' values of that iteration) -> the checks, or None
Evaluator = Callable[[str, float, dict[str, str]], list[ConditionCheck] | None]


def mode_values(modes: str) -> dict[str, str]:
    """`MODE@ACTIVE:LOITERING#OTHER@X` -> {MODE: ACTIVE:LOITERING, OTHER: X}: what the helm's
    mode variables held in that iteration (the helm sets them before it checks conditions)."""
    out: dict[str, str] = {}
    if modes and modes != "none":
        for part in modes.split("#"):
            var, at, value = part.partition("@")
            if at:
                out[var] = value
    return out


def attach_conditions(c: Community, evaluate: Evaluator) -> None:
    modes_at = {r.iteration: r.modes for r in c.iterations}
    for behavior, changes in c.behaviors.items():
        for change in changes:
            change.conditions = evaluate(behavior, change.t - c.offset, mode_values(modes_at.get(change.iteration, "")))


def values_before(log: AlogFile, names: Iterable[str], t: float) -> dict[str, str | float]:
    """The value of each variable last posted strictly before `t` (log time): what the helm's
    info buffer held at the start of the iteration stamped `t`."""
    out: dict[str, str | float] = {}
    for name in names:
        series = log.get(name)
        if series is None or not len(series):
            continue
        times = np.frombuffer(series.times, dtype=np.float64)
        index = int(np.searchsorted(times, t, side="left")) - 1
        if index >= 0:
            out[name] = series.value(index)
    return out


# ---------------------------------------------------------------------------------------------
# Ranges between vehicles


@dataclass
class Encounter:
    a: str
    b: str
    t: Floats
    range: Floats
    cpa_t: float
    cpa_range: float
    cpa_a: tuple[float, float]
    cpa_b: tuple[float, float]


def _held(track: Track, at: Floats) -> tuple[Floats, Floats]:
    index = np.clip(np.searchsorted(track.t, at, side="right") - 1, 0, None)
    return track.x[index], track.y[index]


def encounter(a_name: str, a: Track, b_name: str, b: Track) -> Encounter | None:
    """Range between two vehicles at every sample time of either (each at its last sample),
    over the time both have positions; the closest point of approach is its minimum."""
    start = max(a.t[0], b.t[0])
    end = min(a.t[-1], b.t[-1])
    if end < start:
        return None
    at = np.union1d(a.t[(a.t >= start) & (a.t <= end)], b.t[(b.t >= start) & (b.t <= end)])
    ax, ay = _held(a, at)
    bx, by = _held(b, at)
    rng = np.hypot(ax - bx, ay - by)
    k = int(np.argmin(rng))
    return Encounter(a_name, b_name, at, rng, float(at[k]), float(rng[k]), (float(ax[k]), float(ay[k])),
                     (float(bx[k]), float(by[k])))


def problems_of(logs: Iterable[AlogFile]) -> list[LogProblem]:
    return [p for log in logs for p in log.problems]
