"""Mission COLREGS (missions/colregs): two vehicles on crossing courses, each with today's contact
manager (pContactMgrV20) and an AvdColregsV22 template. ben comes from abe's starboard side, so
abe gives way (rule 15/16) and passes astern of ben, who stands on (rule 17); both reach their
points and stop: the run ends by itself."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from ivpc.cli import main
from ivpc.runtime.runner import CommunityRecord, RunOptions, RunResult, closest_approaches, run_missions

ROOT = Path(__file__).resolve().parents[2]
MISSION = ROOT / "missions" / "colregs"
FILES = [str(MISSION / "abe.moos"), str(MISSION / "ben.moos")]
MIN_UTIL_CPA = 8.0


@pytest.fixture(scope="module")
def colregs() -> RunResult:
    result, diags = run_missions(FILES, RunOptions())
    assert result is not None, [d.message for d in diags]
    return result


def _modes(record: CommunityRecord, var: str) -> list[str]:
    seen: list[str] = []
    for m in record.messages:
        if m.var == var and m.source == "pHelmIvP" and isinstance(m.value, str) and (not seen or seen[-1] != m.value):
            seen.append(m.value)
    return seen


def test_colregs_runs_to_its_natural_end(colregs: RunResult) -> None:
    assert colregs.stop_reason == "every vehicle idle and stopped", colregs.stop_reason
    for name, goal in (("abe", (0.0, 240.0)), ("ben", (-140.0, 120.0))):
        record = colregs.community(name)
        last = record.trajectory[-1]
        assert math.dist(last[1:3], goal) < 10.0 and abs(last[4]) < 0.05, (name, last)
        assert any(m.var == "MISSION" and m.value == "complete" for m in record.messages)
        assert record.errors == []


def test_the_helm_asks_the_contact_manager_and_spawns_on_its_alert(colregs: RunResult) -> None:
    for name, other in (("abe", "ben"), ("ben", "abe")):
        record = colregs.community(name)
        requests = [m.value for m in record.messages if m.var == "BCM_ALERT_REQUEST"]
        assert requests == ["id=avdcol_, on_flag=CONTACT_INFO=name=$[VNAME] # contact=$[VNAME],alert_range=60, "
                            "cpa_range=70"]
        infos = [m for m in record.messages if m.var == "CONTACT_INFO" and m.source == "pContactMgrV20"]
        assert infos and infos[0].value == f"name={other} # contact={other}"
        spawned = [c for c in record.behavior_states if c.behavior == f"avdcol_{other}"]
        assert [c.state for c in spawned][:2] == ["running", "active"] and spawned[-1].state == "removed"


def test_abe_gives_way_astern_and_ben_stands_on(colregs: RunResult) -> None:
    abe, ben = colregs.community("abe"), colregs.community("ben")
    assert _modes(abe, "COLREGS_AVOID_MODE_BEN")[:3] == ["none", "giveway:stern", "cpa"]
    assert _modes(ben, "COLREGS_AVOID_MODE_ABE")[:3] == ["none", "standon:stern", "cpa"]
    assert _modes(abe, "COLREGS_AVOID_MODE_BEN")[-1] == "complete"
    (_, _, distance, _), = closest_approaches(colregs.communities)
    assert distance > MIN_UTIL_CPA
    # abe crosses ben's track (y = 120) only once ben is west of it: astern, never ahead
    for row in abe.trajectory:
        if row[2] >= 120.0:
            ben_x = next(r[1] for r in reversed(ben.trajectory) if r[0] <= row[0])
            assert ben_x < row[1], f"abe crossed ahead of ben at t={row[0]:.1f}"
            break
    # ben stands on: its heading stays within a few degrees of west while abe gives way
    posts = [(m.time, m.value) for m in abe.messages if m.var == "COLREGS_AVOID_MODE_BEN"]
    start = next(t for t, v in posts if v == "giveway:stern")
    end = next(t for t, v in posts if t > start and v != "giveway:stern")
    window = [r for r in ben.trajectory if start <= r[0] <= end]
    assert window and all(abs(r[3] - 270.0) < 5.0 for r in window)


def test_colregs_is_clean_under_ivpc_check(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", *FILES]) == 0
    assert "no problems found" in capsys.readouterr().out
