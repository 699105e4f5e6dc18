"""`ivpc nsplug` against every recorded run of the real nsplug (shared/corpus/nsplug-cases.jsonl).

Each case runs in a copy of its corpus directory with newlines on stdin (as the recordings were
made); the bytes written, the exit status and what was printed on stdout must equal nsplug's.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from conftest import SHARED, shared_path

from ivpc.commands import nsplug as nsplug_cli

CASES_FILE = SHARED / "corpus" / "nsplug-cases.jsonl"


def _load_cases() -> list[dict[str, Any]]:
    if not CASES_FILE.exists():
        return []
    with open(CASES_FILE, encoding="utf-8") as f:
        return [json.loads(line) for line in f if line.strip()]


CASES = _load_cases()


@pytest.fixture(scope="session")
def corpus_copy(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One writable copy of all corpora for the session (the shared folder is read-only)."""
    source = shared_path("corpus")
    root = tmp_path_factory.mktemp("nsplug-corpus")
    for name in sorted({c["corpus"] for c in CASES}):
        shutil.copytree(source / name, root / name, symlinks=True)
        for directory, _, files in os.walk(root / name):
            os.chmod(directory, 0o755)
            for file in files:
                path = os.path.join(directory, file)
                if not os.path.islink(path):
                    os.chmod(path, 0o644)
    return root


def _sha(data: bytes | None) -> str | None:
    return None if data is None else hashlib.sha256(data).hexdigest()


def _run_in_process(case: dict[str, Any], cwd: Path, monkeypatch: pytest.MonkeyPatch) -> tuple[int, bytes]:
    monkeypatch.chdir(cwd)
    captured = io.BytesIO()
    stdout = io.TextIOWrapper(captured, encoding="utf-8")
    monkeypatch.setattr(sys, "stdout", stdout)
    monkeypatch.setattr(sys, "stdin", io.StringIO("\n" * 2000))
    code = nsplug_cli.run(list(case["args"]))
    stdout.flush()
    return code, captured.getvalue()


def test_the_reference_cases_are_all_there() -> None:
    shared_path("corpus", "nsplug-cases.jsonl")
    assert len(CASES) == 525


@pytest.mark.parametrize("case", CASES, ids=[c["id"] for c in CASES])
def test_same_bytes_exit_and_messages_as_real_nsplug(
    case: dict[str, Any], corpus_copy: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    cwd = corpus_copy / case["corpus"] / case["dir"]
    out = cwd / case["args"][1]
    if out.exists():
        out.unlink()
    code, printed = _run_in_process(case, cwd, monkeypatch)
    written = out.read_bytes() if out.is_file() else None
    expected_dir = SHARED / "corpus" / "nsplug-expected"
    if _sha(written) != case["output_sha256"] and written is not None:
        expected = (expected_dir / f"{case['id']}.out").read_bytes().decode("latin-1").splitlines()
        got = written.decode("latin-1").splitlines()
        first = next((i for i, (a, b) in enumerate(zip(expected, got, strict=False)) if a != b), None)
        pytest.fail(f"output differs from nsplug's (first differing line index {first})")
    assert (code, _sha(written)) == (case["exit"], case["output_sha256"])
    if _sha(printed) != case["stdout_sha256"]:
        expected_text = (expected_dir / f"{case['id']}.stdout").read_bytes()
        assert printed.decode("latin-1") == expected_text.decode("latin-1")


def _first(predicate: Any) -> list[dict[str, Any]]:
    return [c for c in CASES if predicate(c)][:1]


# A launch-script run, a --strict run that stops at an undefined macro, a missing include.
SMOKE = (
    _first(lambda c: c["kind"].startswith("real:") and c["exit"] == 0)
    + _first(lambda c: c["kind"] == "none_strict" and c["exit"] == 1)
    + _first(lambda c: c["kind"] == "all" and c["exit"] == 1)
)


@pytest.mark.parametrize("case", SMOKE, ids=[c["id"] for c in SMOKE])
def test_subprocess_smoke(case: dict[str, Any], corpus_copy: Path) -> None:
    cwd = corpus_copy / case["corpus"] / case["dir"]
    out = cwd / case["args"][1]
    if out.exists():
        out.unlink()
    proc = subprocess.run(
        [sys.executable, "-m", "ivpc", "nsplug", *case["args"]],
        cwd=cwd,
        input=b"\n" * 2000,
        capture_output=True,
        timeout=120,
        env={**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[2])},
    )
    written = out.read_bytes() if out.is_file() else None
    assert proc.returncode == case["exit"]
    assert _sha(written) == case["output_sha256"]
    assert _sha(proc.stdout) == case["stdout_sha256"]
    assert proc.stderr == b""
