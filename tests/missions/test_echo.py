"""Mission Echo (seed-platform.md §13.5): bearing-line behaviors are spawned by BEARING_POINT
posts with a new name (once per name), and retire when their duration runs out."""

from __future__ import annotations

from pathlib import Path

import pytest

from ivpc.runtime.runner import CommunityRecord, Poke, RunOptions, run_missions

ROOT = Path(__file__).resolve().parents[2]
ECHO = ROOT / "missions" / "echo" / "echo.moos"


@pytest.fixture(scope="module")
def henry() -> CommunityRecord:
    pokes = (
        Poke(30.0, "BEARING_POINT", "name=bng-line-5--58 # bearing_point=-5,-58"),
        Poke(40.0, "BEARING_POINT", "name=bng-line-5--58 # bearing_point=-5,-58"),  # same click: no new spawn
        Poke(50.0, "BEARING_POINT", "name=bng-line13--124 # bearing_point=13,-124 # duration=20"),
        Poke(100.0, "AUTO_SPAWN", "true"),
        Poke(130.0, "AUTO_SPAWN", "false"),
    )
    result, diags = run_missions([str(ECHO)], RunOptions(duration=200.0, pokes=pokes))
    assert result is not None, [d.message for d in diags]
    return result.community("henry")


def test_echo_spawns_once_per_name(henry: CommunityRecord) -> None:
    assert henry.modes[0].value == "ACTIVE:SURVEYING"  # E1
    first = {c.behavior: c for c in reversed(henry.behavior_states) if c.previous == ""}
    assert first["bng-line"].state == "running"  # a bearing line produces no function: running, never active
    assert 30.0 <= first["bng-line-5--58"].time <= 31.0
    assert 50.0 <= first["bng-line13--124"].time <= 51.0
    spawned = [c.behavior for c in henry.behavior_states if c.previous == "" and c.behavior == "bng-line-5--58"]
    assert len(spawned) == 1  # E2
    assert not any(c.state == "active" for c in henry.behavior_states if c.behavior.startswith("bng-line"))


def test_echo_retires_spawned_bearing_lines(henry: CommunityRecord) -> None:
    removed = {c.behavior: c.time for c in henry.behavior_states if c.state == "removed"}
    assert "bng-line13--124" in removed and 70.0 <= removed["bng-line13--124"] <= 72.0  # duration 20
    auto = {c.behavior for c in henry.behavior_states if c.behavior.startswith("bng-line-auto-")}
    assert len(auto) >= 10  # the AUTO_SPAWN script, every 1.44 s for 30 s
    assert auto <= set(removed)  # each lived its 5-10 s and was removed
    assert "bng-line" not in removed and "bng-line-5--58" not in removed


def test_the_seed_decides_the_random_spawns_and_nothing_else_does() -> None:
    from ivpc.runtime.outputs import alog_text

    def log(seed: int) -> str:
        pokes = (Poke(5.0, "AUTO_SPAWN", "true"), Poke(25.0, "AUTO_SPAWN", "false"))
        result, _ = run_missions([str(ECHO)], RunOptions(duration=40.0, pokes=pokes, seed=seed))
        assert result is not None
        return alog_text(result, "echo.moos")

    first, again, other = log(7), log(7), log(8)
    assert first == again  # byte-identical
    assert first != other
    assert "bng-line-auto-" in first
