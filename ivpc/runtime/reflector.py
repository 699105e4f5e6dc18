"""The Reflector: an IvP function made of linear pieces that approximate an underlying function.

Behaviors whose preference has no closed piecewise form (AvoidCollision, CutRange, Trail, the
ROC waypoint) hand the Reflector an *underlying function* over the helm domain and get pieces:

1. uniform pieces tiling the domain (a piece size per variable, or a total piece budget);
2. directed refinement: chosen regions re-tiled with smaller pieces;
3. a linear fit of every piece from samples of the underlying function;
4. smart refinement: the worst-fitting piece is cut in half along its longest side, refitted,
   and so on while its fit error exceeds a threshold, up to a number of extra pieces;
5. optional auto-peak: the piece holding the maximum is cut toward its rising side until the
   maximum sits on a single grid point.

Facts from shared/notes/upstream-runtime.md §3.8-§3.9. Deliberate differences (docs/builders.md):
the priority queue of stage 4 is exact and deterministic (upstream's replaces random leaves via
rand() and keeps a phantom entry, quirk 11), and the underlying function is one vectorised call
over native values instead of evalPoint-then-evalBox per point.
"""

from __future__ import annotations

import functools
import heapq
import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt

from ivpc.runtime.coupler import normalize, value_range
from ivpc.runtime.ivpfunction import IvPDomain, IvPFunction
from ivpc.runtime.zaic import BuildError

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

UnderlyingFunction = Callable[[FloatArray], FloatArray]
"""Takes native values shaped (k, dims) in domain order and returns k utilities."""

# Above this many grid points the underlying function is sampled on demand instead of being
# evaluated once over the whole grid.
DENSE_GRID_LIMIT = 1_000_000
# Grids this small are always evaluated densely for refinement (cheap either way).
DENSE_SMALL_GRID = 50_000

ErrorMode = Literal["samples", "exhaustive"]

# Relative size of fit errors treated as floating-point noise by smart refinement.
FIT_NOISE = 1e-9


@dataclass(frozen=True)
class IndexBox:
    """An inclusive box of grid indices, one (lo, hi) pair per domain variable, domain order."""

    lo: tuple[int, ...]
    hi: tuple[int, ...]


@dataclass(frozen=True)
class Refinement:
    """Directed refinement: re-tile `region` with pieces of `piece` points per variable."""

    region: IndexBox
    piece: tuple[int, ...]


@dataclass(frozen=True)
class ReflectorSpec:
    """How to build pieces. Sizes are in grid points, per variable in domain order.

    uniform_piece wins over uniform_amount (a total piece budget split over the variables);
    uniform_grid is only the grid-cell hint handed to the solver (default: uniform_piece).
    smart refinement adds up to max(smart_amount, pieces*smart_percent/100) pieces while the
    worst piece's fit error exceeds smart_thresh. error_mode "samples" (upstream) measures a
    piece's error at its fit samples; "exhaustive" at every grid point of the piece, so the
    reported error bounds the true deviation. plateaus/basins are regions where the caller
    knows the function is at its max/min: each becomes one piece, constant at known_max /
    known_min when given (otherwise fitted like any piece). notes (e.g. from parsing) are
    copied into the function's notes.
    """

    uniform_amount: int = 1
    uniform_piece: tuple[int, ...] | None = None
    uniform_grid: tuple[int, ...] | None = None
    refinements: tuple[Refinement, ...] = ()
    smart_amount: int = 0
    smart_percent: float = 0.0
    smart_thresh: float = 0.0
    strict_range: bool = True
    auto_peak: bool = False
    auto_peak_max: int = 1000
    normalize: bool = True
    error_mode: ErrorMode = "samples"
    plateaus: tuple[IndexBox, ...] = ()
    basins: tuple[IndexBox, ...] = ()
    known_max: float | None = None
    known_min: float | None = None
    notes: tuple[str, ...] = ()
    # Variables the underlying function does not depend on (AvoidObstacleV24's speed): the fit of
    # the pieces that share their ranges of the other variables is computed once (it is the same:
    # a zero slope along these and the same samples otherwise), so the result is unchanged.
    constant_in: tuple[str, ...] = ()


# ---------------------------------------------------------------------------------------------
# Box arithmetic


@functools.lru_cache(maxsize=256)
def uniform_edges(points: tuple[int, ...], amount: int) -> tuple[int, ...]:
    """Piece edge lengths for about `amount` uniform pieces (BuildUtils genUnifBox).

    Splits are added one at a time to the variable with the most points per piece (the first
    such variable on ties) while the total number of pieces stays within `amount`.
    """
    pieces = [1] * len(points)
    while True:
        per_piece = [math.ceil(p / q) for p, q in zip(points, pieces, strict=True)]
        widest = max(range(len(points)), key=lambda d: (per_piece[d], -d))
        if per_piece[widest] <= 1:
            break
        trial = pieces.copy()
        trial[widest] += 1
        if math.prod(trial) > amount:
            break
        pieces = trial
    return tuple(math.ceil(p / q) for p, q in zip(points, pieces, strict=True))


def tile(region: IndexBox, edges: tuple[int, ...]) -> tuple[IntArray, IntArray]:
    """Boxes of `edges` points tiling `region`, the last box per variable clipped.

    Listed in reverse generation order (generation varies the first variable fastest): upstream
    prepends each new box to its list, and the order is the solver's tie-break order. The
    arrays are shared between calls (cached) and read-only.
    """
    return _tile(region, edges)


@functools.lru_cache(maxsize=256)
def _tile(region: IndexBox, edges: tuple[int, ...]) -> tuple[IntArray, IntArray]:
    starts_per_dim = [
        np.arange(lo, hi + 1, edge, dtype=np.int64) for lo, hi, edge in zip(region.lo, region.hi, edges, strict=True)
    ]
    # meshgrid 'ij' with reversed axes makes the first variable vary fastest after raveling.
    grids = np.meshgrid(*reversed(starts_per_dim), indexing="ij")
    starts = np.stack([g.ravel() for g in reversed(grids)], axis=1)
    ends = np.minimum(starts + np.asarray(edges, dtype=np.int64) - 1, np.asarray(region.hi, dtype=np.int64))
    lo, hi = starts[::-1].copy(), ends[::-1].copy()
    lo.setflags(write=False)
    hi.setflags(write=False)
    return lo, hi


def subtract(lo: tuple[int, ...], hi: tuple[int, ...], region: IndexBox) -> list[tuple[tuple[int, ...], tuple[int, ...]]]:
    """The parts of box [lo, hi] outside `region`, sliced off one variable at a time."""
    rest_lo, rest_hi = list(lo), list(hi)
    parts: list[tuple[tuple[int, ...], tuple[int, ...]]] = []
    for d in range(len(lo)):
        if rest_lo[d] < region.lo[d]:
            part_hi = rest_hi.copy()
            part_hi[d] = region.lo[d] - 1
            parts.append((tuple(rest_lo), tuple(part_hi)))
            rest_lo[d] = region.lo[d]
        if rest_hi[d] > region.hi[d]:
            part_lo = rest_lo.copy()
            part_lo[d] = region.hi[d] + 1
            parts.append((tuple(part_lo), tuple(rest_hi)))
            rest_hi[d] = region.hi[d]
    return parts


def _overlaps(lo: IntArray, hi: IntArray, region: IndexBox) -> npt.NDArray[np.bool_]:
    inside: npt.NDArray[np.bool_] = np.all((lo <= np.asarray(region.hi)) & (hi >= np.asarray(region.lo)), axis=1)
    return inside


# ---------------------------------------------------------------------------------------------
# Sampling and fitting


class GridSampler:
    """Values of the underlying function at index points, evaluated at most once per point
    when the grid is small enough to hold densely."""

    def __init__(self, domain: IvPDomain, fn: UnderlyingFunction) -> None:
        self.domain = domain
        self.fn = fn
        self.shape = tuple(v.points for v in domain.vars)
        self.low = np.asarray([v.low for v in domain.vars], dtype=np.float64)
        self.delta = np.asarray([v.delta for v in domain.vars], dtype=np.float64)
        self.dense: FloatArray | None = None
        self.evaluations = 0
        self.problem: str | None = None

    def _call(self, points: IntArray) -> FloatArray:
        native = points.astype(np.float64) * self.delta + self.low
        out = np.asarray(self.fn(native), dtype=np.float64).reshape(-1)
        self.evaluations += points.shape[0]
        if out.shape[0] != points.shape[0]:
            self.problem = f"the underlying function returned {out.shape[0]} values for {points.shape[0]} points"
            return np.zeros(points.shape[0])
        if not np.all(np.isfinite(out)):
            self.problem = "the underlying function returned a non-finite value"
            return np.nan_to_num(out, nan=0.0, posinf=0.0, neginf=0.0)
        return out

    def densify(self) -> bool:
        if self.dense is None and math.prod(self.shape) <= DENSE_GRID_LIMIT:
            every = np.stack([a.ravel() for a in np.indices(self.shape, dtype=np.int64)], axis=1)
            self.dense = self._call(every).reshape(self.shape)
        return self.dense is not None

    def at(self, points: IntArray) -> FloatArray:
        """Values at index points shaped (..., dims)."""
        flat = points.reshape(-1, points.shape[-1])
        if self.dense is not None:
            values = self.dense[tuple(flat.T)]
        else:
            values = self._call(flat)
        return np.asarray(values, dtype=np.float64).reshape(points.shape[:-1])


@dataclass(frozen=True)
class Fit:
    coef: FloatArray  # (pieces, dims+1): slopes per index, intercept
    error: FloatArray  # (pieces,)


def fit_pieces(
    lo: IntArray, hi: IntArray, sampler: GridSampler, *, strict_range: bool, error_mode: ErrorMode
) -> Fit:
    """Linear fit of every box from its corners (and centre), as the degree-1 Regressor does.

    Slope per variable = mean over the corner pairs that differ only in that variable of the
    value difference over the width; intercept = mean residual over the samples, clamped with
    `strict_range` so the plane stays within the sampled values at the samples.
    """
    count, dims = lo.shape
    bits = np.asarray(list(itertools.product((0, 1), repeat=dims)), dtype=np.int64)
    # corners[p, c, d] = hi if bit d of corner c is set else lo
    corners = np.where(bits[None, :, :] == 1, hi[:, None, :], lo[:, None, :])
    corner_values = sampler.at(corners)
    width = (hi - lo).astype(np.float64)
    slopes = np.zeros((count, dims), dtype=np.float64)
    for d in range(dims):
        with_bit = bits[:, d] == 1
        diff = corner_values[:, with_bit] - corner_values[:, ~with_bit]
        mean_diff = diff.mean(axis=1)
        slopes[:, d] = np.where(width[:, d] > 0, mean_diff / np.where(width[:, d] > 0, width[:, d], 1.0), 0.0)
    center = lo + (hi - lo) // 2
    wide = np.any(hi - lo > 1, axis=1)
    center_values = sampler.at(center)
    samples = np.concatenate([corners, center[:, None, :]], axis=1).astype(np.float64)
    values = np.concatenate([corner_values, center_values[:, None]], axis=1)
    used = np.concatenate([np.ones((count, corners.shape[1]), dtype=bool), wide[:, None]], axis=1)
    plane = np.einsum("psd,pd->ps", samples, slopes)
    n_used = used.sum(axis=1)
    intercept = np.where(used, values - plane, 0.0).sum(axis=1) / n_used
    if strict_range:
        big = np.inf
        sample_max = np.where(used, values, -big).max(axis=1)
        sample_min = np.where(used, values, big).min(axis=1)
        plane_max = np.where(used, plane, -big).max(axis=1)
        plane_min = np.where(used, plane, big).min(axis=1)
        intercept = np.where(intercept + plane_max > sample_max, sample_max - plane_max, intercept)
        intercept = np.where(intercept + plane_min < sample_min, sample_min - plane_min, intercept)
    coef = np.column_stack([slopes, intercept])
    if error_mode == "samples":
        residual = np.where(used, values - (plane + intercept[:, None]), 0.0)
        error = np.sqrt((residual**2).sum(axis=1)) / n_used
    else:
        error = _exhaustive_errors(lo, hi, coef, sampler)
    return Fit(coef=coef, error=error)


def _fit(lo: IntArray, hi: IntArray, sampler: GridSampler, spec: ReflectorSpec) -> Fit:
    """`fit_pieces`, once per distinct piece when the function is constant along some variables."""
    varying = [d for d, v in enumerate(sampler.domain.vars) if v.name not in spec.constant_in]
    if len(varying) == lo.shape[1] or spec.error_mode == "exhaustive":
        return fit_pieces(lo, hi, sampler, strict_range=spec.strict_range, error_mode=spec.error_mode)
    # What a piece's fit depends on: its ranges of the varying variables, and whether its centre
    # is a sample (a side longer than one step, in any variable).
    radix = [sampler.shape[d] for d in varying]
    if math.prod(p * p for p in radix) * 2 >= 2**62:
        return fit_pieces(lo, hi, sampler, strict_range=spec.strict_range, error_mode=spec.error_mode)
    key = np.any(hi - lo > 1, axis=1).astype(np.int64)
    for d, points in zip(varying, radix, strict=True):
        key = (key * points + lo[:, d]) * points + hi[:, d]
    _, first, inverse = np.unique(key, return_index=True, return_inverse=True)
    fit = fit_pieces(lo[first], hi[first], sampler, strict_range=spec.strict_range, error_mode=spec.error_mode)
    return Fit(coef=fit.coef[inverse], error=fit.error[inverse])


def fit_box_scalar(lo: list[int], hi: list[int], dense: FloatArray, *, strict_range: bool) -> tuple[list[float], float]:
    """`fit_pieces` for one box from the dense grid in plain Python floats, with the same
    formulas: refinement fits boxes one or two at a time, where numpy's per-call overhead would
    dominate. Returns the coefficients and the samples-mode fit error."""
    dims = len(lo)
    corners = list(itertools.product(*[(a, b) for a, b in zip(lo, hi, strict=True)]))
    values = [dense.item(c) for c in corners]
    half = len(corners) // 2
    slopes: list[float] = []
    for d in range(dims):
        width = hi[d] - lo[d]
        if width <= 0:
            slopes.append(0.0)
            continue
        bit = 1 << (dims - 1 - d)
        total = sum(values[c] - values[c ^ bit] for c in range(len(corners)) if c & bit)
        slopes.append((total / half) / width)
    samples = [list(c) for c in corners]
    if any(b - a > 1 for a, b in zip(lo, hi, strict=True)):
        center = [a + (b - a) // 2 for a, b in zip(lo, hi, strict=True)]
        samples.append(center)
        values.append(dense.item(tuple(center)))
    plane = [sum(sl * p for sl, p in zip(slopes, point, strict=True)) for point in samples]
    n = len(samples)
    intercept = sum(v - q for v, q in zip(values, plane, strict=True)) / n
    if strict_range:
        if intercept + max(plane) > max(values):
            intercept = max(values) - max(plane)
        if intercept + min(plane) < min(values):
            intercept = min(values) - min(plane)
    error = math.sqrt(sum((v - q - intercept) ** 2 for v, q in zip(values, plane, strict=True))) / n
    return [*slopes, intercept], error


def _exhaustive_errors(lo: IntArray, hi: IntArray, coef: FloatArray, sampler: GridSampler) -> FloatArray:
    """Max |underlying - piece| over every grid point of each piece (needs the dense grid)."""
    assert sampler.dense is not None
    axes = np.indices(sampler.shape, dtype=np.float64)
    errors = np.zeros(lo.shape[0], dtype=np.float64)
    for k in range(lo.shape[0]):
        box = tuple(slice(int(a), int(b) + 1) for a, b in zip(lo[k], hi[k], strict=True))
        plane = np.full(sampler.dense[box].shape, coef[k, -1])
        for d in range(lo.shape[1]):
            plane = plane + coef[k, d] * axes[d][box]
        errors[k] = float(np.abs(sampler.dense[box] - plane).max())
    return errors


# ---------------------------------------------------------------------------------------------
# The stages


def _checked_sizes(name: str, sizes: tuple[int, ...] | None, dims: int, errors: list[str]) -> None:
    if sizes is None:
        return
    if len(sizes) != dims:
        errors.append(f"{name} needs one size per domain variable ({dims}), got {len(sizes)}")
    elif any(s < 1 for s in sizes):
        errors.append(f"{name} sizes must be at least 1 point, got {list(sizes)}")


def _validate(domain: IvPDomain, spec: ReflectorSpec) -> list[str]:
    errors: list[str] = []
    dims = domain.size
    if dims == 0:
        errors.append("the domain has no variables")
        return errors
    if spec.uniform_amount < 1:
        errors.append(f"uniform_amount must be at least 1, got {spec.uniform_amount}")
    _checked_sizes("uniform_piece", spec.uniform_piece, dims, errors)
    _checked_sizes("uniform_grid", spec.uniform_grid, dims, errors)
    for k, refinement in enumerate(spec.refinements):
        _checked_sizes(f"refine_piece {k}", refinement.piece, dims, errors)
        region = refinement.region
        if len(region.lo) != dims or len(region.hi) != dims:
            errors.append(f"refine_region {k} needs one interval per domain variable ({dims})")
            continue
        for d, var in enumerate(domain.vars):
            if not (0 <= region.lo[d] <= region.hi[d] < var.points):
                errors.append(
                    f"refine_region {k}: {var.name} interval [{region.lo[d]}, {region.hi[d]}] "
                    f"is not within [0, {var.points - 1}]"
                )
    flats = [*spec.plateaus, *spec.basins]
    for k, box in enumerate(flats):
        if len(box.lo) != dims or len(box.hi) != dims or not all(
            0 <= a <= b < v.points for a, b, v in zip(box.lo, box.hi, domain.vars, strict=True)
        ):
            errors.append(f"plateau/basin region {k} is not a box within the domain grid")
    for i, j in itertools.combinations(range(len(flats)), 2):
        a, b = flats[i], flats[j]
        if len(a.lo) == len(b.lo) == dims and all(
            x_lo <= y_hi and y_lo <= x_hi for x_lo, x_hi, y_lo, y_hi in zip(a.lo, a.hi, b.lo, b.hi, strict=True)
        ):
            errors.append(f"plateau/basin regions {i} and {j} overlap")
    for name, known in (("known_max", spec.known_max), ("known_min", spec.known_min)):
        if known is not None and not math.isfinite(known):
            errors.append(f"{name} must be a finite number, got {known!r}")
    if spec.smart_amount < 0 or spec.smart_percent < 0 or not math.isfinite(spec.smart_percent):
        errors.append("smart_amount and smart_percent must not be negative")
    if not math.isfinite(spec.smart_thresh) or spec.smart_thresh < 0:
        errors.append(f"smart_thresh must be a non-negative number, got {spec.smart_thresh!r}")
    if spec.error_mode not in ("samples", "exhaustive"):
        errors.append(f"error_mode must be 'samples' or 'exhaustive', got {spec.error_mode!r}")
    elif spec.error_mode == "exhaustive" and math.prod(v.points for v in domain.vars) > DENSE_GRID_LIMIT:
        errors.append(f"error_mode 'exhaustive' needs a domain of at most {DENSE_GRID_LIMIT} grid points")
    return errors


def _carve(lo: IntArray, hi: IntArray, region: IndexBox) -> tuple[list[IntArray], list[IntArray]]:
    """The pieces with `region` cut out: untouched pieces first, then the outside parts of the
    pieces it touches, in piece order."""
    touching = _overlaps(lo, hi, region)
    keep_lo: list[IntArray] = [lo[~touching]] if (~touching).any() else []
    keep_hi: list[IntArray] = [hi[~touching]] if (~touching).any() else []
    parts = [
        part
        for k in np.flatnonzero(touching)
        for part in subtract(tuple(int(v) for v in lo[k]), tuple(int(v) for v in hi[k]), region)
    ]
    if parts:
        keep_lo.append(np.asarray([p[0] for p in parts], dtype=np.int64))
        keep_hi.append(np.asarray([p[1] for p in parts], dtype=np.int64))
    return keep_lo, keep_hi


def _directed(lo: IntArray, hi: IntArray, refinement: Refinement) -> tuple[IntArray, IntArray]:
    keep_lo, keep_hi = _carve(lo, hi, refinement.region)
    extent = tuple(b - a + 1 for a, b in zip(refinement.region.lo, refinement.region.hi, strict=True))
    tiles_lo, tiles_hi = tile(refinement.region, tuple(min(e, x) for e, x in zip(refinement.piece, extent, strict=True)))
    keep_lo.append(tiles_lo)
    keep_hi.append(tiles_hi)
    return np.concatenate(keep_lo), np.concatenate(keep_hi)


def _with_flats(lo: IntArray, hi: IntArray, flats: list[IndexBox]) -> tuple[IntArray, IntArray]:
    """Cut every plateau/basin region out of the pieces and append each as one piece."""
    for region in flats:
        keep_lo, keep_hi = _carve(lo, hi, region)
        lo = np.concatenate(keep_lo) if keep_lo else np.zeros((0, lo.shape[1]), dtype=np.int64)
        hi = np.concatenate(keep_hi) if keep_hi else np.zeros((0, hi.shape[1]), dtype=np.int64)
    flat_lo = np.asarray([r.lo for r in flats], dtype=np.int64).reshape(-1, lo.shape[1])
    flat_hi = np.asarray([r.hi for r in flats], dtype=np.int64).reshape(-1, hi.shape[1])
    return np.concatenate([lo, flat_lo]), np.concatenate([hi, flat_hi])


def _split(lo: list[int], hi: list[int], low_share: Callable[[int], int], dim: int) -> tuple[Box, Box]:
    """Cut a box across `dim`; the low part keeps low_share(points along dim) points."""
    length = hi[dim] - lo[dim] + 1
    keep = low_share(length)
    low_hi = list(hi)
    low_hi[dim] = lo[dim] + keep - 1
    high_lo = list(lo)
    high_lo[dim] = lo[dim] + keep
    return (list(lo), low_hi), (high_lo, list(hi))


Box = tuple[list[int], list[int]]


@dataclass
class _Pieces:
    lo: list[list[int]]
    hi: list[list[int]]
    coef: list[FloatArray]
    error: list[float]

    def arrays(self) -> tuple[IntArray, IntArray, FloatArray, FloatArray]:
        return (
            np.asarray(self.lo, dtype=np.int64),
            np.asarray(self.hi, dtype=np.int64),
            np.asarray(self.coef, dtype=np.float64),
            np.asarray(self.error, dtype=np.float64),
        )


def _refit_pair(
    pieces: _Pieces, index: int, halves: tuple[Box, Box],
    sampler: GridSampler, spec: ReflectorSpec,
) -> int:
    """Replace piece `index` by two halves (low half in place, high half appended); returns the
    index of the high half."""
    if sampler.dense is not None and spec.error_mode == "samples":
        fits = [fit_box_scalar(h[0], h[1], sampler.dense, strict_range=spec.strict_range) for h in halves]
        coefs = [np.asarray(f[0], dtype=np.float64) for f in fits]
        errors = [f[1] for f in fits]
    else:
        lo = np.asarray([h[0] for h in halves], dtype=np.int64)
        hi = np.asarray([h[1] for h in halves], dtype=np.int64)
        fit = fit_pieces(lo, hi, sampler, strict_range=spec.strict_range, error_mode=spec.error_mode)
        coefs = [fit.coef[0], fit.coef[1]]
        errors = [float(fit.error[0]), float(fit.error[1])]
    pieces.lo[index], pieces.hi[index] = halves[0]
    pieces.coef[index], pieces.error[index] = coefs[0], errors[0]
    pieces.lo.append(halves[1][0])
    pieces.hi.append(halves[1][1])
    pieces.coef.append(coefs[1])
    pieces.error.append(errors[1])
    return len(pieces.lo) - 1


def _smart(pieces: _Pieces, budget: int, sampler: GridSampler, spec: ReflectorSpec) -> int:
    """Cut the worst-fitting piece in half until the budget is spent or every piece fits."""
    # Many small sample sets: one dense evaluation is cheaper, unless the grid is much larger
    # than what the refinement could sample.
    samples_needed = 2 * budget * (2 ** len(sampler.shape) + 1)
    if math.prod(sampler.shape) <= max(DENSE_SMALL_GRID, 20 * samples_needed):
        sampler.densify()
    # Rounding noise in the fit of an exactly linear piece must not count as misfit.
    magnitude = float(np.abs(sampler.dense).max()) if sampler.dense is not None and sampler.dense.size else 1.0
    good_enough = spec.smart_thresh + FIT_NOISE * max(1.0, magnitude)
    queue = [(-e, k) for k, e in enumerate(pieces.error) if pieces.lo[k] != pieces.hi[k]]
    heapq.heapify(queue)
    splits = 0
    while queue and splits < budget:
        worst, k = heapq.heappop(queue)
        if -worst <= good_enough:
            break
        lo, hi = pieces.lo[k], pieces.hi[k]
        extents = [b - a + 1 for a, b in zip(lo, hi, strict=True)]
        dim = max(range(len(extents)), key=lambda d: (extents[d], -d))
        halves = _split(lo, hi, lambda n: (n + 1) // 2, dim)
        high = _refit_pair(pieces, k, halves, sampler, spec)
        splits += 1
        for index in (k, high):
            if pieces.lo[index] != pieces.hi[index]:
                heapq.heappush(queue, (-pieces.error[index], index))
    return splits


def _auto_peak(pieces: _Pieces, sampler: GridSampler, spec: ReflectorSpec) -> int:
    """Cut the piece holding the maximum 3:1 toward its rising side until it is one point."""
    cuts = 0
    while cuts < spec.auto_peak_max:
        lo_arr, hi_arr, coef, _ = pieces.arrays()
        slopes = coef[:, :-1]
        top = np.where(slopes < 0, slopes * lo_arr, slopes * hi_arr).sum(axis=1) + coef[:, -1]
        k = int(np.argmax(top))
        lo, hi = pieces.lo[k], pieces.hi[k]
        extents = [b - a + 1 for a, b in zip(lo, hi, strict=True)]
        if max(extents) == 1:
            break
        dim = max(range(len(extents)), key=lambda d: (extents[d], -d))
        rising_high = coef[k, dim] >= 0

        def share(n: int, rising_high: bool = rising_high) -> int:
            quarter = max(1, n // 4)
            return n - quarter if rising_high else quarter

        _refit_pair(pieces, k, _split(lo, hi, share, dim), sampler, spec)
        cuts += 1
    return cuts


def reflect(domain: IvPDomain, fn: UnderlyingFunction, spec: ReflectorSpec | None = None) -> IvPFunction | BuildError:
    """Build pieces approximating `fn` over `domain` (OF_Reflector create + extract).

    The result carries in `extra`: "fit_errors" (per piece, in the spec's error mode),
    "max_fit_error", "evaluations" (calls of fn per point), "smart_splits" and "notes".
    """
    spec = spec or ReflectorSpec()
    errors = _validate(domain, spec)
    if errors:
        return BuildError("OF_Reflector", tuple(errors))
    points = tuple(v.points for v in domain.vars)
    universe = IndexBox(tuple(0 for _ in points), tuple(p - 1 for p in points))
    edges = tuple(min(e, p) for e, p in zip(spec.uniform_piece or uniform_edges(points, spec.uniform_amount), points,
                                            strict=True))
    lo, hi = tile(universe, edges)
    gel = spec.uniform_grid or edges
    grid = tuple(min(g, p) - 1 for g, p in zip(gel, points, strict=True))
    for refinement in spec.refinements:
        lo, hi = _directed(lo, hi, refinement)
        grid = tuple(p - 1 for p in points)
    flats = [*spec.plateaus, *spec.basins]
    if flats:
        lo, hi = _with_flats(lo, hi, flats)
    sampler = GridSampler(domain, fn)
    if spec.error_mode == "exhaustive":
        sampler.densify()
    fit = _fit(lo, hi, sampler, spec)
    first_flat = lo.shape[0] - len(flats)
    for k, known in enumerate([spec.known_max] * len(spec.plateaus) + [spec.known_min] * len(spec.basins)):
        if known is not None:
            # A region the caller knows is flat at the function's max (min): constant, exact.
            fit.coef[first_flat + k] = 0.0
            fit.coef[first_flat + k, -1] = known
            fit.error[first_flat + k] = 0.0
            if spec.error_mode == "exhaustive":
                # The promise of this mode is a true bound, even if the caller's value is off.
                at = slice(first_flat + k, first_flat + k + 1)
                fit.error[at] = _exhaustive_errors(lo[at], hi[at], fit.coef[at], sampler)
    budget = max(spec.smart_amount, int(lo.shape[0] * spec.smart_percent / 100))
    splits = cuts = 0
    if budget > 0 or spec.auto_peak:
        # Refinement changes pieces one at a time: Python lists are cheaper than numpy here.
        pieces = _Pieces(lo=lo.tolist(), hi=hi.tolist(), coef=list(fit.coef), error=fit.error.tolist())
        splits = _smart(pieces, budget, sampler, spec) if budget > 0 else 0
        cuts = _auto_peak(pieces, sampler, spec) if spec.auto_peak else 0
        lo_arr, hi_arr, coef, fit_errors = pieces.arrays()
    else:
        lo_arr, hi_arr, coef, fit_errors = lo, hi, fit.coef, fit.error
    if sampler.problem is not None:
        return BuildError("OF_Reflector", (sampler.problem,))
    function = IvPFunction(
        domain=domain,
        lo=lo_arr.astype(np.int32),
        hi=hi_arr.astype(np.int32),
        coef=coef,
        degree=1,
        grid=grid,
        extra={"notes": list(spec.notes)},
    )
    scale = 1.0
    if spec.normalize:
        extent = value_range(function)
        if extent is not None and extent[1] > extent[0]:
            scale = 100.0 / (extent[1] - extent[0])  # fit errors scale with the function
        function = normalize(function)
    function.extra.update(
        {
            "fit_errors": fit_errors * scale,
            "max_fit_error": float(fit_errors.max() * scale) if fit_errors.size else 0.0,
            "evaluations": sampler.evaluations,
            "smart_splits": splits,
            "auto_peak_cuts": cuts,
        }
    )
    return function


# ---------------------------------------------------------------------------------------------
# The string form behaviors use (build_info, e.g. "uniform_piece = discrete @ course:3,speed:3")


def _parse_box_spec(domain: IvPDomain, text: str, *, interval: bool) -> tuple[dict[str, tuple[float, ...]], str] | str:
    kind, sep, body = text.partition("@")
    kind = kind.strip()
    if not sep or kind not in ("discrete", "native"):
        return f"expected 'discrete @ var:...' or 'native @ var:...', got {text.strip()!r}"
    if kind == "native" and not interval:
        return "piece and grid sizes are counts of points: use 'discrete @ ...'"
    out: dict[str, tuple[float, ...]] = {}
    for item in body.split(","):
        fields = [f.strip() for f in item.split(":")]
        if not fields[0]:
            continue
        want = 3 if interval else 2
        if len(fields) != want:
            return f"expected {'var:low:high' if interval else 'var:points'} in {item.strip()!r}"
        name = fields[0]
        if not domain.has(name):
            return f"variable {name!r} is not in the domain {list(domain.names)}"
        try:
            numbers = tuple(float(f) for f in fields[1:])
        except ValueError:
            return f"not a number in {item.strip()!r}"
        if not all(math.isfinite(v) for v in numbers):
            return f"not a finite number in {item.strip()!r}"
        out[name] = numbers
    return out, kind


def parse_reflector_spec(domain: IvPDomain, text: str) -> ReflectorSpec | BuildError:
    """Parse the '#'-separated `param = value` form (case-insensitive, as upstream lower-cases it).

    Sizes name variables (`course:3,speed:3`); a variable left out gets one piece (or cell)
    over its whole range. Regions are `discrete @ var:lo:hi` (indices) or `native @ var:lo:hi`
    (values, snapped to the nearest grid point); each `refine_region` pairs with the next
    `refine_piece`; `plateau_region` / `basin_region` give flat regions.
    """
    errors: list[str] = []
    notes: list[str] = []
    values: dict[str, object] = {}
    regions: list[IndexBox] = []
    refinements: list[Refinement] = []
    plateaus: list[IndexBox] = []
    basins: list[IndexBox] = []
    points = tuple(v.points for v in domain.vars)

    def sizes(value: str) -> tuple[int, ...] | None:
        parsed = _parse_box_spec(domain, value, interval=False)
        if isinstance(parsed, str):
            errors.append(parsed)
            return None
        by_name, _ = parsed
        # A size beyond the variable's extent means one piece along it.
        return tuple(min(int(by_name[v.name][0]), v.points) if v.name in by_name else v.points for v in domain.vars)

    def region(value: str) -> IndexBox | None:
        parsed = _parse_box_spec(domain, value, interval=True)
        if isinstance(parsed, str):
            errors.append(parsed)
            return None
        by_name, kind = parsed
        lo: list[int] = []
        hi: list[int] = []
        for var, n in zip(domain.vars, points, strict=True):
            if var.name not in by_name:
                lo.append(0)
                hi.append(n - 1)
                continue
            a, b = by_name[var.name]
            if kind == "native":
                lo.append(var.index_of(a))
                hi.append(var.index_of(b))
            else:
                lo.append(int(a))
                hi.append(int(b))
        return IndexBox(tuple(lo), tuple(hi))

    def number(name: str, value: str, kind: type[int] | type[float]) -> None:
        try:
            values[name] = kind(float(value)) if kind is int else float(value)
        except (ValueError, OverflowError):
            errors.append(f"{name} must be a number, got {value!r}")

    def flag(name: str, value: str) -> None:
        if value in ("true", "false"):
            values[name] = value == "true"
        else:
            errors.append(f"{name} must be true or false, got {value!r}")

    for chunk in text.lower().split("#"):
        if not chunk.strip():
            continue
        param, sep, value = (s.strip() for s in chunk.partition("="))
        if not sep:
            errors.append(f"expected 'param = value', got {chunk.strip()!r}")
            continue
        if param == "uniform_amount":
            number("uniform_amount", value, int)
        elif param in ("uniform_piece", "uniform_box"):
            values["uniform_piece"] = sizes(value)
        elif param == "uniform_grid":
            values["uniform_grid"] = sizes(value)
        elif param == "refine_region":
            box = region(value)
            if box is not None:
                regions.append(box)
        elif param == "refine_piece":
            piece = sizes(value)
            if piece is not None:
                if not regions:
                    errors.append("refine_piece must follow a refine_region")
                else:
                    refinements.append(Refinement(regions.pop(), piece))
        elif param in ("plateau_region", "basin_region"):
            box = region(value)
            if box is not None:
                (plateaus if param == "plateau_region" else basins).append(box)
        elif param in ("smart_amount",):
            number(param, value, int)
        elif param in ("smart_percent", "smart_thresh"):
            number(param, value, float)
        elif param in ("strict_range", "auto_peak"):
            flag(param, value)
        elif param == "queue_levels":
            notes.append("queue_levels is accepted and ignored: the refinement queue is exact")
        else:
            errors.append(f"unknown reflector parameter {param!r}")
    if regions:
        errors.append("a refine_region has no refine_piece after it")
    if errors:
        return BuildError("OF_Reflector", tuple(errors))
    return ReflectorSpec(
        uniform_amount=_int(values.get("uniform_amount"), 1),
        uniform_piece=_sizes(values.get("uniform_piece")),
        uniform_grid=_sizes(values.get("uniform_grid")),
        refinements=tuple(refinements),
        plateaus=tuple(plateaus),
        basins=tuple(basins),
        smart_amount=_int(values.get("smart_amount"), 0),
        smart_percent=_float(values.get("smart_percent"), 0.0),
        smart_thresh=_float(values.get("smart_thresh"), 0.0),
        strict_range=bool(values.get("strict_range", True)),
        auto_peak=bool(values.get("auto_peak", False)),
        notes=tuple(notes),
    )


def _int(value: object, default: int) -> int:
    return value if isinstance(value, int) and not isinstance(value, bool) else default


def _float(value: object, default: float) -> float:
    return float(value) if isinstance(value, int | float) and not isinstance(value, bool) else default


def _sizes(value: object) -> tuple[int, ...] | None:
    return value if isinstance(value, tuple) else None


def reflect_from_text(domain: IvPDomain, fn: UnderlyingFunction, text: str) -> IvPFunction | BuildError:
    """`reflect` configured by the string form (OF_Reflector::create(string))."""
    spec = parse_reflector_spec(domain, text)
    if isinstance(spec, BuildError):
        return spec
    return reflect(domain, fn, spec)


__all__ = [
    "IndexBox",
    "Refinement",
    "ReflectorSpec",
    "UnderlyingFunction",
    "fit_pieces",
    "parse_reflector_spec",
    "reflect",
    "reflect_from_text",
    "subtract",
    "tile",
    "uniform_edges",
]
