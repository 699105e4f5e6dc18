"""`ivpc sweep --scheduler` on a real Dask cluster: a scheduler and two workers started as separate
processes on this machine. The results equal those of local workers; a worker killed mid-sweep
loses no run."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from ivpc.cli import main

pytest.importorskip("distributed", reason="the Dask extra (pip install 'ivpc[dask]') is not installed")

ROOT = Path(__file__).resolve().parents[2]
ALPHA = ROOT / "missions" / "alpha" / "alpha.moos"


class Cluster:
    def __init__(self, address: str, scheduler: subprocess.Popen[bytes], workers: list[subprocess.Popen[bytes]]) -> None:
        self.address = address
        self.scheduler = scheduler
        self.workers = workers


def _wait_for(predicate: object, seconds: float, what: str) -> None:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if predicate():  # type: ignore[operator]
            return
        time.sleep(0.2)
    pytest.fail(f"timed out waiting for {what}")


@pytest.fixture(scope="module")
def cluster(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Cluster]:
    folder = tmp_path_factory.mktemp("dask")
    info = folder / "scheduler.json"
    logs = [open(folder / name, "wb") for name in ("scheduler.log", "w0.log", "w1.log")]  # noqa: SIM115
    scheduler = subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--scheduler-file", str(info),
                                  "--port", "0", "--no-dashboard", "--host", "127.0.0.1"], stdout=logs[0], stderr=logs[0])
    workers: list[subprocess.Popen[bytes]] = []
    try:
        _wait_for(lambda: info.exists() and info.stat().st_size > 0, 60, "the Dask scheduler")
        time.sleep(0.5)
        address = json.loads(info.read_text())["address"]
        for log in logs[1:]:
            workers.append(subprocess.Popen(
                [sys.executable, "-m", "distributed.cli.dask_worker", address, "--nthreads", "1", "--no-nanny",
                 "--no-dashboard", "--host", "127.0.0.1"], stdout=log, stderr=log))
        from distributed import Client

        with Client(address, timeout=30) as client:
            client.wait_for_workers(2, timeout=60)
        yield Cluster(address, scheduler, workers)
    finally:
        for process in [*workers, scheduler]:
            if process.poll() is None:
                process.kill()
            process.wait()
        for log in logs:
            log.close()


def test_the_cluster_gives_the_results_of_local_workers(cluster: Cluster, tmp_path: Path) -> None:
    common = [str(ALPHA), "--vary", "waypt_survey.speed=1,2.5", "--vary", "uSimMarine.start_x=0,30", "--repeats", "2",
              "--duration", "30", "--metric", "max:NAV_SPEED", "--seed", "5", "--quiet", "--no-plots"]
    assert main(["sweep", *common, "-j", "1", "--out", str(tmp_path / "local")]) == 0
    assert main(["sweep", *common, "--scheduler", cluster.address, "--out", str(tmp_path / "dask")]) == 0
    local = (tmp_path / "local" / "results.csv").read_text()
    assert local.count("\n") == 9
    assert (tmp_path / "dask" / "results.csv").read_text() == local


def test_an_unreachable_scheduler_is_a_one_line_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["sweep", str(ALPHA), "--vary", "waypt_survey.speed=1", "--duration", "5", "--quiet",
                 "--scheduler", "tcp://127.0.0.1:9", "--out", str(tmp_path / "out")])
    assert code == 2
    err = capsys.readouterr().err
    assert "cannot reach the Dask scheduler at tcp://127.0.0.1:9" in err and err.count("\n") == 1


def test_a_worker_killed_mid_sweep_loses_no_run(cluster: Cluster, tmp_path: Path) -> None:
    """Runs last in this module: it kills one of the two workers."""
    out = tmp_path / "out"
    sweep = subprocess.Popen([sys.executable, "-m", "ivpc", "sweep", str(ALPHA), "--vary",
                              "waypt_survey.speed=1,1.5,2", "--repeats", "2", "--duration", "150", "--quiet", "--no-plots",
                              "--scheduler", cluster.address, "--out", str(out)],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    journal = out / "runs.jsonl"
    _wait_for(lambda: journal.exists() and journal.read_text().count("\n") >= 1, 300, "the first run")
    finished_before = journal.read_text().count("\n")
    os.kill(cluster.workers[0].pid, signal.SIGKILL)
    stdout, stderr = sweep.communicate(timeout=600)
    assert sweep.returncode == 0, stderr.decode()
    assert finished_before < 6
    lines = (out / "results.csv").read_text().splitlines()
    assert len(lines) == 7
    rows = [line.split(",") for line in lines[1:]]
    assert [int(r[0]) for r in rows] == list(range(6))
    assert all(r[5] == "ok" for r in rows), lines
