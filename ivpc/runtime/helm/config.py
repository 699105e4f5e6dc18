"""The helm's own configuration: what the engine needs from the pHelmIvP block.

`helm_config_from_moos` reads a mission's pHelmIvP block (decision domain, engagement settings,
AppTick); `ivpc helm` builds a `HelmConfig` from the command line for a lone .bhv file.
"""

from __future__ import annotations

from dataclasses import dataclass

from ivpc.diagnostics import Code, Diagnostic, Severity
from ivpc.ir.models import MoosFile, Param
from ivpc.ir.span import Span
from ivpc.ir.values import Invalid, parse_bool, parse_number
from ivpc.runtime.ivpfunction import DomainVar, IvPDomain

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
    name: str = "pHelmIvP"

    @property
    def optional(self) -> frozenset[str]:
        return frozenset(v.name for v in self.domain.vars if v.optional)


DEFAULT_DOMAIN = IvPDomain((DomainVar("speed", 0.0, 4.0, 21), DomainVar("course", 0.0, 359.0, 360)))


def _bool_param(text: str, what: str, default: bool, span: Span, diags: list[Diagnostic]) -> bool:
    parsed = parse_bool(text)
    if isinstance(parsed, Invalid):
        diags.append(R006(f"{what}: {parsed.message}; using {str(default).lower()}", span, hint="use true or false"))
        return default
    return parsed.value


def helm_config_from_moos(moos: MoosFile, *, report_cpu: bool = False, post_ipf: bool = True) -> tuple[HelmConfig | None, list[Diagnostic]]:
    """The helm configuration of a mission's pHelmIvP block."""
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
    values: dict[str, Param] = {}
    for param in block.params:
        # The helm reads its block in reverse file order, each line overwriting the last, so the
        # first line in the file is the one that sticks.
        values.setdefault(param.key, param)
    kwargs: dict[str, object] = {}
    for keys, attribute in ((("start_engaged", "active_start", "start_in_drive"), "start_engaged"),
                            (("allow_disengage", "allow_disengaged"), "allow_disengage"),
                            (("disengage_on_allstop", "disengaged_on_allstop"), "disengage_on_allstop")):
        for key in keys:
            if key in values:
                default = attribute == "allow_disengage"
                kwargs[attribute] = _bool_param(values[key].value, key, default, values[key].value_span, diags)
    if "other_override_var" in values:
        kwargs["other_override_var"] = values["other_override_var"].value
    tick = 4.0
    if "apptick" in values:
        number = parse_number(values["apptick"].value)
        if isinstance(number, Invalid) or number.value < 0:
            diags.append(R006(f"AppTick {values['apptick'].value!r} is not a rate; using 4", values["apptick"].value_span,
                              hint="AppTick is in Hz, e.g. 4"))
        else:
            tick = number.value
    community = moos.global_value("community")
    return HelmConfig(
        domain=IvPDomain(variables),
        start_engaged=bool(kwargs.get("start_engaged", False)),
        allow_disengage=bool(kwargs.get("allow_disengage", True)),
        disengage_on_allstop=bool(kwargs.get("disengage_on_allstop", False)),
        other_override_var=str(kwargs["other_override_var"]) if "other_override_var" in kwargs else None,
        community=community.value if community else "",
        app_tick=tick,
        report_cpu=report_cpu,
        post_ipf=post_ipf,
    ), diags
