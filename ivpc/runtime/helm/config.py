"""The helm's own configuration: what the engine needs from the pHelmIvP block.

`helm_config_from_moos` reads a mission's pHelmIvP block (decision domain, engagement settings,
AppTick); `ivpc helm` builds a `HelmConfig` from the command line for a lone .bhv file.
"""

from __future__ import annotations

from dataclasses import dataclass

from ivpc.diagnostics import Code, Diagnostic, Severity
from ivpc.ir.models import MoosFile, Param
from ivpc.ir.span import Span
from ivpc.ir.values import is_number_literal, strip_quotes
from ivpc.runtime.ivpfunction import DomainVar, IvPDomain
from ivpc.schemas.apps import HELM

R005 = Code(
    "R005",
    Severity.ERROR,
    "helm has no decision domain",
    """What it detects: a helm configuration with no usable `domain` line.

Why it matters: with an empty domain today's helm builds no behavior at all.

Example: a pHelmIvP block without `Domain = course:0:359:360`.

Fix: add the domain lines, e.g. `Domain = course:0:359:360` and `Domain = speed:0:4:21`.""",
)
R006 = Code(
    "R006",
    Severity.WARNING,
    "helm parameter ignored",
    """What it detects: a pHelmIvP parameter the runtime reads whose value it cannot use (for example
`start_engaged = maybe`).

Why it matters: the default is used instead, which may not be what you meant.

Example: `START_ENGAGED = yes please`.

Fix: use `true` or `false`.""",
)


@dataclass(frozen=True)
class HelmConfig:
    """What the engine needs from the pHelmIvP block (or from the command line for a lone .bhv)."""

    domain: IvPDomain
    start_engaged: bool = False
    allow_disengage: bool = True
    disengage_on_allstop: bool = False
    other_override_var: str | None = None
    community: str = ""
    app_tick: float = 4.0
    post_ipf: bool = True
    report_cpu: bool = False
    # Today's helm makes no decision in the first second after startup (HelmIvP.cpp:410-411).
    startup_hold: float = 1.0
    # The mission's MOOSTimeWarp: wall seconds of today's helm (a TestFailure hang) are this many
    # simulated seconds.
    time_warp: float = 1.0
    # `ivp_behavior_dir` lines: where today's helm loads behaviors its factory does not build.
    behavior_dirs: tuple[str, ...] = ()
    name: str = "pHelmIvP"

    @property
    def optional(self) -> frozenset[str]:
        return frozenset(v.name for v in self.domain.vars if v.optional)


DEFAULT_DOMAIN = IvPDomain((DomainVar("speed", 0.0, 4.0, 21), DomainVar("course", 0.0, 359.0, 360)))


def helm_config_from_moos(moos: MoosFile, *, report_cpu: bool = False, post_ipf: bool = True) -> tuple[HelmConfig | None, list[Diagnostic]]:
    """The helm configuration of a mission's pHelmIvP block, read through its schema (values and
    defaults from `ivpc.schemas.apps.HELM`); a value the helm cannot use keeps the default (R006)."""
    diags: list[Diagnostic] = []
    block = moos.block("pHelmIvP")
    file_span = Span(file=moos.path, line=1)
    if block is None:
        return None, [R005(f"{moos.path} has no ProcessConfig = pHelmIvP block", file_span,
                           hint="add a pHelmIvP block with domain and behaviors lines")]
    # Today's helm walks its block in reverse file order, so the domain comes out reversed (§6.1).
    variables = tuple(DomainVar(d.name, d.low, d.high, d.points, d.optional) for d in reversed(moos.helm_domain))
    if not variables:
        return None, [R005("the pHelmIvP block has no usable domain line", block.span,
                           hint="add e.g. `Domain = course:0:359:360` and `Domain = speed:0:4:21`")]
    reading = HELM.read(block.params)
    used = {"START_ENGAGED", "ALLOW_DISENGAGE", "DISENGAGE_ON_ALLSTOP", "OTHER_OVERRIDE_VAR", "AppTick"}
    for problem in reading.problems:
        if problem.spec is not None and problem.spec.name in used and isinstance(problem.line, Param):
            default = problem.spec.default
            kept = f"; using {default}" if default is not None else "; it is ignored"
            diags.append(R006(f"{problem.line.name}: {problem.message}{kept}", problem.line.value_span, hint=problem.hint))
    values = reading.values
    other = values.get("OTHER_OVERRIDE_VAR")
    community = moos.global_value("community")
    tick = values.get("AppTick")
    warp_text = strip_quotes(warp_param.value) if (warp_param := moos.global_value("MOOSTimeWarp")) else ""
    warp = float(warp_text) if is_number_literal(warp_text) and float(warp_text) > 0 else 1.0
    behavior_dirs = tuple(p.value.strip() for p in block.params
                          if p.key in ("ivp_behavior_dir", "ivp_behavior_dirs") and p.value.strip())
    return HelmConfig(
        domain=IvPDomain(variables),
        start_engaged=values.get("START_ENGAGED") is True,
        allow_disengage=values.get("ALLOW_DISENGAGE") is not False,
        disengage_on_allstop=values.get("DISENGAGE_ON_ALLSTOP") is True,
        other_override_var=other if isinstance(other, str) else None,
        community=community.value if community else "",
        app_tick=float(tick) if isinstance(tick, float) else 4.0,
        report_cpu=report_cpu,
        post_ipf=post_ipf,
        time_warp=warp,
        behavior_dirs=behavior_dirs,
    ), diags
