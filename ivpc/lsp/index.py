"""What the editor features know about a mission: its IR per vehicle, as the last check loaded it.

A `MissionIndex` is built by the worker after the fast check of a mission (the loads are the ones
that check made, from the load cache), and completed with the mode witnesses after the Z3 pass
(the mode analysis that pass computed, not a new one). Requests only read it; nothing here runs
Z3 or reads a file.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import TypeVar

from ivpc.checker.config import CheckConfig
from ivpc.ir.models import Behavior, BehaviorFile, MoosFile, ProcessConfig
from ivpc.ir.modes import ModeEntry
from ivpc.ir.span import Span
from ivpc.ir.xref import Access


@dataclass
class VehicleView:
    """One expansion of the mission: a vehicle (or the only one), its files, macros and variables."""

    vehicle: str | None
    moos: MoosFile | None
    bhvs: list[BehaviorFile]
    macros: dict[str, str]
    accesses: list[Access]


@dataclass
class MissionIndex:
    root: str
    config: CheckConfig
    views: list[VehicleView]
    fleet: str | None = None
    # (mode variable, full value) -> vehicle -> witness (the inputs that reach it); filled after
    # the Z3 pass. `unreachable` lists the values the pass proved unreachable.
    witnesses: dict[tuple[str, str], dict[str | None, dict[str, object]]] = field(default_factory=dict)
    unreachable: set[tuple[str, str]] = field(default_factory=set)
    complete: bool = False

    def vehicles(self) -> list[str]:
        return [v.vehicle for v in self.views if v.vehicle]

    # ---- what is in a file ------------------------------------------------------------------
    def behaviors_in(self, path: str) -> list[Behavior]:
        return _unique_by_span(b for v in self.views for f in v.bhvs for b in f.behaviors if _in(b.span, path))

    def modes_in(self, path: str) -> list[ModeEntry]:
        return _unique_by_span(e for v in self.views for f in v.bhvs for e in f.modes if _in(e.span, path))

    def blocks_in(self, path: str) -> list[ProcessConfig]:
        return _unique_by_span(b for v in self.views if v.moos for b in v.moos.blocks if _in(b.span, path))

    def antler_spans_in(self, path: str) -> list[Span]:
        return _unique_spans(v.moos.antler.span for v in self.views
                             if v.moos and v.moos.antler and _in(v.moos.antler.span, path))

    def behavior_at(self, path: str, line: int) -> Behavior | None:
        """The behavior block containing 1-based `line` of `path`."""
        for b in self.behaviors_in(path):
            if _contains(b.span, b.close_span, line):
                return b
        return None

    def block_at(self, path: str, line: int) -> ProcessConfig | None:
        for b in self.blocks_in(path):
            if _contains(b.span, b.close_span, line):
                return b
        return None

    # ---- variables ---------------------------------------------------------------------------
    def accesses(self, var: str) -> list[tuple[str | None, Access]]:
        """Every (vehicle, access) of `var`, one per distinct source and place."""
        seen: set[tuple[str, str, str, int]] = set()
        out = []
        for v in self.views:
            for a in v.accesses:
                if a.var != var:
                    continue
                key = (a.kind, a.source, a.span.file if a.span else "", a.span.line if a.span else 0)
                if key not in seen:
                    seen.add(key)
                    out.append((v.vehicle, a))
        return out

    def variables(self) -> list[str]:
        return sorted({a.var for v in self.views for a in v.accesses})

    def posted_values(self, var: str) -> list[str]:
        """The constants the mission posts to `var` (initialize values, flags, buttons, modes)."""
        values = [a.value for _, a in self.accesses(var) if a.kind == "write" and a.value is not None]
        values += [e.full_value for e in self.mode_entries() if e.var == var]
        values += [e.full_else_value for e in self.mode_entries() if e.var == var and e.full_else_value]
        return list(dict.fromkeys(v for v in values if v))

    # ---- modes ---------------------------------------------------------------------------------
    def mode_entries(self) -> list[ModeEntry]:
        return _unique_by_span(e for v in self.views for f in v.bhvs for e in f.modes)

    def mode_variables(self) -> list[str]:
        return list(dict.fromkeys(e.var for e in self.mode_entries()))

    def mode_value_spans(self, var: str, value: str) -> list[Span]:
        """Where `var` gets `value`: the `set` line of the block (or its else value)."""
        out = []
        for e in self.mode_entries():
            if e.var.lower() != var.lower():
                continue
            if e.full_value == value and e.span is not None:
                out.append(e.span)
            elif e.full_else_value == value and (e.else_span or e.span) is not None:
                out.append(e.else_span or e.span)  # type: ignore[arg-type]
        return _unique_spans(out)

    # ---- macros --------------------------------------------------------------------------------
    def macro_values(self, name: str) -> dict[str | None, str]:
        return {v.vehicle: v.macros[name] for v in self.views if name in v.macros}

    def macro_names(self) -> list[str]:
        return sorted({name for v in self.views for name in v.macros})

    def files(self) -> set[str]:
        out = {os.path.abspath(self.root)}
        for v in self.views:
            if v.moos:
                out.add(os.path.abspath(v.moos.path))
            out |= {os.path.abspath(f.path) for f in v.bhvs}
        return out


def _in(span: Span | None, path: str) -> bool:
    return span is not None and os.path.abspath(span.file) == path


def _contains(start: Span, close: Span | None, line: int) -> bool:
    end = close.line if close is not None and close.file == start.file else start.end_line or start.line
    return start.line <= line <= end


_T = TypeVar("_T", Behavior, ModeEntry, ProcessConfig)


def _unique_by_span(items: Iterator[_T]) -> list[_T]:
    seen: set[tuple[str, int, int]] = set()
    out = []
    for item in items:
        span = item.span
        key = (os.path.abspath(span.file), span.line, span.col) if span else ("", 0, 0)
        if key not in seen:
            seen.add(key)
            out.append(item)
    return out


def _unique_spans(spans: Iterator[Span] | list[Span]) -> list[Span]:
    seen: set[tuple[str, int, int]] = set()
    out = []
    for span in spans:
        key = (os.path.abspath(span.file), span.line, span.col)
        if key not in seen:
            seen.add(key)
            out.append(span)
    return out


def build_index(root: str, config: CheckConfig) -> MissionIndex:
    """The index of the mission checked as `ivpc check ROOT` (the check just made fills the load
    cache, so this re-reads nothing)."""
    from ivpc.checker.engine import CheckOptions, define_sets, is_fleet_file
    from ivpc.checker.missions import load_missions, mission_xref

    missions, _ = load_missions(root, {}, None, (), config, context=True)
    macros: dict[str | None, dict[str, str]] = {}
    fleet = None
    if is_fleet_file(root):
        from ivpc.fleet.checks import fleet_check_runs

        fleet = root
        runs, _ = fleet_check_runs(root)
        for run in runs:
            macros.setdefault(run.community or None, {}).update(run.macros)
    else:
        for vehicle, defines, _unknown in define_sets(CheckOptions(config=config)):
            macros[vehicle] = dict(defines)
    views = [
        VehicleView(m.vehicle, m.moos, list(m.bhvs), macros.get(m.vehicle, {}), mission_xref(m, missions))
        for m in missions
        if m.moos is not None or m.bhvs
    ]
    return MissionIndex(root=root, config=config, views=views, fleet=fleet)


def add_witnesses(index: MissionIndex) -> None:
    """The mode witnesses of the Z3 pass that just ran (its analyses are cached per file)."""
    from ivpc.checker.semantic import mission_analysis
    from ivpc.checker.smt.decide import SolverConfig

    solver = SolverConfig.from_settings(index.config.z3_rlimit, index.config.z3_timeout_ms)
    for view in index.views:
        for bhv in view.bhvs:
            if not bhv.modes:
                continue
            analysis = mission_analysis(bhv, view.moos, solver, index.config.external)
            for info in analysis.values:
                reached = analysis.reachable.get(info.var, {})
                if info.value in reached:
                    index.witnesses.setdefault((info.var, info.value), {})[view.vehicle] = dict(reached[info.value])
                else:
                    index.unreachable.add((info.var, info.value))
    index.complete = True
