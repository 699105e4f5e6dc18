"""Nothing a mission file or a path contains reaches the terminal as markup, an emoji or a control
sequence, in any command or output format; a file that is not text is one clear error."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

# A name and a value that rich would turn into an emoji (`:100:`) and bold text (`[bold]`).
TRICKY = "a:100:[bold]b"
MOOS = f"""ServerHost = localhost
ServerPort = 9000
Community = alpha

ProcessConfig = ANTLER
{{
  Run = MOOSDB @ NewConsole = false
  Run = uSimMarine @ NewConsole = false
  Run = pHelmIvP @ NewConsole = false
}}

ProcessConfig = uSimMarine
{{
  start_x = :100: [bold]x[/bold]
}}

ProcessConfig = pHelmIvP
{{
  AppTick = 4
  behaviors = {TRICKY}.bhv
  domain = course:0:359:360
  domain = speed:0:4:21
}}
"""
BHV = """initialize DEPLOY = true

Behavior = BHV_Waypoint
{
  name = way:100:[bold]pt
  condition = DEPLOY = true
  speed = :100:
  points = 0,0 : 10,10
}
"""


def _ivpc(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "ivpc", *args], cwd=cwd, capture_output=True, text=True,
                          stdin=subprocess.DEVNULL, timeout=300)


@pytest.fixture
def tricky(tmp_path: Path) -> Path:
    (tmp_path / f"{TRICKY}.moos").write_text(MOOS)
    (tmp_path / f"{TRICKY}.bhv").write_text(BHV)
    return tmp_path


def _assert_literal(text: str) -> None:
    assert "\U0001f4af" not in text  # the 💯 emoji
    assert TRICKY in text, text


@pytest.mark.parametrize("fmt", ["text", "json", "sarif", "github"])
def test_check_prints_names_and_values_literally_in_every_format(tricky: Path, fmt: str) -> None:
    done = _ivpc("check", f"{TRICKY}.moos", "--format", fmt, "--color", "always", cwd=tricky)
    assert done.returncode == 1, done.stderr
    out = done.stdout
    if fmt == "github":
        # Workflow-command properties escape ':' (as %3A); the message keeps its text.
        assert "a%3A100%3A[bold]b.bhv" in out and "\U0001f4af" not in out
    else:
        _assert_literal(out)
    if fmt == "text":
        assert "[bold]x[/bold]" in out  # the value in the code frame, unstyled
        assert "\x1b[1mx" not in out   # `x` was not made bold
    if fmt in ("json", "sarif"):
        json.loads(out)


def test_modes_graph_parse_and_run_print_diagnostics_literally(tricky: Path) -> None:
    for args in (("modes", f"{TRICKY}.bhv"), ("graph", f"{TRICKY}.moos"), ("parse", f"{TRICKY}.moos"),
                 ("run", f"{TRICKY}.moos", "--duration", "5", "--no-plot", "--out", "out"),
                 ("compile", f"{TRICKY}.moos")):
        done = _ivpc(*args, cwd=tricky)
        text = done.stdout + done.stderr
        assert "\U0001f4af" not in text, args
        assert ":100:" in text or TRICKY in text, (args, text)


def test_targ_and_nsplug_print_diagnostics_literally(tmp_path: Path) -> None:
    (tmp_path / f"{TRICKY}.moos").write_text("ServerHost = localhost\nCommunity = $(VNAME)\n")
    done = _ivpc("nsplug", f"{TRICKY}.moos", "out.moos", "--strict", cwd=tmp_path)
    assert "\U0001f4af" not in done.stdout + done.stderr
    (tmp_path / "launch.sh").write_text(f"#!/bin/bash\nnsplug '{TRICKY}.moos' targ.moos -f VNAME=$UNSET\n"
                                        "./init:100:[bold].sh\n")
    done = _ivpc("targ", "--from-launch", "launch.sh", "-o", "-", cwd=tmp_path)
    text = done.stdout + done.stderr
    assert "\U0001f4af" not in text and ":100:" in text, text


def test_control_characters_in_a_file_never_reach_the_terminal(tmp_path: Path) -> None:
    (tmp_path / "esc.moos").write_text("ServerHost = localhost\nServerPort = 9000\nCommunity = a\n"
                                       "ProcessConfig = uSimMarine\n{\n  foo = \x1b[31mRED\x07\n}\n")
    done = _ivpc("check", "esc.moos", "--color", "never", cwd=tmp_path)
    assert "S100" in done.stdout
    assert "\x1b" not in done.stdout and "\x07" not in done.stdout
    assert "\ufffd[31mRED" in done.stdout


@pytest.mark.parametrize("name", ["prog.moos", "prog.bhv"])
def test_a_binary_file_is_one_error_at_line_1(tmp_path: Path, name: str) -> None:
    (tmp_path / name).write_bytes(bytes(range(256)) * 20 + b"\nBehavior = BHV_Waypoint\n{\n}\n")
    done = _ivpc("check", name, "--format", "json", cwd=tmp_path)
    assert done.returncode == 1
    found = json.loads(done.stdout)["diagnostics"]
    assert [(d["code"], d["span"]["line"], d["span"]["col"]) for d in found] == [("P021", 1, 1)]
    text = _ivpc("check", name, cwd=tmp_path).stdout
    assert "\x00" not in text and text.count("|") == 0  # no code frame of binary bytes


def test_a_binary_without_nul_bytes_is_not_text_but_a_latin1_comment_is(tmp_path: Path) -> None:
    # Bytes 0x80-0xff and control characters, no NUL: not text.
    (tmp_path / "noise.moos").write_bytes(bytes(b for b in range(1, 256) if b not in b"\n\t\r") * 30)
    done = _ivpc("check", "noise.moos", "--format", "json", cwd=tmp_path)
    assert [d["code"] for d in json.loads(done.stdout)["diagnostics"]] == ["P021"]
    # One Latin-1 byte in a comment of a real file: still checked as text.
    (tmp_path / "latin.moos").write_bytes(b"// caf\xe9\nServerHost = localhost\nServerPort = 9000\nCommunity = a\n")
    done = _ivpc("check", "latin.moos", "--format", "json", cwd=tmp_path)
    assert "P021" not in [d["code"] for d in json.loads(done.stdout)["diagnostics"]]


def test_a_binary_named_by_a_mission_is_reported_once(tmp_path: Path) -> None:
    shutil.copy(Path(__file__).parent.parent / "missions" / "alpha" / "alpha.moos", tmp_path / "alpha.moos")
    (tmp_path / "alpha.bhv").write_bytes(b"\x7fELF\x00\x00" * 500)
    done = _ivpc("check", "alpha.moos", "--format", "json", cwd=tmp_path)
    codes = [d["code"] for d in json.loads(done.stdout)["diagnostics"] if d["span"]["file"].endswith("alpha.bhv")]
    assert codes == ["P021"]
