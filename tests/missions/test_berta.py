"""Mission Berta (seed-platform.md §13.6): two vehicles and a shoreside, run together from their
targ files. DEPLOY reaches both vehicles through pShare; their transits cross; each spawns an
avoid-collision behavior for the other and their closest approach stays above the behavior's
min_util_cpa_dist (8 m)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from ivpc.runtime.runner import CommunityRecord, RunOptions, RunResult, run_missions

ROOT = Path(__file__).resolve().parents[2]
FLEET = ROOT / "missions" / "berta" / "fleet.toml"
MIN_UTIL_CPA = 8.0


@pytest.fixture(scope="module")
def berta(tmp_path_factory: pytest.TempPathFactory) -> RunResult:
    out = tmp_path_factory.mktemp("berta")
    subprocess.run([sys.executable, "-m", "ivpc", "targ", str(FLEET), "--out", str(out)], check=True,
                   capture_output=True, cwd=ROOT)
    files = [str(out / f"targ_{name}.moos") for name in ("henry", "gilda", "shoreside")]
    result, diags = run_missions(files, RunOptions(duration=300.0))
    assert result is not None, [d.message for d in diags]
    return result


def test_berta_deploy_reaches_both_vehicles_through_pshare(berta: RunResult) -> None:
    for name in ("henry", "gilda"):
        vehicle = berta.community(name)
        deploys = [m for m in vehicle.messages if m.var == "DEPLOY" and m.source == "pShare"]
        assert deploys and deploys[0].community == "shoreside" and deploys[0].value == "true"
        assert vehicle.modes[0].value == "ACTIVE:LOITERING"
        reports = [m for m in vehicle.messages if m.var == "NODE_REPORT"]
        other = "gilda" if name == "henry" else "henry"
        assert reports and all(m.community == other for m in reports)
    shore = berta.community("shoreside")
    assert {m.community for m in shore.messages if m.var == "NODE_REPORT"} == {"henry", "gilda"}


def test_berta_vehicles_cross_and_avoid_each_other(berta: RunResult) -> None:
    henry, gilda = berta.community("henry"), berta.community("gilda")
    # the spawned behavior's name ends with the CONTACT_INFO name (avd_<other>)
    assert any(c.behavior.endswith("avd_gilda") for c in henry.behavior_states)
    assert any(c.behavior.endswith("avd_henry") for c in gilda.behavior_states)
    assert any(c.behavior.endswith("avd_gilda") and c.state == "active" for c in henry.behavior_states)
    (a, b, distance, when), = [(a, b, d, t) for a, b, d, t in _approaches(berta)]
    assert {a, b} == {"henry", "gilda"}
    assert distance > MIN_UTIL_CPA, f"closest approach {distance:.1f} m at {when:.0f} s"
    # they did cross: henry starts west of gilda and loiters east of her (x=125 vs x=0) before the
    # shoreside's first permutation at 180 s
    def x_at(record: CommunityRecord, t: float) -> float:
        return next(r[1] for r in record.trajectory if r[0] >= t)

    assert x_at(henry, 0.0) < x_at(gilda, 0.0) and x_at(henry, 150.0) > x_at(gilda, 150.0) + 60.0


def _approaches(result: RunResult) -> list[tuple[str, str, float, float]]:
    from ivpc.runtime.runner import closest_approaches

    return closest_approaches(result.communities)


def test_berta_from_the_command_line_writes_per_community_outputs(tmp_path: Path) -> None:
    import json

    from ivpc.cli import main
    from ivpc.runtime.alog import parse_alog

    subprocess.run([sys.executable, "-m", "ivpc", "targ", str(FLEET), "--out", str(tmp_path)], check=True,
                   capture_output=True, cwd=ROOT)
    files = [str(tmp_path / f"targ_{name}.moos") for name in ("henry", "gilda", "shoreside")]
    out = tmp_path / "out"
    assert main(["run", *files, "--duration", "40", "--out", str(out), "-q", "--no-plot"]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["gilda.alog", "gilda.csv", "henry.alog", "henry.csv", "run.alog",
                                                     "shoreside.alog", "summary.json"]
    _, rows = parse_alog((out / "run.alog").read_text())
    assert {r.source.rsplit("@", 1)[-1] for r in rows} == {"henry", "gilda", "shoreside"}
    assert [r.time for r in rows] == sorted(r.time for r in rows)
    _, henry_rows = parse_alog((out / "henry.alog").read_text())
    assert henry_rows and not any("@" in r.source for r in henry_rows)
    assert len(henry_rows) < len(rows)
    summary = json.loads((out / "summary.json").read_text())
    assert [(c["a"], c["b"]) for c in summary["closest_approaches"]] == [("henry", "gilda")]
    assert summary["vehicles"]["shoreside"]["has_helm"] is False
