"""The coupler: two IvP functions over disjoint variables become one over both (OF_Coupler).

Waypoint, Loiter, StationKeep, Shadow, Trail and PeriodicSurface build a course ZAIC and a speed
(or depth) ZAIC and couple them: each input is normalized to [0, its weight], every pair of
pieces (first function's pieces outer, second's inner) becomes one piece whose interval is the
pair's intervals side by side and whose linear function is the sum, and the result is
normalized to [0, 100]. Facts from shared/notes/upstream-runtime.md §1.3 and §3.7.

Also here: `normalize` (PDMap::normalize), per-piece extremes and a dense evaluation of a
function over its whole grid, which tests and the reflector use as an oracle.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from ivpc.runtime.ivpfunction import IvPDomain, IvPFunction
from ivpc.runtime.zaic import BuildError, BuildResult, Quirks

FloatArray = npt.NDArray[np.float64]


def _notes_of(f: IvPFunction) -> list[str]:
    notes = f.extra.get("notes")
    return [str(n) for n in notes] if isinstance(notes, list) else []


def piece_extremes(f: IvPFunction) -> tuple[FloatArray, FloatArray]:
    """Each piece's minimum and maximum over its own box (IvPBox::minVal / maxVal, degree 1)."""
    slopes = f.coef[:, :-1]
    intercept = f.coef[:, -1]
    at_lo = slopes * f.lo
    at_hi = slopes * f.hi
    highest = np.where(slopes < 0, at_lo, at_hi).sum(axis=1) + intercept
    lowest = np.where(slopes < 0, at_hi, at_lo).sum(axis=1) + intercept
    return lowest.astype(np.float64), highest.astype(np.float64)


def value_range(f: IvPFunction) -> tuple[float, float] | None:
    """(min, max) of the function over its pieces, or None for a function with no pieces."""
    if f.pieces == 0:
        return None
    lowest, highest = piece_extremes(f)
    return float(lowest.min()), float(highest.max())


def normalize(
    f: IvPFunction, base: float = 0.0, span: float = 100.0, *, quirks: Quirks = Quirks.UPSTREAM
) -> IvPFunction:
    """A copy of `f` scaled so its values run over [base, base+span] (for base 0, as upstream
    always calls it).

    Upstream adds (base - min) to every intercept and then multiplies everything by
    span/(max-min), so for base != 0 the range is really [base*k, base*k + span]; kept as is.
    A constant function is returned unchanged upstream (quirk 2: it keeps its raw utility);
    FIXED sets it to the constant base+span, i.e. "every point is as good as the best".
    """
    extent = value_range(f)
    coef = f.coef.copy()
    notes = _notes_of(f)
    if extent is not None:
        low, high = extent
        if high - low > 0:
            coef[:, -1] += base - low
            coef *= span / (high - low)
        elif quirks is Quirks.FIXED:
            coef[:, :-1] = 0.0
            coef[:, -1] = base + span
        else:
            notes.append(f"upstream quirk: a constant function is not normalized (kept at {high:g})")
    return IvPFunction(
        domain=f.domain,
        lo=f.lo.copy(),
        hi=f.hi.copy(),
        coef=coef,
        degree=f.degree,
        pwt=f.pwt,
        context=f.context,
        grid=f.grid,
        extra={**f.extra, "notes": notes},
    )


def couple_raw(first: IvPFunction, second: IvPFunction, *, context: str = "") -> BuildResult:
    """The product function without any normalization (OF_Coupler::coupleRaw)."""
    errors: list[str] = []
    if first.degree != second.degree:
        errors.append(f"the functions have different degrees ({first.degree} and {second.degree})")
    shared = sorted(set(first.domain.names) & set(second.domain.names))
    if shared:
        errors.append(f"the functions share domain variables {shared}; coupling needs disjoint ones")
    if errors:
        return BuildError("OF_Coupler", tuple(errors))
    count_first, count_second = first.pieces, second.pieces
    dims_first = first.domain.size
    # Pair (i, j) is piece i of the first function with piece j of the second, j fastest.
    lo = np.hstack([np.repeat(first.lo, count_second, axis=0), np.tile(second.lo, (count_first, 1))])
    hi = np.hstack([np.repeat(first.hi, count_second, axis=0), np.tile(second.hi, (count_first, 1))])
    slopes = np.hstack(
        [np.repeat(first.coef[:, :dims_first], count_second, axis=0), np.tile(second.coef[:, :-1], (count_first, 1))]
    )
    intercept = np.repeat(first.coef[:, -1], count_second) + np.tile(second.coef[:, -1], count_first)
    domain = IvPDomain(first.domain.vars + second.domain.vars)
    notes = _notes_of(first) + _notes_of(second)
    if first.pieces == 0 or second.pieces == 0:
        notes.append("an input function has no pieces, so the coupled function has none (infeasible)")
    return IvPFunction(
        domain=domain,
        lo=lo.astype(np.int32),
        hi=hi.astype(np.int32),
        coef=np.column_stack([slopes, intercept]).astype(np.float64),
        degree=first.degree,
        context=context or first.context,
        # The coupled PDMap keeps the default gelbox (whole domain): a single grid cell.
        grid=tuple(v.points - 1 for v in domain.vars),
        extra={"notes": notes},
    )


def couple(
    first: IvPFunction,
    second: IvPFunction,
    first_weight: float = 50.0,
    second_weight: float = 50.0,
    *,
    normalize_result: bool = True,
    quirks: Quirks = Quirks.UPSTREAM,
    context: str = "",
) -> BuildResult:
    """Couple two functions over disjoint variables, weighting them first_weight:second_weight.

    The inputs are not modified. The result's domain is the first function's variables followed
    by the second's; its values run over [0, 100] unless `normalize_result` is False.
    """
    errors: list[str] = []
    for name, weight in (("first_weight", first_weight), ("second_weight", second_weight)):
        if not math.isfinite(weight) or weight <= 0:
            errors.append(f"{name} must be a positive number, got {weight!r}")
    if errors:
        return BuildError("OF_Coupler", tuple(errors))
    coupled = couple_raw(
        normalize(first, 0.0, first_weight, quirks=quirks),
        normalize(second, 0.0, second_weight, quirks=quirks),
        context=context,
    )
    if isinstance(coupled, BuildError) or not normalize_result:
        return coupled
    return normalize(coupled, 0.0, 100.0, quirks=quirks)


def evaluate_on_grid(f: IvPFunction) -> tuple[FloatArray, npt.NDArray[np.int32]]:
    """The value at every grid point and how many pieces cover it, as dense arrays shaped like
    the domain. Where pieces overlap, the first one in piece order gives the value (as
    `IvPFunction.value_at` does); uncovered points are NaN."""
    shape = tuple(v.points for v in f.domain.vars)
    values = np.full(shape, np.nan)
    counts = np.zeros(shape, dtype=np.int32)
    axes = np.indices(shape, dtype=np.float64) if f.pieces else None
    for k in range(f.pieces - 1, -1, -1):
        box = tuple(slice(int(a), int(b) + 1) for a, b in zip(f.lo[k], f.hi[k], strict=True))
        assert axes is not None
        plane = np.full(values[box].shape, f.coef[k, -1])
        for d in range(f.domain.size):
            plane = plane + f.coef[k, d] * axes[d][box]
        values[box] = plane
        counts[box] += 1
    return values, counts


def expand_to_domain(f: IvPFunction, domain: IvPDomain) -> BuildResult:
    """`f` re-embedded in a larger domain (IvPFunction::transDomain): its variables keep their
    intervals and slopes, every other variable of `domain` gets its full index range and slope 0.
    The solver needs every function over the problem's whole domain (helm `alignOFs`)."""
    if f.domain == domain:
        return f
    missing = [name for name in f.domain.names if not domain.has(name)]
    if missing:
        return BuildError("transDomain", (f"variables {missing} are not in the domain {list(domain.names)}",))
    mismatched = [v.name for v in f.domain.vars if domain.vars[domain.index(v.name)] != v]
    if mismatched:
        return BuildError("transDomain", (f"variables {mismatched} have a different grid in the target domain",))
    placement = [domain.index(name) for name in f.domain.names]
    lo = np.zeros((f.pieces, domain.size), dtype=np.int32)
    hi = np.tile(np.asarray([v.points - 1 for v in domain.vars], dtype=np.int32), (f.pieces, 1))
    coef = np.zeros((f.pieces, domain.size + 1), dtype=np.float64)
    lo[:, placement] = f.lo
    hi[:, placement] = f.hi
    coef[:, placement] = f.coef[:, :-1]
    coef[:, -1] = f.coef[:, -1]
    grid = None
    if f.grid is not None:
        own = dict(zip(f.domain.names, f.grid, strict=True))
        grid = tuple(own.get(v.name, v.points - 1) for v in domain.vars)
    return IvPFunction(
        domain=domain, lo=lo, hi=hi, coef=coef, degree=f.degree, pwt=f.pwt, context=f.context,
        grid=grid, extra=dict(f.extra),
    )
