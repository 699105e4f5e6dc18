"""Building and writing a page (see ivpc.view for the entry points)."""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass

from ivpc.ioutil import write_atomic
from ivpc.view.alog import LogProblem
from ivpc.view.build import Inputs, build_run, resolve_inputs, run_data
from ivpc.view.encode import Blobs
from ivpc.view.page import render_page


@dataclass(frozen=True)
class ViewOutcome:
    path: str
    size: int
    problems: tuple[LogProblem, ...]
    notes: tuple[str, ...]
    vehicles: tuple[str, ...]


def _one(inputs: Inputs, blobs: Blobs) -> tuple[dict[str, object], list[LogProblem], list[str], list[str]]:
    run = build_run(inputs)
    data = run_data(run, blobs)
    vehicles = [c.name for c in run.communities if c.track is not None]
    return data, run.problems, run.notes, vehicles


def write_view(paths: Sequence[str], out: str, missions: Sequence[str] = (), title: str | None = None) -> ViewOutcome:
    inputs = resolve_inputs(paths, missions)
    blobs = Blobs()
    data, problems, notes, vehicles = _one(inputs, blobs)
    text = render_page(title or f"ivpc view: {inputs.label}", [data], blobs)
    write_atomic(out, text)
    return ViewOutcome(out, len(text.encode("utf-8")), tuple(problems), tuple(notes), tuple(vehicles))


def write_compare(runs: Sequence[Sequence[str]], out: str, titles: Sequence[str] | None = None) -> ViewOutcome:
    blobs = Blobs()
    datas: list[dict[str, object]] = []
    problems: list[LogProblem] = []
    notes: list[str] = []
    vehicles: list[str] = []
    for k, paths in enumerate(runs):
        inputs = resolve_inputs(paths)
        if titles and k < len(titles):
            inputs.label = titles[k]
        data, p, n, v = _one(inputs, blobs)
        datas.append(data)
        problems += p
        notes += n
        vehicles += v
    label = " | ".join(str(d["label"]) for d in datas)
    text = render_page(f"ivpc view: {label}", datas, blobs, compare=True)
    write_atomic(out, text)
    return ViewOutcome(out, len(text.encode("utf-8")), tuple(problems), tuple(notes), tuple(vehicles))


def default_output(paths: Sequence[str]) -> str:
    """`view.html` in the run folder (or next to the first log)."""
    first = paths[0]
    folder = first if os.path.isdir(first) else (os.path.dirname(first) or ".")
    return os.path.join(folder, "view.html")
