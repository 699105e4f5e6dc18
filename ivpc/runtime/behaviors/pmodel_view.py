"""BHV_PModelView: draw the turn ownship is about to make (no objective function).

Facts from today's source (lib_behaviors-marine/BHV_PModelView.cpp, PlatModel.cpp, XYSeglr.cpp;
read, not copied): while running, when DESIRED_SPEED is not 0, it posts VIEW_SEGLR, the helm
platform model's turn from ownship toward DESIRED_HEADING, labelled `<vehicle>_seglr` (ray 20 m,
head 1, vertex size 2, lime green); leaving the running state it posts it inactive. `edge_color`,
`vertex_color` and `vertex_size` are read and not used.

The helm's platform model (`pmgen = alg=dubins ...` in the pHelmIvP block) is not simulated: the
turn is drawn as today's helm draws it without one, a ray from ownship along the desired heading.
"""

from __future__ import annotations

from typing import ClassVar

from ivpc.runtime.behavior import HelmServices
from ivpc.runtime.behaviors._common import ParamTableMixin, number_setter, text_setter
from ivpc.runtime.ivpfunction import IvPDomain, IvPFunction


class PModelView(ParamTableMixin):
    KIND: ClassVar[str] = "BHV_PModelView"
    DOMAIN_NEEDS: ClassVar[tuple[str, ...]] = ("course", "speed")

    def __init__(self, helm: HelmServices, domain: IvPDomain) -> None:
        super().__init__(helm, domain)
        self.osx = self.osy = 0.0
        self.des_hdg = self.des_spd = 0.0
        for name in ("edge_color", "vertex_color"):
            self.accept(name, text_setter(name, lambda _t: None))
        self.accept("vertex_size", number_setter("vertex_size", lambda _v: None))

    def info_vars(self) -> tuple[str, ...]:
        return ("NAV_X", "NAV_Y", "NAV_HEADING", "NAV_SPEED", "DESIRED_HEADING", "DESIRED_SPEED")

    def _seglr(self, active: bool) -> str:
        head = f"pts={{{self.osx:.1f},{self.osy:.1f}}},ray={self.des_hdg:.1f}"
        label = f"label={self.vehicle_name()}_seglr"
        if not active:
            return f"{head},active=false,{label},ray_len=5,head_size=3"
        return f"{head},{label},vertex_color=lime_green,vertex_size=2,ray_len=20,head_size=1"

    def on_run_state(self) -> IvPFunction | None:
        pose = self.ownship()
        if not pose.has_position:
            self.error("No ownship X/Y info in info_buffer.")
            return None
        self.osx, self.osy = pose.x, pose.y
        self.des_hdg = self.get_double("DESIRED_HEADING") or 0.0
        self.des_spd = self.get_double("DESIRED_SPEED") or 0.0
        if self.des_spd != 0:
            self.post("VIEW_SEGLR", self._seglr(True))
        return None

    def on_run_to_idle_state(self) -> None:
        self.post("VIEW_SEGLR", self._seglr(False))
