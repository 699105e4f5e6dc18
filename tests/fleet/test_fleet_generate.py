"""`ivpc targ FLEET`: nsplug's bytes, atomic writes guarded by the manifest, --only, --out."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ivpc.commands.targ import run as targ
from ivpc.fleet.generate import MANIFEST_NAME
from ivpc.grammar.nsplug import NsplugOptions, expand_file

TEMPLATE = """\
ServerPort = $(VPORT)
Community  = $(VNAME)
#include plug_warp.moos
#ifdef VROLE chaser
speed = 2
#else
speed = 1
#endif
"""

FLEET = """\
[fleet]
warp = 10

[ports]
VPORT = 9001

[vehicle]
templates = ["meta_vehicle.moos"]

[[vehicles]]
name = "abe"
macros = { VROLE = "chaser" }

[[vehicles]]
name = "ben"
"""


@pytest.fixture
def mission(tmp_path: Path) -> Path:
    (tmp_path / "meta_vehicle.moos").write_text(TEMPLATE)
    (tmp_path / "plug_warp.moos").write_text("MOOSTimeWarp = $(WARP)\n")
    (tmp_path / "fleet.toml").write_text(FLEET)
    return tmp_path


def _nsplug(folder: Path, macros: dict[str, str]) -> bytes:
    return expand_file("meta_vehicle.moos", macros, NsplugOptions(force=True, cwd=str(folder))).output


def test_writes_what_nsplug_writes_with_the_same_macros(mission: Path) -> None:
    assert targ([str(mission / "fleet.toml")]) == 0
    abe = _nsplug(mission, {"VPORT": "9001", "VNAME": "abe", "WARP": "10", "VROLE": "chaser"})
    ben = _nsplug(mission, {"VPORT": "9002", "VNAME": "ben", "WARP": "10"})
    assert (mission / "targ_abe.moos").read_bytes() == abe
    assert (mission / "targ_ben.moos").read_bytes() == ben
    assert b"speed = 2" in abe and b"speed = 1" in ben and b"MOOSTimeWarp = 10" in ben


def test_manifest_lets_ivpc_replace_its_own_outputs(mission: Path) -> None:
    assert targ([str(mission / "fleet.toml")]) == 0
    manifest = json.loads((mission / MANIFEST_NAME).read_text())
    assert set(manifest["files"]) == {"targ_abe.moos", "targ_ben.moos"}
    # a change in the fleet rewrites the file ivpc wrote before, without --force
    (mission / "fleet.toml").write_text(FLEET.replace("warp = 10", "warp = 20"))
    assert targ([str(mission / "fleet.toml")]) == 0
    assert b"MOOSTimeWarp = 20" in (mission / "targ_abe.moos").read_bytes()


def test_a_file_ivpc_did_not_write_is_left_alone_unless_force(mission: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (mission / "targ_abe.moos").write_text("hand made\n")
    assert targ([str(mission / "fleet.toml")]) == 1
    assert "[F021]" in capsys.readouterr().err
    assert (mission / "targ_abe.moos").read_text() == "hand made\n"
    assert (mission / "targ_ben.moos").exists()  # the other file is independent
    assert targ([str(mission / "fleet.toml"), "--force"]) == 0
    assert (mission / "targ_abe.moos").read_text().startswith("ServerPort = 9001\n")


def test_a_hand_edit_after_generation_is_protected(mission: Path) -> None:
    assert targ([str(mission / "fleet.toml")]) == 0
    with open(mission / "targ_ben.moos", "a") as f:
        f.write("// my tuning\n")
    (mission / "fleet.toml").write_text(FLEET.replace("warp = 10", "warp = 20"))
    assert targ([str(mission / "fleet.toml")]) == 1
    assert (mission / "targ_ben.moos").read_text().endswith("// my tuning\n")


def test_missing_include_writes_nothing_for_that_run(mission: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (mission / "plug_warp.moos").unlink()
    assert targ([str(mission / "fleet.toml")]) == 1
    err = capsys.readouterr().err
    assert "[F020]" in err and "[N005]" in err  # the missing include, with its N-code
    assert not (mission / "targ_abe.moos").exists()


def test_only_and_out(mission: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "build"
    assert targ([str(mission / "fleet.toml"), "--only", "ben", "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == [MANIFEST_NAME, "targ_ben.moos"]
    assert not (mission / "targ_ben.moos").exists()
    assert targ([str(mission / "fleet.toml"), "--only", "bne"]) == 1
    assert "[F023]" in capsys.readouterr().err


def test_dry_run_writes_nothing(mission: Path) -> None:
    assert targ([str(mission / "fleet.toml"), "--dry-run"]) == 0
    assert not (mission / "targ_abe.moos").exists() and not (mission / MANIFEST_NAME).exists()


def test_usage_errors(tmp_path: Path) -> None:
    assert targ([]) == 2
    assert targ([str(tmp_path / "missing.toml")]) == 2


def test_warp_and_define_override_every_run(mission: Path) -> None:
    assert targ([str(mission / "fleet.toml"), "--warp", "25", "-D", "VROLE=chaser"]) == 0
    for name in ("targ_abe.moos", "targ_ben.moos"):
        text = (mission / name).read_text()
        assert "MOOSTimeWarp = 25" in text and "speed = 2" in text
