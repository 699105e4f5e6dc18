"""IvP domains and IvP functions: the data the builders produce and the C solver consumes.

A function is a set of pieces over the integer grid of a domain (shared/notes/upstream-runtime.md
§1). Piece p covers, in every dimension d, the inclusive index interval [lo[p,d], hi[p,d]] and has
the value `coef[p,d_0]*i_0 + ... + coef[p,d_{n-1}]*i_{n-1} + coef[p,n]` at index point (i_0..).
Slopes are per index step, not per native unit; a degree-0 piece has zero slopes. The piece order
is meaningful (it is the solver's iteration order and decides ties) and is preserved everywhere.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt


@dataclass(frozen=True)
class DomainVar:
    name: str
    low: float
    high: float
    points: int
    optional: bool = False

    @property
    def delta(self) -> float:
        return 0.0 if self.points <= 1 else (self.high - self.low) / (self.points - 1)

    def value(self, index: int) -> float:
        return self.low + index * self.delta

    def index_of(self, value: float) -> int:
        """The grid index nearest to `value`, clipped to the domain."""
        if self.points <= 1:
            return 0
        i = int(math.floor((value - self.low) / self.delta + 0.5))
        return min(max(i, 0), self.points - 1)


@dataclass(frozen=True)
class IvPDomain:
    vars: tuple[DomainVar, ...]

    @property
    def names(self) -> tuple[str, ...]:
        # Asked several times per helm iteration (has, index, the solver's checks); kept in the
        # instance dict on first use (not a field: equality and hashing are untouched).
        cached = self.__dict__.get("_names")
        if cached is None:
            cached = self.__dict__["_names"] = tuple([v.name for v in self.vars])
        return cached

    @property
    def size(self) -> int:
        return len(self.vars)

    def index(self, name: str) -> int:
        return self.names.index(name)

    def has(self, name: str) -> bool:
        return name in self.names

    def sub(self, names: tuple[str, ...]) -> IvPDomain | None:
        """The sub-domain of `names` in this domain's order, or None if any is missing (`subDomain`)."""
        if not all(self.has(n) for n in names):
            return None
        return IvPDomain(tuple(v for v in self.vars if v.name in names))


@dataclass
class IvPFunction:
    domain: IvPDomain
    lo: npt.NDArray[np.int32]  # shape (pieces, dims), inclusive
    hi: npt.NDArray[np.int32]  # shape (pieces, dims), inclusive
    coef: npt.NDArray[np.float64]  # shape (pieces, dims + 1): slopes..., intercept
    degree: int = 1
    pwt: float = 1.0
    context: str = ""
    grid: tuple[int, ...] | None = None  # the encoder's "G" gelbox hints, if known
    extra: dict[str, object] = field(default_factory=dict)

    @property
    def pieces(self) -> int:
        return int(self.lo.shape[0])

    def value_at(self, point: tuple[int, ...]) -> float | None:
        """The (unweighted) value at an index point, from the first piece that contains it."""
        p = np.asarray(point)
        inside = np.all((self.lo <= p) & (p <= self.hi), axis=1)
        hits = np.flatnonzero(inside)
        if hits.size == 0:
            return None
        k = int(hits[0])
        return float(self.coef[k, :-1] @ p + self.coef[k, -1])
