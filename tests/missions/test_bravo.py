"""Mission Bravo (seed-platform.md §13.2): Alpha's survey driven by hierarchical modes. MODE goes
INACTIVE -> ACTIVE:SURVEYING -> ACTIVE:RETURNING -> INACTIVE, and poking MODE changes nothing."""

from __future__ import annotations

from pathlib import Path

from ivpc.runtime.runner import Poke, RunOptions, RunResult, run_missions

ROOT = Path(__file__).resolve().parents[2]
BRAVO = ROOT / "missions" / "bravo" / "bravo.moos"


def _run(*pokes: Poke) -> RunResult:
    # The DEPLOY button's DEPLOY=true is replaced by DEPLOY=false at t=0 and pressed at t=10, so the
    # helm is seen INACTIVE first.
    options = RunOptions(pokes=(Poke(0.0, "DEPLOY", "false"), Poke(10.0, "DEPLOY", "true"), *pokes))
    result, diags = run_missions([str(BRAVO)], options)
    assert result is not None, [d.message for d in diags]
    return result


def test_bravo_modes_switch_as_declared() -> None:
    result = _run()
    bravo = result.community("bravo")
    assert result.stop_reason == "every vehicle idle and stopped"
    assert [m.value for m in bravo.modes] == ["INACTIVE", "ACTIVE:SURVEYING", "ACTIVE:RETURNING", "INACTIVE"]
    times = [m.time for m in bravo.modes]
    assert 10.0 <= times[1] <= 11.0  # the deploy at t=10
    modeset = [m.value for m in bravo.messages if m.var == "IVPHELM_MODESET"]
    # the seed's IVPHELM_MODESET (today's helm may prefix the mode variable, `MODE#`)
    assert len(modeset) == 1 and str(modeset[0]).endswith("---,ACTIVE#---,INACTIVE#ACTIVE,SURVEYING#ACTIVE,RETURNING")
    survey = [c for c in bravo.behavior_states if c.behavior == "waypt_survey"]
    assert [c.state for c in survey][:2] == ["idle", "active"]
    # The survey ran only in SURVEYING, the return only in RETURNING.
    returning_at = times[2]
    assert all(c.time <= returning_at + 0.5 for c in survey if c.state == "active")
    assert [index for _, index, _, _ in bravo.waypoints][:10] == [0, 1, 2, 3, 4] * 2


def test_poking_mode_changes_nothing() -> None:
    plain = _run().community("bravo")
    poked = _run(Poke(100.0, "MODE", "foo")).community("bravo")
    helm_modes = [m.value for m in poked.messages if m.var == "MODE" and m.source == "pHelmIvP"]
    assert helm_modes == [m.value for m in plain.messages if m.var == "MODE" and m.source == "pHelmIvP"]
    assert [(round(t, 1), i) for t, i, _, _ in poked.waypoints] == [(round(t, 1), i) for t, i, _, _ in plain.waypoints]
