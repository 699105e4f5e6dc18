"""`ivpc sweep` end to end on Alpha (short runs): every factor kind changes what the runs do, the
results do not depend on the number of workers, --resume runs only what is missing, failures are
rows, and a bad factor is refused before any run."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from ivpc.cli import main

ROOT = Path(__file__).resolve().parents[2]
ALPHA = ROOT / "missions" / "alpha" / "alpha.moos"


def _rows(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def _sweep(*args: str) -> int:
    return main(["sweep", *args, "--quiet", "--no-plots"])


def test_behavior_and_app_factors_and_identical_results_for_any_worker_count(tmp_path: Path) -> None:
    common = [str(ALPHA), "--vary", "waypt_survey.speed=1,2.5", "--vary", "uSimMarine.start_x=0,30",
              "--duration", "40", "--metric", "max:NAV_SPEED", "--metric", "min:NAV_X", "--seed", "3"]
    assert _sweep(*common, "-j", "1", "--out", str(tmp_path / "one")) == 0
    assert _sweep(*common, "-j", "2", "--out", str(tmp_path / "two")) == 0
    one = (tmp_path / "one" / "results.csv").read_text()
    assert one == (tmp_path / "two" / "results.csv").read_text()
    rows = _rows(tmp_path / "one" / "results.csv")
    assert [(r["waypt_survey.speed"], r["uSimMarine.start_x"]) for r in rows] == [
        ("1.0", "0.0"), ("1.0", "30.0"), ("2.5", "0.0"), ("2.5", "30.0")]
    assert all(r["status"] == "ok" and r["mission_time"] == "40.0" for r in rows)
    # the behavior's speed is what the vehicle reaches; the simulator starts where it is told
    assert float(rows[0]["max:NAV_SPEED"]) <= 1.05 < 2.4 <= float(rows[2]["max:NAV_SPEED"])
    assert float(rows[0]["min:NAV_X"]) == pytest.approx(0.0, abs=0.5)
    assert float(rows[1]["min:NAV_X"]) == pytest.approx(30.0, abs=0.5)
    assert len({r["hash"] for r in rows}) == 4 and len({r["seed"] for r in rows}) == 4
    table = pq.read_table(tmp_path / "one" / "results.parquet").to_pylist()
    assert [t["max:NAV_SPEED"] for t in table] == [float(r["max:NAV_SPEED"]) for r in rows]
    summary = _rows(tmp_path / "one" / "summary.csv")
    assert len(summary) == 4 and summary[0]["success_rate"] == "1.0"


def test_macro_and_poke_factors_from_a_sweep_file(tmp_path: Path) -> None:
    mission = tmp_path / "m.moos"
    mission.write_text(ALPHA.read_text().replace("START_Y       = 0", "START_Y       = $(SY)"))
    (tmp_path / "alpha.bhv").write_text((ALPHA.parent / "alpha.bhv").read_text())
    sweep = tmp_path / "sweep.toml"
    sweep.write_text('''mission = "m.moos"
[run]
duration = 30
[factors]
"-D:SY" = [0, -25]
"poke:0:DEPLOY" = ["true", "false"]
[metrics]
variables = ["max:NAV_Y"]
conditions = { deployed = "DEPLOY = true" }
''')
    assert _sweep(str(sweep), "-j", "2", "--out", str(tmp_path / "out")) == 0
    rows = _rows(tmp_path / "out" / "results.csv")
    assert [(r["-D:SY"], r["poke:0:DEPLOY"]) for r in rows] == [
        ("0.0", "true"), ("0.0", "false"), ("-25.0", "true"), ("-25.0", "false")]
    assert [float(r["max:NAV_Y"]) for r in rows][2:] == [pytest.approx(-25, abs=0.5)] * 2
    moved = [float(r["distance:alpha"]) for r in rows]
    assert moved[0] > 10 and moved[1] == 0.0 and moved[2] > 10 and moved[3] == 0.0
    assert [r["when:deployed"] for r in rows] == ["0.0", "", "0.0", ""]


def test_resume_runs_only_what_is_missing(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    args = [str(ALPHA), "--vary", "waypt_survey.speed=1,2,3", "--duration", "20", "-j", "1", "--out", str(out)]
    assert _sweep(*args) == 0
    before = (out / "results.csv").read_text()
    journal = (out / "runs.jsonl").read_text().splitlines()
    kept = [json.loads(line) for line in journal[:1]]
    (out / "runs.jsonl").write_text(journal[0] + "\n" + journal[1][:20])  # one run lost, one torn by a kill
    (out / "results.csv").unlink()
    assert main(["sweep", *args, "--resume", "--no-plots"]) == 0
    assert "1 kept from an earlier sweep" in capsys.readouterr().out
    assert (out / "results.csv").read_text() == before
    assert kept[0]["hash"] in before


def test_a_run_over_its_wall_limit_is_a_failed_row(tmp_path: Path) -> None:
    out = tmp_path / "out"
    assert _sweep(str(ALPHA), "--vary", "waypt_survey.speed=1,2", "--duration", "60", "--wall-limit", "1e-6",
                  "-j", "1", "--out", str(out)) == 0
    rows = _rows(out / "results.csv")
    assert [r["status"] for r in rows] == ["failed", "failed"]
    assert all("wall limit" in r["error"] for r in rows)
    assert [r["success_rate"] for r in _rows(out / "summary.csv")] == ["0.0", "0.0"]


@pytest.mark.parametrize(("vary", "words"), [
    ("waypt_survey.speed=-1,2", "factor `waypt_survey.speed` = -1: `speed`: -1 is out of range"),
    ("waypt_survy.speed=1", "did you mean `waypt_survey.speed`?"),
    ("uSimMarine.start_xx=1", "`start_xx` is not a parameter of uSimMarine"),
    ("uSimMarine.start_x=left", "`left` is not a number"),
    ("waypt_survey.speed=uniform(1,2)", "a grid needs levels"),
])
def test_a_bad_factor_is_refused_before_any_run(tmp_path: Path, capsys: pytest.CaptureFixture[str], vary: str,
                                                words: str) -> None:
    assert _sweep(str(ALPHA), "--vary", vary, "--out", str(tmp_path / "out")) == 1
    err = capsys.readouterr().err
    assert words in err, err
    assert not (tmp_path / "out").exists()


def test_usage_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert _sweep(str(tmp_path / "none.moos")) == 2
    assert "cannot read the mission" in capsys.readouterr().err
    assert _sweep(str(ALPHA), "--vary", "x.y") == 2
    assert _sweep(str(ALPHA), "--vary", "-D:X") == 2  # read as a factor, not as the -D option
    assert "--vary '-D:X': expected NAME=VALUES" in capsys.readouterr().err
    assert _sweep(str(tmp_path / "none.toml")) == 2


def test_problems_found_after_reading_point_at_their_key(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(f'mission = "{ALPHA}"\n[run]\nuntil = "RETURN = = true"\n[requirements]\nok = "always (NAV_X > 0)"\n'
                     'bad = "always (NAV_X >"\n[factors]\n"waypt_survey.sped" = [1]\n')
    assert _sweep(str(sweep)) == 1
    err = capsys.readouterr().err.splitlines()
    assert any(line.startswith(f"ivpc sweep: {sweep}:3:1: until 'RETURN = = true'") for line in err), err
    assert any(line.startswith(f"ivpc sweep: {sweep}:6:1: requirement bad") for line in err), err


def test_the_grade_of_a_self_grading_mission_is_a_metric(tmp_path: Path) -> None:
    graded = ROOT / "missions" / "graded" / "waypoint" / "waypoint.moos"
    sweep = tmp_path / "sweep.toml"
    # pMissionEval passes when the vehicle ends near (30,-90): a survey that stops at (80,-90) fails
    sweep.write_text(f'mission = "{graded}"\n[factors]\n"waypt_survey.points" = ["30,-40:80,-40:80,-90:30,-90", '
                     '"30,-40:80,-40:80,-90"]\n')
    assert _sweep(str(sweep), "-j", "2", "--out", str(tmp_path / "out")) == 0
    rows = _rows(tmp_path / "out" / "results.csv")
    assert [(r["grade"], r["passed"]) for r in rows] == [("pass", "1.0"), ("fail", "0.0")]
    assert float(rows[0]["waypoint.x"]) < 45 < float(rows[1]["waypoint.x"])
    assert [r["success_rate"] for r in _rows(tmp_path / "out" / "summary.csv")] == ["1.0", "0.0"]
