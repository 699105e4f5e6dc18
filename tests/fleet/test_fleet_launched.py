"""`ivpc check launch.sh` and `ivpc run launch.sh -- ARGS`: the script is traced, then what it makes
is checked (diagnostics on the templates' lines) or what it would launch is run."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from ivpc.commands.check import run as check
from ivpc.commands.run import run as run_mission

pytestmark = pytest.mark.skipif(shutil.which("bash") is None, reason="the trace runs launch scripts under bash")

BERTA = Path(__file__).resolve().parents[2] / "missions" / "berta"


def _berta(tmp_path: Path) -> Path:
    mission = tmp_path / "berta"
    shutil.copytree(BERTA, mission, ignore=shutil.ignore_patterns("targ_*", ".ivpc-targ.json", "fleet.toml"))
    return mission


def test_check_a_launch_script_points_at_the_templates(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    mission = _berta(tmp_path)
    bhv = mission / "meta_vehicle.bhv"
    lines = bhv.read_text().splitlines()
    index = next(i for i, line in enumerate(lines) if line.strip().lower().startswith("speed"))
    lines[index] = lines[index].split("=")[0] + "= fast"
    bhv.write_text("\n".join(lines) + "\n")
    status = check([str(mission / "launch.sh"), "--no-semantic", "--format", "json"])
    out = capsys.readouterr().out
    findings = json.loads(out)["diagnostics"]
    assert status == 1
    located = [f for f in findings if f["severity"] == "error"]
    assert located and all(f["span"]["file"].endswith("meta_vehicle.bhv") for f in located), located
    assert any(f["span"]["line"] == index + 1 for f in located)
    assert "ivpc-trace-" not in out and "ivpc-launch-" not in out
    assert sorted(p.name for p in mission.iterdir()) == sorted(p.name for p in BERTA.iterdir()
                                                                if not p.name.startswith(("targ_", ".ivpc-targ", "fleet.toml")))


def test_check_a_launch_script_that_makes_nothing(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    script = tmp_path / "launch.sh"
    script.write_text("#!/bin/bash\necho nothing to do\n")
    assert check([str(script)]) == 1
    assert "F037" in capsys.readouterr().out


def test_run_a_launch_script_runs_what_it_would_launch(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    mission = _berta(tmp_path)
    out = tmp_path / "run"
    status = run_mission([str(mission / "launch.sh"), "--duration", "5", "--no-plot", "--out", str(out), "--", "10"])
    assert status == 0, capsys.readouterr().err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["end_time"] == 5.0
    assert sorted(p.name for p in out.glob("*.csv")) == ["gilda.csv", "henry.csv"]
    assert not list(mission.glob("targ_*"))  # the user's folder is not touched


def test_launch_script_arguments_need_one_script(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    mission = _berta(tmp_path)
    assert run_mission([str(mission / "launch.sh"), str(mission / "launch.sh")]) == 2
    assert "one launch script" in capsys.readouterr().err
