"""The C solver against brute-force oracles (hypothesis) for both tie rules, and the helm's problem
setup (addOF)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ivpc.runtime.ivpfunction import DomainVar, IvPDomain, IvPFunction
from ivpc.runtime.solver import Solver, prepare_function, solve

# ------------------------------------------------------------------ the oracle (tests only)


def brute_force(domain: IvPDomain, functions: list[IvPFunction]) -> tuple[float, tuple[int, ...]] | None:
    """Every grid point: a function's value is its best covering piece, the total is the weighted
    sum; the answer is the maximum and, among equal maxima, the lexicographically greatest point."""
    shape = tuple(v.points for v in domain.vars)
    total = np.zeros(shape)
    grids = np.meshgrid(*[np.arange(n) for n in shape], indexing="ij")
    for f in functions:
        values = np.full(shape, -np.inf)
        for p in range(f.pieces):
            inside = np.ones(shape, dtype=bool)
            v = np.full(shape, f.pwt * f.coef[p, -1])
            for d in range(domain.size):
                inside &= (grids[d] >= f.lo[p, d]) & (grids[d] <= f.hi[p, d])
                if f.degree == 1:
                    v = v + (f.pwt * f.coef[p, d]) * grids[d]
            values = np.where(inside, np.maximum(values, v), values)
        total = total + values
    best = total.max()
    if best == -np.inf:
        return None
    flat = np.flatnonzero(total.ravel() == best)
    return float(best), tuple(int(i) for i in np.unravel_index(flat[-1], shape))


def upstream_brute_force(domain: IvPDomain, functions: list[IvPFunction]) -> tuple[float, tuple[int, ...]] | None:
    """Today's helm's IvPProblem::solve without its pruning, as it runs: depth-first over the first
    function's pieces in order, then for each next function the pieces its grid lists for the
    node box (cells of `grid[d] + 1` points, at least 2, walked from the highest cell down with
    the last variable fastest; pieces in order within a cell, each listed once, in the first
    cell met); the node's coefficients are summed node + piece, a leaf's value is the maximum of
    that sum on its box (intercept first, then each variable) and only a strictly greater leaf
    replaces the best. Plain Python floats, in upstream's order of operations."""
    dims = range(domain.size)
    points = [v.points for v in domain.vars]
    weighted = [[[float(f.pwt * c) if (d == domain.size or f.degree == 1) else 0.0
                  for d, c in enumerate(row)] for row in f.coef.tolist()] for f in functions]
    best: list[tuple[float, tuple[int, ...]]] = []

    def width(f: IvPFunction, d: int) -> int:
        gel = f.grid[d] + 1 if f.grid is not None else points[d]
        return min(max(gel, 2), points[d])

    def listed(level: int, lo: list[int], hi: list[int]) -> list[int]:
        f = functions[level]
        if level == 0:
            return list(range(f.pieces))
        cells = [range(hi[d] // width(f, d), lo[d] // width(f, d) - 1, -1) for d in dims]
        order: list[int] = []
        for cell in itertools.product(*cells):
            for i in range(f.pieces):
                in_cell = all(f.lo[i, d] // width(f, d) <= cell[d] <= f.hi[i, d] // width(f, d) for d in dims)
                meets = all(f.lo[i, d] <= hi[d] and lo[d] <= f.hi[i, d] for d in dims)
                if in_cell and meets and i not in order:
                    order.append(i)
        return order

    def search(level: int, lo: list[int], hi: list[int], cf: list[float]) -> None:
        if level == len(functions):
            corner = tuple(lo[d] if cf[d] < 0 else hi[d] for d in dims)
            value = cf[-1]
            for d in dims:
                value += cf[d] * corner[d]
            if not best or value > best[0][0]:
                best[:] = [(value, corner)]
            return
        f = functions[level]
        for i in listed(level, lo, hi):
            nlo = [int(f.lo[i, d]) if level == 0 else max(lo[d], int(f.lo[i, d])) for d in dims]
            nhi = [int(f.hi[i, d]) if level == 0 else min(hi[d], int(f.hi[i, d])) for d in dims]
            if any(a > b for a, b in zip(nlo, nhi, strict=True)):
                continue
            w = weighted[level][i]
            search(level + 1, nlo, nhi, list(w) if level == 0 else [a + b for a, b in zip(cf, w, strict=True)])

    search(0, [], [], [])
    return best[0] if best else None


# ------------------------------------------------------------------ random problems


@st.composite
def problems(draw: st.DrawFn, *, integer: bool) -> tuple[IvPDomain, list[IvPFunction]]:
    dim = draw(st.integers(1, 3))
    max_points = {1: 40, 2: 14, 3: 7}[dim]
    domain = IvPDomain(
        tuple(
            DomainVar(f"v{d}", 0.0, float(n - 1) if n > 1 else 0.0, n)
            for d, n in enumerate(draw(st.lists(st.integers(1, max_points), min_size=dim, max_size=dim)))
        )
    )
    k = draw(st.integers(1, 5))
    number = st.integers(-5, 5).map(float) if integer else st.floats(-50, 50, allow_nan=False)
    functions = []
    for _ in range(k):
        boxes = _partition(draw, domain, draw(st.integers(0, 6)))
        if draw(st.booleans()) and len(boxes) > 1 and draw(st.integers(0, 4)) == 0:
            boxes.pop(draw(st.integers(0, len(boxes) - 1)))  # leave a hole: uncovered points
        lo = np.array([b[0] for b in boxes], dtype=np.int32).reshape(len(boxes), dim)
        hi = np.array([b[1] for b in boxes], dtype=np.int32).reshape(len(boxes), dim)
        slopes_zero = st.sampled_from([0.0, 0.0]) | number  # plateaus are common in helm functions
        coef = np.array(
            [[draw(slopes_zero) for _ in range(dim)] + [draw(number)] for _ in boxes], dtype=np.float64
        ).reshape(len(boxes), dim + 1)
        degree = draw(st.sampled_from([1, 1, 1, 0]))
        if degree == 0:
            coef[:, :-1] = 0.0
        weight = float(draw(st.integers(1, 4))) if integer else draw(st.floats(0.5, 100))
        # the gel box (upstream's grid cells), read by the upstream tie rule only
        grid = draw(st.none() | st.tuples(*[st.integers(-1, v.points) for v in domain.vars]))
        functions.append(IvPFunction(domain, lo, hi, coef, degree=degree, pwt=weight, grid=grid))
    return domain, functions


def _partition(draw: st.DrawFn, domain: IvPDomain, depth: int) -> list[tuple[list[int], list[int]]]:
    """A guillotine partition of the grid into boxes (the shape every builder produces)."""
    boxes = [([0] * domain.size, [v.points - 1 for v in domain.vars])]
    for _ in range(depth):
        i = draw(st.integers(0, len(boxes) - 1))
        lo, hi = boxes[i]
        d = draw(st.integers(0, domain.size - 1))
        if hi[d] == lo[d]:
            continue
        cut = draw(st.integers(lo[d], hi[d] - 1))
        left = (lo, hi[:d] + [cut] + hi[d + 1 :])
        right = (lo[:d] + [cut + 1] + lo[d + 1 :], hi)
        boxes[i : i + 1] = [left, right]
    return boxes


SETTINGS = settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@SETTINGS
@given(problems(integer=True), st.data())
def test_optimum_and_tie_rule_match_brute_force(problem: tuple[IvPDomain, list[IvPFunction]], data: st.DataObject) -> None:
    domain, functions = problem
    expected = brute_force(domain, functions)
    solver = Solver(domain, functions, add_of=False)
    seed = data.draw(st.tuples(*[st.integers(0, v.points - 1) for v in domain.vars]))
    for method, with_seed in itertools.product(("auto", "bnb", "dense"), (False, True)):
        result = solver.solve(seed if with_seed else None, method=method, tie="lex")  # type: ignore[arg-type]
        if expected is None:
            assert not result.found
            continue
        # integer coefficients: arithmetic is exact, so the value and the tie rule are exact too
        assert result.found and result.value == expected[0], (method, with_seed)
        assert result.index == expected[1], (method, with_seed)


@SETTINGS
@given(problems(integer=False), st.lists(st.integers(1, 9), min_size=3, max_size=3))
def test_float_problems_reach_the_brute_force_optimum(
    problem: tuple[IvPDomain, list[IvPFunction]], widths: list[int]
) -> None:
    domain, functions = problem
    expected = brute_force(domain, functions)
    solver = Solver(domain, functions, add_of=False)
    for method, cell_width in (("bnb", None), ("dense", None), ("bnb", widths[: domain.size])):
        result = solver.solve(method=method, cell_width=cell_width, tie="lex")  # type: ignore[arg-type]
        assert result.found == (expected is not None)
        if expected is not None:
            assert result.value == pytest.approx(expected[0], rel=1e-9, abs=1e-9)


@SETTINGS
@given(st.booleans().flatmap(lambda integer: problems(integer=integer)), st.data())
def test_upstream_tie_rule_matches_upstreams_search(
    problem: tuple[IvPDomain, list[IvPFunction]], data: st.DataObject
) -> None:
    """Float coefficients too: the same operations in the same order give the very same bits, so
    the value is compared exactly and every tie, real or rounded, goes the way upstream's goes."""
    domain, functions = problem
    expected = upstream_brute_force(domain, functions)
    solver = Solver(domain, functions, add_of=False)
    seed = data.draw(st.tuples(*[st.integers(0, v.points - 1) for v in domain.vars]))
    widths = data.draw(st.tuples(*[st.integers(1, v.points) for v in domain.vars]))
    for method, with_seed, cell_width in (("auto", False, None), ("bnb", True, None), ("bnb", False, widths)):
        result = solver.solve(seed if with_seed else None, method=method, cell_width=cell_width)  # type: ignore[arg-type]
        if expected is None:
            assert not result.found
            continue
        assert result.found and (result.value, result.index) == expected, (method, with_seed, cell_width)


def test_the_upstream_tie_rule_keeps_the_first_of_equal_pieces() -> None:
    """A speed ZAIC whose summit (1.3) falls between two grid points: 1.2 and 1.4 are equally good,
    and today's helm keeps the first piece's point (1.2); the lexicographic rule takes 1.4."""
    speed = IvPDomain((DomainVar("speed", 0, 4, 21),))
    two = IvPFunction(speed, np.array([[4], [7]], dtype=np.int32), np.array([[6], [9]], dtype=np.int32),
                      np.array([[1.0, 94.0], [-1.0, 107.0]]), pwt=1.0)
    assert Solver(speed, [two]).solve().point == (1.2000000000000002,)
    assert Solver(speed, [two]).solve(tie="lex").point == (1.4000000000000001,)
    assert Solver(speed, [two]).solve(method="dense").point == (1.4000000000000001,)  # dense: lex only
    with pytest.raises(ValueError, match="dense"):
        Solver(speed, [two]).solve(method="dense", tie="upstream")


def test_point_values_follow_the_domain() -> None:
    domain = IvPDomain((DomainVar("course", 0, 359, 360), DomainVar("speed", 0, 4, 21)))
    plane = IvPFunction(
        domain,
        np.array([[0, 0]], dtype=np.int32),
        np.array([[359, 20]], dtype=np.int32),
        np.array([[-1.0, 2.0, 10.0]]),
        pwt=1.0,
    )
    result = Solver(domain, [plane], add_of=False).solve()
    assert result.index == (0, 20)
    assert result.point == (0.0, 4.0)
    assert result.value == 50.0
    assert result.as_dict(domain) == {"course": 0.0, "speed": 4.0}


def _one_piece(domain: IvPDomain, coef: list[float], pwt: float) -> IvPFunction:
    return IvPFunction(
        domain,
        np.zeros((1, domain.size), dtype=np.int32),
        np.array([[v.points - 1 for v in domain.vars]], dtype=np.int32),
        np.array([coef]),
        pwt=pwt,
    )


def test_add_of_drops_non_positive_weights_and_normalizes_wide_ranges() -> None:
    domain = IvPDomain((DomainVar("x", 0, 10, 11),))
    wide = _one_piece(domain, [30.0, -50.0], pwt=2.0)  # values -50..250: range 300 > 100
    narrow = _one_piece(domain, [5.0, 0.0], pwt=2.0)  # range 50: untouched
    assert prepare_function(_one_piece(domain, [1.0, 0.0], pwt=0.0)) is None
    normalized = prepare_function(wide)
    assert normalized is not None
    values = normalized.coef[0, 1] + normalized.coef[0, 0] * np.arange(11)
    assert (float(values.min()), float(values.max())) == pytest.approx((0.0, 100.0))
    assert prepare_function(narrow) is narrow
    # the weighted optimum: 2 * 100 (normalized wide) + 2 * 50 at x = 10
    result = solve(domain, [wide, narrow, _one_piece(domain, [-100.0, 0.0], pwt=-1.0)])
    assert result.index == (10,) and result.value == pytest.approx(300.0)


def test_no_solution_when_functions_cover_disjoint_regions() -> None:
    domain = IvPDomain((DomainVar("x", 0, 9, 10),))

    def piece(lo: int, hi: int) -> IvPFunction:
        return IvPFunction(domain, np.array([[lo]], dtype=np.int32), np.array([[hi]], dtype=np.int32),
                           np.array([[1.0, 0.0]]), pwt=1.0)

    result = solve(domain, [piece(0, 3), piece(6, 9)])
    assert not result.found and result.index == ()


def test_workspace_is_reused_across_solves() -> None:
    domain = IvPDomain((DomainVar("x", 0, 99, 100), DomainVar("y", 0, 9, 10)))
    rng = np.random.default_rng(5)
    functions = []
    for _ in range(4):
        cuts = np.sort(rng.choice(np.arange(1, 100), 9, replace=False))
        lo = np.concatenate([[0], cuts])
        hi = np.concatenate([cuts - 1, [99]])
        n = len(lo)
        functions.append(IvPFunction(
            domain,
            np.stack([lo, np.zeros(n, dtype=np.int64)], axis=1).astype(np.int32),
            np.stack([hi, np.full(n, 9)], axis=1).astype(np.int32),
            rng.integers(-5, 6, size=(n, 3)).astype(np.float64),
            pwt=1.0,
        ))
    solver = Solver(domain, functions, add_of=False)
    first = solver.solve()
    buffer = solver._workspace
    again = [solver.solve(seed) for seed in ((0, 0), (50, 5), first.index)]
    assert solver._workspace is buffer  # no new workspace
    assert all(r.index == first.index and r.value == first.value for r in again)
    expected = brute_force(domain, functions)
    assert expected is not None and (first.value, first.index) == expected



def test_functions_over_a_sub_domain_are_aligned_like_the_helm() -> None:
    from ivpc.runtime.solver import align_function

    course = DomainVar("course", 0, 359, 360)
    speed = DomainVar("speed", 0, 4, 21)
    both = IvPDomain((course, speed))
    heading = IvPFunction(IvPDomain((course,)), np.array([[0], [91]], dtype=np.int32),
                          np.array([[90], [359]], dtype=np.int32), np.array([[1.0, 0.0], [-1.0, 180.0]]), pwt=1.0)
    fast = IvPFunction(IvPDomain((speed,)), np.array([[0]], dtype=np.int32), np.array([[20]], dtype=np.int32),
                       np.array([[2.0, 1.0]]), pwt=1.0)
    aligned = align_function(heading, both)
    assert aligned.lo.tolist() == [[0, 0], [91, 0]] and aligned.hi.tolist() == [[90, 20], [359, 20]]
    assert aligned.coef.tolist() == [[1.0, 0.0, 0.0], [-1.0, 0.0, 180.0]]
    result = solve(both, [heading, fast])
    # heading spans -179..90 (> 100), so addOF normalizes it to 0..100 first; fast is 1..41
    assert result.index == (90, 20) and result.value == pytest.approx(100.0 + 41.0)
    with pytest.raises(ValueError, match="depth"):
        align_function(IvPFunction(IvPDomain((DomainVar("depth", 0, 9, 10),)), np.zeros((1, 1), dtype=np.int32),
                                   np.full((1, 1), 9, dtype=np.int32), np.zeros((1, 2))), both)
