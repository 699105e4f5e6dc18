"""ZAIC builders: one-variable IvP functions (ZAIC_PEAK, ZAIC_HEQ, ZAIC_LEQ, ZAIC_SPD, ZAIC_HDG).

Every builder takes the helm's `IvPDomain`, the name of the one variable it is about and its
parameters, and returns an `IvPFunction` over the one-variable sub-domain, or a `BuildError`
when the parameters cannot make a function. Behaviors call these every helm iteration, so the
utility of every grid point is computed with numpy in one pass and only the (few) pieces are
walked in Python.

Facts implemented from shared/notes/upstream-runtime.md §3.1-§3.5 and seed-behaviors.md §9.
Upstream quirks are reproduced by default (`Quirks.UPSTREAM`) because the runtime models what
today's pHelmIvP decides, ties and infeasibility included; `Quirks.FIXED` gives the repaired
behaviour. docs/builders.md lists each quirk and the choice made for it. When a quirk actually
changes the output it is named in `IvPFunction.extra["notes"]`, as are silently clipped
parameters, so a behavior can post them as BHV_WARNING.
"""

from __future__ import annotations

import bisect
import enum
import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt

from ivpc.runtime.ivpfunction import DomainVar, IvPDomain, IvPFunction

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int32]

# The §3.1 extraction merges grid points into one linear piece while they stay within this
# distance of the run's trend line (ZAIC_PEAK.cpp / ZAIC_HDG.cpp use the same constant).
EXTRACTION_TOLERANCE = 0.001

# ZAIC_LEQ / ZAIC_HEQ give their flat parts a tiny slope so the solver's "zero slope -> high
# index" rule does not push the decision away from the summit (ZAIC_LEQ.h:40, ZAIC_HEQ.h:38).
HLEQ_TIE_BREAK = 1e-5


class Quirks(enum.StrEnum):
    """Whether a builder reproduces upstream accidents (the default) or repairs them."""

    UPSTREAM = "upstream"
    FIXED = "fixed"


@dataclass(frozen=True)
class BuildError:
    """Parameters that cannot make an IvP function; behaviors post the messages as BHV_WARNING."""

    builder: str
    messages: tuple[str, ...]

    def __str__(self) -> str:
        return f"{self.builder}: " + "; ".join(self.messages)


BuildResult = IvPFunction | BuildError


@dataclass(frozen=True)
class PeakComponent:
    """One summit of a ZAIC_PEAK function; widths in the variable's units, deltas in utility."""

    summit: float
    peakwidth: float = 0.0
    basewidth: float = 0.0
    summitdelta: float = 0.0
    minutil: float = 0.0
    maxutil: float = 100.0


# ---------------------------------------------------------------------------------------------
# Shared helpers


def grid_values(var: DomainVar) -> FloatArray:
    """Native value of every grid point, computed as upstream does (`i*delta + low`)."""
    return _grid_terms(var)[0]


@functools.lru_cache(maxsize=64)
def _grid_terms(var: DomainVar) -> tuple[FloatArray, FloatArray, FloatArray]:
    """x, x-low and high-x for every grid point; cached because the helm domain never changes
    and behaviors rebuild their functions every iteration. Read-only, shared."""
    x = np.arange(var.points, dtype=np.float64) * var.delta + var.low
    terms = (x, x - var.low, var.high - x)
    for t in terms:
        t.setflags(write=False)
    return terms


def one_var_function(
    var: DomainVar,
    lo: Sequence[int] | IntArray,
    hi: Sequence[int] | IntArray,
    slope: Sequence[float] | FloatArray,
    intercept: Sequence[float] | FloatArray,
    *,
    context: str,
    notes: list[str],
) -> IvPFunction:
    """Pack 1-D pieces (inclusive index intervals, slope per index, intercept at index 0)."""
    lo_arr = np.asarray(lo, dtype=np.int32).reshape(-1, 1)
    hi_arr = np.asarray(hi, dtype=np.int32).reshape(-1, 1)
    coef = np.empty((lo_arr.shape[0], 2), dtype=np.float64)
    coef[:, 0] = slope
    coef[:, 1] = intercept
    return IvPFunction(
        domain=IvPDomain((var,)),
        lo=lo_arr,
        hi=hi_arr,
        coef=coef,
        degree=1,
        context=context,
        # ZAIC PDMaps keep the default gelbox = the whole domain: one grid cell.
        grid=(var.points - 1,),
        extra={"notes": notes},
    )


@dataclass
class PieceList:
    """1-D pieces collected in emission order (the order is the solver's tie-break order)."""

    lo: list[int]
    hi: list[int]
    slope: list[float]
    intercept: list[float]

    @classmethod
    def empty(cls) -> PieceList:
        return cls([], [], [], [])

    def add(self, first: int, last: int, slope: float, intercept: float) -> None:
        self.lo.append(first)
        self.hi.append(last)
        self.slope.append(slope)
        self.intercept.append(intercept)

    def function(self, var: DomainVar, *, context: str, notes: list[str]) -> IvPFunction:
        return one_var_function(var, self.lo, self.hi, self.slope, self.intercept, context=context, notes=notes)


def _find_var(builder: str, domain: IvPDomain, var: str) -> DomainVar | BuildError:
    # The first variable of that name, as `domain.index` finds it, without building name tuples.
    found = next((v for v in domain.vars if v.name == var), None)
    if found is None:
        return BuildError(builder, (f"variable {var!r} is not in the domain {list(domain.names)}",))
    if found.points < 1:
        return BuildError(builder, (f"variable {var!r} has no grid points",))
    return found


def _non_finite(names_values: dict[str, float]) -> list[str]:
    return [f"{name} must be a finite number, got {value!r}" for name, value in names_values.items()
            if not math.isfinite(value)]


def _bounded(index: float, points: int) -> float:
    """An index computed in floats, kept just outside [0, points) so a huge (even infinite)
    parameter can be converted to int; the callers clip to the domain anyway."""
    return min(max(index, -1.0), float(points + 1))


def _c_int(value: float) -> int:
    """C's `(int)` cast: truncation toward zero (upstream index arithmetic depends on it)."""
    return int(math.trunc(value))


# ---------------------------------------------------------------------------------------------
# §3.1 piecewise-linear extraction from point values


@dataclass(frozen=True)
class LinearPieces:
    lo: IntArray
    hi: IntArray
    slope: FloatArray
    intercept: FloatArray
    out_of_order: bool  # the upstream last-point quirk fired


def _scan_for_break(values: FloatArray, start: int, begin: int) -> int:
    """Index of the first break at or after `begin` of the run starting at `start`, or
    len(values) if none.

    The trend line goes through the run's first two points; a later point breaks the run if it
    is off the line by more than the tolerance or steps against the trend's direction. Scanned
    in growing windows so a long run costs a few numpy passes, not a Python loop per point.
    """
    n = int(values.shape[0])
    first_val = values[start]
    trend_slope = values[start + 1] - first_val
    window = 32
    while begin < n:
        end = min(n, begin + window)
        idx = np.arange(begin, end)
        trend = first_val + trend_slope * (idx - start)
        here = values[begin:end]
        step = here - values[begin - 1 : end - 1]
        off_line = np.abs(trend - here) > EXTRACTION_TOLERANCE
        if trend_slope > 0:
            broken = off_line | (step < 0)
        elif trend_slope < 0:
            broken = off_line | (step > 0)
        else:
            broken = off_line
        if broken.any():
            return begin + int(np.argmax(broken))
        begin = end
        window *= 4
    return n


# Points past a non-breaking candidate that _BreakFinder tests one by one before scanning with numpy.
_SCALAR_LOOKAHEAD = 4


class _BreakFinder:
    """First break of a run, found mostly without scanning; same answer as a full scan.

    Point i can break a run only if the values bend at or before i (a second difference is
    not negligible: tiny ones add up to at most half the tolerance over the whole domain) or a
    step changes sign (the step-against-trend test). Up to the first such candidate after the
    run's start every point stays on the trend line and steps with it, so the candidate is
    checked with scalar arithmetic, and only if it does not break does a numpy scan continue.
    ZAIC values are piecewise linear, so a run usually ends exactly at its first candidate.
    """

    def __init__(self, values: FloatArray, plain: list[float] | None = None) -> None:
        n = int(values.shape[0])
        self.values = values
        self.plain: list[float] = values.tolist() if plain is None else plain
        bend = EXTRACTION_TOLERANCE / (n * n)
        steps = values[1:] - values[:-1]  # np.diff's arithmetic, without its overhead
        signs = np.sign(steps)
        # candidate point i (2 <= i < n): bend at i-1, or step i-1->i differs in sign from i-2->i-1
        candidate = np.abs(steps[1:] - steps[:-1]) > bend
        candidate |= signs[1:] != signs[:-1]
        self.bends: list[int] = (candidate.nonzero()[0] + 2).tolist()  # np.flatnonzero without its wrapper

    def __call__(self, start: int) -> int:
        v = self.plain
        n = len(v)
        at = bisect.bisect_left(self.bends, start + 2)
        if at == len(self.bends):
            return n
        k = self.bends[at]
        first_val = v[start]
        trend_slope = v[start + 1] - first_val
        # The candidate, then (a bend that did not break the run usually breaks it a point or two
        # later) the next few points, each by the scan's own test, before the numpy scan.
        last = min(n, k + 1 + _SCALAR_LOOKAHEAD)
        for i in range(k, last):
            here = v[i]
            step = here - v[i - 1]
            off_line = abs(first_val + trend_slope * (i - start) - here) > EXTRACTION_TOLERANCE
            against = (trend_slope > 0 and step < 0) or (trend_slope < 0 and step > 0)
            if off_line or against:
                return i
        return _scan_for_break(self.values, start, last) if last < n else n


def extract_pieces(values: FloatArray, quirks: Quirks = Quirks.UPSTREAM) -> LinearPieces:
    """Merge per-index utilities into linear pieces (ZAIC_PEAK::setPDMap, §3.1).

    Each piece is the chord through its end points. Upstream quirks kept in UPSTREAM mode: when
    the very last point breaks the run, its single-point piece is emitted before the piece it
    broke off from; a one-point domain yields no piece at all. FIXED emits pieces in index order
    and gives a one-point domain its single piece.
    """
    n = int(values.shape[0])
    los: list[int] = []
    his: list[int] = []
    slopes: list[float] = []
    intercepts: list[float] = []

    plain = values.tolist()

    def chord(first: int, last: int) -> None:
        slope = 0.0 if last == first else (plain[last] - plain[first]) / (last - first)
        los.append(first)
        his.append(last)
        slopes.append(slope)
        intercepts.append(plain[first] - slope * first)

    out_of_order = False
    if n == 1:
        if quirks is Quirks.FIXED:
            chord(0, 0)
    elif n > 1:
        first_break = _BreakFinder(values, plain)
        start = 0
        while True:
            if start >= n - 1:
                chord(start, n - 1)  # unreachable by construction; keeps coverage total
                break
            brk = first_break(start)
            if brk >= n:
                chord(start, n - 1)
                break
            if brk == n - 1:
                if quirks is Quirks.UPSTREAM:
                    out_of_order = True
                    chord(n - 1, n - 1)
                    chord(start, n - 2)
                else:
                    chord(start, n - 2)
                    chord(n - 1, n - 1)
                break
            chord(start, brk - 1)
            start = brk
    return LinearPieces(
        lo=np.asarray(los, dtype=np.int32),
        hi=np.asarray(his, dtype=np.int32),
        slope=np.asarray(slopes, dtype=np.float64),
        intercept=np.asarray(intercepts, dtype=np.float64),
        out_of_order=out_of_order,
    )


def _finite_or_error(builder: str, f: IvPFunction) -> BuildResult:
    """Extreme parameters (utilities near the float limit, sub-normal widths) can overflow;
    such a function is useless to the solver, so it is reported instead of returned."""
    if np.isfinite(f.coef).all():
        return f
    return BuildError(builder, ("the parameters are too extreme to compute utilities (numeric overflow)",))


def _function_from_values(
    builder: str, var: DomainVar, values: FloatArray, quirks: Quirks, context: str, notes: list[str]
) -> BuildResult:
    if not np.isfinite(values).all():
        return BuildError(builder, ("the parameters are too extreme to compute utilities (numeric overflow)",))
    # Utilities near the float limit can overflow in the break tests; such a function is then
    # reported by `_finite_or_error`, so numpy's warnings would only be noise on the terminal.
    with np.errstate(over="ignore", invalid="ignore"):
        pieces = extract_pieces(values, quirks)
    if pieces.out_of_order:
        notes.append("upstream quirk: the last grid point's piece is listed before its neighbour")
    if var.points == 1 and quirks is Quirks.UPSTREAM:
        notes.append("upstream quirk: a one-point domain gives a function with no pieces (infeasible)")
    return _finite_or_error(
        builder,
        one_var_function(var, pieces.lo, pieces.hi, pieces.slope, pieces.intercept, context=context, notes=notes),
    )


# ---------------------------------------------------------------------------------------------
# ZAIC_PEAK (§3.2)


def _checked_peak(component: PeakComponent, notes: list[str], k: int) -> PeakComponent | str:
    c = component
    isfinite = math.isfinite
    # The common case first: finite values that need no clipping are used as given (the full
    # check below would make an equal component and note nothing).
    if (isfinite(c.summit) and isfinite(c.minutil) and isfinite(c.maxutil) and c.minutil < c.maxutil
            and isfinite(c.peakwidth) and isfinite(c.basewidth) and isfinite(c.summitdelta)
            and c.peakwidth >= 0 and c.basewidth >= 0 and 0 <= c.summitdelta <= c.maxutil - c.minutil):
        span = c.maxutil - c.minutil
        if (c.peakwidth == 0 or isfinite(span / c.peakwidth)) and (c.basewidth == 0 or isfinite(span / c.basewidth)):
            return c
    bad = _non_finite(
        {
            "summit": component.summit,
            "peakwidth": component.peakwidth,
            "basewidth": component.basewidth,
            "summitdelta": component.summitdelta,
            "minutil": component.minutil,
            "maxutil": component.maxutil,
        }
    )
    if bad:
        return f"component {k}: " + "; ".join(bad)
    if component.minutil >= component.maxutil:
        return f"component {k}: minutil ({component.minutil:g}) must be below maxutil ({component.maxutil:g})"
    peakwidth, basewidth, summitdelta = component.peakwidth, component.basewidth, component.summitdelta
    for name, value in (("peakwidth", peakwidth), ("basewidth", basewidth), ("summitdelta", summitdelta)):
        if value < 0:
            notes.append(f"component {k}: negative {name} {value:g} clipped to 0")
    peakwidth, basewidth, summitdelta = max(peakwidth, 0.0), max(basewidth, 0.0), max(summitdelta, 0.0)
    span = component.maxutil - component.minutil
    # A width so small that utility/width overflows would turn the ramp into inf*0 = NaN.
    if 0 < peakwidth and not math.isfinite(span / peakwidth):
        notes.append(f"component {k}: peakwidth {peakwidth:g} is too small to use; taken as 0")
        peakwidth = 0.0
    if 0 < basewidth and not math.isfinite(span / basewidth):
        notes.append(f"component {k}: basewidth {basewidth:g} is too small to use; taken as 0")
        basewidth = 0.0
    if summitdelta > span:
        notes.append(f"component {k}: summitdelta {summitdelta:g} clipped to maxutil-minutil = {span:g}")
        summitdelta = span
    return PeakComponent(
        summit=component.summit,
        peakwidth=peakwidth,
        basewidth=basewidth,
        summitdelta=summitdelta,
        minutil=component.minutil,
        maxutil=component.maxutil,
    )


def peak_component_values(var: DomainVar, c: PeakComponent, *, wrap: bool, summit_insist: bool) -> FloatArray:
    """Utility of every grid point for one (already validated) ZAIC_PEAK component.

    Written for few numpy calls (the helm builds several of these every iteration); each value
    is the same float expression as the plain formula, only computed in place."""
    x, from_low, to_high = _grid_terms(var)
    summit = c.summit
    d = x - summit
    np.abs(d, out=d)
    if wrap:
        # The way round the other side: summit > x holds for a prefix of the ascending grid.
        split = int(x.searchsorted(summit, side="left"))
        around = np.empty_like(d)
        below, above = around[:split], around[split:]
        delta = var.delta
        np.add(from_low[:split], var.high - summit, out=below)
        below += delta
        np.add(to_high[split:], summit - var.low, out=above)
        above += delta
        np.minimum(d, around, out=d)
    pw, bw, mx, mn = c.peakwidth, c.basewidth, c.maxutil, c.minutil
    summitdelta = 0.0 if pw <= 0 else c.summitdelta
    # Distances are clipped into each branch's own range before the arithmetic: identical
    # values where a branch applies, and no overflow from tiny widths where it does not.
    if bw > 0:
        ramp = np.maximum(d, pw)
        np.minimum(ramp, pw + bw, out=ramp)
        ramp -= pw
        ramp *= (mx - summitdelta - mn) / bw
        np.subtract(mx - summitdelta, ramp, out=ramp)
        u = np.where(d <= pw + bw, ramp, mn)
    else:
        u = np.full(var.points, mn, dtype=np.float64)
    in_peak = d <= pw
    if pw > 0 and summitdelta != 0:
        top = np.minimum(d, pw)
        top *= summitdelta / pw
        np.subtract(mx, top, out=top)
        u = np.where(in_peak, top, u)
    else:
        u[in_peak] = mx
    np.minimum(u, mx, out=u)
    if summit_insist and not np.count_nonzero(u != mn):
        # A function that is flat at minutil says nothing; make the point nearest the summit
        # the single best one (this is what makes pw=0, bw=0 usable).
        if summit < var.low:
            u[0] = mx
        elif summit > var.high:
            u[-1] = mx
        else:
            u[int(np.argmin(np.abs(x - summit)))] = mx
    return u


def zaic_peak_values(
    var: DomainVar,
    components: Sequence[PeakComponent],
    *,
    wrap: bool = False,
    combine: Literal["max", "sum"] = "max",
    summit_insist: bool = True,
) -> FloatArray | BuildError:
    """The utility of every grid point of a ZAIC_PEAK (what the pieces approximate)."""
    notes: list[str] = []
    checked = _check_components(components, notes)
    if isinstance(checked, BuildError):
        return checked
    return _combine(var, checked, wrap=wrap, combine=combine, summit_insist=summit_insist)


def _check_components(components: Sequence[PeakComponent], notes: list[str]) -> list[PeakComponent] | BuildError:
    if not components:
        return BuildError("ZAIC_PEAK", ("at least one summit component is needed",))
    checked: list[PeakComponent] = []
    errors: list[str] = []
    for k, component in enumerate(components):
        result = _checked_peak(component, notes, k)
        if isinstance(result, str):
            errors.append(result)
        else:
            checked.append(result)
    if errors:
        return BuildError("ZAIC_PEAK", tuple(errors))
    return checked


def _combine(
    var: DomainVar,
    components: Sequence[PeakComponent],
    *,
    wrap: bool,
    combine: Literal["max", "sum"],
    summit_insist: bool,
) -> FloatArray:
    total: FloatArray | None = None
    # Extreme parameters may overflow to inf/NaN; the caller checks the result, so numpy's
    # warnings would only be noise on the user's terminal.
    with np.errstate(all="ignore"):
        for component in components:
            u = peak_component_values(var, component, wrap=wrap, summit_insist=summit_insist)
            if total is None:
                total = u  # a fresh array: the next components are combined into it in place
            elif combine == "max":
                np.maximum(total, u, out=total)
            else:
                total += u  # component order, as upstream sums
    assert total is not None
    return total


def zaic_peak(
    domain: IvPDomain,
    var: str,
    components: Sequence[PeakComponent],
    *,
    wrap: bool = False,
    combine: Literal["max", "sum"] = "max",
    summit_insist: bool = True,
    quirks: Quirks = Quirks.UPSTREAM,
    context: str = "",
) -> BuildResult:
    """ZAIC_PEAK: one or more summits over `var`, combined by max (default) or sum.

    `wrap` measures distance the short way round (course/heading domains). With `summit_insist`
    (upstream's default) a component that is flat at its minutil gets maxutil at the grid point
    nearest its summit.
    """
    found = _find_var("ZAIC_PEAK", domain, var)
    if isinstance(found, BuildError):
        return found
    key = (found, tuple(components), wrap, combine, summit_insist, quirks)
    cached = _PEAK_CACHE.get(key)
    if cached is not None:
        return cached.function(context)
    if combine not in ("max", "sum"):
        return BuildError("ZAIC_PEAK", (f"combine must be 'max' or 'sum', got {combine!r}",))
    notes: list[str] = []
    checked = _check_components(components, notes)
    if isinstance(checked, BuildError):
        return checked
    values = _combine(found, checked, wrap=wrap, combine=combine, summit_insist=summit_insist)
    built = _function_from_values("ZAIC_PEAK", found, values, quirks, context, notes)
    if isinstance(built, BuildError):
        return built
    entry = _CachedFunction.of(built)
    if len(_PEAK_CACHE) >= PEAK_CACHE_SIZE:
        # Start afresh: constant inputs come back at once, and clearing is O(1) amortized where
        # dropping the oldest entry of a dict one by one is not.
        _PEAK_CACHE.clear()
    _PEAK_CACHE[key] = entry
    return entry.function(context)


@dataclass(frozen=True)
class _CachedFunction:
    """A built function kept for reuse: its arrays are read-only and shared by every copy handed
    out; each caller gets its own `IvPFunction` (behaviors set `pwt` and `context` on it) and its
    own list of notes."""

    domain: IvPDomain
    lo: IntArray
    hi: IntArray
    coef: FloatArray
    grid: tuple[int, ...] | None
    notes: tuple[str, ...]

    @classmethod
    def of(cls, f: IvPFunction) -> _CachedFunction:
        for array in (f.lo, f.hi, f.coef):
            array.setflags(write=False)
        notes = f.extra.get("notes")
        return cls(f.domain, f.lo, f.hi, f.coef, f.grid, tuple(str(n) for n in notes) if isinstance(notes, list) else ())

    def function(self, context: str) -> IvPFunction:
        return IvPFunction(domain=self.domain, lo=self.lo, hi=self.hi, coef=self.coef, degree=1, context=context,
                           grid=self.grid, extra={"notes": list(self.notes)})


# ZAIC_PEAK functions by their inputs. Behaviors rebuild their functions every helm iteration and
# many inputs never change (a waypoint's cruise speed, a constant heading), so a repeated build is
# a dictionary lookup. Only successful builds are kept. A key cannot tell 0.0 from -0.0; the two
# give functions that differ at most in the sign of a zero, which nothing downstream can see.
PEAK_CACHE_SIZE = 512
_PEAK_CACHE: dict[tuple[object, ...], _CachedFunction] = {}


# ---------------------------------------------------------------------------------------------
# ZAIC_HEQ / ZAIC_LEQ (§3.3)


@dataclass(frozen=True)
class _HleqSetup:
    var: DomainVar
    one: int
    two: int
    ramp_points: int
    summitdelta: float
    minutil: float
    maxutil: float
    notes: list[str]


def _hleq_setup(
    builder: str,
    domain: IvPDomain,
    var: str,
    summit: float,
    basewidth: float,
    summitdelta: float,
    minutil: float,
    maxutil: float,
    quirks: Quirks,
    high_side: bool,
) -> _HleqSetup | BuildError:
    found = _find_var(builder, domain, var)
    if isinstance(found, BuildError):
        return found
    errors = _non_finite(
        {"summit": summit, "basewidth": basewidth, "summitdelta": summitdelta, "minutil": minutil, "maxutil": maxutil}
    )
    if basewidth < 0:
        errors.append(f"basewidth must not be negative, got {basewidth:g}")
    if minutil >= maxutil:
        errors.append(f"minutil ({minutil:g}) must be below maxutil ({maxutil:g})")
    if errors:
        return BuildError(builder, tuple(errors))
    notes: list[str] = []
    if summitdelta < 0:
        notes.append(f"negative summitdelta {summitdelta:g} clipped to 0")
        summitdelta = 0.0
    n, delta = found.points, found.delta

    def index(value: float) -> int:
        if n == 1 or delta <= 0:
            return 0
        if quirks is Quirks.UPSTREAM:
            # Upstream forgets to subtract the domain low (right only when low == 0).
            raw = _c_int(_bounded(value / delta + 0.5, n))
        else:
            raw = int(math.floor(_bounded((value - found.low) / delta + 0.5, n)))
        return min(max(raw, 0), n - 1)

    if quirks is Quirks.UPSTREAM and found.low != 0:
        notes.append(f"upstream quirk: indices computed without subtracting the domain low {found.low:g}")
    if high_side:
        one, two = index(summit - basewidth), index(summit)
    else:
        one, two = index(summit), index(summit + basewidth)
    two = max(one, two)
    # The ramp length may exceed the domain (a gentle slope); only infinity needs a bound.
    ramp_points = _c_int(min((basewidth + delta / 2) / delta, 1e15)) if delta > 0 else 0
    if quirks is Quirks.FIXED:
        # Upstream takes the ramp length from the rounded basewidth, not from the rounded end
        # points, so the ramp can stop short of maxutil or dip a step below minutil.
        ramp_points = two - one
    elif ramp_points <= 0 and two > one:
        # Upstream would divide by zero; a ramp over the points it actually spans is the
        # only sensible reading.
        notes.append("basewidth rounds to zero grid steps; the ramp spans the points between its ends")
        ramp_points = two - one
    return _HleqSetup(found, one, two, ramp_points, summitdelta, minutil, maxutil, notes)


def zaic_leq(
    domain: IvPDomain,
    var: str,
    summit: float,
    basewidth: float = 0.0,
    summitdelta: float = 0.0,
    minutil: float = 0.0,
    maxutil: float = 100.0,
    *,
    quirks: Quirks = Quirks.UPSTREAM,
    context: str = "",
) -> BuildResult:
    """ZAIC_LEQ: maxutil at and below the summit, falling to minutil over basewidth above it."""
    s = _hleq_setup("ZAIC_LEQ", domain, var, summit, basewidth, summitdelta, minutil, maxutil, quirks, False)
    if isinstance(s, BuildError):
        return s
    n, one, two = s.var.points, s.one, s.two
    pieces = PieceList.empty()
    pieces.add(0, one, HLEQ_TIE_BREAK, s.maxutil)
    if s.summitdelta > 0 and one > 1:
        pieces.hi[0] = one - 1
        pieces.add(one, one, 0.0, s.maxutil + s.summitdelta)
    if one < two:
        down = -(s.maxutil - s.minutil) / s.ramp_points
        base = s.maxutil + abs(down) * one if one != 0 else s.minutil + abs(down) * two
        pieces.add(one + 1, two, down, base)
    if two < n - 1:
        pieces.add(two + 1, n - 1, -HLEQ_TIE_BREAK, s.minutil)
    return _finite_or_error("ZAIC_LEQ", pieces.function(s.var, context=context, notes=s.notes))


def zaic_heq(
    domain: IvPDomain,
    var: str,
    summit: float,
    basewidth: float = 0.0,
    summitdelta: float = 0.0,
    minutil: float = 0.0,
    maxutil: float = 100.0,
    *,
    quirks: Quirks = Quirks.UPSTREAM,
    context: str = "",
) -> BuildResult:
    """ZAIC_HEQ: maxutil at and above the summit, falling to minutil over basewidth below it.

    UPSTREAM quirk: when the summit maps to the top grid index no piece covers that index, so
    any IvP problem containing the function is infeasible there (golden G5). FIXED covers it.
    """
    s = _hleq_setup("ZAIC_HEQ", domain, var, summit, basewidth, summitdelta, minutil, maxutil, quirks, True)
    if isinstance(s, BuildError):
        return s
    n, one, two = s.var.points, s.one, s.two
    pieces = PieceList.empty()
    if two < n - 1:
        pieces.add(two, n - 1, -HLEQ_TIE_BREAK, s.maxutil)
        if s.summitdelta > 0 and two < n - 2:
            pieces.lo[0] = two + 1
            pieces.add(two, two, 0.0, s.maxutil + s.summitdelta)
    elif quirks is Quirks.FIXED:
        pieces.add(n - 1, n - 1, -HLEQ_TIE_BREAK, s.maxutil)
    else:
        s.notes.append(f"upstream quirk: the top index {n - 1} is covered by no piece (infeasible there)")
    if one < two:
        up = (s.maxutil - s.minutil) / s.ramp_points
        base = s.minutil - up * one if one != 0 else s.maxutil - up * two
        pieces.add(one, two - 1, up, base)
    if one > 0:
        pieces.add(0, one - 1, HLEQ_TIE_BREAK, s.minutil)
    return _finite_or_error("ZAIC_HEQ", pieces.function(s.var, context=context, notes=s.notes))


# ---------------------------------------------------------------------------------------------
# ZAIC_SPD and the vertex-list builder (§3.4)


def pieces_from_vertices(
    vertices: Sequence[tuple[int, float]], quirks: Quirks = Quirks.UPSTREAM
) -> tuple[PieceList, bool]:
    """Pieces through consecutive (index, utility) vertices (PDMapBuilder, §3.4).

    Vertices must start at index 0, end at the last index and strictly increase. Returns the pieces
    and whether the upstream overlap quirk fired: for two adjacent vertices
    that are not the last pair upstream makes the piece [d_i, d_i+1], which also covers d_i,
    already in the previous piece (the values agree there). FIXED starts it at d_i+1.
    """
    pieces = PieceList.empty()
    overlap = False

    def line(first: int, last: int, a: tuple[int, float], b: tuple[int, float]) -> None:
        if first == last:
            value = a[1] if first == a[0] else b[1]
            pieces.add(first, last, 0.0, value)
            return
        s = (b[1] - a[1]) / (b[0] - a[0])
        pieces.add(first, last, s, a[1] - s * a[0])

    if len(vertices) == 1:
        index, value = vertices[0]
        pieces.add(index, index, 0.0, value)
        return pieces, overlap
    line(vertices[0][0], vertices[1][0], vertices[0], vertices[1])
    last_pair = len(vertices) - 2
    for i in range(1, len(vertices) - 1):
        a, b = vertices[i], vertices[i + 1]
        if a[0] + 1 == b[0]:
            if i == last_pair or quirks is Quirks.FIXED:
                line(b[0], b[0], a, b)
            else:
                overlap = True
                line(a[0], b[0], a, b)
        else:
            line(a[0] + 1, b[0], a, b)
    return pieces, overlap


def zaic_spd(
    domain: IvPDomain,
    var: str,
    medspd: float,
    lowspd: float | None = None,
    hghspd: float | None = None,
    lowspd_util: float = 0.0,
    hghspd_util: float = 0.0,
    minspd_util: float = 0.0,
    maxspd_util: float = 0.0,
    maxutil: float = 100.0,
    *,
    quirks: Quirks = Quirks.UPSTREAM,
    context: str = "",
) -> BuildResult:
    """ZAIC_SPD: maxutil at the preferred (medium) speed, vertices at the low/high speeds.

    `lowspd`/`hghspd` default to the domain's ends; utilities are kept within [0, maxutil].
    """
    found = _find_var("ZAIC_SPD", domain, var)
    if isinstance(found, BuildError):
        return found
    low = found.low if lowspd is None else lowspd
    high = found.high if hghspd is None else hghspd
    errors = _non_finite(
        {
            "medspd": medspd, "lowspd": low, "hghspd": high, "lowspd_util": lowspd_util,
            "hghspd_util": hghspd_util, "minspd_util": minspd_util, "maxspd_util": maxspd_util,
            "maxutil": maxutil,
        }
    )
    if not errors and maxutil < 0:
        errors.append(f"maxutil must not be negative, got {maxutil:g}")
    if errors:
        return BuildError("ZAIC_SPD", tuple(errors))
    notes: list[str] = []

    def clamp(name: str, value: float, lowest: float, highest: float) -> float:
        kept = min(max(value, lowest), highest)
        if kept != value:
            notes.append(f"{name} {value:g} clamped to {kept:g}")
        return kept

    med = clamp("medspd", medspd, found.low, found.high)
    low = clamp("lowspd", low, found.low, med)
    high = clamp("hghspd", high, med, found.high)
    low_u = clamp("lowspd_util", lowspd_util, 0.0, maxutil)
    high_u = clamp("hghspd_util", hghspd_util, 0.0, maxutil)
    min_u = clamp("minspd_util", minspd_util, 0.0, maxutil)
    max_u = clamp("maxspd_util", maxspd_util, 0.0, maxutil)
    if low == found.low:
        low_u = min_u
    if high == found.high:
        high_u = max_u
    n, delta = found.points, found.delta

    def index(value: float) -> int:
        if n == 1 or delta <= 0:
            return 0
        return min(max(_c_int((value - found.low) / delta + 0.5), 0), n - 1)

    one = index(low)
    two = max(one, index(med))
    three = max(two, index(high))
    vertices: list[tuple[int, float]] = []
    if two != 0:
        vertices.append((0, min_u))
    if one != 0 and one != two:
        vertices.append((one, low_u))
    vertices.append((two, maxutil))
    if three != two:
        vertices.append((three, high_u))
    if n - 1 != three:
        vertices.append((n - 1, max_u))
    pieces, overlap = pieces_from_vertices(vertices, quirks)
    if overlap:
        notes.append("upstream quirk: adjacent vertices give two pieces that share a grid point")
    return _finite_or_error("ZAIC_SPD", pieces.function(found, context=context, notes=notes))


# ---------------------------------------------------------------------------------------------
# ZAIC_HDG (§3.5)


def zaic_hdg_values(
    var: DomainVar,
    summit: float,
    ldelta: float,
    hdelta: float,
    ldelta_util: float,
    hdelta_util: float,
    lminutil: float,
    hminutil: float,
    maxutil: float,
) -> FloatArray:
    """Utility of every grid point of an (already validated) ZAIC_HDG."""
    x = grid_values(var)
    if summit < 180:
        left = (x < summit) | (summit + (360 - x) < 180)
    else:
        left = (summit > x) & (summit - x < 180)
    # Each branch is computed for every point and then selected; values of unselected
    # branches (e.g. a huge slope from a tiny delta) may overflow and are discarded.
    with np.errstate(all="ignore"):
        # Right of the summit (clockwise).
        d_right = x - summit
        d_right = np.where(d_right < 0, d_right + 360, d_right)
        brk_right = math.fmod(summit + hdelta, 360.0)
        e_right = x - brk_right
        e_right = np.where(e_right < 0, e_right + 360, e_right)
        near_right = maxutil - ((maxutil - hdelta_util) / hdelta) * d_right if hdelta > 0 else d_right * 0 + maxutil
        far_right = (
            hdelta_util - ((hdelta_util - hminutil) / (180 - hdelta)) * e_right if hdelta < 180 else e_right * 0 + hdelta_util
        )
        # At the summit itself the near part is maxutil, also when a tiny delta makes its slope
        # infinite (inf * 0 would be NaN); elsewhere the same values as the formula.
        near_right = np.where(d_right == 0, maxutil, near_right)
        u_right = np.where(d_right == hdelta, hdelta_util, np.where(d_right < hdelta, near_right, far_right))
        # Left of the summit (counter-clockwise).
        d_left = summit - x
        d_left = np.where(d_left < 0, d_left + 360, d_left)
        brk_left = summit - ldelta
        if brk_left < 0:
            brk_left += 360
        e_left = np.mod(brk_left - x, 360.0)
        near_left = maxutil - ((maxutil - ldelta_util) / ldelta) * d_left if ldelta > 0 else d_left * 0 + maxutil
        far_left = (
            ldelta_util - ((ldelta_util - lminutil) / (180 - ldelta)) * e_left if ldelta < 180 else e_left * 0 + ldelta_util
        )
        near_left = np.where(d_left == 0, maxutil, near_left)
        u_left = np.where(d_left == ldelta, ldelta_util, np.where(d_left < ldelta, near_left, far_left))
    return np.where(left, u_left, u_right).astype(np.float64)


def zaic_hdg(
    domain: IvPDomain,
    var: str,
    summit: float,
    ldelta: float,
    hdelta: float,
    ldelta_util: float = 50.0,
    hdelta_util: float = 50.0,
    lminutil: float = 0.0,
    hminutil: float = 0.0,
    maxutil: float = 100.0,
    *,
    quirks: Quirks = Quirks.UPSTREAM,
    context: str = "",
) -> BuildResult:
    """ZAIC_HDG: a heading preference that falls off differently to the left and the right.

    Utility is maxutil at the summit, falls linearly to ldelta_util / hdelta_util at ldelta /
    hdelta degrees to the left / right, then linearly to lminutil / hminutil at the opposite
    heading. The domain must be a full circle starting at 0 (upstream silently substitutes
    course:0:359:360 otherwise, which would not line up with the helm; we refuse instead).
    """
    found = _find_var("ZAIC_HDG", domain, var)
    if isinstance(found, BuildError):
        return found
    errors = _non_finite(
        {
            "summit": summit, "ldelta": ldelta, "hdelta": hdelta, "ldelta_util": ldelta_util,
            "hdelta_util": hdelta_util, "lminutil": lminutil, "hminutil": hminutil, "maxutil": maxutil,
        }
    )
    if errors:
        return BuildError("ZAIC_HDG", tuple(errors))
    full_circle = found.points >= 4 and found.low == 0 and abs(found.high + found.delta - 360.0) < 1e-6
    if not full_circle:
        errors.append(
            f"the domain of {var!r} must be the circle [0, 360) with at least 4 points "
            f"(like course:0:359:360), got {found.low:g}..{found.high:g} with {found.points} points"
        )
    if lminutil > maxutil or hminutil > maxutil:
        errors.append(f"lminutil ({lminutil:g}) and hminutil ({hminutil:g}) must not exceed maxutil ({maxutil:g})")
    elif lminutil == maxutil and hminutil == maxutil:
        errors.append(f"lminutil and hminutil both equal maxutil ({maxutil:g}): the function would be flat")
    if errors:
        return BuildError("ZAIC_HDG", tuple(errors))
    notes: list[str] = []

    def clamp(name: str, value: float, lowest: float, highest: float) -> float:
        kept = min(max(value, lowest), highest)
        if kept != value:
            notes.append(f"{name} {value:g} clamped to {kept:g}")
        return kept

    wrapped = summit % 360.0
    if wrapped != summit:
        notes.append(f"summit {summit:g} taken as {wrapped:g}")
    ldelta = clamp("ldelta", ldelta, 0.0, 180.0)
    hdelta = clamp("hdelta", hdelta, 0.0, 180.0)
    ldelta_util = clamp("ldelta_util", ldelta_util, lminutil, maxutil)
    hdelta_util = clamp("hdelta_util", hdelta_util, hminutil, maxutil)
    values = zaic_hdg_values(found, wrapped, ldelta, hdelta, ldelta_util, hdelta_util, lminutil, hminutil, maxutil)
    return _function_from_values("ZAIC_HDG", found, values, quirks, context, notes)


# ---------------------------------------------------------------------------------------------
# ZAIC_Vector (§3.6)


def nearest_index(var: DomainVar, value: float) -> int:
    """IvPDomain::getDiscreteVal with snap 2: the nearest grid index, exact halves rounding down
    (computed as the ceiling of ((value - delta/2) - low)/delta), clipped to the domain."""
    if value <= var.low or var.points <= 1:
        return 0
    if value >= var.high:
        return var.points - 1
    return min(max(math.ceil(((value - var.delta / 2) - var.low) / var.delta), 0), var.points - 1)


def zaic_vector(
    domain: IvPDomain,
    var: str,
    values: Sequence[float],
    utilities: Sequence[float],
    *,
    context: str = "",
) -> BuildResult:
    """ZAIC_Vector: a piecewise-linear preference through (value, utility) points.

    Each value snaps to its nearest grid index; utilities landing on one index are averaged;
    the first and last utilities extend to the ends of the domain; consecutive vertices are
    joined by pieces (each but the first starting one past its left vertex). Points are taken
    in order of their grid index.
    """
    found = _find_var("ZAIC_Vector", domain, var)
    if isinstance(found, BuildError):
        return found
    errors: list[str] = []
    if len(values) != len(utilities):
        errors.append(f"{len(values)} domain values but {len(utilities)} utilities")
    if not values:
        errors.append("at least one (value, utility) point is needed")
    if any(not math.isfinite(v) for v in [*values, *utilities]):
        errors.append("values and utilities must be finite numbers")
    if errors:
        return BuildError("ZAIC_Vector", tuple(errors))
    sums: dict[int, float] = {}
    counts: dict[int, int] = {}
    for value, utility in zip(values, utilities, strict=True):
        index = nearest_index(found, value)
        sums[index] = sums.get(index, 0.0) + utility
        counts[index] = counts.get(index, 0) + 1
    vertices = [(index, sums[index] / counts[index]) for index in sorted(sums)]
    notes: list[str] = []
    if len(vertices) < len(values):
        notes.append("several points snap to one grid index; their utilities are averaged")
    if vertices[0][0] != 0:
        vertices.insert(0, (0, vertices[0][1]))
    if vertices[-1][0] != found.points - 1:
        vertices.append((found.points - 1, vertices[-1][1]))
    pieces = PieceList.empty()
    if len(vertices) == 1:
        pieces.add(0, 0, 0.0, vertices[0][1])
    for k in range(len(vertices) - 1):
        (a, ua), (b, ub) = vertices[k], vertices[k + 1]
        slope = (ub - ua) / (b - a)
        pieces.add(a if k == 0 else a + 1, b, slope, ua - slope * a)
    return _finite_or_error("ZAIC_Vector", pieces.function(found, context=context, notes=notes))
