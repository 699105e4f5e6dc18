"""The IvP solver from Python: packs IvP functions into flat arrays and calls the C solver.

The solving is all in C (solver_c/, through the `_solver` extension built by `pip install`). This
module only does what the helm's `Problem::addOF` does before solving (drop non-positive
priority weights, normalize a function whose range exceeds 100 to [0, 100];
shared/notes/upstream-runtime.md §2.1), packs the arrays once, and keeps a reusable workspace so
repeated solves of one problem (with a new seed each helm iteration) allocate nothing in C.

Answer: the grid point maximising the sum of weight * function. Equal maxima are decided by
the tie rule (docs/solver.md, "Tie rule"): by default today's helm's (`tie="upstream"`: the leaf
its IvPProblem search meets first, values compared with its arithmetic), which is what decides
e.g. speed 1.2 or 1.4 for a summit of 1.3 on a 0.2 grid; `tie="lex"` takes the lexicographically
greatest index tuple (the only rule dense evaluation can follow).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Literal

import numpy as np
import numpy.typing as npt

from ivpc.runtime import _solver
from ivpc.runtime.ivpfunction import IvPDomain, IvPFunction

Method = Literal["auto", "bnb", "dense"]
Tie = Literal["upstream", "lex"]
_METHOD_CODES: dict[str, int] = {"auto": 0, "bnb": 1, "dense": 2}
_TIE_CODES: dict[str, int] = {"lex": 0, "upstream": 1}
_METHOD_NAMES = {1: "bnb", 2: "dense"}
NORMALIZE_RANGE = 100.0


@dataclass(frozen=True)
class SolveResult:
    found: bool
    index: tuple[int, ...]  # grid indices of the optimum
    point: tuple[float, ...]  # their values: low + index * delta
    value: float  # the weighted sum at the optimum
    method: str  # "bnb" or "dense": what the solver ran
    nodes: int
    leaves: int
    cells: int
    cells_searched: int
    times_ns: tuple[int, ...]  # one per repetition, measured in C around the solve call

    def as_dict(self, domain: IvPDomain) -> dict[str, float]:
        return {v.name: x for v, x in zip(domain.vars, self.point, strict=True)}


def prepare_function(function: IvPFunction) -> IvPFunction | None:
    """What `Problem::addOF` does before the weight is multiplied in (by the C solver): None for
    a priority weight <= 0; a function whose (max - min) exceeds 100 is shifted and scaled to
    [0, 100] (add -min to every intercept, then multiply every coefficient by 100/(max - min))."""
    if not function.pwt > 0:
        return None
    if function.pieces == 0:
        return function
    # Upstream's min/max read the written ends as if inclusive, so a function decoded with
    # exclusive bounds is measured on those (ivpc.runtime.ipf keeps them in `extra`).
    lo = function.extra.get("written_lo", function.lo)
    hi = function.extra.get("written_hi", function.hi)
    bottom, top = _solver.function_range(
        np.ascontiguousarray(lo, dtype=np.int32),
        np.ascontiguousarray(hi, dtype=np.int32),
        np.ascontiguousarray(Solver._degree_one(function), dtype=np.float64),
        function.domain.size,
    )
    if top - bottom <= NORMALIZE_RANGE:
        return function
    coef = function.coef.copy()
    coef[:, -1] += 0.0 - bottom
    coef *= NORMALIZE_RANGE / (top - bottom)
    return replace(function, coef=coef)


def align_function(function: IvPFunction, domain: IvPDomain) -> IvPFunction:
    """Embed a function into a larger domain, as the helm's `alignOFs`/`transDomain` do: each
    variable of `domain` the function lacks spans its full index range with slope 0; the
    intercept is kept. A function already over `domain` is returned as is. ValueError when the
    function has a variable `domain` lacks or a variable with another number of points."""
    if function.domain.names == domain.names:
        return function
    n = function.pieces
    lo = np.zeros((n, domain.size), dtype=np.int32)
    hi = np.empty((n, domain.size), dtype=np.int32)
    coef = np.zeros((n, domain.size + 1), dtype=np.float64)
    coef[:, -1] = function.coef[:, -1]
    for target, var in enumerate(domain.vars):
        hi[:, target] = var.points - 1
    for source, var in enumerate(function.domain.vars):
        if not domain.has(var.name):
            raise ValueError(f"function variable '{var.name}' is not in the problem domain")
        target = domain.index(var.name)
        if domain.vars[target].points != var.points:
            raise ValueError(f"variable '{var.name}' has {var.points} points in the function and "
                             f"{domain.vars[target].points} in the problem domain")
        lo[:, target] = function.lo[:, source]
        hi[:, target] = function.hi[:, source]
        coef[:, target] = function.coef[:, source]
    # The gel box follows (upstream's transDomain): a new variable spans its whole range.
    own = dict(zip(function.domain.names, function.grid, strict=True)) if function.grid is not None else {}
    grid = tuple(own.get(v.name, v.points - 1) for v in domain.vars)
    return replace(function, domain=domain, lo=lo, hi=hi, coef=coef, grid=grid, extra={})


class Solver:
    """One problem, packed for the C solver, with a workspace reused across solves.

    `add_of` applies the helm's `addOF` (drop weights <= 0, normalize ranges above 100).
    `align` embeds functions over a sub-domain into `domain` by variable name (the helm's
    `alignOFs`); without it (as for `.ipp` files, which upstream never aligns) every function
    must already be over the problem's grid.
    """

    def __init__(
        self, domain: IvPDomain, functions: Sequence[IvPFunction], *, add_of: bool = True, align: bool = False,
        workspace: bytearray | None = None,
    ) -> None:
        """`workspace`: a buffer to solve in, grown in place when too small; a caller that solves
        a new problem every step (the helm) passes the same one each time, so nothing is
        allocated per solve."""
        prepared = [prepare_function(f) for f in functions] if add_of else list(functions)
        if align:
            prepared = [None if f is None else align_function(f, domain) for f in prepared]
        self.domain = domain
        self.functions: list[IvPFunction] = [f for f in prepared if f is not None]
        dim = domain.size
        grid = [v.points for v in domain.vars]
        for f in self.functions:
            if f.domain.size != dim or [v.points for v in f.domain.vars] != grid:
                raise ValueError("every function must be defined over the problem's domain grid")
        self._points = np.array(grid, dtype=np.int32)
        self._counts = np.array([f.pieces for f in self.functions], dtype=np.int32)
        self._weights = np.array([f.pwt for f in self.functions], dtype=np.float64)
        # Each function's gel box (upstream's IvPGrid cells; only the upstream tie rule reads it).
        self._grids = np.array([g for f in self.functions for g in (f.grid or [v.points - 1 for v in domain.vars])],
                               dtype=np.int32)
        if len(self.functions) == 1:
            # One function (the usual helm problem): its arrays as they are, nothing to join.
            only = self.functions[0]
            self._lo = np.ascontiguousarray(only.lo, dtype=np.int32)
            self._hi = np.ascontiguousarray(only.hi, dtype=np.int32)
            self._coef = np.ascontiguousarray(self._degree_one(only), dtype=np.float64)
        elif self.functions:
            self._lo = np.ascontiguousarray(np.concatenate([f.lo for f in self.functions]), dtype=np.int32)
            self._hi = np.ascontiguousarray(np.concatenate([f.hi for f in self.functions]), dtype=np.int32)
            coef = np.concatenate([self._degree_one(f) for f in self.functions])
            self._coef = np.ascontiguousarray(coef, dtype=np.float64)
        else:
            self._lo = np.zeros((0, dim), dtype=np.int32)
            self._hi = np.zeros((0, dim), dtype=np.int32)
            self._coef = np.zeros((0, dim + 1), dtype=np.float64)
        self._workspace = bytearray() if workspace is None else workspace
        self._needed: dict[tuple[int, int, tuple[int, ...] | None], int] = {}  # bytes per (method, tie, widths)

    @staticmethod
    def _degree_one(f: IvPFunction) -> npt.NDArray[np.float64]:
        if f.degree == 1:
            return f.coef
        constant = np.zeros_like(f.coef)
        constant[:, -1] = f.coef[:, -1]
        return constant

    @property
    def pieces_per_function(self) -> list[int]:
        return [f.pieces for f in self.functions]

    def solve(
        self,
        seed: Sequence[int] | None = None,
        *,
        method: Method = "auto",
        cell_width: Sequence[int] | None = None,
        reps: int = 1,
        tie: Tie | None = None,
    ) -> SolveResult:
        """Solve (reps times, each timed in C). `seed`: grid indices of a point believed good,
        e.g. the previous decision; it speeds up the search and never changes the answer.
        `tie`: the tie rule; by default "upstream", except for dense evaluation (`method="dense"`),
        which can only follow "lex"."""
        if tie is None:
            tie = "lex" if method == "dense" else "upstream"
        if method == "dense" and tie == "upstream":
            raise ValueError("dense evaluation cannot follow the upstream tie rule: use tie='lex' or method 'bnb'")
        code = _METHOD_CODES[method]
        tie_code = _TIE_CODES[tie]
        widths = None if cell_width is None else np.array(cell_width, dtype=np.int32)
        seed_arr = None if seed is None else np.array(seed, dtype=np.int32)
        key = (code, tie_code, None if cell_width is None else tuple(cell_width))
        needed = self._needed.get(key)
        if needed is None:
            needed = self._needed[key] = _solver.workspace_size(
                self._points, self._counts, self._weights, self._lo, self._hi, self._coef, code, widths, tie_code,
                self._grids,
            )
        missing = needed - len(self._workspace)
        if missing > 0:
            self._workspace.extend(bytes(missing))
        found, index, value, used, nodes, leaves, cells, searched, times = _solver.solve(
            self._points, self._counts, self._weights, self._lo, self._hi, self._coef, seed_arr, code, widths,
            tie_code, self._grids, self._workspace, reps,
        )
        point = tuple([v.value(i) for v, i in zip(self.domain.vars, index, strict=True)]) if found else ()
        return SolveResult(
            found=bool(found),
            index=tuple(index) if found else (),
            point=point,
            value=float(value) if found else float("nan"),
            method=_METHOD_NAMES.get(used, str(used)),
            nodes=nodes,
            leaves=leaves,
            cells=cells,
            cells_searched=searched,
            times_ns=tuple(times),
        )


def solve(
    domain: IvPDomain,
    functions: Sequence[IvPFunction],
    seed: Sequence[int] | None = None,
    *,
    method: Method = "auto",
    tie: Tie | None = None,
) -> SolveResult:
    """Solve once, with the helm's problem setup: `addOF`, then `alignOFs` onto `domain`."""
    return Solver(domain, functions, align=True).solve(seed, method=method, tie=tie)
