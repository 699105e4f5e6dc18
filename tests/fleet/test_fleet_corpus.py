"""`ivpc targ --from-launch` + `ivpc targ` reproduce, byte for byte, what the corpus missions' own
launch scripts made real nsplug write (the reference outputs in nsplug-expected/): each script is
traced under bash and the fleet file made from the trace regenerates every reference file."""

from __future__ import annotations

import json
import shutil
import zipfile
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


# run_*.sh are templates a layout's launch.sh sources after setting these folders; the reference
# runs ran them in missions/ with the folders set to "." (in the environment here). The obstacle
# map and layout they expand first live in a layout folder: MIT_SP's stand in (under `bash -e` the
# script stops at the first nsplug that fails, as it would for its user).
LAYOUT_FILES = ("MIT_SP/meta_obstacles_map.txt", "MIT_SP/basic/meta_obstacles_layout.txt")
ENVIRONMENT = {
    "run_benchmark.sh": ["LAYOUT_DIR=.", "MAP_DIR=.", "MISSIONS_DIR=."],
    "run_monte_carlo.sh": ["LAYOUT_DIR=.", "MAP_DIR=.", "MISSIONS_DIR=."],
}


def _benchmark_zip(folder: Path, trials: int) -> None:
    """The benchmark scripts unzip `benchmark_obstacles.zip` (a binary the corpus does not keep)
    and count its files: the reference runs had one with 3 trials (known/unknown pairs)."""
    with zipfile.ZipFile(folder / "benchmark_obstacles.zip", "w") as archive:
        for i in range(trials):
            for kind in ("known", "unknown"):
                archive.writestr(f"tmp/benchmark_obstacles_{kind}_{i}.txt", f"poly = pts={{{i},0:{i},1:{i + 1},1}}\n")


@pytest.mark.parametrize(("corpus", "folder", "script"), _groups())
def test_traced_fleet_writes_the_bytes_nsplug_wrote(
    corpus: str, folder: str, script: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    cases_file = shared_path("corpus", "nsplug-cases.jsonl")
    cases = [json.loads(line) for line in cases_file.read_text().splitlines()]
    cases = [c for c in cases if c["corpus"] == corpus and c["dir"] == folder and c["kind"] == f"real:{script}"]
    top = folder.split("/")[0]
    shutil.copytree(shared_path("corpus", corpus, top), tmp_path / top)
    for path in (tmp_path / top).rglob("*"):
        path.chmod(0o755 if path.is_dir() else 0o644)  # the shared copy is read-only
    run_dir = tmp_path / folder
    for case in cases:  # the references were made with no stale output present
        (run_dir / case["args"][1]).unlink(missing_ok=True)
    if "benchmark" in folder or script == "run_benchmark.sh":
        _benchmark_zip(run_dir, 3)
    if script in ENVIRONMENT:
        for name in LAYOUT_FILES:
            shutil.copy(run_dir / name, run_dir / Path(name).name)
    env = [arg for pin in ENVIRONMENT.get(script, []) for arg in ("--env", pin)]
    status = targ(["--from-launch", str(run_dir / script), *env])
    err = capsys.readouterr().err
    assert status == 0, err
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
