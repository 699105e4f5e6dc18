"""`ivpc helm`: run a mission's helm (or a lone .bhv) against a script and read its posts."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from ivpc.cli import main

ROOT = Path(__file__).resolve().parents[2]
ALPHA = ROOT / "missions" / "alpha" / "alpha.moos"


def _script(tmp_path: Path, posts: list[dict[str, object]], name: str = "script.json") -> str:
    path = tmp_path / name
    path.write_text(json.dumps(posts))
    return str(path)


def _lines(text: str) -> list[dict[str, object]]:
    return [json.loads(line) for line in text.splitlines() if line.strip()]


def test_alpha_helm_heads_for_the_first_waypoint(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    if not ALPHA.exists():
        pytest.skip("missions/alpha is not in this tree")
    script = _script(tmp_path, [
        {"t": 0, "nav": {"x": 0, "y": 0, "heading": 180, "speed": 0}},
        {"t": 0, "var": "MOOS_MANUAL_OVERIDE", "value": "false"},
        {"t": 0, "var": "DEPLOY", "value": "true"},
    ])
    code = main(["helm", str(ALPHA), "--script", script, "--until", "2", "--var", "DESIRED_HEADING",
                 "--var", "DESIRED_SPEED"])
    assert code == 0
    posts = _lines(capsys.readouterr().out)
    heading = [p["value"] for p in posts if p["var"] == "DESIRED_HEADING"]
    speed = [p["value"] for p in posts if p["var"] == "DESIRED_SPEED"]
    # (60,-40) from the origin is at bearing 123.7 degrees; the survey speed is 2.0.
    assert heading and all(isinstance(h, float) and abs(h - 124.0) <= 1.0 for h in heading)
    assert speed and set(speed) == {2.0}


def test_out_writes_json_lines_and_a_run_is_deterministic(tmp_path: Path) -> None:
    bhv = tmp_path / "one.bhv"
    bhv.write_text("initialize DEPLOY = true\nBehavior = BHV_ConstantSpeed\n{\n  name = cs\n  speed = 1.2\n"
                   "  duration = no-time-limit\n}\n")
    first, second = tmp_path / "a.jsonl", tmp_path / "b.jsonl"
    args = [str(bhv), "--nav", "0,0,0,0", "--engage", "--until", "3", "--domain", "speed:0:4:21"]
    assert main(["helm", *args, "--out", str(first)]) == 0
    assert main(["helm", *args, "--out", str(second)]) == 0
    assert first.read_bytes() == second.read_bytes()
    posts = _lines(first.read_text())
    speeds = {p["value"] for p in posts if p["var"] == "DESIRED_SPEED" and p["value"] != 0.0}
    assert len(speeds) == 1 and float(str(speeds.pop())) == pytest.approx(1.2)
    assert all(p["source"] == "pHelmIvP" for p in posts)


def test_toml_script_and_all_includes_the_script_posts(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bhv = tmp_path / "one.bhv"
    bhv.write_text("Behavior = BHV_ConstantSpeed\n{\n  name = cs\n  speed = 1\n  duration = no-time-limit\n}\n")
    script = tmp_path / "s.toml"
    script.write_text('until = 1.5\n[[post]]\nt = 0\nvar = "MOOS_MANUAL_OVERIDE"\nvalue = "false"\n'
                      '[[post]]\nt = 0\nnav = { x = 0, y = 0, heading = 0, speed = 0 }\n')
    assert main(["helm", str(bhv), "--script", str(script), "--domain", "speed:0:4:21", "--all"]) == 0
    posts = _lines(capsys.readouterr().out)
    assert any(p["source"] == "uScript" and p["var"] == "NAV_X" for p in posts)
    assert max(float(str(p["t"])) for p in posts) == 1.5


def test_a_mission_with_errors_exits_1_with_diagnostics(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bhv = tmp_path / "bad.bhv"
    bhv.write_text("Behavior = BHV_NoSuchThing\n{\n  name = x\n}\n")
    assert main(["helm", str(bhv)]) == 1
    err = capsys.readouterr().err
    assert "R001" in err and "Traceback" not in err


def test_a_bad_script_exits_1(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bhv = tmp_path / "one.bhv"
    bhv.write_text("Behavior = BHV_ConstantSpeed\n{\n  name = cs\n  speed = 1\n}\n")
    script = _script(tmp_path, [{"t": 0, "var": "DEPLOY"}])
    assert main(["helm", str(bhv), "--script", script]) == 1
    assert "R010" in capsys.readouterr().err
    broken = tmp_path / "broken.json"
    broken.write_text("[{")
    assert main(["helm", str(bhv), "--script", str(broken)]) == 1


def test_usage_errors_exit_2(tmp_path: Path) -> None:
    assert main(["helm", os.path.join(str(tmp_path), "missing.bhv")]) == 2
    bhv = tmp_path / "one.bhv"
    bhv.write_text("Behavior = BHV_ConstantSpeed\n{\n  name = cs\n  speed = 1\n}\n")
    assert main(["helm", str(bhv), "--nav", "1,2"]) == 2
    assert main(["helm", str(bhv), "--domain", "speed:0"]) == 2


def test_a_parse_error_is_rendered_with_its_location(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bhv = tmp_path / "perr.bhv"
    bhv.write_text("Behavior = BHV_ConstantSpeed\n{\n  name = cs\n  condition = (A=1) and B=2\n}\n")
    assert main(["helm", str(bhv)]) == 1
    err = capsys.readouterr().err
    assert "perr.bhv:4:" in err and "P100" in err and "Traceback" not in err


def test_the_runtime_does_not_import_the_checker() -> None:
    import subprocess
    import sys

    code = ("import sys, ivpc.runtime.helm, ivpc.runtime.helm_script, ivpc.runtime.moosdb; "
            "print([m for m in sys.modules if m.startswith('ivpc.checker')])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    assert out.stdout.strip() == "[]"


def test_moos_helm_settings_are_read_from_the_phelmivp_block(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "m.bhv").write_text("Behavior = BHV_ConstantSpeed\n{\n  name = cs\n  speed = 1\n"
                                    "  duration = no-time-limit\n}\n")
    (tmp_path / "m.moos").write_text(
        "Community = henry\nProcessConfig = pHelmIvP\n{\n  AppTick = 2\n  Behaviors = m.bhv\n"
        "  Domain = speed:0:4:21\n  START_ENGAGED = true\n  START_ENGAGED = false\n}\n")
    assert main(["helm", str(tmp_path / "m.moos"), "--nav", "0,0,0,0", "--until", "2",
                 "--var", "IVPHELM_ENGAGED", "--var", "DESIRED_SPEED"]) == 0
    posts = _lines(capsys.readouterr().out)
    assert posts[0]["var"] == "IVPHELM_ENGAGED" and posts[0]["value"] == "ENGAGED"  # the first line sticks
    assert [p["t"] for p in posts if p["var"] == "DESIRED_SPEED"] == [1.0, 1.5, 2.0]  # AppTick 2
