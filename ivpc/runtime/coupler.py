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


def _extremes(lo: npt.NDArray[np.int32], hi: npt.NDArray[np.int32], coef: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Per-piece min and max: intercept plus, per variable, the slope times the end it favours.

    Summed in upstream's order (IvPBox::minVal/maxVal): the intercept, then variable 0, 1, ...
    A different order can round the normalization range one ulp apart, which scales every
    coefficient of a coupled function by a different last bit and can flip a tie the helm's
    solver decides by those bits (speed 1.2 or 1.4 for a summit of 1.3)."""
    slopes = coef[:, :-1]
    negative = slopes < 0
    at_lo = slopes * lo
    at_hi = slopes * hi
    highest: FloatArray = coef[:, -1].copy()
    lowest: FloatArray = coef[:, -1].copy()
    for d in range(slopes.shape[1]):
        highest += np.where(negative[:, d], at_lo[:, d], at_hi[:, d])
        lowest += np.where(negative[:, d], at_hi[:, d], at_lo[:, d])
    return lowest, highest


def piece_extremes(f: IvPFunction) -> tuple[FloatArray, FloatArray]:
    """Each piece's minimum and maximum over its own box (IvPBox::minVal / maxVal, degree 1)."""
    return _extremes(f.lo, f.hi, f.coef)


def value_range(f: IvPFunction) -> tuple[float, float] | None:
    """(min, max) of the function over its pieces, or None for a function with no pieces."""
    if f.pieces == 0:
        return None
    lowest, highest = piece_extremes(f)
    return float(lowest.min()), float(highest.max())


def _normalized_coef(
    lo: npt.NDArray[np.int32], hi: npt.NDArray[np.int32], coef: FloatArray, base: float, span: float,
    quirks: Quirks, notes: list[str],
) -> FloatArray:
    """PDMap::normalize on the coefficient array (a new array; the input is left alone)."""
    out = coef.copy()
    if coef.shape[0] == 0:
        return out
    lowest, highest = _extremes(lo, hi, coef)
    # minimum/maximum.reduce: what .min()/.max() run, without their Python wrappers
    low, high = float(np.minimum.reduce(lowest)), float(np.maximum.reduce(highest))
    if high - low > 0:
        out[:, -1] += base - low
        out *= span / (high - low)
    elif quirks is Quirks.FIXED:
        out[:, :-1] = 0.0
        out[:, -1] = base + span
    else:
        notes.append(f"upstream quirk: a constant function is not normalized (kept at {high:g})")
    return out


# Normalized coefficients of read-only inputs (the ZAIC cache's shared arrays): a behavior couples
# a new course function with the same speed function every iteration. Keyed by the arrays'
# identities; each entry holds the arrays themselves, so an id cannot be reused while cached.
_NORMALIZED_CACHE_SIZE = 256
_NORMALIZED: dict[tuple[int, int, int, float, float, Quirks],
                  tuple[tuple[npt.NDArray[np.int32], npt.NDArray[np.int32], FloatArray], FloatArray, tuple[str, ...]]] = {}


def _normalized_shared(
    lo: npt.NDArray[np.int32], hi: npt.NDArray[np.int32], coef: FloatArray, base: float, span: float,
    quirks: Quirks, notes: list[str],
) -> FloatArray:
    """`_normalized_coef`, remembered when the inputs are read-only arrays (they cannot change)."""
    if lo.flags.writeable or hi.flags.writeable or coef.flags.writeable:
        return _normalized_coef(lo, hi, coef, base, span, quirks, notes)
    key = (id(lo), id(hi), id(coef), base, span, quirks)
    hit = _NORMALIZED.get(key)
    if hit is not None and hit[0][0] is lo and hit[0][1] is hi and hit[0][2] is coef:
        notes.extend(hit[2])
        return hit[1]
    added: list[str] = []
    out = _normalized_coef(lo, hi, coef, base, span, quirks, added)
    out.setflags(write=False)
    if len(_NORMALIZED) >= _NORMALIZED_CACHE_SIZE:
        _NORMALIZED.clear()  # start afresh (see zaic's cache)
    _NORMALIZED[key] = ((lo, hi, coef), out, tuple(added))
    notes.extend(added)
    return out


def normalize(
    f: IvPFunction, base: float = 0.0, span: float = 100.0, *, quirks: Quirks = Quirks.UPSTREAM
) -> IvPFunction:
    """A copy of `f` scaled so its values run over [base, base+span] (for base 0, as upstream
    always calls it).

    Upstream adds (base - min) to every intercept and then multiplies everything by
    span/(max-min), so for base != 0 the range is really [base*k, base*k + span]; kept as is.
    A constant function is returned unchanged upstream (quirk 2: it keeps its raw utility);
    FIXED sets it to the constant base+span, i.e. "every point is as good as the best".
    The copy shares the interval arrays with `f` (builders never modify arrays in place).
    """
    notes = _notes_of(f)
    coef = _normalized_coef(f.lo, f.hi, f.coef, base, span, quirks, notes)
    return IvPFunction(
        domain=f.domain,
        lo=f.lo,
        hi=f.hi,
        coef=coef,
        degree=f.degree,
        pwt=f.pwt,
        context=f.context,
        grid=f.grid,
        extra={**f.extra, "notes": notes},
    )


def _coupling_errors(first: IvPFunction, second: IvPFunction) -> BuildError | None:
    errors: list[str] = []
    if first.degree != second.degree:
        errors.append(f"the functions have different degrees ({first.degree} and {second.degree})")
    shared = sorted(set(first.domain.names) & set(second.domain.names))
    if shared:
        errors.append(f"the functions share domain variables {shared}; coupling needs disjoint ones")
    return BuildError("OF_Coupler", tuple(errors)) if errors else None


def _product(
    first: IvPFunction, first_coef: FloatArray, second: IvPFunction, second_coef: FloatArray
) -> tuple[npt.NDArray[np.int32], npt.NDArray[np.int32], FloatArray]:
    """Pair (i, j) = piece i of the first function with piece j of the second, j fastest: the
    intervals side by side and the linear functions summed (what intersecting them gives)."""
    count_first, count_second = first.pieces, second.pieces
    dims_first = first.domain.size
    pairs = count_first * count_second
    dims = dims_first + second.domain.size
    lo = np.empty((pairs, dims), dtype=np.int32)
    hi = np.empty((pairs, dims), dtype=np.int32)
    coef = np.empty((pairs, dims + 1), dtype=np.float64)
    # Filled through (first, second, ...) views by broadcasting: no temporaries.
    for out, a, b in ((lo, first.lo, second.lo), (hi, first.hi, second.hi)):
        grid = out.reshape(count_first, count_second, dims)
        grid[:, :, :dims_first] = a[:, None, :]
        grid[:, :, dims_first:] = b[None, :, :]
    grid_coef = coef.reshape(count_first, count_second, dims + 1)
    grid_coef[:, :, :dims_first] = first_coef[:, None, :-1]
    grid_coef[:, :, dims_first:dims] = second_coef[None, :, :-1]
    grid_coef[:, :, dims] = first_coef[:, None, -1] + second_coef[None, :, -1]
    return lo, hi, coef


def _coupled_function(
    first: IvPFunction, second: IvPFunction, lo: npt.NDArray[np.int32], hi: npt.NDArray[np.int32],
    coef: FloatArray, notes: list[str], context: str,
) -> IvPFunction:
    domain = IvPDomain(first.domain.vars + second.domain.vars)
    if first.pieces == 0 or second.pieces == 0:
        notes.append("an input function has no pieces, so the coupled function has none (infeasible)")
    return IvPFunction(
        domain=domain,
        lo=lo,
        hi=hi,
        coef=coef,
        degree=first.degree,
        context=context or first.context,
        # The coupled PDMap keeps the default gelbox (whole domain): a single grid cell.
        grid=tuple(v.points - 1 for v in domain.vars),
        extra={"notes": notes},
    )


def couple_raw(first: IvPFunction, second: IvPFunction, *, context: str = "") -> BuildResult:
    """The product function without any normalization (OF_Coupler::coupleRaw)."""
    problem = _coupling_errors(first, second)
    if problem is not None:
        return problem
    lo, hi, coef = _product(first, first.coef, second, second.coef)
    return _coupled_function(first, second, lo, hi, coef, _notes_of(first) + _notes_of(second), context)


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
    problem = _coupling_errors(first, second)
    if problem is not None:
        return problem
    notes = _notes_of(first) + _notes_of(second)
    first_coef = _normalized_shared(first.lo, first.hi, first.coef, 0.0, first_weight, quirks, notes)
    second_coef = _normalized_shared(second.lo, second.hi, second.coef, 0.0, second_weight, quirks, notes)
    lo, hi, coef = _product(first, first_coef, second, second_coef)
    if normalize_result:
        coef = _normalized_coef(lo, hi, coef, 0.0, 100.0, quirks, notes)
    return _coupled_function(first, second, lo, hi, coef, notes, context)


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
