"""The Alpha mission's helm end to end, with the real Waypoint behaviors and a toy kinematic
ownship (heading and speed follow the helm's decision at once): survey, return, stop."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from ivpc.runtime.helm_script import Script, ScriptApp, ScriptPost, load_helm
from ivpc.runtime.moosdb import Message, MoosApp, MoosDB, Scheduler

ALPHA = Path(__file__).resolve().parents[2] / "missions" / "alpha" / "alpha.moos"


class Kinematics(MoosApp):
    def __init__(self) -> None:
        super().__init__("uKinematics", 4.0)
        self.x = self.y = self.heading = self.speed = 0.0
        self.track: list[tuple[float, float]] = []

    def on_startup(self) -> None:
        self.register("DESIRED_HEADING")
        self.register("DESIRED_SPEED")

    def on_new_mail(self, mail: list[Message]) -> None:
        for m in mail:
            if m.var == "DESIRED_HEADING" and isinstance(m.value, float):
                self.heading = m.value
            elif m.var == "DESIRED_SPEED" and isinstance(m.value, float):
                self.speed = m.value

    def iterate(self) -> None:
        self.x += 0.25 * self.speed * math.sin(math.radians(self.heading))
        self.y += 0.25 * self.speed * math.cos(math.radians(self.heading))
        self.track.append((self.x, self.y))
        for var, value in (("NAV_X", self.x), ("NAV_Y", self.y), ("NAV_HEADING", self.heading), ("NAV_SPEED", self.speed)):
            self.notify(var, value)


def test_alpha_surveys_twice_returns_home_and_stops() -> None:
    if not ALPHA.exists():
        pytest.skip("missions/alpha is not in this tree")
    helm, diags = load_helm(str(ALPHA), post_ipf=False)
    assert helm is not None, diags
    db = MoosDB()
    seen: list[Message] = []
    db.observers.append(seen.append)
    scheduler = Scheduler(db)
    scheduler.add(ScriptApp(Script((ScriptPost(0.0, "MOOS_MANUAL_OVERIDE", "false"), ScriptPost(0.0, "DEPLOY", "true")))))
    ownship = Kinematics()
    scheduler.add(ownship)
    scheduler.add(helm)
    scheduler.run_until(700.0)

    def posts(var: str) -> list[tuple[float, object]]:
        return [(m.time, m.value) for m in seen if m.var == var and m.source == "pHelmIvP"]

    returns = posts("RETURN")
    deploys = posts("DEPLOY")
    # initialize posts false at startup; the survey's endflag sets RETURN, the return's endflags clear both.
    assert [v for _, v in returns] == ["false", "true", "false"]
    assert [v for _, v in deploys] == ["false", "false"]
    t_return, t_home = returns[1][0], returns[2][0]
    assert 200.0 < t_return < t_home
    # Five waypoints twice: every vertex passed within the capture radii, then home at (0,0).
    for vx, vy in [(60, -40), (60, -160), (150, -160), (180, -100), (150, -40)]:
        assert min(math.hypot(x - vx, y - vy) for x, y in ownship.track) < 10.0
    assert math.hypot(ownship.x, ownship.y) < 8.0
    # After the mission: nothing to do, outputs zeroed once.
    allstop = [v for t, v in posts("IVPHELM_ALLSTOP") if t >= t_home]
    assert allstop == ["NothingToDo", "NothingToDo"]
    assert posts("DESIRED_SPEED")[-1][1] == 0.0
