"""Issue 12, item 7: `ivpc check` answers the same on a quiet and on a busy machine.

Every Z3 query is bounded by its resource limit (`rlimit`), which stops at the same step however
loaded the machine is; nothing else in the semantic pass reads a clock. The file below asks easy
questions (its modes) and hard ones (component matches between two variables, numbers read from
strings): with a small limit some are answered and some are not, and which ones must not depend
on how much CPU the check gets.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

HEAVY = Path(__file__).resolve().parents[1] / "data" / "z3_heavy.bhv"
COMMAND = [sys.executable, "-m", "ivpc", "check", "--format", "json", "--z3-rlimit", "20000", str(HEAVY)]
# Two CPU-bound processes, one per core of a 2-core machine.
BURNER = [sys.executable, "-c", "while True: pass"]


def _check() -> subprocess.CompletedProcess[bytes]:
    return subprocess.run(COMMAND, capture_output=True, check=False)


def test_check_json_is_the_same_bytes_beside_two_busy_processes() -> None:
    quiet = _check()
    burners = [subprocess.Popen(BURNER) for _ in range(2)]
    try:
        busy = _check()
    finally:
        for burner in burners:
            burner.kill()
            burner.wait()
    assert quiet.returncode == busy.returncode == 0, quiet.stderr.decode()
    assert quiet.stdout == busy.stdout
    # The limit stops the hard questions (M090) and not the easy ones (every mode's reachability
    # is answered): the case where a time bound would give different answers on a busy machine.
    assert b'"code": "M090"' in quiet.stdout and b"z3-rlimit = 20000" in quiet.stdout
    assert b"is reachable" not in quiet.stdout
