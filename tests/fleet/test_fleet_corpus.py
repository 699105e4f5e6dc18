"""`ivpc targ --from-launch` + `ivpc targ` reproduce, byte for byte, what the corpus missions' own
launch scripts make nsplug write (the reference outputs of real nsplug in nsplug-expected/)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from conftest import SHARED, shared_path

from ivpc.commands.targ import run as targ


def _groups() -> list[tuple[str, str, str]]:
    path = SHARED / "corpus" / "nsplug-cases.jsonl"
    if not path.exists():
        return [("(no ../shared)", "", "")]
    seen: list[tuple[str, str, str]] = []
    for line in path.read_text().splitlines():
        record = json.loads(line)
        if record["kind"].startswith("real:"):
            key = (record["corpus"], record["dir"], record["kind"][len("real:"):])
            if key not in seen:
                seen.append(key)
    return seen


# The run_*.sh scripts are normally sourced by a launch.sh that sets these folders; the reference
# runs executed them from their own folder. NUM_TRIALS comes from `ls tmp | wc -l` after an unzip,
# which ivpc does not run: the reference runs saw 3 trials.
PINS = {
    "launch.sh": ["NUM_TRIALS=3"],
    "run_benchmark.sh": ["NUM_TRIALS=3", "LAYOUT_DIR=.", "MAP_DIR=.", "MISSIONS_DIR=."],
    "run_monte_carlo.sh": ["LAYOUT_DIR=.", "MAP_DIR=.", "MISSIONS_DIR=."],
}


@pytest.mark.parametrize(("corpus", "folder", "script"), _groups())
def test_translated_fleet_writes_the_bytes_nsplug_wrote(
    corpus: str, folder: str, script: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    cases_file = shared_path("corpus", "nsplug-cases.jsonl")
    cases = [json.loads(line) for line in cases_file.read_text().splitlines()]
    cases = [c for c in cases if c["corpus"] == corpus and c["dir"] == folder and c["kind"] == f"real:{script}"]
    # copy the smallest tree that holds everything the scripts reach (monte-carlo: the missions/)
    top = folder.split("/")[0]
    shutil.copytree(shared_path("corpus", corpus, top), tmp_path / top)
    run_dir = tmp_path / folder
    for case in cases:  # the references were made with no stale output present
        (run_dir / case["args"][1]).unlink(missing_ok=True)
    pins = [arg for pin in PINS.get(script, []) for arg in ("--set", pin)]
    assert targ(["--from-launch", str(run_dir / script), *pins]) == 0, capsys.readouterr().err
    status = targ([str(run_dir / "fleet.toml")])
    err = capsys.readouterr().err
    references = {case["args"][1] for case in cases}
    if status != 0:
        # only a run nsplug itself fails on (the script's obstacle map that is not in this folder),
        # never one of the reference outputs
        failed = [line for line in err.splitlines() if "[F020]" in line]
        assert status == 1 and failed, err
        assert not any(f" {name} is not generated" in line for line in failed for name in references), err
    expected_dir = shared_path("corpus", "nsplug-expected")
    assert cases
    for case in cases:
        written = (run_dir / case["args"][1]).read_bytes()
        expected = (expected_dir / f"{case['id']}.out").read_bytes()
        assert written == expected, f"{case['args'][1]} differs from nsplug's output ({case['id']})"
