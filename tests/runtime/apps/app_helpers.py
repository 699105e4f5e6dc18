"""Helpers for the simulated-app tests: a ProcessConfig block from text, and a small community."""

from __future__ import annotations

import random

import pytest

from ivpc.grammar.moos_parser import parse_moos
from ivpc.ir.models import ProcessConfig
from ivpc.runtime.apps import factory_for
from ivpc.runtime.apps.base import ConfigProblem, SimApp
from ivpc.runtime.moosdb import Message, MoosApp, Scheduler


def block_from(app: str, body: str) -> ProcessConfig:
    """`ProcessConfig = app { body }` parsed by the real .moos parser (so values are MOOS-stripped)."""
    moos, diagnostics = parse_moos(f"ProcessConfig = {app}\n{{\n{body}\n}}\n", path="test.moos")
    block = moos.block(app)
    assert block is not None, diagnostics
    return block


def build(app: str, body: str = "", *, community: str = "alpha", seed: int = 1, **kwargs: object) -> MoosApp:
    factory = factory_for(app)
    assert factory is not None
    result = factory(block_from(app, body), community, random.Random(seed), **kwargs)  # type: ignore[arg-type]
    if not isinstance(result, MoosApp):
        pytest.fail(f"{app} did not build: {result}")
    return result


def problems_of(app: str, body: str) -> list[ConfigProblem]:
    factory = factory_for(app)
    assert factory is not None
    result = factory(block_from(app, body), "alpha", random.Random(1))
    if isinstance(result, SimApp):
        return result.config_problems
    assert isinstance(result, list)
    return result


Posted = tuple[float, str, str | float]


def drive(apps: list[MoosApp], until: float, *, pokes: list[tuple[float, str, str | float]] | None = None,
          sources: tuple[str, ...] | None = None) -> tuple[list[Posted], Scheduler]:
    """Run `apps` in one community until `until`, posting `pokes` (time, var, value) from a poke
    source at their times; every post of the apps (or of `sources`) as (time, var, value)."""
    sched = Scheduler()
    for app in apps:
        sched.add(app)
    names = sources or tuple(a.name for a in apps)
    posts: list[Posted] = []
    sched.db.observers.append(lambda m: posts.append((m.time, m.var, m.value)) if m.source in names else None)
    for when, var, value in sorted(pokes or [], key=lambda p: p[0]):
        sched.run_until(when)
        sched.db.publish(Message(var, value, "poke", when))
    sched.run_until(until)
    return posts, sched
