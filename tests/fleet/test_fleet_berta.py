"""missions/berta: its fleet.toml is the translation of its launch.sh, and `ivpc targ` writes the
bytes the script writes when bash really runs it (`./launch.sh --just_make`)."""

from __future__ import annotations

import functools
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from ivpc.commands.nsplug import run as nsplug
from ivpc.commands.targ import run as targ
from ivpc.fleet.launch import translate as _translate

BERTA = Path(__file__).resolve().parents[2] / "missions" / "berta"
OUTPUTS = ["targ_henry.moos", "targ_henry.bhv", "targ_gilda.moos", "targ_gilda.bhv", "targ_shoreside.moos"]

# `ivpc nsplug` in this process for the trace's nsplug stand-in, as the commands pass it
translate = functools.partial(_translate, nsplug=nsplug)



def test_committed_fleet_file_is_the_translation_of_launch_sh() -> None:
    translation = translate(str(BERTA / "launch.sh"), fleet_path=str(BERTA / "fleet.toml"))
    assert translation.mismatches == []
    assert [d for d in translation.diagnostics if d.severity != "info"] == []
    assert (BERTA / "fleet.toml").read_text() == translation.toml


@pytest.mark.skipif(shutil.which("bash") is None, reason="needs bash to run the mission's launch.sh")
def test_targ_writes_what_launch_sh_writes(tmp_path: Path) -> None:
    by_script = tmp_path / "script"
    by_ivpc = tmp_path / "ivpc"
    shutil.copytree(BERTA, by_script, ignore=shutil.ignore_patterns("targ_*", ".ivpc-targ.json"))
    shutil.copytree(BERTA, by_ivpc, ignore=shutil.ignore_patterns("targ_*", ".ivpc-targ.json"))
    # the script uses the real nsplug when installed, else `ivpc nsplug` (next to this python)
    env = dict(os.environ, PATH=os.pathsep.join([str(Path(sys.executable).parent), os.environ.get("PATH", "")]))
    done = subprocess.run(
        ["bash", "launch.sh", "--just_make"], cwd=by_script, env=env, capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stdout + done.stderr
    assert targ([str(by_ivpc / "fleet.toml"), "--check"]) == 0
    for name in OUTPUTS:
        assert (by_ivpc / name).read_bytes() == (by_script / name).read_bytes(), name
