"""What a sweep writes to its `--out` folder.

* `counterexamples/run_N/`: for each run that violates a requirement (the worst 20), the plan
  with its factors applied, `reproduce.sh` (the `ivpc run` that replays it) and its facts.
* `runs.jsonl`: the journal, one line per finished run (its hash and its row), appended as runs
  finish; `--resume` keeps the rows of runs whose hash is still in the sweep and whose status is ok.
* `results.csv` and `results.parquet`: one row per run in run order, with `run`, `point`,
  `repeat`, `seed`, `hash`, `status`, `error`, every factor, every metric and the robustness of
  every requirement (`req:NAME`, with `satisfied` 1/0). In the CSV a
  number is written as Python's shortest round-trip text, a missing value as an empty field.
* `summary.csv`: one row per design point: its factors, `runs`, `ok` (runs that completed),
  `success_rate` (runs that completed, satisfied every requirement and, with an evaluator, were
  graded pass) with its 95% Wilson interval (`success_low`, `success_high`), then the mean,
  std (sample), min and max of each numeric metric over the completed runs.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import shlex
from collections.abc import Iterable, Mapping, Sequence
from typing import IO

from ivpc.ioutil import write_atomic
from ivpc.ir.span import Span
from ivpc.runtime.plan import CompiledPlan, plan_to_json
from ivpc.runtime.runner import Poke
from ivpc.sweep.execute import RunSettings, Task
from ivpc.sweep.factors import apply, value_text
from ivpc.sweep.metrics import Row

LEADING = ("run", "point", "repeat", "seed", "hash", "status", "error")
JOURNAL = "runs.jsonl"


def full_row(task: Task, row: Row) -> dict[str, float | str | int]:
    out: dict[str, float | str | int] = {"run": task.key.index, "point": task.key.point, "repeat": task.key.repeat,
                                         "seed": task.key.seed, "hash": task.hash}
    out["status"] = row.get("status", "failed")
    out["error"] = row.get("error", "")
    for name, value in task.key.values:
        out[name] = value
    for name, value in row.items():
        if name not in out:
            out[name] = value
    return out


class Journal:
    """The append-only record of finished runs."""

    def __init__(self, directory: str) -> None:
        self.path = os.path.join(directory, JOURNAL)
        self._file: IO[str] | None = None

    def read(self) -> dict[str, dict[str, float | str | int]]:
        """The rows of the journal by run hash (a torn last line, from a kill, is skipped)."""
        rows: dict[str, dict[str, float | str | int]] = {}
        try:
            with open(self.path, encoding="utf-8") as f:
                for line in f:
                    try:
                        entry = json.loads(line)
                    except json.JSONDecodeError:
                        continue
                    if isinstance(entry, dict) and isinstance(entry.get("hash"), str):
                        rows[entry["hash"]] = entry
        except FileNotFoundError:
            pass
        return rows

    def append(self, row: dict[str, float | str | int]) -> None:
        if self._file is None:
            self._file = open(self.path, "a", encoding="utf-8")  # noqa: SIM115 (kept open while runs finish)
        self._file.write(json.dumps(row) + "\n")
        self._file.flush()

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None


def columns_of(rows: Sequence[dict[str, float | str | int]], factors: Sequence[str]) -> list[str]:
    columns = [*LEADING, *factors]
    seen = set(columns)
    for row in rows:
        for name in row:
            if name not in seen:
                seen.add(name)
                columns.append(name)
    return columns


def _text(value: float | str | int | None) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return "" if math.isnan(value) else repr(value)
    return str(value)


def csv_text(rows: Sequence[dict[str, float | str | int]], columns: Sequence[str]) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(columns)
    for row in rows:
        writer.writerow([_text(row.get(c)) for c in columns])
    return buffer.getvalue()


def write_parquet(path: str, rows: Sequence[dict[str, float | str | int]], columns: Sequence[str]) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    arrays = []
    for name in columns:
        values = [row.get(name) for row in rows]
        present = [v for v in values if v is not None]
        if name in ("run", "point", "repeat", "seed"):
            arrays.append(pa.array(values, type=pa.int64()))
        elif present and all(isinstance(v, int | float) and not isinstance(v, bool) for v in present):
            arrays.append(pa.array([None if v is None else float(v) for v in values], type=pa.float64()))
        else:
            arrays.append(pa.array([None if v is None else str(v) for v in values], type=pa.string()))
    table = pa.Table.from_arrays(arrays, names=list(columns))
    sink = pa.BufferOutputStream()
    pq.write_table(table, sink)
    write_atomic(path, sink.getvalue().to_pybytes())


def wilson(successes: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """The Wilson score interval of a success rate (95% by default)."""
    if n == 0:
        return math.nan, math.nan
    p = successes / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return max(0.0, centre - half), min(1.0, centre + half)


def metric_columns(rows: Iterable[dict[str, float | str | int]], columns: Sequence[str], factors: Sequence[str]
                   ) -> list[str]:
    """The columns of numeric metrics (every value a float)."""
    found: list[str] = []
    row_list = list(rows)
    skip = {*LEADING, *factors}
    for name in columns:
        if name in skip:
            continue
        present = [r[name] for r in row_list if name in r]
        if present and all(isinstance(v, float) for v in present):
            found.append(name)
    return found


def summary_rows(rows: Sequence[dict[str, float | str | int]], columns: Sequence[str], factors: Sequence[str]
                 ) -> tuple[list[dict[str, float | str | int]], list[str]]:
    metrics = metric_columns(rows, columns, factors)
    by_point: dict[int, list[dict[str, float | str | int]]] = {}
    for row in rows:
        point = row["point"]
        assert isinstance(point, int)
        by_point.setdefault(point, []).append(row)
    out: list[dict[str, float | str | int]] = []
    for point, group in sorted(by_point.items()):
        ok = [r for r in group if r.get("status") == "ok"]
        passed = [r for r in ok if r.get("satisfied", 1.0) == 1.0 and r.get("passed", 1.0) == 1.0]
        low, high = wilson(len(passed), len(group))
        summary: dict[str, float | str | int] = {"point": point}
        for name in factors:
            summary[name] = group[0].get(name, "")
        summary.update({"runs": len(group), "ok": len(ok), "success_rate": len(passed) / len(group),
                        "success_low": low, "success_high": high})
        for name in metrics:
            values = [v for r in ok if isinstance(v := r.get(name), float) and not math.isnan(v)]
            if values:
                mean = sum(values) / len(values)
                std = math.sqrt(sum((v - mean) ** 2 for v in values) / (len(values) - 1)) if len(values) > 1 else math.nan
                summary.update({f"{name}:mean": mean, f"{name}:std": std, f"{name}:min": min(values),
                                f"{name}:max": max(values)})
        out.append(summary)
    summary_columns = ["point", *factors, "runs", "ok", "success_rate", "success_low", "success_high"]
    for name in metrics:
        summary_columns += [f"{name}:mean", f"{name}:std", f"{name}:min", f"{name}:max"]
    return out, summary_columns


def write_results(directory: str, rows: Sequence[dict[str, float | str | int]], factors: Sequence[str]) -> list[str]:
    """results.csv, results.parquet and summary.csv (rows in run order); the paths written."""
    ordered = sorted(rows, key=lambda r: int(r["run"]))
    columns = columns_of(ordered, factors)
    written = []
    path = os.path.join(directory, "results.csv")
    write_atomic(path, csv_text(ordered, columns))
    written.append(path)
    path = os.path.join(directory, "results.parquet")
    write_parquet(path, ordered, columns)
    written.append(path)
    summary, summary_columns = summary_rows(ordered, columns, factors)
    path = os.path.join(directory, "summary.csv")
    write_atomic(path, csv_text(summary, summary_columns))
    written.append(path)
    return written


# ------------------------------------------------------------------------------------ counterexamples

MAX_COUNTEREXAMPLES = 20


def _poke_text(poke: Poke) -> str:
    where = f"{poke.community}/" if poke.community else ""
    value = poke.value if isinstance(poke.value, str) else value_text(poke.value)
    return f"{poke.time:g}:{where}{poke.var}={value}"


def run_command(settings: RunSettings, seed: int, pokes: Sequence[Poke], requirements: Mapping[str, str]) -> list[str]:
    """The `ivpc run` arguments that replay a run from its plan.json."""
    command = ["ivpc", "run", "plan.json", "--seed", str(seed)]
    if settings.duration is not None:
        command += ["--duration", repr(settings.duration)]
    else:
        command += ["--limit", repr(settings.limit)]
    if settings.until is not None:
        command += ["--until", settings.until.text]
    if not settings.deploy:
        command.append("--no-deploy")
    for poke in [*settings.pokes, *pokes]:
        command += ["--poke", _poke_text(poke)]
    for name, formula in requirements.items():
        command += ["--require", f"{name}={formula}"]
    return [*command, "--out", "run", "--no-plot"]


def write_counterexamples(directory: str, rows: Sequence[dict[str, float | str | int]], tasks: Mapping[int, Task],
                          plans: Mapping[str, CompiledPlan], settings: RunSettings, requirements: Mapping[str, str]
                          ) -> list[str]:
    """For the runs that violate a requirement (the worst first, at most MAX_COUNTEREXAMPLES):
    `counterexamples/run_N/` with plan.json (the mission with the run's factors applied),
    reproduce.sh (the `ivpc run` that replays it, printing each requirement's robustness) and
    counterexample.json (factors, seed, robustness). The folders written."""
    violating = [r for r in rows if r.get("status") == "ok" and r.get("satisfied") == 0.0]
    violating.sort(key=lambda r: (min((float(r[c]) for c in r if c.startswith("req:")
                                       and isinstance(r[c], float) and not math.isnan(float(r[c]))),
                                      default=math.inf), int(r["run"])))
    written: list[str] = []
    for row in violating[:MAX_COUNTEREXAMPLES]:
        task = tasks.get(int(row["run"]))
        if task is None:
            continue
        folder = os.path.join(directory, "counterexamples", f"run_{task.key.index}")
        os.makedirs(folder, exist_ok=True)
        applied, pokes = apply(plans[task.plan_id], settings.targets, task.key.value_map(),
                               Span(file=settings.source, line=1))
        write_atomic(os.path.join(folder, "plan.json"), plan_to_json(applied))
        command = run_command(settings, task.key.seed, pokes, requirements)
        write_atomic(os.path.join(folder, "reproduce.sh"),
                     f"#!/bin/sh\n# Replays run {task.key.index} of the sweep: prints each requirement's robustness.\n"
                     f'cd "$(dirname "$0")" && exec {shlex.join(command)}\n', mode=0o755)
        facts = {"run": task.key.index, "seed": task.key.seed, "hash": task.hash,
                 "factors": {name: value for name, value in task.key.values},
                 "robustness": {name: row.get(f"req:{name}") for name in requirements}, "command": command}
        write_atomic(os.path.join(folder, "counterexample.json"), json.dumps(facts, indent=1) + "\n")
        written.append(folder)
    return written
