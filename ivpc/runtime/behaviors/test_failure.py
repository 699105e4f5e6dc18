"""BHV_TestFailure: break the helm on purpose when the behavior completes.

Facts from today's source (lib_behaviors-marine/BHV_TestFailure.cpp, read, not copied): no
objective function; on completion (through `duration` or an update) the helm either aborts
(`failure_type = crash`, the default: an assertion fails and the process dies) or spins for N
seconds of wall time (`burn,N` / `hang,N`, default 3 s): no iteration, no post, while the rest of the
community runs on.

Here the helm stops for good (crash) or for N x MOOSTimeWarp seconds of simulated time (burn:
the wall seconds of today's helm at the mission's warp); runs stay a pure function of their inputs.
"""

from __future__ import annotations

from typing import ClassVar

from ivpc.runtime.behavior import HelmServices
from ivpc.runtime.behaviors._common import ParamTableMixin, typed_setter
from ivpc.runtime.ivpfunction import IvPDomain


class TestFailure(ParamTableMixin):
    KIND: ClassVar[str] = "BHV_TestFailure"
    __test__ = False  # not a pytest test class, whatever its name

    def __init__(self, helm: HelmServices, domain: IvPDomain) -> None:
        super().__init__(helm, domain)
        self.failure: tuple[str, float] = ("crash", 0.0)
        self.accept("failure_type", typed_setter(self._set_failure))

    def _set_failure(self, typed: object) -> str | None:
        if isinstance(typed, tuple) and len(typed) == 2:
            self.failure = (str(typed[0]), float(typed[1]))
        return None

    def on_complete_state(self) -> None:
        fail = getattr(self.helm, "helm_failure", None)
        if callable(fail):
            fail(self, self.failure[0], self.failure[1])
