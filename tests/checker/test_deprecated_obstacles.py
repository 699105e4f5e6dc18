"""BHV_AvoidObstacle, BHV_AvoidObstacleV21 and BHV_AvoidObstacleX: refused as today's helm refuses
them, with the same way out.

The real pHelmIvP 24.8 (oracle-helm-check, each kind with a `poly` and nothing else) comes up
MALCONFIG for all three ("<kind> is no longer supported. Use BHV_AvoidObstacleV24 or newer
instead. Set i_understand_this_behavior_is_deprecated=true ..."), and drives (PARK -> DRIVE) when
the block sets `i_understand_this_behavior_is_deprecated` to `true`, `TRUE` or `yes`; `false` is
MALCONFIG again. `ivpc check` says the same (S008 on the Behavior line, or nothing); `ivpc run`
refuses both: without the flag as the helm does (S008), with it because the runtime does not
simulate the old behaviors (R007).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from ivpc.cli import main

MOOS = """ServerHost = localhost
ServerPort = 9000
Community  = alpha
LatOrigin  = 43.825300
LongOrigin = -70.330400
ProcessConfig = ANTLER
{
  Run = MOOSDB @ NewConsole = false
  Run = pHelmIvP @ NewConsole = false
}
ProcessConfig = pHelmIvP
{
  AppTick   = 4
  CommsTick = 4
  Behaviors = test.bhv
  Domain    = course:0:359:360
  Domain    = speed:0:5:26
}
"""

KINDS = ("BHV_AvoidObstacle", "BHV_AvoidObstacleV21", "BHV_AvoidObstacleX")


def _mission(tmp_path: Path, kind: str, flag: str | None) -> Path:
    line = "" if flag is None else f"  i_understand_this_behavior_is_deprecated = {flag}\n"
    (tmp_path / "test.bhv").write_text(f"initialize DEPLOY = true\nBehavior = {kind}\n{{\n  name = avd\n"
                                       f"  poly = pts={{-5,20:5,20:5,30:-5,30}},label=ob1\n{line}}}\n")
    (tmp_path / "test.moos").write_text(MOOS)
    return tmp_path / "test.moos"


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize(("flag", "refused"), [(None, True), ("true", False), ("TRUE", False), ("yes", False),
                                               ("false", True)])
def test_check_refuses_unless_the_flag_reads_true(tmp_path: Path, capsys: pytest.CaptureFixture[str], kind: str,
                                                  flag: str | None, refused: bool) -> None:
    code = main(["check", str(_mission(tmp_path, kind, flag))])
    out = capsys.readouterr().out
    errors = [line for line in out.splitlines() if ": error: " in line]
    if refused:
        assert code == 1
        assert len(errors) == 1 and errors[0].startswith(f"{tmp_path / 'test.bhv'}:2:1: error: {kind} is no longer "
                                                          "supported. Use BHV_AvoidObstacleV24 or newer instead.")
        assert errors[0].endswith("[S008]") and "i_understand_this_behavior_is_deprecated = true" in out
    else:
        assert code == 0 and errors == []


@pytest.mark.parametrize(("flag", "code"), [(None, "S008"), ("true", "R007")])
def test_run_refuses_both_ways_and_says_why(tmp_path: Path, capsys: pytest.CaptureFixture[str], flag: str | None,
                                            code: str) -> None:
    moos = _mission(tmp_path, "BHV_AvoidObstacleX", flag)
    status = main(["run", str(moos), "--duration", "5", "--no-plot", "--out", str(tmp_path / "out")])
    captured = capsys.readouterr()
    text = captured.out + captured.err
    assert status == 1 and f"[{code}]" in text and "BHV_AvoidObstacleV24" in text
    assert not (tmp_path / "out").exists()
