"""`ivpc pickpos [OPTIONS]`: what MOOS-IvP's pickpos prints (vehicle names, colors, speeds, start
positions in a polygon or on a circle, headings), deterministic under `--seed` (docs/targ.md).

Same options and output as pickpos (see `ivpc.fleet.pickpos`); `--seed=N` (default 1) takes the
place of the clock and process id pickpos seeds its random numbers with.

Exit codes: as pickpos: 0 ok, 1 an argument it does not handle or too few file lines, 2 the points
do not fit in the polygon.
"""

from __future__ import annotations

import os
import sys

_HELP = """\
Usage: ivpc pickpos [OPTIONS]

Print what MOOS-IvP's pickpos prints: start positions (--posfile=F, --polygon=/--poly=PTS,
--circle=...), headings (--hdg=LOW:HIGH, --hdg=N, --hdg=X,Y,RELBNG), speeds (--spd=LOW:HIGH),
vehicle names (--vnames, --vnames=a,b, -g1..-g4, --vix=N, -r), colors (--colors, --colors=a,b),
indices (--indices), groups (--grps=a,b[:alt]), lines of a file (--lfile=F), one line per pick.

Options:
  --amt=N          number of picks (default 10)
  --buffer=D       least distance between points in a polygon (default 10; lowered when needed)
  --format=terse   values without their x=, y=, heading=, speed=, color= labels
  --hsnap=S, --ssnap=S   rounding steps of headings (1) and speeds (0.1)
  --file=F         write the picks to F instead of printing them; --reuse keeps an existing F
  --hdrs           two comment lines first; --verbose more detail
  --seed=N         (ivpc) the seed pickpos takes from its clock and pid (default 1)
  -h, --help       this help
"""


def run(argv: list[str]) -> int:
    if not argv or argv[0] in ("-h", "--help", "-help"):
        sys.stdout.write(_HELP)
        return 0
    if argv[0] in ("-v", "--version", "-version"):
        from ivpc import __version__

        print(f"pickpos (ivpc {__version__}), compatible with MOOS-IvP pickpos")
        return 0
    from ivpc.fleet.pickpos import pickpos

    lines, status = pickpos(argv, cwd=os.getcwd())
    sys.stdout.write("".join(line + "\n" for line in lines))
    return status
