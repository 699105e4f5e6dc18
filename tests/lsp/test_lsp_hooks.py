"""The CI hooks as shipped: the pre-commit hook of .pre-commit-hooks.yaml (which files it runs
on, and that its entry checks a changed plug file through its mission), and the commands of the
GitHub Actions workflow in editors/github-actions/ (a SARIF file code scanning accepts)."""

from __future__ import annotations

import json
import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import jsonschema

from lsp.session import ROOT

HOOKS = ROOT / ".pre-commit-hooks.yaml"
WORKFLOW = ROOT / "editors" / "github-actions" / "ivpc.yml"


def _hook_field(name: str) -> str:
    m = re.search(rf"^\s+{name}:\s*(.+)$", HOOKS.read_text(), re.MULTILINE)
    assert m is not None, f"no {name} in {HOOKS}"
    value = m.group(1).strip()
    return value[1:-1] if value[:1] == value[-1:] == "'" else value


def _env() -> dict[str, str]:
    return {**os.environ, "PATH": str(Path(sys.executable).parent) + os.pathsep + os.environ.get("PATH", "")}


def test_hook_runs_on_mission_files_only() -> None:
    files = re.compile(_hook_field("files"))
    for name in ("missions/berta/plug_pHelmIvP.moos", "meta_vehicle.bhv", "a/b/targ_x.xmoos", "fleet.toml",
                 "missions/berta/fleet_two.toml", "ivpc.toml"):
        assert files.search(name), name
    for name in ("Cargo.toml", "pyproject.toml", "README.md", "launch.sh", "moos.txt"):
        assert not files.search(name), name


def test_hook_entry_checks_the_mission_of_a_changed_plug_file(tmp_path: Path) -> None:
    shutil.copytree(ROOT / "missions" / "berta", tmp_path / "berta")
    entry = shlex.split(_hook_field("entry"))
    assert entry[:2] == ["ivpc", "check"]
    plug = tmp_path / "berta" / "plug_pHelmIvP.moos"

    def hook() -> subprocess.CompletedProcess[str]:
        # pre-commit runs the entry in the repository's root with the changed files' paths.
        return subprocess.run([*entry, "berta/plug_pHelmIvP.moos"], cwd=tmp_path, capture_output=True, text=True,
                              env=_env(), timeout=600)

    clean = hook()
    assert clean.returncode == 0, clean.stdout + clean.stderr
    lines = plug.read_text().split("\n")
    plug.write_text("\n".join([*lines[:6], "  bogus_setting = 12", *lines[6:]]))
    broken = hook()
    assert broken.returncode == 1
    assert "berta/plug_pHelmIvP.moos:7:3: error" in broken.stdout
    assert "(for henry, gilda) [S100]" in broken.stdout  # found through the fleet, with each vehicle


def test_workflow_commands_make_a_valid_sarif(tmp_path: Path) -> None:
    shutil.copytree(ROOT / "missions" / "alpha", tmp_path / "alpha")
    commands = re.findall(r"^\s+run: (ivpc .+)$", WORKFLOW.read_text(), re.MULTILINE)
    assert len(commands) == 2
    for command in commands:
        run = subprocess.run(["bash", "-c", command], cwd=tmp_path, capture_output=True, text=True, env=_env(),
                             timeout=600)
        assert run.returncode == 0, command + "\n" + run.stdout + run.stderr
    sarif = json.loads((tmp_path / "ivpc.sarif").read_text())
    schema = json.loads((ROOT / "tests" / "data" / "sarif-schema-2.1.0.json").read_text())
    jsonschema.validate(sarif, schema)
    results = sarif["runs"][0]["results"]
    assert [r["ruleId"] for r in results] == ["S205"]
