"""The pieces of `ivpc sweep`: the sweep file and --vary, factor resolution, designs, seeds, metrics."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ivpc.runtime.moosdb import Message
from ivpc.runtime.runner import CommunityRecord, RunResult, TimedValue, closest_approaches
from ivpc.sweep.design import design_points, runs_of
from ivpc.sweep.metrics import encounters, measure, user_metric
from ivpc.sweep.results import wilson
from ivpc.sweep.spec import (
    FactorSpec,
    FactorValues,
    MetricsSection,
    SweepError,
    UserMetric,
    parse_vary,
    read_sweep_file,
)

ROOT = Path(__file__).resolve().parents[2]
ALPHA = ROOT / "missions" / "alpha" / "alpha.moos"


def _write(tmp_path: Path, text: str) -> str:
    path = tmp_path / "sweep.toml"
    path.write_text(text)
    return str(path)


# ------------------------------------------------------------------------------------ the sweep file


def test_a_sweep_file_reads_into_a_spec(tmp_path: Path) -> None:
    path = _write(tmp_path, f'''mission = "{ALPHA}"
seed = 7
repeats = 2
[run]
duration = 60
[design]
kind = "lhs"
samples = 4
[factors]
"waypt_survey.speed" = [1.5, 2.0]
"uSimMarine.start_x" = {{ uniform = [-20, 20] }}
[metrics]
variables = ["max:NAV_SPEED"]
''')
    spec, problems = read_sweep_file(path)
    assert problems == [] and spec is not None
    assert spec.seed == 7 and spec.repeats == 2 and spec.run.duration == 60 and spec.design.kind == "lhs"
    assert [f.name for f in spec.factors] == ["waypt_survey.speed", "uSimMarine.start_x"]
    assert spec.factors[0].values.levels() == [1.5, 2.0]
    assert spec.factors[1].values.bounds() == (-20, 20)
    assert spec.user_metrics == [UserMetric("max", "NAV_SPEED")]


@pytest.mark.parametrize(("text", "line", "col", "words"), [
    ('mission = "a.moos"\n[design]\nkind = "grid"\nsampels = 3\n', 4, 1, "`design.sampels` is not a key"),
    ('mission = "a.moos"\nrepeats = 0\n', 2, 1, "repeats"),
    ('mission = "a.moos"\n[factors]\n"x.y" = { uniform = [3, 1] }\n', 3, 1, "low < high"),
    ('mission = "a.moos"\n[factors]\n"x.y" = { range = [0, 10] }\n', 3, 1, "step"),
    ('mission = "a.moos"\n[factors]\n  "x.y" = { normal = [1, 2], step = 3 }\n', 3, 3, "range"),
    ('mission = "a.moos"\n[run\n', 2, 5, "not valid TOML"),
    ('seed = 1\n', 1, 1, "`mission` is missing"),
])
def test_sweep_file_problems_point_at_the_line(tmp_path: Path, text: str, line: int, col: int, words: str) -> None:
    path = _write(tmp_path, text)
    spec, problems = read_sweep_file(path)
    assert spec is None and problems
    first = problems[0]
    assert (first.file, first.line, first.col) == (path, line, col), str(first)
    assert words in first.message, str(first)
    assert str(first).startswith(f"{path}:{line}:{col}: ")


def test_vary_forms() -> None:
    listed = parse_vary("waypt_survey.speed=1.5,2,2.5")
    assert isinstance(listed, FactorSpec) and listed.values.levels() == [1.5, 2.0, 2.5]
    stepped = parse_vary("uSimMarine.start_heading=range(0,270,90)")
    assert isinstance(stepped, FactorSpec) and stepped.values.levels() == [0, 90, 180, 270]
    macro = parse_vary("-D:VTYPE=choice(kayak,uuv)")
    assert isinstance(macro, FactorSpec) and macro.name == "-D:VTYPE" and macro.values.levels() == ["kayak", "uuv"]
    normal = parse_vary("x.y=normal(1,0.5,0,2)")
    assert isinstance(normal, FactorSpec) and normal.values.bounds() == (0, 2)
    for bad, words in (("x.y", "NAME=VALUES"), ("x.y=uniform(2,1)", "low < high"), ("x.y=range(0,1)", "(low,high,step)"),
                       ("x.y=1,,2", "empty value"), ("x.y=uniform(a,2)", "must be numbers")):
        message = parse_vary(bad)
        assert isinstance(message, str) and words in message, message


# ------------------------------------------------------------------------------------ designs


def _factor(name: str, **values: object) -> FactorSpec:
    return FactorSpec(name, FactorValues.model_validate(values), SweepError("", 0, 0, ""))


def test_a_grid_is_every_combination_in_order() -> None:
    points = design_points([_factor("a", values=[1.0, 2.0]), _factor("b", values=["x", "y", "z"])], "grid", None, 0)
    assert points == [(("a", a), ("b", b)) for a in (1.0, 2.0) for b in ("x", "y", "z")]


@settings(deadline=None)
@given(st.integers(1, 40), st.integers(0, 2**31 - 1))
def test_a_latin_hypercube_puts_one_sample_in_each_stratum(n: int, seed: int) -> None:
    points = design_points([_factor("a", uniform=(0, 10)), _factor("b", uniform=(-1, 1))], "lhs", n, seed)
    assert len(points) == n
    for index, (low, high) in enumerate(((0, 10), (-1, 1))):
        strata = sorted(int((float(p[index][1]) - low) / (high - low) * n) for p in points)
        assert strata == list(range(n))


@pytest.mark.parametrize("kind", ["random", "sobol", "halton", "lhs"])
def test_sampled_designs_stay_in_bounds_and_follow_the_seed(kind: str) -> None:
    factors = [_factor("u", uniform=(2, 3)), _factor("n", normal=(0, 1), low=-0.5, high=0.5),
               _factor("c", choice=["a", "b"]), _factor("r", range=(0, 30), step=10)]
    points = design_points(factors, kind, 16, 3)
    assert points == design_points(factors, kind, 16, 3)
    assert points != design_points(factors, kind, 16, 4)
    for point in points:
        values = dict(point)
        assert 2 <= float(values["u"]) < 3 and -0.5 <= float(values["n"]) <= 0.5
        assert values["c"] in ("a", "b") and values["r"] in (0, 10, 20, 30)


def test_run_seeds_derive_from_the_master_seed_and_do_not_shift() -> None:
    points = [(("a", 1.0),), (("a", 2.0),)]
    two = runs_of(points, 2, 7)
    three = runs_of(points, 3, 7)
    assert len({r.seed for r in three}) == 6
    assert {(r.point, r.repeat): r.seed for r in two}.items() <= {(r.point, r.repeat): r.seed for r in three}.items()
    assert [r.seed for r in runs_of(points, 2, 8)] != [r.seed for r in two]


# ------------------------------------------------------------------------------------ metrics


def _record(name: str, points: list[tuple[float, float, float]]) -> CommunityRecord:
    record = CommunityRecord(name, has_helm=True, has_trajectory=True)
    record.trajectory = [(t, x, y, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, "") for t, x, y in points]
    return record


def test_closest_approach_and_encounters_on_hand_computed_tracks() -> None:
    # a runs along y=0 from x=0 to x=10 at 1 m/s; b waits at (5, 3); c at (5, 6).
    a = _record("a", [(float(t), float(t), 0.0) for t in range(11)])
    b = _record("b", [(float(t), 5.0, 3.0) for t in range(11)])
    c = _record("c", [(float(t), 5.0, 6.0) for t in range(11)])
    result = RunResult(10.0, "duration", False, [a, b, c], [])
    row = measure(result, MetricsSection(collision_range=4.0, near_miss_range=7.0), [], {})
    assert row["closest:a-b"] == 3.0 and row["closest:a-c"] == 6.0 and row["closest:b-c"] == 3.0
    # a-b: within 4 m for x in (2.36, 7.64): one collision; a-c: within 7 m, never within 4: a near miss.
    assert (row["collisions:a-b"], row["near_misses:a-b"]) == (1.0, 0.0)
    assert (row["collisions:a-c"], row["near_misses:a-c"]) == (0.0, 1.0)
    assert row["closest"] == 3.0 and row["collisions"] == 2.0  # b and c are 3 m apart all along
    assert row["distance:a"] == 10.0 and row["distance:b"] == 0.0
    assert [(x, y, d) for x, y, d, _t in closest_approaches([a, b])] == [("a", "b", 3.0)]


def test_an_encounter_counts_once_and_two_encounters_twice() -> None:
    series = [(float(t), d) for t, d in enumerate([20, 9, 1, 9, 20, 8, 20, 0.5, 0.2, 30])]
    assert encounters(series, 2.0, 10.0) == (2, 1)
    assert encounters(series[:3], 2.0, 10.0) == (1, 0)  # still inside at the end


def test_user_metrics_last_min_max_and_time_weighted_mean() -> None:
    record = CommunityRecord("v")
    record.messages = [Message("X", 1.0, "app", 0.0, "v"), Message("X", 3.0, "app", 2.0, "v"),
                       Message("X", "high", "app", 3.0, "v"), Message("X", 9.0, "bridge", 3.0, "other")]
    result = RunResult(6.0, "duration", False, [record], [])
    assert user_metric(result, UserMetric("last", "X")) == 3.0
    assert user_metric(result, UserMetric("min", "X")) == 1.0
    assert user_metric(result, UserMetric("max", "X")) == 3.0  # the bridged 9 is another community's post
    assert user_metric(result, UserMetric("mean", "X")) == pytest.approx((1 * 2 + 3 * 4) / 6)
    assert math.isnan(user_metric(result, UserMetric("max", "Y")))


def test_time_in_each_mode() -> None:
    record = _record("v", [(0.0, 0.0, 0.0), (10.0, 0.0, 0.0)])
    record.modes = [TimedValue(0.0, "IDLE"), TimedValue(4.0, "SURVEY"), TimedValue(9.0, "IDLE")]
    row = measure(RunResult(10.0, "duration", False, [record], []), MetricsSection(), [], {})
    assert row["mode_time:v:IDLE"] == 5.0 and row["mode_time:v:SURVEY"] == 5.0


def test_wilson_interval() -> None:
    low, high = wilson(8, 10)
    assert low == pytest.approx(0.4902, abs=1e-4) and high == pytest.approx(0.9433, abs=1e-4)
    assert wilson(0, 5)[0] == 0.0 and wilson(5, 5)[1] == 1.0
