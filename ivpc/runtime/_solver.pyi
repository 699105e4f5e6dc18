# Type stub of the C extension built from ivpc/runtime/_solvermodule.c.
from typing import Any

def workspace_size(
    points: Any, counts: Any, weights: Any, lo: Any, hi: Any, coef: Any, method: int, cell_width: Any, tie: int,
    grids: Any,
) -> int: ...
def solve(
    points: Any,
    counts: Any,
    weights: Any,
    lo: Any,
    hi: Any,
    coef: Any,
    seed: Any,
    method: int,
    cell_width: Any,
    tie: int,
    grids: Any,
    workspace: bytearray,
    reps: int,
) -> tuple[int, tuple[int, ...], float, int, int, int, int, int, tuple[int, ...]]: ...
def function_range(lo: Any, hi: Any, coef: Any, dim: int) -> tuple[float, float]: ...
