"""`ivpc view`: a run replayed in the browser, from ivpc run folders and real MOOS-IvP logs.

The public entry points (also for other commands, e.g. a sweep's results page):

* `write_view(paths, out, missions=(), title=None) -> ViewOutcome`: one run (an ivpc run folder,
  a pLogger log folder, or one `.alog` per community) into one self-contained `view.html`;
* `write_compare(runs, out, titles=None) -> ViewOutcome`: several runs side by side in one page,
  one shared time cursor (each element of `runs` is the path list of one run).

Either raises `ViewInputError` (one line: what is wrong and how to fix it) for input the view
cannot show. A page opens at a given instant when its address ends with `#t=<seconds>`, so
other pages link straight to a moment of a run: `run_7/view.html#t=412.5`.
"""

from __future__ import annotations

from ivpc.view.build import ViewInputError
from ivpc.view.write import ViewOutcome, write_compare, write_view

__all__ = ["ViewInputError", "ViewOutcome", "write_compare", "write_view"]
