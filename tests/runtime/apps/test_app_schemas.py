"""Every simulated app is held to its schema (ivpc.schemas.apps): it reads only parameters the
schema declares, and its defaults are the schema's (an empty block and a block that spells out
every schema default build the same app)."""

from __future__ import annotations

import random
from pathlib import Path

import pytest

from ivpc.ir.models import Param, ProcessConfig
from ivpc.ir.span import Span
from ivpc.runtime.apps import APPS
from ivpc.runtime.apps.base import SimApp
from ivpc.schemas.apps import APP_SCHEMAS

SPAN = Span(file="t.moos", line=1)
# The parameters an app needs before it starts at all (pMarinePID refuses to start without gains).
REQUIRED = {"pMarinePID": {"YAW_PID_KP": "0.9", "YAW_PID_KD": "0.3", "YAW_PID_KI": "0.3", "MAXRUDDER": "100",
                           "SPEED_PID_KP": "1", "SPEED_PID_KD": "0", "SPEED_PID_KI": "0", "MAXTHRUST": "100",
                           "DEPTH_CONTROL": "false"},
            # pMissionEval runs without one, but evaluates at once (a problem the app reports)
            "pMissionEval": {"lead_condition": "DONE = true"},
            # uFldObstacleSim has no obstacles (a config warning) without its file.
            "uFldObstacleSim": {"obstacle_file": str(Path(__file__).resolve().parents[3] / "missions" / "obstacle_field"
                                                     / "obstacles.txt")}}


def block(app: str, params: dict[str, str]) -> ProcessConfig:
    lines = tuple(Param(name=k, value=v, raw_value=v, span=SPAN, value_span=SPAN) for k, v in params.items())
    return ProcessConfig(app=app, params=lines, span=SPAN)


def build(app: str, params: dict[str, str]) -> SimApp:
    entry = next(e for e in APPS if e.name == app)
    built = entry.factory(block(app, params), "alpha", random.Random(0))
    assert isinstance(built, SimApp), built
    return built


@pytest.mark.parametrize("app", [e.name for e in APPS])
def test_every_registered_app_has_a_schema(app: str) -> None:
    assert app.lower() in APP_SCHEMAS
    for alias in next(e for e in APPS if e.name == app).aliases:
        assert alias.lower() in APP_SCHEMAS, alias


@pytest.mark.parametrize("app", [e.name for e in APPS])
def test_the_app_uses_the_schema_defaults(app: str) -> None:
    # Building reads every parameter the app knows through its schema (a name the schema lacks
    # raises), so this also holds the app's parameter names to the schema.
    schema = APP_SCHEMAS[app.lower()]
    required = REQUIRED.get(app, {})
    plain = build(app, required)
    spelled = {spec.name: spec.default for spec in schema.params if spec.default is not None}
    explicit = build(app, {**spelled, **required})
    assert plain.config_problems == explicit.config_problems == []
    assert vars(plain)["config"] == vars(explicit)["config"]
