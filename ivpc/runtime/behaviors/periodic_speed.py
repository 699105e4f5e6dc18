"""BHV_PeriodicSpeed: a speed preference for a busy period, none for a lazy period, repeating.

Facts from shared/notes/seed-behaviors.md §10.4 (manual §8.4, L4890-4979). The mode starts
lazy (busy with `initially_busy`); each period's countdown starts when the mode is entered. With
`reset_upon_running` (default) every entry into running restarts the mode and timers; otherwise
they run from helm start whatever the run state. Busy and running: a ZAIC_PEAK over speed
(summit `period_speed`, `peakwidth`, `basewidth`, `summit_delta`); lazy: running, no function.
Posts PS_PENDING_BUSY / PS_PENDING_LAZY (seconds to the next switch, 0 in the other mode; whole
seconds until less than one remains) and PS_BUSY_COUNT (entries into busy).
"""

from __future__ import annotations

from typing import ClassVar

from ivpc.runtime.behavior import HelmServices
from ivpc.runtime.behaviors._common import ParamTableMixin, bool_setter, number_setter, peak, single
from ivpc.runtime.ivpfunction import IvPDomain, IvPFunction


class PeriodicSpeed(ParamTableMixin):
    KIND: ClassVar[str] = "BHV_PeriodicSpeed"
    DOMAIN_NEEDS: ClassVar[tuple[str, ...]] = ("speed",)

    def __init__(self, helm: HelmServices, domain: IvPDomain) -> None:
        super().__init__(helm, domain)
        self.period_busy = 0.0
        self.period_lazy = 0.0
        self.period_speed = 0.0
        self.peakwidth = 0.0
        self.basewidth = 0.0
        self.summit_delta = 25.0
        self.initially_busy = False
        self.reset_upon_running = True
        self.busy = False
        self.mode_start: float | None = None
        self.busy_count = 0
        self.accept("period_busy", number_setter("period_busy", self._set_busy))
        self.accept("period_lazy", number_setter("period_lazy", self._set_lazy))
        self.accept("period_speed", number_setter("period_speed", self._set_speed))
        self.accept("peakwidth", number_setter("peakwidth", self._set_peak), "zaic_peakwidth",
                    "period_peakwidth")
        self.accept("basewidth", number_setter("basewidth", self._set_base), "zaic_basewidth",
                    "period_basewidth")
        self.accept("summit_delta", number_setter("summit_delta", self._set_delta),
                    "zaic_summit_delta")
        self.accept("initially_busy", bool_setter("initially_busy", self._set_initially_busy))
        self.accept("reset_upon_running", bool_setter("reset_upon_running", self._set_reset,
                                                      lambda: self.reset_upon_running))

    def _set_busy(self, seconds: float) -> None:
        self.period_busy = seconds

    def _set_lazy(self, seconds: float) -> None:
        self.period_lazy = seconds

    def _set_speed(self, speed: float) -> None:
        self.period_speed = speed

    def _set_peak(self, width: float) -> None:
        self.peakwidth = width

    def _set_base(self, width: float) -> None:
        self.basewidth = width

    def _set_delta(self, delta: float) -> None:
        self.summit_delta = delta

    def _set_initially_busy(self, flag: bool) -> None:
        self.initially_busy = flag

    def _set_reset(self, flag: bool) -> None:
        self.reset_upon_running = flag

    def _enter(self, busy: bool, at: float) -> None:
        self.busy = busy
        self.mode_start = at
        if busy:
            self.busy_count += 1

    def _reset(self) -> None:
        self.mode_start = None

    def _advance(self) -> None:
        now = self.now()
        if self.mode_start is None:
            self._enter(self.initially_busy, now)
        assert self.mode_start is not None
        # Catch up over whole periods (a long idle stretch may span several switches).
        for _ in range(10_000):
            length = self.period_busy if self.busy else self.period_lazy
            if now - self.mode_start < length or length <= 0 and (self.period_busy + self.period_lazy) <= 0:
                break
            self._enter(not self.busy, self.mode_start + length)
        length = self.period_busy if self.busy else self.period_lazy
        remaining = max(length - (now - self.mode_start), 0.0)
        shown = remaining if remaining < 1.0 else float(int(remaining + 0.5))
        self.post("PS_PENDING_LAZY", shown if self.busy else 0.0)
        self.post("PS_PENDING_BUSY", 0.0 if self.busy else shown)
        self.post("PS_BUSY_COUNT", float(self.busy_count))

    def on_helm_start(self) -> None:
        if not self.reset_upon_running:
            self._advance()

    def on_idle_to_run_state(self) -> None:
        if self.reset_upon_running:
            self._reset()

    def on_idle_state(self) -> None:
        if not self.reset_upon_running:
            self._advance()

    def on_run_state(self) -> IvPFunction | None:
        self._advance()
        if not self.busy:
            return None
        return single(self, peak(self.domain, "speed", self.period_speed, self.peakwidth, self.basewidth,
                                 self.summit_delta))
