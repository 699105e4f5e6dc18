"""uTimerScript: events at their times, pauses, resets, conditions, macros, random times and warps."""

from __future__ import annotations

import math
import random

import pytest
from app_helpers import block_from, build, problems_of
from hypothesis import given, settings
from hypothesis import strategies as st

from ivpc.runtime.apps.sim_marine import SimMarine, force_from_vector
from ivpc.runtime.apps.timer_script import TimerScript, build_timer_script, expand_arithmetic
from ivpc.runtime.moosdb import Message, MoosApp, Scheduler

Post = tuple[float, str, str | float]


def run(body: str, until: float, *, pokes: list[tuple[float, str, str | float]] = (),  # type: ignore[assignment]
        seed: int = 1, extra: list[MoosApp] | None = None) -> tuple[list[Post], TimerScript, Scheduler]:
    sched = Scheduler()
    for app in extra or []:
        sched.add(app)
    timer = build("uTimerScript", "AppTick = 4\n" + body, seed=seed)
    assert isinstance(timer, TimerScript)
    sched.add(timer)
    posts: list[Post] = []
    sched.db.observers.append(
        lambda m: posts.append((m.time, m.var, m.value)) if m.source == "uTimerScript" and m.var != "UTS_STATUS" else None)
    for when, var, value in sorted(pokes, key=lambda p: p[0]):
        sched.run_until(when)
        sched.db.publish(Message(var, value, "poke", when))
    sched.run_until(until)
    return posts, timer, sched


def test_events_post_at_their_times_in_time_order_with_types() -> None:
    posts, _, _ = run("EVENT = var=A, val=1, time=2\nEVENT = var=B, val=hello, time=1\nEVENT = var=C, val=\"99\", time=1",
                      5.0)
    assert posts == [(1.0, "B", "hello"), (1.0, "C", "99"), (2.0, "A", 1.0)]


def test_events_are_quantised_to_the_app_tick() -> None:
    posts, _, _ = run("EVENT = var=A, val=x, time=0.1", 1.0)
    assert posts == [(0.25, "A", "x")]


def test_delay_start_and_time_warp() -> None:
    posts, _, _ = run("DELAY_START = 5\nEVENT = var=A, val=x, time=1", 10.0)
    assert posts == [(6.0, "A", "x")]
    # Seed L9847-9851: a start delay of n seconds with warp 0.5 is observed as 2n.
    posts, _, _ = run("DELAY_START = 5\nTIME_WARP = 0.5\nEVENT = var=A, val=x, time=0", 20.0)
    assert posts == [(10.0, "A", "x")]
    posts, _, _ = run("TIME_WARP = 2\nEVENT = var=A, val=x, time=10", 20.0)
    assert posts == [(5.0, "A", "x")]


def test_paused_script_holds_its_clock_until_unpaused() -> None:
    posts, timer, _ = run("PAUSED = true\nEVENT = var=A, val=x, time=2", 10.0, pokes=[(5.0, "UTS_PAUSE", "false")])
    assert posts == [(7.0, "A", "x")]
    posts, _, _ = run("EVENT = var=A, val=x, time=2\nEVENT = var=B, val=y, time=4", 20.0,
                      pokes=[(1.0, "UTS_PAUSE", "TOGGLE"), (11.0, "UTS_PAUSE", "toggle")])
    assert posts == [(12.0, "A", "x"), (14.0, "B", "y")]


def test_reset_variable_restarts_the_script_and_counts() -> None:
    body = 'EVENT = var=N, val=$[COUNT], time=1\nEVENT = var=N, val=$[COUNT], time=2\nEVENT = var=T, val="RCVD_$[TCOUNT]", time=3'
    posts, timer, _ = run(body, 20.0, pokes=[(10.0, "UTS_RESET", "reset")])
    # The reset reaches the script at 10.25, whose clock restarts there.
    assert posts == [(1.0, "N", 1.0), (2.0, "N", 2.0), (3.0, "T", "RCVD_3"),
                     (11.25, "N", 1.0), (12.25, "N", 2.0), (13.25, "T", "RCVD_6")]
    assert timer.state.resets == 1


def test_reset_time_all_posted_repeats_up_to_reset_max() -> None:
    posts, timer, _ = run("RESET_TIME = all-posted\nRESET_MAX = 2\nEVENT = var=A, val=$[TCOUNT], time=1", 20.0)
    assert posts == [(1.0, "A", 1.0), (2.0, "A", 2.0), (3.0, "A", 3.0)]
    assert timer.state.resets == 2


def test_reset_time_in_seconds_drops_later_events() -> None:
    posts, _, _ = run("RESET_TIME = 3\nRESET_MAX = 1\nEVENT = var=A, val=a, time=1\nEVENT = var=B, val=b, time=5", 20.0)
    assert posts == [(1.0, "A", "a"), (4.0, "A", "a")]


def test_condition_holds_script_time_back() -> None:
    posts, _, _ = run("CONDITION = GO = true\nEVENT = var=A, val=a, time=2\nEVENT = var=B, val=b, time=4", 30.0,
                      pokes=[(1.0, "GO", "true"), (4.0, "GO", "false"), (10.0, "GO", "true")])
    # Script time runs on (1,4] and from 10: A at 3, B two script seconds later, at 11.
    assert posts == [(3.0, "A", "a"), (11.0, "B", "b")]


def test_script_atomic_ignores_conditions_once_started() -> None:
    posts, _, _ = run("SCRIPT_ATOMIC = true\nCONDITION = GO = true\nEVENT = var=A, val=a, time=0\nEVENT = var=B, val=b, time=4",
                      30.0, pokes=[(1.0, "GO", "true"), (2.0, "GO", "false")])
    # GO reaches the script at its next tick (1.25); once A is posted, GO = false no longer matters.
    assert posts == [(1.25, "A", "a"), (5.0, "B", "b")]


def test_numeric_condition_and_upon_awake_restart_gps_proxy() -> None:
    """Delta's GPS unit (Listing 38): at the surface, a fix after a 20-120 s delay, again each surfacing."""
    body = """PAUSED = false
RESET_MAX = unlimited
RESET_TIME = all-posted
CONDITION = NAV_DEPTH < 0.2
UPON_AWAKE = restart
DELAY_START = 20:120
SCRIPT_NAME = GPS_SCRIPT
EVENT = var=GPS_UPDATE_RECEIVED, val="RCVD_$[TCOUNT]", time=0:1"""
    pokes = [(0.0, "NAV_DEPTH", 0.0), (300.0, "NAV_DEPTH", 5.0), (400.0, "NAV_DEPTH", 0.0), (450.0, "NAV_DEPTH", 5.0)]
    for seed in range(5):
        posts, _, _ = run(body, 600.0, pokes=pokes, seed=seed)
        times = [t for t, _, _ in posts]
        assert posts[0][2] == "RCVD_1" and 20.0 <= times[0] <= 121.25
        surfaced = [t for t in times if t < 300.0]
        # After the first fix the script repeats about once a second while at the surface.
        gaps = [b - a for a, b in zip(surfaced, surfaced[1:], strict=False)]
        assert gaps and all(0.0 < g <= 2.25 for g in gaps)
        assert not [t for t in times if 300.0 < t <= 420.0]  # submerged; then a fresh 20-120 s delay
        second = [t for t in times if t > 400.0]
        assert not second or second[0] >= 420.0


def test_same_seed_same_script_different_seed_different_times() -> None:
    body = "EVENT = var=A, val=a, time=0:100\nEVENT = var=B, val=b, time=0:100"
    runs = [run(body, 120.0, seed=s)[0] for s in (7, 7, 8)]
    assert runs[0] == runs[1]
    assert runs[0] != runs[2]


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000), low=st.floats(0, 50), width=st.floats(0, 50))
def test_random_event_times_lie_in_their_range(seed: int, low: float, width: float) -> None:
    high = low + width
    posts, timer, _ = run(f"EVENT = var=A, val=a, time={low!r}:{high!r}", high + 1.0, seed=seed)
    drawn = timer.state.events[0].time
    assert low <= drawn <= high
    assert len(posts) == 1 and drawn <= posts[0][0] < drawn + 0.25 + 1e-9


def test_random_time_warp_is_redrawn_at_reset() -> None:
    _, timer, _ = run("TIME_WARP = 0.25:2.0\nRESET_TIME = all-posted\nEVENT = var=A, val=a, time=1", 30.0, seed=3)
    warps = set()
    for _ in range(10):
        timer.reset()
        warps.add(timer.state.warp)
    assert len(warps) > 1 and all(0.25 <= w <= 2.0 for w in warps)


def test_random_variables_by_key() -> None:
    body = """RESET_TIME = all-posted
RAND_VAR = varname=S, min=0, max=1, key=at_start
RAND_VAR = varname=R, min=10, max=20, key=at_reset
RANDVAR = varname=P, min=100, max=200, key=at_post
EVENT = var=V, val="$[S],$[R],$[P]", time=1"""
    posts, _, _ = run(body, 3.5)
    triples = [tuple(float(x) for x in str(v).split(",")) for _, _, v in posts]
    assert len(triples) == 3
    assert len({t[0] for t in triples}) == 1 and 0 <= triples[0][0] <= 1
    assert len({t[1] for t in triples}) == 3 and all(10 <= t[1] <= 20 for t in triples)
    assert len({t[2] for t in triples}) == 3 and all(100 <= t[2] <= 200 for t in triples)


def test_arithmetic_macros() -> None:
    assert expand_arithmetic("{35 / {4-2}}") == "17.5"
    assert expand_arithmetic("{1.5*-0.2}") == "-0.3"
    assert expand_arithmetic("{abc+1}") == "1"
    assert expand_arithmetic("x={2*3},y={10-4}") == "x=6,y=6"
    assert expand_arithmetic("{not an expression}") == "{not an expression}"
    posts, timer, _ = run('RAND_VAR = varname=MAG, min=0.5, max=1.5\nEVENT = var=F, val="90,{$[MAG]*0.2}", time=0', 1.0)
    mag = timer.random_values["MAG"]
    assert str(posts[0][2]).startswith("90,")
    assert float(str(posts[0][2]).split(",")[1]) == pytest.approx(mag * 0.2, abs=1e-6)


def test_idx_is_a_padded_string_and_a_whole_numeric_macro_is_a_double() -> None:
    posts, _, _ = run("EVENT = var=I, val=$[IDX], time=0\nEVENT = var=C, val=$[TCOUNT], time=0\nEVENT = var=D, val=$[DBTIME], time=1",
                      2.0)
    assert posts == [(0.0, "I", "000"), (0.0, "C", 2.0), (1.0, "D", 1.0)]


def test_forward_jumps_to_the_next_event_or_skips_seconds() -> None:
    posts, _, _ = run("EVENT = var=A, val=a, time=100\nEVENT = var=B, val=b, time=200", 300.0,
                      pokes=[(10.0, "UTS_FORWARD", 0.0), (20.0, "UTS_FORWARD", 50.0)])
    # The pokes reach the script at its next tick. At 10.25 it jumps to script time 100 (A); at
    # 20.25 script time is 110 + 50 = 160, so B (200) comes 40 s later.
    assert posts == [(10.25, "A", "a"), (60.25, "B", "b")]


def test_status_reports_the_script() -> None:
    _, _, sched = run("SCRIPT_NAME = RND_TEST\nRESET_MAX = 5\nUPON_AWAKE = restart\nSHUFFLE = false\nTIME_WARP = 3\n"
                      "EVENT = var=A, val=a, time=3\nEVENT = var=B, val=b, time=60", 1.0)
    assert sched.db.value("UTS_STATUS") == (
        "name=RND_TEST, elapsed_time=3.00, posted=1, pending=1, paused=false, conditions_ok=true, time_warp=3, "
        "start_delay=0, shuffle=false, upon_awake=restart, resets=0/5")


def test_bad_entries_are_dropped_and_reported() -> None:
    problems = problems_of("uTimerScript", "EVENT = var=A, val=1\nEVENT = var=B, val=2, time=-1\n"
                                           "CONDITION = (A = 1) and B = 2\nRAND_VAR = varname=X, min=5, max=1\n"
                                           "TIME_WARP = 0\nRESET_MAX = lots\nEVENT = var=C, val=3, time=1")
    codes = [p.code.code for p in problems]
    assert codes.count("R102") == 4 and codes.count("R100") == 2, [p.message for p in problems]
    timer = build_timer_script(block_from("uTimerScript", "EVENT = var=A, val=1\nEVENT = var=C, val=3, time=1"), "a",
                               random.Random(0))
    assert isinstance(timer, TimerScript) and [e.var for e in timer.config.events] == ["C"]


def test_wind_gusts_net_force_is_zero_after_each_pass() -> None:
    """Charlie's Listing 39: five gusts of +0.2*MAG and five of -0.2*MAG along a random angle."""
    events = "\n".join(f'EVENT = var=USM_FORCE_VECTOR_ADD, val="$[ANG],{{$[MAG]*{sign}0.2}}", time={t}'
                       for sign, times in (("", (0, 2, 4, 6, 8)), ("-", (10, 12, 14, 16, 18))) for t in times)
    body = f"""PAUSED = false
RESET_MAX = unlimited
RESET_TIME = all-posted
DELAY_RESET = 10:60
TIME_WARP = 0.25:2.0
SCRIPT_NAME = WIND
SCRIPT_ATOMIC = true
RANDVAR = varname=ANG, min=0, max=359, key=at_reset
RANDVAR = varname=MAG, min=0.5, max=1.5, key=at_reset
{events}"""
    sim = build("uSimMarine", "AppTick = 4\nPREFIX = NAV")
    assert isinstance(sim, SimMarine)
    posts, timer, _ = run(body, 400.0, extra=[sim], seed=11)
    assert len(posts) >= 20
    fx = fy = 0.0
    for i, (_, var, value) in enumerate(posts, start=1):
        assert var == "USM_FORCE_VECTOR_ADD"
        force = force_from_vector(str(value))
        assert force is not None
        fx, fy = fx + force[0], fy + force[1]
        if i % 10 == 0:
            assert math.hypot(fx, fy) < 1e-5
    pass_lengths = [posts[i + 9][0] - posts[i][0] for i in range(0, len(posts) - 9, 10)]
    assert all(18 * 0.5 - 0.5 <= d <= 18 * 4 + 0.5 for d in pass_lengths)  # 18 s of script at warp 0.25..2
    assert timer.state.resets >= 2


def test_upon_awake_reset_restarts_a_progressed_script_only() -> None:
    body = "UPON_AWAKE = reset\nCONDITION = GO = true\nEVENT = var=A, val=$[TCOUNT], time=1\nEVENT = var=B, val=b, time=100"
    posts, timer, _ = run(body, 30.0, pokes=[(0.0, "GO", "true"), (5.0, "GO", "false"), (10.0, "GO", "true")])
    # A posts at 1.25 + 1; after GO turns true again the progressed script starts over: A again.
    assert [p[1:] for p in posts] == [("A", 1.0), ("A", 2.0)]
    assert posts[1][0] == pytest.approx(11.25) and timer.state.resets == 1
    fresh, timer, _ = run(body.replace("time=1\n", "time=50\n"), 8.0,
                          pokes=[(0.0, "GO", "false"), (2.0, "GO", "true")])
    assert fresh == [] and timer.state.resets == 0  # not progressed: no reset


def test_repeated_scalar_parameter_last_line_wins() -> None:
    _, timer, _ = run("SCRIPT_NAME = FIRST\nSCRIPT_NAME = SECOND\nEVENT = var=A, val=a, time=1", 0.0)
    assert timer.config.script_name == "SECOND"


@given(a=st.floats(-1000, 1000), b=st.floats(-1000, 1000), op=st.sampled_from("+-*/"))
def test_arithmetic_matches_python(a: float, b: float, op: str) -> None:
    a, b = round(a, 3), round(b, 3)
    expected = {"+": a + b, "-": a - b, "*": a * b, "/": a / b if b != 0 else 0.0}[op]
    got = float(expand_arithmetic(f"{{{a!r}{op}{b!r}}}"))
    assert got == pytest.approx(expected, rel=1e-6, abs=1e-6)
