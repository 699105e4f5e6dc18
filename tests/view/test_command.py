"""`ivpc view` and `ivpc run --view` on the command line: what is written, and bad input (one
clear message each, documented exit codes, no traceback)."""

from __future__ import annotations

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import urllib.request
from pathlib import Path

import pytest
from viewtools import MISSIONS, REAL_LOG, alpha_run, ivpc


def test_run_view_writes_a_self_contained_page(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "run_alpha"
    code = ivpc("run", MISSIONS / "alpha" / "alpha.moos", "--duration", "60", "--no-plot", "--out", out,
                "--view", "--no-open")
    assert code == 0
    page = (out / "view.html").read_text()
    assert "wrote " + str(out / "view.html") in capsys.readouterr().out
    # everything is inside: no script, style or data fetched from anywhere
    assert not re.search(r"<script[^>]+src=|<link[^>]+href=|https?://(?!github\.com/leeoniya)", page)
    assert "uPlot 1.6.32" in page and "MIT License" in page


def test_log_without_navigation(alpha_run: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    lines = (alpha_run / "run.alog").read_text().splitlines(keepends=True)
    kept = [ln for ln in lines if not re.match(r"\S+\s+(NAV_|NODE_REPORT)", ln)]
    log = tmp_path / "nonav.alog"
    log.write_text("".join(kept))
    assert ivpc("view", log, "--no-open") == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no navigation" in err[0] and "NAV_X" in err[0] and "nonav.alog" in err[0]
    assert not (tmp_path / "view.html").exists()


def test_run_folder_of_an_older_ivpc(alpha_run: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    old = tmp_path / "run_old"
    shutil.copytree(alpha_run, old)
    summary = json.loads((old / "summary.json").read_text())
    del summary["summary_version"]
    (old / "summary.json").write_text(json.dumps(summary))
    assert ivpc("view", old, "--no-open") == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "older ivpc" in err[0] and "run the mission again" in err[0]
    assert f"ivpc view {old / 'run.alog'}" in err[0]
    # its log alone is still a log
    assert ivpc("view", old / "run.alog", "--no-open", "-q") == 0


def test_truncated_log_is_a_warning(alpha_run: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    data = (alpha_run / "run.alog").read_bytes()
    cut = tmp_path / "cut.alog"
    cut.write_bytes(data[: len(data) // 2 + 3])
    assert ivpc("view", cut, "--no-open", "-q") == 0
    err = capsys.readouterr().err
    assert re.search(r"cut\.alog:\d+:1: the log was cut short", err)


@pytest.mark.parametrize("content, message", [
    (b"", "the file is empty"),
    (b"%% LOGSTART 0\n%% nothing else\n", "has no log rows"),
    (bytes(range(256)) * 40, "not an alog"),
])
def test_files_that_are_not_logs(tmp_path: Path, capsys: pytest.CaptureFixture[str], content: bytes,
                                 message: str) -> None:
    path = tmp_path / "bad.alog"
    path.write_bytes(content)
    assert ivpc("view", path, "--no-open") == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0] and "Traceback" not in err[0]


def test_usage_and_io_errors(tmp_path: Path, alpha_run: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert ivpc("view", tmp_path / "nothing_here.alog", "--no-open") == 2
    assert "no such file or folder" in capsys.readouterr().err
    empty = tmp_path / "empty_dir"
    empty.mkdir()
    assert ivpc("view", empty, "--no-open") == 1
    assert "no .alog file and no summary.json" in capsys.readouterr().err
    assert ivpc("view", "--compare", alpha_run, "--no-open") == 2
    assert ivpc("view", alpha_run, "-o", tmp_path / "no" / "such" / "dir" / "v.html", "--no-open") == 2
    assert "cannot write" in capsys.readouterr().err


def test_pLogger_copies_beside_a_log_give_the_conditions(alpha_run: Path, tmp_path: Path) -> None:
    """A log folder with the `._bhv` copy pLogger keeps shows each behavior's conditions."""
    folder = tmp_path / "LOG_ALPHA"
    folder.mkdir()
    shutil.copy(alpha_run / "run.alog", folder / "LOG_ALPHA.alog")
    shutil.copy(MISSIONS / "alpha" / "alpha.bhv", folder / "alpha._bhv")
    assert ivpc("view", folder, "--no-open", "-q") == 0
    from ivpc.view.build import build_run, resolve_inputs

    run = build_run(resolve_inputs([str(folder)]))
    survey = run.communities[0].behaviors["waypt_survey"]
    assert survey[0].state == "active" and survey[0].conditions is not None
    assert {c.text for c in survey[0].conditions} == {"DEPLOY = true", "RETURN = false"}
    assert all(c.holds for c in survey[0].conditions)
    later = next(c for c in survey if c.state == "idle")
    assert [c.text for c in later.conditions or [] if not c.holds] == ["RETURN = false"]


def test_gzipped_real_log(tmp_path: Path) -> None:
    log = tmp_path / "alpha.alog.gz"
    shutil.copy(REAL_LOG, log)
    assert ivpc("view", log, "--no-open", "-q") == 0
    assert (tmp_path / "view.html").stat().st_size > 100_000


def test_serve_on_loopback_only(alpha_run: Path, tmp_path: Path) -> None:
    page = tmp_path / "v.html"
    assert ivpc("view", alpha_run, "-o", page, "--no-open", "-q") == 0
    proc = subprocess.Popen([sys.executable, "-m", "ivpc", "view", str(alpha_run), "-o", str(page), "-q",
                             "--serve", "--no-open"], stdout=subprocess.PIPE, text=True,
                            env={**os.environ, "PYTHONUNBUFFERED": "1"})
    try:
        assert proc.stdout is not None
        line = proc.stdout.readline()
        url = re.search(r"http://127\.0\.0\.1:\d+/v\.html", line)
        assert url, line
        with urllib.request.urlopen(url.group(0), timeout=10) as response:
            assert response.status == 200
            assert response.read() == page.read_bytes()
    finally:
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=10) == 0
