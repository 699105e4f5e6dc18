"""The complete pass's child process: the same findings as `ivpc check` in-process (the editor's
text included), a child that dies is a PassFailed (the server carries on), and closing a running
pass stops its child at once."""

from __future__ import annotations

import os
import signal
import time

import pytest

from ivpc import sources
from ivpc.checker.engine import CheckOptions, check_paths
from ivpc.lsp import complete
from lsp.session import ROOT, WAIT_S

ALPHA = ROOT / "missions" / "alpha"


def _finish(one: complete.Pass) -> complete.CompleteResult:
    deadline = time.monotonic() + WAIT_S
    while time.monotonic() < deadline:
        result = one.poll()
        if result is not None:
            return result
        complete.wait([one], 0.05)
    one.close()
    raise AssertionError("the pass did not finish")


def test_child_reports_what_the_check_reports_for_the_editors_text() -> None:
    bhv = ALPHA / "alpha.bhv"
    text = bhv.read_text().replace("  speed = 2.0", "  spead = 2.0", 1)
    root = str(ALPHA / "alpha.moos")
    result = _finish(complete.Pass(root, {str(bhv): text}))
    with sources.overlay({str(bhv): text}):
        expected = check_paths([root], CheckOptions()).diagnostics
    assert sorted(result.diagnostics, key=repr) == sorted(expected, key=repr)
    assert any(d.code == "S001" for d in result.diagnostics)


def test_a_dead_child_is_a_failed_pass() -> None:
    one = complete.Pass(str(ROOT / "missions" / "berta" / "fleet.toml"), {})
    os.kill(one.process.pid, signal.SIGKILL)
    with pytest.raises(complete.PassFailed, match="exit code"):
        _finish(one)


def test_closing_a_running_pass_stops_its_child() -> None:
    one = complete.Pass(str(ROOT / "missions" / "berta" / "fleet.toml"), {})
    assert one.process.is_alive()
    one.close()
    assert not one.process.is_alive()
    assert one.poll() is None
