"""BHV_Timer: no objective function; the general machinery (condition -> duration -> endflags).

Facts from shared/notes/seed-behaviors.md §10.12 (manual §8.12, L5508-5519) and
upstream-runtime.md §4.11: it posts the seconds accumulated idle and running in TIMER_IDLE and
TIMER_RUNNING (with `status_suffix`, or under the names `var_status_idle` / `var_status_running`).
"""

from __future__ import annotations

from typing import ClassVar

from ivpc.runtime.behavior import HelmServices
from ivpc.runtime.behaviors._common import ParamTableMixin, text_setter, var_setter
from ivpc.runtime.ivpfunction import IvPDomain, IvPFunction


class Timer(ParamTableMixin):
    KIND: ClassVar[str] = "BHV_Timer"
    DOMAIN_NEEDS: ClassVar[tuple[str, ...]] = ()

    def __init__(self, helm: HelmServices, domain: IvPDomain) -> None:
        super().__init__(helm, domain)
        self.idle_var = "TIMER_IDLE"
        self.running_var = "TIMER_RUNNING"
        self.suffix = ""  # today's helm: appended to both names when posting, as written, `_` in front
        self.idle_seconds = 0.0
        self.running_seconds = 0.0
        self.last_time: float | None = None
        self.accept("status_suffix", text_setter("status_suffix", self._set_suffix))
        self.accept("var_status_idle", var_setter("var_status_idle", self._set_idle_var))
        self.accept("var_status_running", var_setter("var_status_running", self._set_running_var))

    def _set_suffix(self, suffix: str) -> None:
        self.suffix = suffix if suffix.startswith("_") else "_" + suffix

    def _set_idle_var(self, name: str) -> None:
        self.idle_var = name

    def _set_running_var(self, name: str) -> None:
        self.running_var = name

    def _elapsed(self) -> float:
        now = self.now()
        elapsed = 0.0 if self.last_time is None else max(now - self.last_time, 0.0)
        self.last_time = now
        return elapsed

    def _post(self) -> None:
        if self.idle_var:
            self.post(self.idle_var + self.suffix, round(self.idle_seconds, 2))
        if self.running_var:
            self.post(self.running_var + self.suffix, round(self.running_seconds, 2))

    def on_idle_state(self) -> None:
        self.idle_seconds += self._elapsed()
        self._post()

    def on_run_state(self) -> IvPFunction | None:
        self.running_seconds += self._elapsed()
        self._post()
        return None
