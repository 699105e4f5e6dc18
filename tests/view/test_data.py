"""The view's reading and reduction of a log, against oracles: the helm's journaling of
IVPHELM_SUMMARY and its BHV_IPF packets written here from their specification
(shared/notes/seed-platform.md §9.5, ipf-format.md §1), and the map's levels of detail."""

from __future__ import annotations

import math
import zlib
from pathlib import Path

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from viewtools import REAL_LOG

from ivpc.view import extract as ex
from ivpc.view.alog import IpfKeeper, read_alog
from ivpc.view.build import _dedupe, _lod_levels, _thin
from ivpc.view.encode import encode_column
from ivpc.view.shapes import parse_view

NAMES = ["loiter", "waypt_return", "station-keep", "avd_gilda"]
STATES = ["active", "running", "idle", "completed"]


@st.composite
def helm_states(draw: st.DrawFn) -> dict[str, object]:
    behaviors = {n: draw(st.sampled_from(STATES)) for n in draw(st.lists(st.sampled_from(NAMES), unique=True))}
    return {"modes": draw(st.sampled_from(["none", "MODE@ACTIVE:LOITERING", "MODE@ACTIVE:RETURNING#M2@X"])),
            "course": draw(st.integers(0, 359)), "speed": draw(st.sampled_from([0.0, 1.2, 2.0])),
            "behaviors": behaviors, "pwt": {n: draw(st.sampled_from([100, 200])) for n in behaviors}}


def report(state: dict[str, object], iteration: int) -> dict[str, str]:
    """The full summary fields of one iteration, as the helm's HelmReport lists them."""
    behaviors: dict[str, str] = state["behaviors"]  # type: ignore[assignment]
    pwt: dict[str, int] = state["pwt"]  # type: ignore[assignment]
    fields = {"modes": str(state["modes"]), "decision": f"var=speed:{state['speed']},var=course:{state['course']}"}
    for key, name in (("active_bhvs", "active"), ("running_bhvs", "running"), ("idle_bhvs", "idle"),
                      ("completed_bhvs", "completed")):
        entries = [f"{b}$1.0$" + (f"{pwt[b]}.00$9$0.00$0/0" if name == "active" else "n/a")
                   for b, s in behaviors.items() if s == name]
        fields[key] = ":".join(entries) or "none"
    return fields


@settings(max_examples=60)
@given(st.lists(helm_states(), min_size=1, max_size=12))
def test_journaled_summary_replays_to_every_iteration(states: list[dict[str, object]]) -> None:
    """Only changed fields are posted after the first summary; the replay restores each one."""
    from ivpc.view.alog import Series

    series = Series("IVPHELM_SUMMARY")
    previous: dict[str, str] = {}
    for i, state in enumerate(states):
        fields = report(state, i + 1)
        parts = [f"iter={i + 1}", f"utc_time={i * 0.25:.2f}", 'ivpdomain="course,0,359,360:speed,0,4,21"']
        parts += [fields[k] if k == "decision" else f"{k}={v}" for k, v in fields.items() if previous.get(k) != v]
        previous = fields
        series.add(i * 0.25, 0, ",".join(parts))
    replay = ex.helm_iterations(series, 0.0)
    assert [r.iteration for r in replay] == list(range(1, len(states) + 1))
    for record, state in zip(replay, states, strict=True):
        assert ex.mode_label(record.modes) == ex.mode_label(str(state["modes"]))
        assert record.decision == {"speed": state["speed"], "course": float(state["course"])}  # type: ignore[arg-type]
        assert {b: s for b, (s, _) in record.states.items()} == state["behaviors"]
        assert {b: p for b, (s, p) in record.states.items() if s == "active"} == {
            b: float(state["pwt"][b]) for b, s in state["behaviors"].items() if s == "active"}  # type: ignore[index]


def packets(descriptor: str, iteration: int, text: str) -> list[str]:
    """The helm's BHV_IPF packets of one function (ipf-format.md §1)."""
    ident = f"{descriptor}^{iteration}"
    body = 2000 - (len(ident) + 50)
    total = len(text) // body + 1
    return [f"P,{ident},{total},{n + 1},{text[n * body:(n + 1) * body]}" for n in range(total)]


@settings(max_examples=40)
@given(st.lists(st.tuples(st.sampled_from(NAMES), st.integers(1, 5000), st.integers(1, 6000)), min_size=1,
                max_size=6, unique_by=lambda f: (f[0], f[1])), st.randoms(use_true_random=False))
def test_ipf_packets_reassemble(functions: list[tuple[str, int, int]], rnd: object) -> None:
    from ivpc.view.alog import AlogFile

    texts = {(b, i): "H," + "".join(chr(48 + (k * 7 + n) % 40) for k in range(n)) for b, i, n in functions}
    keeper = IpfKeeper(budget=10**9)
    all_packets = [(b, i, p) for (b, i), text in texts.items() for p in packets(b, i, text)]
    rnd.shuffle(all_packets)  # type: ignore[attr-defined]
    for _b, i, p in all_packets:
        keeper.add(float(i), p)
    log = AlogFile(path="x", logstart=0.0, header={}, series={}, sources=[], rows=0, first_time=0, last_time=0,
                   ipf=keeper, problems=[])
    got = {(b, r.iteration): text for r in ex.ipf_records(log, 0.0) for b, text in r.functions}
    assert got == texts
    # one packet lost: that function is left out, the others stay
    keeper.packets = [p for p in keeper.packets if p[2] != packets(*functions[0][:2], texts[functions[0][:2]])[-1]]
    got = {(b, r.iteration): text for r in ex.ipf_records(log, 0.0) for b, text in r.functions}
    assert functions[0][:2] not in got and len(got) == len(texts) - 1


def test_ipf_budget_keeps_evenly_spaced_iterations() -> None:
    keeper = IpfKeeper(budget=50_000)
    for iteration in range(1, 2001):
        keeper.add(iteration * 0.25, f"P,loiter^{iteration},1,1,H," + "x" * 200)
    kept = sorted({p[1] for p in keeper.packets})
    assert keeper.size <= 50_000 and keeper.stride > 1
    assert kept == list(range(keeper.stride, 2001, keeper.stride))


@settings(max_examples=30)
@given(st.integers(0, 2**32 - 1), st.integers(5000, 20000))
def test_levels_of_detail_stay_within_their_tolerance(seed: int, n: int) -> None:
    rng = np.random.default_rng(seed)
    steps = rng.normal(0, 1.0, size=(n, 2)).cumsum(axis=0)
    t = np.arange(n, dtype=np.float64)
    track = ex.Track("test", t, steps[:, 0], steps[:, 1], t * 0, t * 0, t * 0)
    levels = _lod_levels(track)
    assert levels, "a track this long gets levels of detail"
    for eps, keep in levels:
        assert keep[0] == 0 and keep[-1] == n - 1 and np.all(np.diff(keep) > 0)
        # every dropped point is within one grid cell of the kept point before it
        owner = keep[np.searchsorted(keep, np.arange(n), side="right") - 1]
        gap = np.hypot(track.x - track.x[owner], track.y - track.y[owner])
        assert gap.max() <= eps * math.sqrt(2) + 1e-9
    assert len(levels[-1][1]) < n


@given(st.lists(st.floats(-1e3, 1e3, allow_nan=False), min_size=1, max_size=3000), st.integers(20, 400))
def test_thinning_keeps_extremes_and_ends(values: list[float], limit: int) -> None:
    t = np.arange(len(values), dtype=np.float64)
    v = np.array(values)
    tt, vv, width = _thin(t, v, limit)
    assert tt[0] == 0 and np.all(np.diff(tt) > 0)
    assert vv.min() == v.min() and vv.max() == v.max()
    assert len(tt) <= max(limit, 3) or width == 0


@given(st.lists(st.sampled_from([0.0, 1.0, 2.5]), min_size=0, max_size=60))
def test_dedupe_keeps_the_step_plot(values: list[float]) -> None:
    t = np.arange(len(values), dtype=np.float64)
    v = np.array(values, dtype=np.float64)
    tt, vv = _dedupe(t, v)
    for probe in np.arange(-0.5, len(values), 0.5):
        i, j = np.searchsorted(t, probe, side="right") - 1, np.searchsorted(tt, probe, side="right") - 1
        assert (i < 0 and j < 0) or v[i] == vv[j]


@given(st.lists(st.floats(-2e4, 2e4, allow_nan=False), max_size=500))
def test_delta_columns_round_trip(values: list[float]) -> None:
    data = np.frombuffer(encode_column("d", np.array(values), 100.0), dtype="<i4")
    back = np.cumsum(data.astype(np.int64)) / 100.0
    assert np.allclose(back, values, atol=0.005 + 1e-9)
    assert len(zlib.compress(b"")) > 0


def test_view_posts_in_all_spellings() -> None:
    seg = parse_view("VIEW_SEGLIST", "pts={60,-40:60,-160:150,-160},label=survey,edge_color=red")
    assert seg and seg.points == ((60, -40), (60, -160), (150, -160)) and seg.label == "survey" and seg.color == "red"
    old = parse_view("VIEW_POLYGON", "133,-32:143,-42:143,-58:label,loiter:edge_color,white")
    assert old and old.kind == "polygon" and len(old.points) == 3 and old.label == "loiter"
    pt = parse_view("VIEW_POINT", "x=60,y=-40,label=wpt")
    assert pt and pt.points == ((60, -40),)
    off = parse_view("VIEW_POINT", "x=0,y=0,label=wpt,active=false")
    assert off and not off.active
    circle = parse_view("VIEW_CIRCLE", "x=5,y=6,radius=20,label=range")
    assert circle and circle.radius == 20
    assert parse_view("VIEW_POLYGON", "garbage") is None


def test_real_log_header_and_values(tmp_path: Path) -> None:
    """pLogger's header (LOGSTART without a colon), five-decimal times, the blank after each
    value and `app:aux` sources."""
    log = read_alog(str(REAL_LOG))
    assert log.logstart is not None and log.logstart > 1e9 and not log.problems
    deploy = log.get("DEPLOY")
    assert deploy is not None and deploy.texts is not None and "true" in deploy.texts
    assert any(s.startswith("pHelmIvP:") for s in log.sources)
    assert ex.community_name(log) == "alpha"
