"""`plots/` of a sweep (matplotlib, PNG): each numeric metric that varies against each numeric
factor (`METRIC.png`, one panel per factor), the success rate of each design point with its Wilson
interval (`success_rate.png`), and the tracks of the best and the worst run (`tracks.png`: the
lowest and highest requirement robustness, or without requirements the shortest and longest
mission time), which are run again for their trajectories: a run is a pure function of its plan,
factors and seed, so the replay is the run.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Callable, Sequence

from ivpc.ioutil import write_atomic
from ivpc.runtime.runner import RunResult

Rows = Sequence[dict[str, float | str | int]]
MAX_FACTORS = 6


def _file_name(metric: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", metric).strip("_") or "metric"


def _save(figure: object, path: str) -> None:
    import io

    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=90, metadata={"Software": None})  # type: ignore[attr-defined]
    write_atomic(path, buffer.getvalue())


def _numeric(rows: Rows, name: str) -> bool:
    values = [r.get(name) for r in rows if r.get("status") == "ok"]
    return bool(values) and all(isinstance(v, float) for v in values)


def write_plots(directory: str, rows: Rows, factors: Sequence[str], metrics: Sequence[str],
                summary: Rows, replay: Callable[[int], RunResult | None] | None, score: str | None) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder = os.path.join(directory, "plots")
    os.makedirs(folder, exist_ok=True)
    written: list[str] = []
    ok = [r for r in rows if r.get("status") == "ok"]
    axes_factors = [f for f in factors if _numeric(rows, f)][:MAX_FACTORS]
    for metric in metrics:
        if not axes_factors or not _numeric(rows, metric) or len({r[metric] for r in ok}) < 2:
            continue  # a metric that is the same in every run says nothing against the factors
        figure, axes = plt.subplots(1, len(axes_factors), figsize=(4 * len(axes_factors), 3.2), squeeze=False)
        for axis, factor in zip(axes[0], axes_factors, strict=True):
            axis.scatter([float(r[factor]) for r in ok], [float(r[metric]) for r in ok], s=14)
            axis.set_xlabel(factor)
            axis.set_ylabel(metric)
            axis.grid(alpha=0.3)
        figure.tight_layout()
        path = os.path.join(folder, f"{_file_name(metric)}.png")
        _save(figure, path)
        plt.close(figure)
        written.append(path)
    if summary:
        figure, axis = plt.subplots(figsize=(max(4.0, 0.4 * len(summary)), 3.2))
        points = [int(s["point"]) for s in summary]
        rates = [float(s["success_rate"]) for s in summary]
        low = [max(0.0, r - float(s["success_low"])) for r, s in zip(rates, summary, strict=True)]
        high = [max(0.0, float(s["success_high"]) - r) for r, s in zip(rates, summary, strict=True)]
        axis.bar(points, rates, yerr=[low, high], capsize=3)
        axis.set_xlabel("design point")
        axis.set_ylabel("success rate (95% Wilson)")
        axis.set_ylim(0, 1.05)
        figure.tight_layout()
        path = os.path.join(folder, "success_rate.png")
        _save(figure, path)
        plt.close(figure)
        written.append(path)
    scored = [r for r in ok if score is not None and isinstance(r.get(score), float) and not math.isnan(float(r[score]))]
    if replay is not None and scored:
        best = min(scored, key=lambda r: (float(r[score]), int(r["run"])))  # type: ignore[index]
        worst = max(scored, key=lambda r: (float(r[score]), -int(r["run"])))  # type: ignore[index]
        figure, axis = plt.subplots(figsize=(5, 5))
        for label, row, style in (("lowest", best, "-"), ("highest", worst, "--")):
            result = replay(int(row["run"]))
            if result is None:
                continue
            for record in result.communities:
                if record.trajectory:
                    axis.plot([p[1] for p in record.trajectory], [p[2] for p in record.trajectory], style,
                              label=f"{record.name}, run {row['run']} ({label} {score})")
        axis.set_aspect("equal", adjustable="datalim")
        axis.grid(alpha=0.3)
        axis.legend(fontsize=7)
        axis.set_xlabel("x (m)")
        axis.set_ylabel("y (m)")
        figure.tight_layout()
        path = os.path.join(folder, "tracks.png")
        _save(figure, path)
        plt.close(figure)
        written.append(path)
    return written
