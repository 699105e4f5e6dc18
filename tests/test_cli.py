from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from ivpc.cli import COMMANDS, main


def test_help_lists_every_command(capsys: object) -> None:
    assert main(["--help"]) == 0
    out = capsys.readouterr().out  # type: ignore[attr-defined]
    for command in COMMANDS:
        assert command.name in out


def test_unknown_command_suggests_and_exits_2(capsys: object) -> None:
    assert main(["chek"]) == 2
    err = capsys.readouterr().err  # type: ignore[attr-defined]
    assert "did you mean 'check'" in err


def test_no_arguments_is_a_usage_error() -> None:
    assert main([]) == 2


def test_python_dash_m_works() -> None:
    p = subprocess.run([sys.executable, "-m", "ivpc", "--version"], capture_output=True, text=True)
    assert p.returncode == 0 and p.stdout.startswith("ivpc ")


def test_help_does_not_import_heavy_modules() -> None:
    code = "import sys; from ivpc.cli import main; main(['--help']); print(sorted(m for m in ('z3','numpy','lark') if m in sys.modules))"
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert p.stdout.strip().endswith("[]")


def test_an_output_file_that_cannot_be_written_is_a_one_line_error(tmp_path: object, capsys: object) -> None:
    from pathlib import Path

    target = str(Path(str(tmp_path)) / "no-such-folder" / "report.json")
    mission = str(Path(__file__).resolve().parent.parent / "missions" / "bravo")
    for argv in (["check", mission, "--format", "json", "-o", target], ["modes", mission + "/bravo.bhv", "-o", target]):
        assert main(argv) == 2
        err = capsys.readouterr().err  # type: ignore[attr-defined]
        assert err.count("\n") == 1 and "cannot write" in err and "report.json" in err


def test_a_folder_with_nothing_to_check_is_a_usage_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # A mistyped folder in CI must not pass as "no problems found".
    assert main(["check", str(tmp_path)]) == 2
    assert "no .moos, .bhv or fleet file in this folder" in capsys.readouterr().err
    for command in ("modes", "graph"):
        assert main([command, str(tmp_path)]) == 2
        assert "is a folder; give a .bhv, .moos or fleet file" in capsys.readouterr().err
