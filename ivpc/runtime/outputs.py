"""The files `ivpc run --out DIR` writes, each atomically, and the terminal summary.

* `run.alog`: every message of every community in the MOOS alog format (ivpc.runtime.alog); a
  run of several communities also writes `<community>.alog` per community, and tags the merged
  file's sources `app@community`;
* `<vehicle>.csv`: one row per simulator step (`TRAJECTORY_COLUMNS`);
* `summary.json`: the run's outcome: stop reason, modes timeline, behavior state changes,
  all-stops, waypoints reached, closest approaches, apps not simulated, pokes, and with an
  evaluator (pMissionEval) its `evaluation` per community and the run's `grade`;
* the evaluator's report file (`report_file`, e.g. `results.txt`): what pMissionEval appends to
  it, written fresh in the run's folder (`report_files`);
* `track.png` / `track.svg`: the tracks (segments coloured by mode), waypoints and polygons
  drawn by the behaviors (their last VIEW_SEGLIST / VIEW_POLYGON / VIEW_POINT posts).

`ivpc run` streams the alogs and the CSVs to disk as the run goes (`OutputStream`, under
temporary names renamed when the run is done), so its memory does not grow with mission time;
the summary and the plot come from the run's bounded state (ivpc.runtime.recording). The files
are the same bytes as those `write_outputs` renders from a run that kept its logs.
"""

from __future__ import annotations

import json
import math
import os
import re
from collections.abc import Sequence

from ivpc.ioutil import AtomicFile, write_atomic
from ivpc.runtime.alog import AlogHeader, message_row, render_alog
from ivpc.runtime.evaluation import Evaluation, overall_grade
from ivpc.runtime.moosdb import Message
from ivpc.runtime.plan import CompiledPlan
from ivpc.runtime.recording import TRAJECTORY_COLUMNS, TrajectoryRow
from ivpc.runtime.runner import CommunityRecord, RunResult

SUMMARY_VERSION = 1
DEFAULT_LOGSTART = 0.0


def _num(value: float) -> str:
    return "" if math.isnan(value) else f"{value:.3f}"


def trajectory_line(row: TrajectoryRow) -> str:
    """One CSV row (no newline)."""
    *numbers, mode = row
    fields = [f"{numbers[0]:.3f}", *(_num(v) for v in numbers[1:])]
    return ",".join([*fields, mode.replace(",", ";")])


def trajectory_csv(record: CommunityRecord) -> str:
    lines = [",".join(TRAJECTORY_COLUMNS)]
    lines.extend(trajectory_line(row) for row in record.trajectory)
    return "\n".join(lines) + "\n"


def alog_text(result: RunResult, mission: str, logstart: float = DEFAULT_LOGSTART) -> str:
    names = tuple(c.name for c in result.communities)
    header = AlogHeader(logstart, mission, names)
    if len(result.communities) == 1:
        return render_alog(header, (message_row(m) for m in result.communities[0].messages))
    merged = [(m.time, index, seq, m) for index, c in enumerate(result.communities) for seq, m in enumerate(c.messages)]
    merged.sort(key=lambda item: (item[0], item[1], item[2]))
    return render_alog(header, (message_row(item[3], with_community=True) for item in merged))


def community_alog_text(result: RunResult, record: CommunityRecord, mission: str,
                        logstart: float = DEFAULT_LOGSTART) -> str:
    header = AlogHeader(logstart, mission, (record.name,))
    return render_alog(header, (message_row(m) for m in record.messages))


def summary_data(result: RunResult) -> dict[str, object]:
    vehicles: dict[str, object] = {}
    for record in result.communities:
        last = record.last_row
        vehicles[record.name] = {
            "has_helm": record.has_helm,
            "modes": [{"t": round(m.time, 3), "mode": m.value} for m in record.modes],
            "engaged": [{"t": round(m.time, 3), "value": m.value} for m in record.engaged],
            "allstops": [{"t": round(m.time, 3), "reason": m.value} for m in record.allstops],
            "behavior_states": [{"t": round(c.time, 3), "behavior": c.behavior, "from": c.previous or None,
                                 "to": c.state} for c in record.behavior_states],
            "waypoints_reached": [{"t": round(t, 3), "index": index, "x": _round(x), "y": _round(y)}
                          for t, index, x, y in record.waypoints],
            "errors": [{"t": round(e.time, 3), "message": e.value} for e in record.errors],
            "final": None if last is None else {"t": round(last[0], 3), "x": _round(last[1]), "y": _round(last[2]),
                                                "heading": _round(last[3]), "speed": _round(last[4]),
                                                "depth": _round(last[5]), "mode": last[9]},
            "not_simulated": record.not_simulated,
            "messages": record.message_count,
        }
    data: dict[str, object] = {
        "summary_version": SUMMARY_VERSION,
        "end_time": round(result.end_time, 3),
        "stop_reason": result.stop_reason,
        "interrupted": result.interrupted,
        "pokes": [{"t": p.time, "community": p.community, "var": p.var, "value": p.value} for p in result.pokes],
        "vehicles": vehicles,
        "closest_approaches": [{"a": a, "b": b, "distance": round(d, 3), "t": round(t, 3)}
                               for a, b, d, t in result.closest],
    }
    evaluations = result.evaluations
    if evaluations:
        data["grade"] = overall_grade(evaluations)
        data["evaluation"] = evaluation_data(evaluations)
    return data


def evaluation_data(evaluations: Sequence[Evaluation]) -> dict[str, object]:
    """`evaluation` of summary.json: per community (`community/app` for a second evaluator of one
    community) the evaluator's grade, deciding condition, report columns and line."""
    out: dict[str, object] = {}
    for evaluation in evaluations:
        key = evaluation.community if evaluation.community not in out else f"{evaluation.community}/{evaluation.app}"
        out[key] = evaluation.as_json()
    return out


def report_files(evaluations: Sequence[Evaluation]) -> dict[str, str]:
    """The report files the evaluators write, by their configured name: every write, in the order
    of mission time (evaluators sharing a file append to it in turn, as in one working folder)."""
    writes = sorted(((w.time, index, w) for index, e in enumerate(evaluations) for w in e.writes),
                    key=lambda item: (item[0], item[1]))
    files: dict[str, str] = {}
    for _time, _index, write in writes:
        files[write.file] = files.get(write.file, "") + write.text
    return files


def append_reports(result: RunResult, plan: CompiledPlan) -> list[str]:
    """Append each evaluator's report writes to its report_file where the mission says: relative
    to the folder of its community's .moos file, as pMissionEval appends in its working folder.
    The paths written. Raises OSError."""
    folders = {c.name: os.path.dirname(os.path.abspath(c.source)) for c in plan.communities}
    written: list[str] = []
    for evaluation in result.evaluations:
        folder = folders.get(evaluation.community)
        if folder is None:
            continue
        for name, text in report_files([evaluation]).items():
            path = name if os.path.isabs(name) else os.path.join(folder, name)
            with open(path, "a", encoding="utf-8") as handle:
                handle.write(text)
            if path not in written:
                written.append(path)
    return written


def report_path(directory: str, name: str) -> str:
    """Where a report file goes in the run's folder: its configured path when it stays inside,
    else its base name."""
    relative = os.path.normpath(name)
    if os.path.isabs(relative) or relative.startswith(".."):
        relative = os.path.basename(relative)
    return os.path.join(directory, relative)


def _round(value: float) -> float | None:
    return None if math.isnan(value) else round(value, 3)


def summary_text(result: RunResult) -> str:
    """The readable summary printed on the terminal."""
    lines = [f"ran {result.end_time:.1f} s of mission time; stopped: {result.stop_reason}"]
    evaluations = result.evaluations
    if evaluations:
        lines.append(f"grade: {overall_grade(evaluations)}")
        several = len(evaluations) > 1
        for evaluation in evaluations:
            who = f"{evaluation.community} {evaluation.app}: " if several else ""
            lines.append(f"  {who}{evaluation.describe()}")
            if evaluation.report_line is not None:
                lines.append(f"  report: {evaluation.report_line}")
    if result.pokes:
        several = len(result.communities) > 1
        shown = [f"{p.time:g}s {f'{p.community}/' if several and p.community else ''}{p.var}={p.value!s}"
                 for p in result.pokes[:8]]
        more = f" (+{len(result.pokes) - 8} more)" if len(result.pokes) > 8 else ""
        lines.append("pokes: " + ", ".join(shown) + more)
    else:
        lines.append("pokes: none (no pMarineViewer DEPLOY button in the mission; deploy with --poke 0:DEPLOY=true)")
    skipped = sorted({name for c in result.communities for name in c.not_simulated})
    if skipped:
        lines.append(f"not simulated: {', '.join(skipped)}")
    for record in result.communities:
        lines.append("")
        lines.append(f"== {record.name}")
        if record.modes:
            lines.append("  modes:     " + "  ".join(f"{m.time:.1f}s {m.value}" for m in record.modes))
        if record.engaged:
            lines.append("  engaged:   " + "  ".join(f"{m.time:.1f}s {m.value}" for m in record.engaged))
        if record.allstops:
            lines.append("  all-stops: " + "  ".join(f"{m.time:.1f}s {m.value}" for m in record.allstops))
        if record.waypoints:
            lines.append("  waypoints reached: " + "  ".join(
                f"{t:.1f}s #{index}" + ("" if math.isnan(x) else f" at ({x:.0f},{y:.0f})")
                for t, index, x, y in record.waypoints))
        if record.behavior_states:
            lines.append("  behaviors:")
            for change in record.behavior_states:
                lines.append(f"    {change.time:8.1f}s {change.behavior}: {change.previous or '-'} -> {change.state}")
        if record.errors:
            lines.append(f"  BHV_ERROR: {len(record.errors)} (first: {record.errors[0].value})")
        if record.last_row is not None:
            last = record.last_row
            lines.append(f"  final:     ({last[1]:.1f},{last[2]:.1f}) heading {last[3]:.0f} speed {last[4]:.2f}")
    for a, b, d, t in result.closest:
        lines.append(f"closest approach {a}-{b}: {d:.1f} m at {t:.1f}s")
    return "\n".join(lines) + "\n"


# ------------------------------------------------------------------------------------ plots

_PTS = re.compile(r"pts\s*=\s*\{([^}]*)\}", re.IGNORECASE)


def geometry_points(text: str) -> list[tuple[float, float]]:
    """The vertices of a VIEW_SEGLIST / VIEW_POLYGON post (`pts={x,y:x,y}` or `x,y:x,y:label,...`)
    or the one point of a VIEW_POINT (`x=..,y=..`)."""
    match = _PTS.search(text)
    body = match.group(1) if match else text
    points: list[tuple[float, float]] = []
    if match or ":" in body:
        for part in body.split(":"):
            xy = part.split(",")
            if len(xy) >= 2:
                try:
                    points.append((float(xy[0]), float(xy[1])))
                except ValueError:
                    continue
        return points
    fields = {}
    for part in text.split(","):
        key, _, value = part.partition("=")
        fields[key.strip().lower()] = value.strip()
    try:
        return [(float(fields["x"]), float(fields["y"]))]
    except (KeyError, ValueError):
        return []


def _inactive(text: str) -> bool:
    lowered = text.replace(" ", "").lower()
    return "active=false" in lowered


def write_plots(result: RunResult, directory: str, title: str) -> list[str]:
    """track.png and track.svg; the files written."""
    import io

    import matplotlib

    matplotlib.use("Agg")
    from matplotlib import pyplot as plt

    # Fixed metadata so the same run gives the same files.
    matplotlib.rcParams["svg.hashsalt"] = "ivpc"
    figure, axes = plt.subplots(figsize=(8, 7), dpi=100)
    tracks = {c.name: c.track.rows() for c in result.communities}
    modes = sorted({row[9] for rows in tracks.values() for row in rows})
    palette = plt.get_cmap("tab10")
    colour = {mode: palette(i % 10) for i, mode in enumerate(m for m in modes if m)}
    colour[""] = (0.6, 0.6, 0.6, 1.0)  # the first steps, before the helm posts a mode
    for record in result.communities:
        for var, style in (("VIEW_POLYGON", "-"), ("VIEW_SEGLIST", "--")):
            for _label, text in sorted(record.geometry.get(var, {}).items()):
                if _inactive(text):
                    continue
                pts = geometry_points(text)
                if len(pts) < 2:
                    continue
                if var == "VIEW_POLYGON":
                    pts = [*pts, pts[0]]
                xs, ys = zip(*pts, strict=True)
                axes.plot(xs, ys, style, color="0.55", linewidth=0.8, zorder=1)
                if var == "VIEW_SEGLIST":
                    axes.scatter(xs, ys, marker="o", s=14, color="0.3", zorder=2)
        rows = [r for r in tracks[record.name] if not (math.isnan(r[1]) or math.isnan(r[2]))]
        if len(rows) >= 2:
            # One polyline per stretch of one mode (each starts where the previous ended), so the
            # SVG holds a few paths rather than one per simulator step.
            start = 0
            for end in range(1, len(rows) + 1):
                if end == len(rows) or rows[end][9] != rows[start][9]:
                    stretch = rows[start:min(end + 1, len(rows))]
                    axes.plot([r[1] for r in stretch], [r[2] for r in stretch], color=colour[rows[start][9]],
                              linewidth=1.6, zorder=3, solid_capstyle="butt")
                    start = end
            axes.annotate(record.name, (rows[-1][1], rows[-1][2]), fontsize=8, zorder=4)
            axes.scatter([rows[0][1]], [rows[0][2]], marker="^", s=30, color="black", zorder=4)
    for mode in modes:
        axes.plot([], [], color=colour[mode], label=mode or "(before the first mode)")
    if modes:
        axes.legend(loc="best", fontsize=8, title="mode")
    axes.set_aspect("equal", adjustable="datalim")
    axes.autoscale_view()
    axes.set_xlabel("x (m)")
    axes.set_ylabel("y (m)")
    axes.set_title(title, fontsize=10)
    axes.grid(True, linewidth=0.3)
    written: list[str] = []
    for extension, metadata in (("png", {"Software": None}), ("svg", {"Date": None, "Creator": None})):
        buffer = io.BytesIO()
        figure.savefig(buffer, format=extension, metadata=metadata)
        path = os.path.join(directory, f"track.{extension}")
        write_atomic(path, buffer.getvalue())
        written.append(path)
    plt.close(figure)
    return written


class OutputStream:
    """The alogs and trajectory CSVs of a run, written as it goes (a `RunSink` for `Runner.run`)
    under temporary names in `directory`; `commit()` renames them onto their names, `discard()`
    removes them. Only the merged alog's rows of the current lock step are held in memory (sorted
    at each boundary as `alog_text` sorts the whole run: time, community, publication order).
    Raises OSError when the directory is unusable."""

    def __init__(self, directory: str, mission: str, records: Sequence[CommunityRecord], *,
                 logstart: float = DEFAULT_LOGSTART) -> None:
        os.makedirs(directory, exist_ok=True)
        names = tuple(r.name for r in records)
        self._files: list[AtomicFile] = []
        self._several = len(records) > 1
        self._merged = self._open(os.path.join(directory, "run.alog"))
        self._merged.write(render_alog(AlogHeader(logstart, mission, names), ()))
        self._alogs: list[AtomicFile] = []
        if self._several:
            for name in names:
                alog = self._open(os.path.join(directory, f"{name}.alog"))
                alog.write(render_alog(AlogHeader(logstart, mission, (name,)), ()))
                self._alogs.append(alog)
        self._csvs: list[AtomicFile | None] = []
        header = ",".join(TRAJECTORY_COLUMNS) + "\n"
        for record in records:
            csv = self._open(os.path.join(directory, f"{record.name}.csv")) if record.has_trajectory else None
            if csv is not None:
                csv.write(header)
            self._csvs.append(csv)
        # (time, community, publication number, message) of the merged alog's pending rows
        self._pending: list[tuple[float, int, int, Message]] = []
        self._seq = 0

    def _open(self, path: str) -> AtomicFile:
        try:
            file = AtomicFile(path)
        except BaseException:
            self.discard()
            raise
        self._files.append(file)
        return file

    def message(self, community: int, message: Message) -> None:
        if not self._several:
            self._merged.write(message_row(message) + "\n")
            return
        self._alogs[community].write(message_row(message) + "\n")
        self._pending.append((message.time, community, self._seq, message))
        self._seq += 1

    def row(self, community: int, row: TrajectoryRow) -> None:
        csv = self._csvs[community]
        if csv is not None:
            csv.write(trajectory_line(row) + "\n")

    def boundary(self, now: float) -> None:
        pending = self._pending
        if pending:
            pending.sort()  # (time, community, number) is unique: messages are never compared
            self._merged.write("".join(message_row(item[3], with_community=True) + "\n" for item in pending))
            pending.clear()

    def commit(self) -> list[str]:
        """Rename every file onto its name (run.alog, the community alogs, the CSVs); the paths."""
        self.boundary(math.inf)
        try:
            for file in self._files:
                file.commit()
        except BaseException:
            self.discard()
            raise
        return [file.path for file in self._files]

    def discard(self) -> None:
        for file in self._files:
            file.discard()


def write_outputs(result: RunResult, directory: str, mission: str, *, logstart: float = DEFAULT_LOGSTART,
                  plots: bool = True, stream: OutputStream | None = None) -> list[str]:
    """Every output file; the paths written. The logs are `stream`'s when the run streamed them,
    else rendered from the records (a run that kept its logs; none are written when it did not).
    Raises OSError when the directory is unusable."""
    os.makedirs(directory, exist_ok=True)
    written: list[str] = []

    def put(name: str, text: str) -> None:
        path = os.path.join(directory, name)
        write_atomic(path, text)
        written.append(path)

    if stream is not None:
        written.extend(stream.commit())
    elif result.logs_kept:
        put("run.alog", alog_text(result, mission, logstart))
        if len(result.communities) > 1:
            for record in result.communities:
                put(f"{record.name}.alog", community_alog_text(result, record, mission, logstart))
        for record in result.communities:
            if record.has_trajectory:
                put(f"{record.name}.csv", trajectory_csv(record))
    put("summary.json", json.dumps(summary_data(result), indent=1) + "\n")
    for name, text in report_files(result.evaluations).items():
        path = report_path(directory, name)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        write_atomic(path, text)
        written.append(path)
    if plots:
        names = [c.name for c in result.communities if c.last_row is not None]
        title = mission if len(names) <= 1 else f"{mission}: {', '.join(names)}"
        written.extend(write_plots(result, directory, title))
    return written


def vehicles_with_tracks(result: RunResult) -> Sequence[CommunityRecord]:
    return [c for c in result.communities if c.last_row is not None]
