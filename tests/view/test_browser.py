"""The page in a real browser (headless Debian Chromium through Playwright): what it shows at a
cursor time is checked against the logs themselves, read here by a separate reader
(ivpc.runtime.alog.parse_alog) and against ivpc run's own summary.json."""

from __future__ import annotations

import gzip
import json
from pathlib import Path
from typing import Any

import pytest
from viewtools import (
    MISSIONS,
    OpenView,
    alpha_run,
    berta_run,
    browser,
    ivpc,
    open_view,
    real_log_dir,
    screenshot,
)

from ivpc.runtime.alog import AlogRow, parse_alog


def rows_of(path: Path) -> list[AlogRow]:
    data = gzip.decompress(path.read_bytes()) if path.suffix == ".gz" else path.read_bytes()
    _, rows = parse_alog(data.decode("utf-8", errors="replace"))
    return [AlogRow(r.time, r.var, r.source, r.value.strip()) for r in rows]


def last(rows: list[AlogRow], var: str, t: float) -> AlogRow | None:
    found = None
    for r in rows:
        if r.var == var and r.time <= t:
            found = r
    return found


def summary_list(rows: list[AlogRow], field: str, t: float) -> list[str]:
    """The behaviors of one IVPHELM_SUMMARY list (`active_bhvs`, ...) in force at t."""
    value = "none"
    for r in rows:
        if r.var == "IVPHELM_SUMMARY" and r.time <= t:
            for part in r.value.split(","):
                key, _, v = part.partition("=")
                if key == field:
                    value = v
    return [] if value in ("none", "") else sorted(e.split("$")[0] for e in value.split(":"))


def move_to(page: Any, t: float) -> None:
    page.fill("#time", str(t))
    page.press("#time", "Enter")
    page.wait_for_function(f"Math.abs(window.ivpcView.time - {t}) < 1e-6")
    page.evaluate("() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")


def card(page: Any, vehicle: str) -> Any:
    return page.locator(f'.scope[data-vehicle="{vehicle}"]')


def shown_position(page: Any, vehicle: str) -> tuple[float, float]:
    c = card(page, vehicle)
    return float(c.locator(".pos .x").inner_text()), float(c.locator(".pos .y").inner_text())


def shown_states(page: Any, vehicle: str, state: str) -> list[str]:
    return sorted(card(page, vehicle).locator(f'tr[data-state="{state}"]').evaluate_all(
        "rows => rows.map(r => r.dataset.behavior)"))


def cursor(page: Any) -> float:
    """The time field as the user reads it: the page redraws it on the next animation frame after
    a time change, so wait two frames (the render queued before ours has run) before reading."""
    page.evaluate("() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")
    return float(page.input_value("#time"))


# ---------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def alpha_page(alpha_run: Path) -> Path:
    assert ivpc("view", alpha_run, "--no-open", "-q", "--mission", MISSIONS / "alpha" / "alpha.moos") == 0
    return alpha_run / "view.html"


def test_alpha_positions_states_and_conditions(alpha_page: Path, alpha_run: Path, open_view: OpenView,
                                              tmp_path: Path) -> None:
    rows = rows_of(alpha_run / "run.alog")
    summary = json.loads((alpha_run / "summary.json").read_text())
    page = open_view(alpha_page)
    for t in (12.0, 150.35, 300.0, 440.0):
        move_to(page, t)
        x, y = shown_position(page, "alpha")
        nx, ny = last(rows, "NAV_X", t), last(rows, "NAV_Y", t)
        assert nx is not None and ny is not None
        assert x == pytest.approx(float(nx.value), abs=0.006) and y == pytest.approx(float(ny.value), abs=0.006)
        # the behavior states ivpc run recorded in summary.json, replayed to t
        state: dict[str, str] = {}
        for change in summary["vehicles"]["alpha"]["behavior_states"]:
            if change["t"] <= t:
                state[change["behavior"]] = change["to"]
        assert shown_states(page, "alpha", "active") == sorted(b for b, s in state.items() if s == "active")
        assert shown_states(page, "alpha", "active") == summary_list(rows, "active_bhvs", t)
    # after the survey's endflag RETURN=true the return behavior runs, and its condition says why
    move_to(page, 440.0)
    row = card(page, "alpha").locator('tr[data-behavior="waypt_survey"]')
    assert "RETURN = false" in row.inner_text() and "RETURN=true" in row.inner_text()
    assert row.locator(".cond .no").count() == 1
    screenshot(page, "view_alpha.png", tmp_path, full_page=True)


def test_alpha_event_click_keyboard_and_functions(alpha_page: Path, alpha_run: Path, open_view: OpenView) -> None:
    rows = rows_of(alpha_run / "run.alog")
    page = open_view(alpha_page)
    # play for a moment, then pause: the cursor moved and stays
    page.select_option("#speed", "10")  # the run's 519 s take 52 s to play: the pause comes first
    page.click("#play")
    page.wait_for_function("window.ivpcView.time > 2")
    page.click("#play")
    paused = page.evaluate("window.ivpcView.time")
    page.wait_for_timeout(300)
    assert 2 < paused < 519 and page.evaluate("window.ivpcView.time") == paused
    page.fill(".events input[type=search]", "RETURN = true")
    first = page.locator(".evrow").first
    first.wait_for()
    posted = next(r for r in rows if r.var == "RETURN" and r.value == "true" and r.source.startswith("pHelmIvP"))
    first.click()
    page.wait_for_function(f"Math.abs(window.ivpcView.time - {posted.time}) < 1e-6")
    assert cursor(page) == pytest.approx(posted.time, abs=0.005)
    # the right arrow steps to the next helm iteration
    page.locator("body").click(position={"x": 5, "y": 5})
    page.keyboard.press("ArrowRight")
    later = sorted(r.time for r in rows if r.var == "IVPHELM_SUMMARY" and r.time > posted.time + 1e-6)[0]
    page.wait_for_function(f"Math.abs(window.ivpcView.time - {later}) < 1e-6")
    # the objective functions of that iteration: one figure per active behavior, and the sum
    figures = page.locator(".ipfgrid figure").evaluate_all("fs => fs.map(f => f.dataset.ipf)")
    active = summary_list(rows, "active_bhvs", later)
    assert figures[0].startswith("combined")
    assert sorted(f.split(" (")[0] for f in figures[1:]) == active


@pytest.fixture(scope="module")
def berta_page(berta_run: Path) -> Path:
    mission = berta_run.parent / "berta"
    assert ivpc("view", berta_run, "--no-open", "-q", "--mission", mission / "targ_henry.moos",
                "--mission", mission / "targ_gilda.moos") == 0
    return berta_run / "view.html"


def test_berta_two_vehicles_modes_avoidance_and_range(berta_page: Path, berta_run: Path, open_view: OpenView,
                                                     tmp_path: Path) -> None:
    summary = json.loads((berta_run / "summary.json").read_text())
    logs = {v: rows_of(berta_run / f"{v}.alog") for v in ("henry", "gilda")}
    cpa = summary["closest_approaches"][0]
    page = open_view(berta_page)
    for t in (30.0, cpa["t"], 250.0):
        move_to(page, t)
        for vehicle, rows in logs.items():
            x, y = shown_position(page, vehicle)
            nx, ny = last(rows, "NAV_X", t), last(rows, "NAV_Y", t)
            assert nx is not None and ny is not None
            assert (x, y) == (pytest.approx(float(nx.value), abs=0.006), pytest.approx(float(ny.value), abs=0.006))
            modes = [m for m in summary["vehicles"][vehicle]["modes"] if m["t"] <= t]
            assert card(page, vehicle).locator(".mode-value").inner_text() == modes[-1]["mode"]
            assert shown_states(page, vehicle, "active") == summary_list(rows, "active_bhvs", t)
    # at the closest approach each vehicle is avoiding the other (a spawned behavior)
    move_to(page, cpa["t"])
    assert any(b.startswith("avd_") for b in shown_states(page, "henry", "active") + shown_states(page, "gilda", "running"))
    pair = page.locator(".pair").first.inner_text()
    hx, hy = shown_position(page, "henry")
    gx, gy = shown_position(page, "gilda")
    assert f"{((hx - gx) ** 2 + (hy - gy) ** 2) ** 0.5:.1f} m" in pair
    # the page's closest point of approach is the one ivpc run reported
    shown_cpa = float(pair.split("closest ")[1].split(" m")[0])
    assert shown_cpa == pytest.approx(cpa["distance"], abs=0.15)
    screenshot(page, "view_berta.png", tmp_path, full_page=True)


def test_real_moos_ivp_log(real_log_dir: Path, open_view: OpenView, tmp_path: Path) -> None:
    """A log of today's MOOS-IvP (pLogger, pHelmIvP, uSimMarineV22): the same page."""
    log = next(real_log_dir.glob("*.alog"))
    assert ivpc("view", real_log_dir, "--no-open", "-q") == 0
    rows = rows_of(log)
    page = open_view(real_log_dir / "view.html")
    navs = [r.time for r in rows if r.var == "NAV_X"]
    for t in (navs[100] + 0.1, navs[700] + 0.1, navs[1000] + 0.1):
        move_to(page, t)
        x, y = shown_position(page, "alpha")
        nx, ny = last(rows, "NAV_X", t), last(rows, "NAV_Y", t)
        assert nx is not None and ny is not None
        assert (x, y) == (pytest.approx(float(nx.value), abs=0.006), pytest.approx(float(ny.value), abs=0.006))
        assert shown_states(page, "alpha", "active") == summary_list(rows, "active_bhvs", t)
        assert shown_states(page, "alpha", "idle") == summary_list(rows, "idle_bhvs", t)
        state = last(rows, "IVPHELM_STATE", t)
        assert state is not None and card(page, "alpha").locator(".helm-state").inner_text() == state.value
    # the mission's end: click the MISSION = complete event
    done = next(r for r in rows if r.var == "MISSION" and r.value == "complete")
    page.fill(".events input[type=search]", "MISSION = complete")
    page.locator(".evrow").first.click()
    page.wait_for_function(f"Math.abs(window.ivpcView.time - {done.time}) < 1e-3")
    # the functions logged at most every 5 s are shown with the iteration they belong to
    move_to(page, 200.0)
    assert "functions of helm iteration" in page.locator("#ipf-panel").inner_text()
    page.fill(".events input[type=search]", "")
    screenshot(page, "view_real_s1_alpha.png", tmp_path, full_page=True)


def test_truncated_log_is_viewed_with_a_note(alpha_run: Path, tmp_path: Path, open_view: OpenView) -> None:
    text = (alpha_run / "run.alog").read_bytes()
    cut = tmp_path / "cut.alog"
    cut.write_bytes(text[: len(text) // 3 + 7])
    assert ivpc("view", cut, "--no-open", "-q", "-o", tmp_path / "cut.html") == 0
    page = open_view(tmp_path / "cut.html")
    assert "cut short" in page.locator("#notes").inner_text()
    assert card(page, "alpha").locator(".pos .x").count() == 1


def test_damaged_page_says_so(alpha_page: Path, tmp_path: Path, open_view: OpenView) -> None:
    """A page cut short (a copy that failed half-way) shows a message, never a blank page."""
    html = alpha_page.read_text()
    # cut inside the data after the page's script, and before the script itself
    for k, cut in enumerate((html.rindex('<script type="application/octet-stream"'),
                             html.index("/* ivpc view: the replay page"))):
        damaged = tmp_path / f"damaged{k}.html"
        damaged.write_text(html[:cut] + "</script></body></html>")
        browser_page = open_view(damaged, ready=False, allow_errors=True)
        browser_page.wait_for_selector("#fatal:not([hidden])")
        assert "could not be shown" in browser_page.inner_text("#fatal")


def test_compare_two_runs_one_cursor(alpha_run: Path, berta_run: Path, tmp_path: Path, open_view: OpenView) -> None:
    out = tmp_path / "compare.html"
    assert ivpc("view", "--compare", alpha_run, berta_run, "--no-open", "-q", "-o", out) == 0
    page = open_view(out, t=120)
    assert cursor(page) == pytest.approx(120)
    assert page.locator(".mapwrap").count() == 2
    move_to(page, 200.0)
    times = page.locator(".scope .pos").evaluate_all("ps => ps.map(p => parseFloat(p.dataset.t))")
    assert len(times) == 3 and all(195.0 <= t <= 200.0 for t in times)
