"""Imported by the fork server of the complete pass (never by the server itself): a small mission is
checked here once, so that every lazily built piece (grammars and their lexers, z3 and its string
theory, the schemas, the rules' caches) is ready in each forked pass (see complete.py)."""

from __future__ import annotations

import os
import tempfile

_MOOS = """ServerHost = localhost
ServerPort = 9000
Community  = warm
ProcessConfig = ANTLER
{
  Run = MOOSDB @ NewConsole = false
  Run = pHelmIvP @ NewConsole = false
}
ProcessConfig = pHelmIvP
{
  Behaviors = warm.bhv
  Domain = course:0:359:360
  Domain = speed:0:4:21
}
"""
_BHV = """initialize DEPLOY = false
set MODE = ACTIVE {
  DEPLOY = true
} INACTIVE
set MODE = SURVEYING {
  MODE = ACTIVE
  RETURN != true
}
Behavior = BHV_Waypoint
{
  name = survey
  condition = MODE == SURVEYING
  endflag = RETURN = true
  speed = 2
  points = 0,0:10,0
}
"""


def _warm() -> None:
    from ivpc.checker.engine import CheckOptions, check_paths, clear_load_cache
    from ivpc.lsp import complete  # noqa: F401  (the pass's own code)
    from ivpc.lsp.index import add_witnesses, build_index

    with tempfile.TemporaryDirectory(prefix="ivpc-lsp-warm-") as folder:
        moos = os.path.join(folder, "warm.moos")
        with open(moos, "w", encoding="utf-8") as f:
            f.write(_MOOS)
        with open(os.path.join(folder, "warm.bhv"), "w", encoding="utf-8") as f:
            f.write(_BHV)
        check_paths([moos], CheckOptions())
        add_witnesses(build_index(moos, CheckOptions().config))
    clear_load_cache()


try:
    _warm()
except Exception:  # nothing to warm is not an error: the pass reports what is wrong
    pass
