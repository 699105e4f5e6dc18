"""What a factor's name means in a mission, and how one value of it changes the plan.

A factor is one of:

* `-D:NAME` (or `D:NAME`): an nsplug macro; each value loads and compiles the mission again;
* `poke:T:VAR` (or `poke:T:COMMUNITY/VAR`): a poke of VAR at T seconds with the factor's value;
* `[COMMUNITY/]BEHAVIOR.PARAM`: a parameter of the behavior named BEHAVIOR (its `name`), set as
  the helm applies an `updates` post: after the behavior's own lines, checked by the behavior's
  schema (a value the helm would refuse is an error before any run);
* `[COMMUNITY/]APP.PARAM`: a parameter of an app's ProcessConfig block (uSimMarine.start_x):
  the block's lines of that name are replaced by one with the value, checked by the app's schema.

Without `COMMUNITY/` the factor applies in every community that has the behavior or the app.
"""

from __future__ import annotations

import difflib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Literal

from ivpc.ir.models import Behavior, BehaviorFile, Mission, Param, ProcessConfig
from ivpc.ir.span import Span
from ivpc.runtime.plan import CommunityPlan, CompiledPlan
from ivpc.runtime.runner import Poke, community_and_var, typed_value
from ivpc.schemas.apps import APP_SCHEMAS
from ivpc.schemas.behaviors import parse_behavior_param
from ivpc.sweep.spec import FactorSpec, SweepError, Value

FactorKind = Literal["macro", "poke", "behavior", "app"]


@dataclass(frozen=True)
class Target:
    """A factor resolved against the mission: what it changes, and in which communities."""

    name: str
    kind: FactorKind
    key: str  # macro name, poke variable, behavior name or app block name
    param: str = ""  # behavior or app parameter
    time: float = 0.0  # of a poke
    communities: tuple[str, ...] = ()


def value_text(value: Value) -> str:
    """A factor value as a mission file would spell it (2.0 -> `2`, 1.25 -> `1.25`)."""
    if isinstance(value, float):
        return str(int(value)) if value.is_integer() and abs(value) < 1e15 else repr(value)
    return value


def macro_name(name: str) -> str | None:
    for prefix in ("-D:", "D:"):
        if name.startswith(prefix):
            return name[len(prefix):].strip()
    return None


def _behaviors(cplan: CommunityPlan) -> dict[str, Behavior]:
    return {b.name: b for f in cplan.mission.behavior_files for b in f.behaviors if b.name}


def _error(where: SweepError, message: str, hint: str = "") -> SweepError:
    return SweepError(where.file, where.line, where.col, message, hint)


def resolve(factor: FactorSpec, plan: CompiledPlan) -> Target | SweepError:
    """What `factor` names in `plan` (the plan of the first macro values), or why it names nothing."""
    name = factor.name
    where = factor.where
    macro = macro_name(name)
    if macro is not None:
        if not macro or any(c.isspace() for c in macro):
            return _error(where, f"factor `{name}`: '{macro}' is not a macro name", "write -D:NAME")
        return Target(name, "macro", macro)
    if name.startswith("poke:"):
        _, _, rest = name.partition(":")
        time_text, colon, var = rest.partition(":")
        try:
            time = float(time_text)
        except ValueError:
            time = -1.0
        if not colon or not time >= 0 or not var.strip():
            return _error(where, f"factor `{name}` is not poke:T:VAR", "write e.g. poke:30:RETURN")
        community, var = community_and_var(var)
        names = tuple(c.name for c in plan.communities)
        if community is not None and community not in names:
            return _error(where, f"factor `{name}`: no community '{community}'", f"the mission has {', '.join(names)}")
        return Target(name, "poke", var, time=time, communities=(community,) if community else ())
    scope: str | None = None
    path = name
    if "/" in path:
        scope, _, path = path.partition("/")
    owner, dot, param = path.rpartition(".")
    if not dot or not owner or not param:
        return _error(where, f"factor `{name}` names no parameter",
                      "write BEHAVIOR.PARAM, APP.PARAM, -D:MACRO or poke:T:VAR")
    communities = [c for c in plan.communities if scope is None or c.name == scope]
    if not communities:
        return _error(where, f"factor `{name}`: no community '{scope}'",
                      f"the mission has {', '.join(c.name for c in plan.communities)}")
    with_behavior = [c.name for c in communities if owner in _behaviors(c)]
    if with_behavior:
        return Target(name, "behavior", owner, param, communities=tuple(with_behavior))
    with_app = [c.name for c in communities if c.mission.moos.block(owner) is not None]
    if with_app:
        return Target(name, "app", owner, param, communities=tuple(with_app))
    known = sorted({b for c in communities for b in _behaviors(c)} | {b.app for c in communities for b in c.mission.moos.blocks})
    near = difflib.get_close_matches(owner, known, n=1)
    hint = f"did you mean `{near[0]}.{param}`?" if near else f"behaviors and apps: {', '.join(known)}"
    return _error(where, f"factor `{name}`: no behavior named '{owner}' and no app block '{owner}'", hint)


def check_values(target: Target, factor: FactorSpec, plan: CompiledPlan) -> list[SweepError]:
    """The values (or the bounds of a distribution) that the behavior's or app's schema refuses."""
    if target.kind not in ("behavior", "app"):
        return []
    samples: list[Value] = list(factor.values.levels() or factor.values.bounds() or ())
    problems: list[SweepError] = []
    for cplan in plan.communities:
        if cplan.name not in target.communities:
            continue
        for value in samples:
            text = value_text(value)
            if target.kind == "behavior":
                behavior = _behaviors(cplan)[target.key]
                _typed, message = parse_behavior_param(behavior.type, target.param, text)
                if message is not None:
                    problems.append(_error(factor.where, f"factor `{factor.name}` = {text}: {message}",
                                           f"the helm would refuse this update of {behavior.type}"))
                    return problems
            else:
                schema = APP_SCHEMAS.get(target.key.lower())
                if schema is None:
                    continue  # an app without a schema takes its text as it is
                spec = schema.lookup(target.param)
                if spec is None:
                    near = difflib.get_close_matches(target.param.lower(), schema.known_names(), n=1)
                    return [_error(factor.where, f"factor `{factor.name}`: `{target.param}` is not a parameter of "
                                   f"{schema.name}", f"did you mean `{near[0]}`?" if near else "")]
                parsed = spec.kind.parse(text)
                message = getattr(parsed, "message", None)
                if message is not None and not getattr(parsed, "warning_only", False):
                    return [_error(factor.where, f"factor `{factor.name}` = {text}: {message}",
                                   f"{schema.name} would refuse this value")]
    return problems


# ------------------------------------------------------------------------------------ applying


def _param(name: str, text: str, where: Span) -> Param:
    return Param(name=name, value=text, raw_value=text, span=where, value_span=where)


def _set_behavior(files: tuple[BehaviorFile, ...], behavior: str, param: Param) -> tuple[BehaviorFile, ...]:
    out: list[BehaviorFile] = []
    for bfile in files:
        changed = tuple(b.model_copy(update={"params": (*b.params, param)}) if b.name == behavior else b
                        for b in bfile.behaviors)
        out.append(bfile.model_copy(update={"behaviors": changed}))
    return tuple(out)


def _set_app(block: ProcessConfig, param: Param) -> ProcessConfig:
    kept = tuple(p for p in block.params if p.key != param.key)
    return block.model_copy(update={"params": (*kept, param)})


def apply(plan: CompiledPlan, targets: Sequence[Target], values: Mapping[str, Value], where: Span
          ) -> tuple[CompiledPlan, list[Poke]]:
    """The plan with the behavior and app factors applied, and the pokes of the poke factors.
    (Macros were applied when the plan was compiled.)"""
    pokes: list[Poke] = []
    communities = list(plan.communities)
    for target in targets:
        if target.name not in values:
            continue
        text = value_text(values[target.name])
        if target.kind == "poke":
            for community in target.communities or (None,):
                pokes.append(Poke(target.time, target.key, typed_value(text), community))
            continue
        if target.kind not in ("behavior", "app"):
            continue
        param = _param(target.param, text, where)
        for index, cplan in enumerate(communities):
            if cplan.name not in target.communities:
                continue
            mission: Mission = cplan.mission
            if target.kind == "behavior":
                mission = mission.model_copy(update={"behavior_files": _set_behavior(mission.behavior_files,
                                                                                      target.key, param)})
            else:
                moos = mission.moos
                blocks = tuple(_set_app(b, param) if b.app.lower() == target.key.lower() else b for b in moos.blocks)
                mission = mission.model_copy(update={"moos": moos.model_copy(update={"blocks": blocks})})
            communities[index] = cplan.model_copy(update={"mission": mission})
    return plan.model_copy(update={"communities": tuple(communities)}), pokes
