"""pAutoPoke (poke timing), pSpoofNode (spoofed contacts) and pMissionHash (MISSION_HASH, seeded)."""

from __future__ import annotations

import math

import pytest
from app_helpers import build, drive, problems_of

from ivpc.runtime.apps.auto_poke import AutoPoke
from ivpc.runtime.apps.mission_hash import MissionHash, hash_short
from ivpc.runtime.apps.node_reporter import parse_node_report
from ivpc.runtime.apps.spoof_node import SpoofNode

# ------------------------------------------------------------------------------------ pAutoPoke


def test_autopoke_pokes_once_at_its_first_iteration_without_required_nodes() -> None:
    app = build("pAutoPoke", "AppTick = 2\nflag = DEPLOY_ALL = true\nflag = SPEED = 2.5\nflag = NOTE = \"12\"")
    posts, _ = drive([app], 10.0)
    # Posted last line first (the app walks MOOS's reversed list forward); typed as configured.
    assert posts == [(0.0, "NOTE", "12"), (0.0, "SPEED", 2.5), (0.0, "DEPLOY_ALL", "true")]


def test_autopoke_waits_for_the_shore_brokers_node_count() -> None:
    app = build("pAutoPoke", "AppTick = 2\nflag = DEPLOY_ALL = true\nrequired_nodes = 2")
    assert isinstance(app, AutoPoke)
    posts, _ = drive([app], 30.0, pokes=[(0.0, "UFSB_NODE_COUNT", 0.0), (4.2, "UFSB_NODE_COUNT", 1.0),
                                         (9.7, "UFSB_NODE_COUNT", 2.0), (20.0, "UFSB_NODE_COUNT", 3.0)])
    # The count reaches 2 at 9.7; the app reads it at its next iteration (2 Hz: 10.0), once.
    assert posts == [(10.0, "DEPLOY_ALL", "true")]
    assert app.posted_at == 10.0


def test_autopoke_configuration_problems() -> None:
    problems = problems_of("pAutoPoke", "flag = NOVALUE\nrequired_nodes = many")
    assert sorted(p.code.code for p in problems) == ["R100", "R102"]
    app = build("pAutoPoke", "required_nodes = 2.7")  # setUIntOnString truncates
    assert isinstance(app, AutoPoke) and app.required_nodes == 2


# ------------------------------------------------------------------------------------ pSpoofNode


def test_spoofs_move_along_their_heading_and_report_every_refresh_interval() -> None:
    app = build("pSpoofNode", "AppTick = 4\nrefresh_interval = 1\nspoof = x=0, y=0, hdg=90, spd=2, name=zed, group=Red")
    posts, _ = drive([app], 5.0)
    reports = [(t, v) for t, var, v in posts if var == "NODE_REPORT"]
    # A report at the first iteration, then each time more than 1 s has passed.
    assert [t for t, _ in reports] == [0.0, 1.25, 2.5, 3.75, 5.0]
    assert reports[0][1] == "NAME=zed,X=0,Y=0,SPD=2,HDG=90,TYPE=kayak,COLOR=purple,GROUP=red,TIME=0,LENGTH=5"
    last = parse_node_report(str(reports[-1][1]))
    assert last is not None and last.x == pytest.approx(10.0) and last.y == pytest.approx(0.0)


def test_spoof_requests_by_mail_cancel_and_expire() -> None:
    app = build("pSpoofNode", "AppTick = 4\ndefault_hdg = 180\ndefault_vtype = heron")
    assert isinstance(app, SpoofNode)
    posts, _ = drive([app], 12.0, pokes=[(1.0, "SPOOF", "x=5,y=5"), (1.0, "SPOOF", "x=1,y=1,name=Tmp,dur=3"),
                                         (6.0, "SPOOF_CANCEL", "vname=c0000")])
    names = {str(v).split(",")[0] for _, var, v in posts if var == "NODE_REPORT"}
    assert names == {"NAME=c0000", "NAME=tmp"}  # the request is lower-cased
    last_tmp = max(t for t, var, v in posts if var == "NODE_REPORT" and "NAME=tmp" in str(v))
    last_c0 = max(t for t, var, v in posts if var == "NODE_REPORT" and "NAME=c0000" in str(v))
    assert 3.5 <= last_tmp <= 4.5 and 5.5 <= last_c0 <= 6.25  # requested at 1.25 (read), 3 s
    first = next(str(v) for _, var, v in posts if var == "NODE_REPORT")
    assert "HDG=180" in first and "TYPE=heron" in first
    assert app.request("x=1") is False and app.request("x=1,y=2,name=a-b") is False


# ------------------------------------------------------------------------------------ pMissionHash


def test_mission_hash_is_posted_every_30s_and_is_the_same_for_the_same_seed() -> None:
    def hashes(seed: int) -> list[tuple[float, str, str | float]]:
        app = build("pMissionHash", "AppTick = 4", seed=seed)
        assert isinstance(app, MissionHash)
        posts, _ = drive([app], 70.0)
        return posts

    posts = hashes(3)
    assert [(t, var) for t, var, _ in posts] == [(0.0, "MISSION_HASH"), (0.0, "MHASH"), (30.25, "MISSION_HASH"),
                                                 (30.25, "MHASH"), (60.5, "MISSION_HASH"), (60.5, "MHASH")]
    full, short = str(posts[0][2]), str(posts[1][2])
    assert full.startswith("mhash=700101-0000") and full.endswith(",utc=0.00")
    assert hash_short(full) == short and len(short) == 9 and short.count("-") == 1
    assert posts == hashes(3)
    assert any(hashes(seed)[1] != posts[1] for seed in range(4, 9))


def test_mission_hash_variables_and_reset() -> None:
    app = build("pMissionHash", "mission_hash_var = RUN_ID\nmhash_short_var = off")
    posts, _ = drive([app], 5.0, pokes=[(2.0, "RESET_MHASH", "now")])
    assert [var for _, var, _ in posts] == ["RUN_ID"]
    assert isinstance(app, MissionHash) and app.mission_hash.endswith(",utc=2.25")
    assert math.isclose(len(problems_of("pMissionHash", "mission_hash_var = A")), 0)
