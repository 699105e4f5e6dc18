"""What `ivpc view` reads and the data it puts in the page.

Inputs (`resolve_inputs`): an ivpc run folder (its `summary.json` says which communities ran;
a one-community run is read from `run.alog`, a multi-community run from each community's
`<community>.alog`, the way a real mission leaves one log per community), a pLogger log folder
(every `.alog` in it, with the `._moos` / `._bhv` copies pLogger keeps beside them), or `.alog`
files (`.alog.gz` too). Several inputs are one run: one log per community, aligned on LOGSTART.

`build_run` reads the logs and extracts the communities (ivpc.view.extract); `run_data` encodes
one run for the page (ivpc.view.encode); ivpc.view.page writes the file.
"""

from __future__ import annotations

import glob
import json
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from ivpc.view import extract as ex
from ivpc.view.alog import IPF_BUDGET_BYTES, AlogError, AlogFile, LogProblem, read_alog
from ivpc.view.encode import Blobs, finite

# The summary.json versions this view reads (ivpc.runtime.outputs.SUMMARY_VERSION).
KNOWN_SUMMARY_VERSIONS = frozenset({1})
# Total samples of variable plots kept in one page; past it the largest series are thinned
# (min and max per time bucket, which is what a plot that wide can show).
VARIABLE_SAMPLES_BUDGET = 1_200_000
# Distinct values past which a text variable is drawn as post marks, not bands.
MAX_TEXT_VALUES = 300
# Points of a range plot between two vehicles (min/max per bucket past it).
RANGE_POINTS = 12_000
# A map level of detail stops once it has fewer points than this.
LOD_MIN_POINTS = 1_500
PALETTE = ("#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22")


class ViewInputError(Exception):
    """What the user gave cannot be viewed; one line: `path: what is wrong; what to do`."""


@dataclass
class Inputs:
    logs: list[str]
    missions: list[str] = field(default_factory=list)  # .moos / ._moos / .bhv / ._bhv files
    summary: dict[str, Any] | None = None
    label: str = ""


def _summary(folder: str) -> dict[str, Any] | None:
    path = os.path.join(folder, "summary.json")
    if not os.path.isfile(path):
        return None
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
    except (OSError, ValueError) as exc:
        raise ViewInputError(f"{path}: not a readable run summary ({exc}); run the mission again with ivpc run") from None
    if not isinstance(data, dict):
        raise ViewInputError(f"{path}: not a run summary; run the mission again with ivpc run")
    version = data.get("summary_version")
    if version not in KNOWN_SUMMARY_VERSIONS:
        known = ", ".join(str(v) for v in sorted(KNOWN_SUMMARY_VERSIONS))
        what = "has no summary_version" if version is None else f"has summary_version {version}"
        alone = os.path.join(folder, "run.alog")
        also = f", or view its log alone: ivpc view {alone}" if os.path.isfile(alone) else ""
        age = "a newer" if isinstance(version, int) and version > max(KNOWN_SUMMARY_VERSIONS) else "an older"
        raise ViewInputError(f"{folder}: this run folder was written by {age} ivpc (summary.json {what}; this ivpc "
                             f"reads version {known}): run the mission again with this ivpc's `ivpc run`{also}")
    return data


def _run_folder(folder: str, summary: dict[str, Any]) -> Inputs:
    vehicles = summary.get("vehicles")
    names = list(vehicles) if isinstance(vehicles, dict) else []
    if len(names) > 1:
        logs = [os.path.join(folder, f"{name}.alog") for name in names]
        missing = [p for p in logs if not os.path.isfile(p)]
        if missing:
            raise ViewInputError(f"{folder}: {os.path.basename(missing[0])} is missing (a run of {len(names)} "
                                 "communities keeps one log per community); run the mission again with ivpc run")
    else:
        logs = [os.path.join(folder, "run.alog")]
        if not os.path.isfile(logs[0]):
            raise ViewInputError(f"{folder}: no run.alog in this run folder (summary.json is there); "
                                 "run the mission again with ivpc run")
    return Inputs(logs=logs, summary=summary, label=os.path.basename(os.path.normpath(folder)))


def _beside(log: str) -> list[str]:
    """pLogger's copies of the mission (`*._moos`) and behavior files (`*._bhv`) in a log folder."""
    folder = os.path.dirname(os.path.abspath(log))
    return sorted(glob.glob(os.path.join(folder, "*._moos")) + glob.glob(os.path.join(folder, "*._bhv")))


def resolve_inputs(paths: Sequence[str], missions: Sequence[str] = ()) -> Inputs:
    logs: list[str] = []
    found_missions: list[str] = list(missions)
    summary: dict[str, Any] | None = None
    labels: list[str] = []
    for path in paths:
        if os.path.isdir(path):
            data = _summary(path)
            if data is not None:
                run = _run_folder(path, data)
                logs += run.logs
                summary = summary or run.summary
                labels.append(run.label)
                continue
            inside = sorted(glob.glob(os.path.join(path, "*.alog")) + glob.glob(os.path.join(path, "*.alog.gz")))
            if not inside:
                raise ViewInputError(f"{path}: no .alog file and no summary.json here: give an ivpc run folder, "
                                     "a pLogger log folder or .alog files")
            logs += inside
            labels.append(os.path.basename(os.path.normpath(path)))
        elif os.path.isfile(path):
            if os.path.basename(path) == "summary.json":
                return resolve_inputs([os.path.dirname(path) or "."], missions)
            logs.append(path)
            labels.append(os.path.basename(path))
        else:
            raise ViewInputError(f"{path}: no such file or folder")
    if not missions:
        for log in logs:
            found_missions += [m for m in _beside(log) if m not in found_missions]
    return Inputs(logs=logs, missions=found_missions, summary=summary, label=" + ".join(dict.fromkeys(labels)))


# ---------------------------------------------------------------------------------------------
# Reading and extracting


@dataclass
class Run:
    label: str
    communities: list[ex.Community]
    problems: list[LogProblem]
    notes: list[str]
    t0: float
    t1: float
    utc0: float | None
    summary: dict[str, Any] | None
    encounters: list[ex.Encounter]
    mission_files: list[str]
    mission_shapes: list[dict[str, Any]] = field(default_factory=list)
    contact_ranges: dict[str, list[float]] = field(default_factory=dict)


def build_run(inputs: Inputs, *, ipf_budget: int = IPF_BUDGET_BYTES) -> Run:
    logs: list[AlogFile] = []
    for path in inputs.logs:
        try:
            logs.append(read_alog(path, ipf_budget=ipf_budget))
        except AlogError as exc:
            raise ViewInputError(str(exc)) from None
    notes: list[str] = []
    starts = [log.logstart for log in logs]
    known = [s for s in starts if s is not None]
    base = min(known) if len(known) == len(starts) and known else None
    if len(logs) > 1 and base is None:
        notes.append("not every log has a LOGSTART: the logs are not aligned on their start times")
    communities: list[ex.Community] = []
    seen: dict[str, int] = {}
    for log in logs:
        name = ex.community_name(log)
        if name in seen:
            seen[name] += 1
            name = f"{name}#{seen[name]}"
        else:
            seen[name] = 1
        offset = (log.logstart - base) if base is not None and log.logstart is not None else 0.0
        communities.append(ex.Community(name=name, log=log, offset=offset))
    for c in communities:
        _fill(c)
    _assign_tracks(communities)
    evaluators, shapes, ranges = _mission(inputs.missions, communities, notes)
    for c in communities:
        evaluator = evaluators.get(c.name.lower())
        if evaluator is not None and c.behaviors:
            ex.attach_conditions(c, evaluator)
    for c in communities:
        c.events = ex.log_events(c, c.log)
    vehicles = [c for c in communities if c.track is not None]
    if not vehicles:
        names = ", ".join(os.path.basename(p) for p in inputs.logs)
        raise ViewInputError(f"{names}: no navigation in the log{'s' if len(logs) > 1 else ''}: no NAV_X/NAV_Y "
                             "and no NODE_REPORT posts, so there is no vehicle to show; log NAV_X and NAV_Y "
                             "(pLogger: `Log = NAV_X @ 0`, or WildCardLogging = true)")
    encounters: list[ex.Encounter] = []
    for i, a in enumerate(vehicles):
        for b in vehicles[i + 1:]:
            assert a.track is not None and b.track is not None
            e = ex.encounter(a.name, a.track, b.name, b.track)
            if e is not None:
                encounters.append(e)
    t0 = min(min(log.first_time for log in logs) + c.offset for c, log in zip(communities, logs, strict=True))
    t1 = max(log.last_time + c.offset for c, log in zip(communities, logs, strict=True))
    t0 = min(t0, 0.0)
    return Run(label=inputs.label, communities=communities, problems=ex.problems_of(logs), notes=notes, t0=t0,
               t1=t1, utc0=base, summary=inputs.summary, encounters=encounters, mission_files=inputs.missions,
               mission_shapes=shapes, contact_ranges=ranges)


def _fill(c: ex.Community) -> None:
    log, off = c.log, c.offset
    c.track = ex.nav_track(log, off)
    summary = log.get("IVPHELM_SUMMARY")
    if summary is not None:
        c.iterations = ex.helm_iterations(summary, off)
        c.behaviors = ex.state_changes(c.iterations)
    domain = log.get("IVPHELM_DOMAIN")
    if domain is not None and len(domain):
        c.domain = ex.parse_domain(domain.text(len(domain) - 1))
    if c.iterations and any(ex.mode_label(r.modes) for r in c.iterations):
        previous: str | None = None
        for r in c.iterations:
            label = ex.mode_label(r.modes)
            if label != previous:
                c.modes.append((r.t, label))
                previous = label
    else:
        c.modes = ex.changes_of(log.get("MODE"), off)
    c.helm_state = ex.changes_of(log.get("IVPHELM_STATE"), off)
    c.allstop = ex.changes_of(log.get("IVPHELM_ALLSTOP"), off)
    c.engaged = ex.changes_of(log.get("IVPHELM_ENGAGED"), off)
    life = log.get("IVPHELM_LIFE_EVENT")
    if life is not None:
        for i in range(len(life)):
            fields = ex.report_fields(life.text(i))
            if fields.get("BNAME") and fields.get("BTYPE"):
                c.behavior_types[fields["BNAME"]] = fields["BTYPE"]
    c.ipf = ex.ipf_records(log, off)
    c.ipf_stride = log.ipf.stride
    c.ipf_seen = log.ipf.seen
    c.shapes = ex.view_shapes(log, off)


def _assign_tracks(communities: list[ex.Community]) -> None:
    """Communities without NAV_X/NAV_Y get their own NODE_REPORT_LOCAL track, and vehicles
    that no log of theirs shows get the NODE_REPORTs another community received."""
    by_name = {c.name.lower(): c for c in communities}
    for c in communities:
        if c.track is None:
            own = ex.report_tracks(c.log, c.offset, "NODE_REPORT_LOCAL").get(c.name.lower())
            if own is not None:
                c.track = own
    for c in list(communities):
        for name, track in ex.report_tracks(c.log, c.offset, "NODE_REPORT").items():
            target = by_name.get(name)
            if target is None:
                target = ex.Community(name=name, log=_empty_log(c.log, name), offset=c.offset)
                target.conditions_from = ""
                communities.append(target)
                by_name[name] = target
            if target.track is None or (target.track.source.startswith("NODE_REPORT ")
                                        and len(track.t) > len(target.track.t)):
                target.track = track


def _empty_log(like: AlogFile, name: str) -> AlogFile:
    return AlogFile(path=like.path, logstart=like.logstart, header={}, series={}, sources=[], rows=0,
                    first_time=like.first_time, last_time=like.last_time, ipf=type(like.ipf)(), problems=[])


def _mission(paths: Sequence[str], communities: Sequence[ex.Community], notes: list[str]
             ) -> tuple[dict[str, ex.Evaluator], list[dict[str, Any]], dict[str, list[float]]]:
    """Per community (lower-cased name): how to check a behavior's conditions at a log time; and
    the mission's own geometry and contact ranges."""
    if not paths:
        return {}, [], {}
    from ivpc.view.mission import evaluators, load_missions, mission_shapes

    by_name = {c.name.lower(): c for c in communities}
    files = load_missions(paths, by_name)
    notes.extend(files.notes)
    shapes, ranges = mission_shapes(files)
    return evaluators(files, by_name), shapes, ranges


# ---------------------------------------------------------------------------------------------
# Encoding one run for the page


def _lod_levels(track: ex.Track) -> list[tuple[float, npt.NDArray[np.int64]]]:
    """Indices of the track points kept at each level of detail: a point is kept when it leaves
    the grid cell (of side eps) of the point before; coarser levels until few points are left."""
    levels: list[tuple[float, npt.NDArray[np.int64]]] = []
    n = len(track.t)
    if n <= LOD_MIN_POINTS:
        return levels
    extent = max(float(np.ptp(track.x)), float(np.ptp(track.y)), 1.0)
    eps = max(extent / 20000.0, 0.05)
    while True:
        cx = np.floor(track.x / eps)
        cy = np.floor(track.y / eps)
        moved = np.ones(n, dtype=bool)
        moved[1:] = (cx[1:] != cx[:-1]) | (cy[1:] != cy[:-1])
        moved[-1] = True
        keep = np.flatnonzero(moved)
        if len(keep) < n * 0.7:
            levels.append((eps, keep))
        if len(keep) <= LOD_MIN_POINTS or eps > extent:
            break
        eps *= 2.0
    return levels


def _track_columns(track: ex.Track) -> list[tuple[str, str, npt.NDArray[Any], float]]:
    cols: list[tuple[str, str, npt.NDArray[Any], float]] = [
        ("t", "d", track.t, 1000.0), ("x", "d", track.x, 100.0), ("y", "d", track.y, 100.0),
        ("heading", "f4", track.heading, 1.0), ("speed", "f4", track.speed, 1.0)]
    if np.any(np.nan_to_num(track.depth) != 0):
        cols.append(("depth", "f4", track.depth, 1.0))
    return cols


def _thin(t: npt.NDArray[np.float64], v: npt.NDArray[np.float64], limit: int
          ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], float]:
    """At most `limit` points: per time bucket the first, min and max samples (in time order)."""
    if len(t) <= limit:
        return t, v, 0.0
    buckets = max(limit // 3, 1)
    width = (t[-1] - t[0]) / buckets or 1.0
    which = np.minimum(((t - t[0]) / width).astype(np.int64), buckets - 1)
    starts = np.flatnonzero(np.diff(which, prepend=-1))
    ends = np.append(starts[1:], len(t))
    keep: list[int] = []
    vv = np.nan_to_num(v, nan=np.inf)
    for s, e in zip(starts.tolist(), ends.tolist(), strict=True):
        seg = vv[s:e]
        lo = s + int(np.argmin(seg))
        hi = s + int(np.argmax(np.where(np.isinf(seg), -np.inf, seg)))
        keep.extend(sorted({s, lo, hi}))
    index = np.array(keep, dtype=np.int64)
    return t[index], v[index], float(width)


def _dedupe(t: npt.NDArray[np.float64], v: npt.NDArray[np.float64]
            ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Drop posts that repeat the value before them, keeping the last of each run (so a step
    plot is unchanged)."""
    if len(v) < 3:
        return t, v
    same_prev = np.zeros(len(v), dtype=bool)
    same_prev[1:] = (v[1:] == v[:-1])
    same_next = np.zeros(len(v), dtype=bool)
    same_next[:-1] = (v[:-1] == v[1:])
    keep = ~(same_prev & same_next)
    return t[keep], v[keep]


TRACK_VARS = {"NAV_X": "x", "NAV_Y": "y", "NAV_HEADING": "heading", "NAV_SPEED": "speed"}


def _variables(c: ex.Community, blobs: Blobs, budget_per: dict[str, int]) -> list[dict[str, Any]]:
    out: list[dict[str, Any]] = []
    own_nav = c.track is not None and c.track.source == "NAV_X, NAV_Y"
    for name in sorted(c.log.series):
        s = c.log.series[name]
        entry: dict[str, Any] = {"name": name, "n": len(s)}
        if own_nav and name in TRACK_VARS:
            entry.update(kind="track", col=TRACK_VARS[name])
            out.append(entry)
            continue
        order = np.argsort(np.frombuffer(s.times, dtype=np.float64), kind="stable")
        t = np.frombuffer(s.times, dtype=np.float64)[order] + c.offset
        if s.numbers is not None:
            v = np.frombuffer(s.numbers, dtype=np.float64)[order]
            t, v = _dedupe(t, v)
            limit = budget_per.get(f"{c.name}\0{name}", len(t))
            t, v, width = _thin(t, v, limit)
            entry.update(kind="num", data=blobs.add_columns([("t", "d", t, 1000.0), ("v", "f8", v, 1.0)]))
            if width:
                entry["thinned"] = {"kept": len(t), "bucket": round(width, 3)}
            out.append(entry)
            continue
        texts = [s.texts[i] for i in order.tolist()] if s.texts is not None else []
        distinct = dict.fromkeys(texts)
        if len(distinct) > MAX_TEXT_VALUES:
            tt, _, width = _thin(t, np.zeros(len(t)), budget_per.get(f"{c.name}\0{name}", len(t)))
            entry.update(kind="ticks", distinct=len(distinct), data=blobs.add_columns([("t", "d", tt, 1000.0)]))
            if width:
                entry["thinned"] = {"kept": len(tt), "bucket": round(width, 3)}
            out.append(entry)
            continue
        table = list(distinct)
        code = {text: i for i, text in enumerate(table)}
        codes = np.array([code[x] for x in texts], dtype=np.float64)
        t2, c2 = _dedupe(t, codes)
        entry.update(kind="text", values=table,
                     data=blobs.add_columns([("t", "d", t2, 1000.0), ("v", "i4", c2.astype(np.int64), 1.0)]))
        out.append(entry)
    return out


def _variable_budget(run: Run) -> dict[str, int]:
    """Water-filling: the cap `c` such that sum(min(n_i, c)) fits the budget; only series over
    the cap are thinned."""
    counts: dict[str, int] = {}
    for c in run.communities:
        for name, s in c.log.series.items():
            counts[f"{c.name}\0{name}"] = len(s)
    total = sum(counts.values())
    if total <= VARIABLE_SAMPLES_BUDGET:
        return {}
    sizes = sorted(counts.values())
    remaining = VARIABLE_SAMPLES_BUDGET
    cap = sizes[-1]
    for i, n in enumerate(sizes):
        share = remaining // (len(sizes) - i)
        if n > share:
            cap = share
            break
        remaining -= n
    return {key: cap for key, n in counts.items() if n > cap}


def _changes(items: Sequence[tuple[float, str]]) -> list[list[object]]:
    return [[round(t, 3), v] for t, v in items]


def _iterations_data(c: ex.Community, blobs: Blobs) -> dict[str, Any] | None:
    if not c.iterations:
        return None
    t = np.array([r.t for r in c.iterations])
    it = np.array([r.iteration for r in c.iterations], dtype=np.float64)
    cols: list[tuple[str, str, npt.NDArray[Any], float]] = [("t", "d", t, 1000.0), ("iter", "d", it, 1.0)]
    names = [d[0] for d in c.domain] or sorted({k for r in c.iterations for k in r.decision})
    for name in names:
        cols.append((f"dec_{name}", "f4", np.array([r.decision.get(name, math.nan) for r in c.iterations]), 1.0))
    return {"data": blobs.add_columns(cols), "decision": names}


def _behaviors_data(c: ex.Community) -> list[dict[str, Any]]:
    out: list[dict[str, Any]] = []
    for name in sorted(c.behaviors):
        changes = []
        for ch in c.behaviors[name]:
            row: list[object] = [round(ch.t, 3), ch.iteration, ch.state, finite(ch.pwt, 2)]
            if ch.conditions is not None:
                row.append([[k.text, bool(k.holds), k.values] for k in ch.conditions])
            changes.append(row)
        out.append({"name": name, "type": c.behavior_types.get(name, ""), "changes": changes})
    return out


def _shapes_data(c: ex.Community, blobs: Blobs) -> dict[str, Any] | None:
    """The VIEW_* posts: a table of objects (kind, label, colour) and the posts
    `[t, object, [x0, y0, x1, y1, ...] or 0 when the post removes it, radius]`."""
    if not c.shapes:
        return None
    objects: dict[tuple[str, str, str], int] = {}
    posts: list[list[object]] = []
    for t, shape in c.shapes:
        key = (shape.kind, shape.label, shape.color)
        index = objects.setdefault(key, len(objects))
        flat: list[float] | int = [round(v, 2) for point in shape.points for v in point] if shape.active else 0
        post: list[object] = [round(t, 3), index, flat]
        if shape.radius:
            post.append(round(shape.radius, 2))
        posts.append(post)
    return blobs.add_json({"objects": [list(k) for k in objects], "posts": posts})


def _ipf_data(c: ex.Community, blobs: Blobs) -> dict[str, Any] | None:
    if not c.ipf:
        return None
    records = [[round(r.t, 3), r.iteration, [[b, text] for b, text in r.functions]] for r in c.ipf]
    return {"data": blobs.add_json(records), "kept": len(c.ipf), "stride": c.ipf_stride, "packets": c.ipf_seen}


def _range_data(e: ex.Encounter, blobs: Blobs) -> dict[str, Any]:
    t, r, width = _thin(e.t, e.range, RANGE_POINTS)
    out: dict[str, Any] = {"a": e.a, "b": e.b, "data": blobs.add_columns([("t", "d", t, 1000.0), ("v", "f4", r, 1.0)]),
                           "cpa": {"t": round(e.cpa_t, 3), "d": round(e.cpa_range, 3),
                                   "pa": [round(v, 2) for v in e.cpa_a], "pb": [round(v, 2) for v in e.cpa_b]}}
    if width:
        out["thinned"] = {"kept": len(t), "bucket": round(width, 3)}
    return out


def run_data(run: Run, blobs: Blobs) -> dict[str, Any]:
    """One run as the page's JSON (numbers in blobs)."""
    budget = _variable_budget(run)
    communities: list[dict[str, Any]] = []
    names = [c.name for c in run.communities]
    events: list[list[object]] = []
    for index, c in enumerate(run.communities):
        entry: dict[str, Any] = {
            "name": c.name, "color": PALETTE[index % len(PALETTE)], "offset": round(c.offset, 3),
            "log": c.log.path if c.log.rows else "", "rows": c.log.rows, "generator": c.log.generator,
            "domain": [[n, lo, hi, pts] for n, lo, hi, pts in c.domain],
            "modes": _changes(c.modes), "helmState": _changes(c.helm_state), "allstop": _changes(c.allstop),
            "engaged": _changes(c.engaged), "behaviors": _behaviors_data(c),
            "conditions": bool(any(ch.conditions is not None for chs in c.behaviors.values() for ch in chs)),
            "helm": _iterations_data(c, blobs), "ipf": _ipf_data(c, blobs),
            "ipfPackets": c.ipf_seen, "contactRanges": run.contact_ranges.get(c.name.lower(), []),
            "shapes": _shapes_data(c, blobs),
            "vars": _variables(c, blobs, budget),
        }
        if c.track is not None:
            entry["track"] = blobs.first_paint(blobs.add_columns(_track_columns(c.track)))
            entry["trackSource"] = c.track.source
            entry["lod"] = [{"eps": round(eps, 4),
                             "data": blobs.first_paint(blobs.add_columns([("i", "d", keep.astype(np.float64), 1.0)]))}
                            for eps, keep in _lod_levels(c.track)]
        communities.append(entry)
        for e in c.events:
            events.append([round(e.t, 3), index, e.kind, e.text])
    events.sort(key=lambda e: (e[0], e[1]))
    summary = run.summary or {}
    return {
        "label": run.label, "t0": round(run.t0, 3), "t1": round(run.t1, 3), "utc0": run.utc0,
        "communities": communities, "names": names,
        "events": blobs.add_json(events), "eventCount": len(events),
        "pairs": [_range_data(e, blobs) for e in run.encounters],
        "notes": [str(p) for p in run.problems] + run.notes,
        "stopReason": summary.get("stop_reason"),
        "missionShapes": run.mission_shapes,
        "missionFiles": run.mission_files,
    }
