"""Run the helm alone against a scripted stream of mail: the way to unit-test a behavior file.

A script is JSON or TOML. JSON: a list of posts, or an object `{"until": 60, "posts": [...]}`.
TOML: `until = 60` and `[[post]]` tables. A post is

    {"t": 0, "var": "DEPLOY", "value": "true"}       a string post (a JSON/TOML string)
    {"t": 0, "var": "SPEED_LIMIT", "value": 2}       a double post (a number)
    {"t": 0, "nav": {"x": 0, "y": 0, "heading": 180, "speed": 0}}
                                                     NAV_X/NAV_Y/NAV_HEADING/NAV_SPEED(/NAV_DEPTH)
    {"t": 0, "var": "MOOS_MANUAL_OVERIDE", "value": "false"}   engage the helm

Posts are published by a script app (`uScript`) that runs before the helm at every instant, so a
post at t is in the helm's mail for its iteration at t. The run ends at `until` (default: the
last post time plus 10 s). Everything is simulated time; the run is deterministic.

Library entry points: `load_script` / `parse_script`, `load_helm` (a .bhv or a .moos file),
`helm_from_bhv_text` (tests), and `run_helm` (returns every message published, in order).
"""

from __future__ import annotations

import dataclasses
import json
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

from ivpc.diagnostics import Code, Diagnostic, Severity, has_errors
from ivpc.grammar.bhv_parser import parse_bhv
from ivpc.grammar.load import load_file, load_mission
from ivpc.ir.models import BehaviorFile, MoosFile
from ivpc.ir.span import Span
from ivpc.runtime.helm import DEFAULT_DOMAIN, Helm, HelmConfig, Registry, helm_config_from_moos
from ivpc.runtime.moosdb import Message, MoosApp, MoosDB, Scheduler

Value = str | float

R010 = Code(
    "R010",
    Severity.ERROR,
    "helm script unreadable",
    """What it detects: a helm script (`ivpc helm --script FILE`) that is not valid JSON or TOML, or
whose posts lack a time, a variable or a value.

Why it matters: the helm cannot be run against a script it cannot read.

Example: `[{"t": 0, "var": "DEPLOY"}]` (no value).

Fix: give every post `t`, and either `var` and `value` or a `nav` table.""",
)

NAV_FIELDS = (("x", "NAV_X"), ("y", "NAV_Y"), ("heading", "NAV_HEADING"), ("speed", "NAV_SPEED"), ("depth", "NAV_DEPTH"))


@dataclass(frozen=True)
class ScriptPost:
    time: float
    var: str
    value: Value


@dataclass(frozen=True)
class Script:
    posts: tuple[ScriptPost, ...] = ()
    until: float | None = None

    @property
    def end_time(self) -> float:
        if self.until is not None:
            return self.until
        return (max((p.time for p in self.posts), default=0.0)) + 10.0


def _number(value: object) -> float | None:
    if isinstance(value, bool):
        return None
    if isinstance(value, (int, float)):
        return float(value)
    return None


def parse_script(data: object, file: str = "<script>") -> tuple[Script | None, list[Diagnostic]]:
    """A script from decoded JSON/TOML data."""
    span = Span(file=file, line=1)
    until: float | None = None
    raw_posts: object = data
    if isinstance(data, Mapping):
        if "until" in data:
            until = _number(data["until"])
            if until is None:
                return None, [R010("`until` must be a number of seconds", span, hint="e.g. until = 60")]
        raw_posts = data.get("posts", data.get("post", []))
    if not isinstance(raw_posts, Sequence) or isinstance(raw_posts, str):
        return None, [R010("the script must be a list of posts", span, hint='e.g. [{"t": 0, "var": "DEPLOY", "value": "true"}]')]
    posts: list[ScriptPost] = []
    for number, item in enumerate(raw_posts, start=1):
        where = f"post {number}"
        if not isinstance(item, Mapping):
            return None, [R010(f"{where} is not an object", span, hint="write {t: ..., var: ..., value: ...}")]
        stamp = _number(item.get("t", item.get("time")))
        if stamp is None or stamp < 0:
            return None, [R010(f"{where} has no time `t` >= 0", span, hint="add t = <seconds>")]
        nav = item.get("nav")
        if nav is not None:
            if not isinstance(nav, Mapping):
                return None, [R010(f"{where}: `nav` must be a table of x, y, heading, speed (depth)", span,
                                   hint='e.g. "nav": {"x": 0, "y": 0, "heading": 0, "speed": 0}')]
            for key, nav_var in NAV_FIELDS:
                if key in nav:
                    value = _number(nav[key])
                    if value is None:
                        return None, [R010(f"{where}: nav {key} must be a number", span, hint="write a number")]
                    posts.append(ScriptPost(stamp, nav_var, value))
            continue
        var = item.get("var")
        if not isinstance(var, str) or not var or any(c.isspace() for c in var):
            return None, [R010(f"{where} has no variable name `var`", span, hint='add "var": "DEPLOY"')]
        if "value" not in item:
            return None, [R010(f"{where} ({var}) has no `value`", span, hint='add "value": "true" (a string) or a number')]
        raw_value = item["value"]
        if isinstance(raw_value, str):
            posts.append(ScriptPost(stamp, var, raw_value))
        elif isinstance(raw_value, bool):
            posts.append(ScriptPost(stamp, var, "true" if raw_value else "false"))
        elif (as_number := _number(raw_value)) is not None:
            posts.append(ScriptPost(stamp, var, as_number))
        else:
            return None, [R010(f"{where} ({var}): the value must be a string or a number", span, hint="quote it")]
    # Stable sort: posts at one instant keep their order in the file.
    posts.sort(key=lambda p: p.time)
    return Script(tuple(posts), until), []


def load_script(path: str) -> tuple[Script | None, list[Diagnostic]]:
    span = Span(file=path, line=1)
    try:
        with open(path, "rb") as f:
            raw = f.read()
    except OSError as exc:
        return None, [R010(f"cannot read {path}: {exc.strerror or exc}", span, hint="check the path")]
    try:
        if path.lower().endswith(".toml"):
            data: object = tomllib.loads(raw.decode("utf-8"))
        else:
            data = json.loads(raw.decode("utf-8"))
    except (ValueError, UnicodeDecodeError) as exc:
        return None, [R010(f"{path} is not valid {'TOML' if path.lower().endswith('.toml') else 'JSON'}: {exc}",
                           span, hint="fix the syntax")]
    return parse_script(data, path)


class ScriptApp(MoosApp):
    """Publishes the script's posts at their times: event-driven, woken exactly at each post time,
    and added before the helm so it runs first at a shared instant."""

    EVENT_DRIVEN = True

    def __init__(self, script: Script, name: str = "uScript") -> None:
        super().__init__(name, 0.0)
        self.script = script
        self._next = 0

    def iterate(self) -> None:
        now = self.now()
        posts = self.script.posts
        while self._next < len(posts) and posts[self._next].time <= now:
            post = posts[self._next]
            self.notify(post.var, post.value)
            self._next += 1

    def next_wakeup(self, now: float) -> float | None:
        return self.script.posts[self._next].time if self._next < len(self.script.posts) else None


@dataclass
class HelmRun:
    messages: list[Message] = field(default_factory=list)
    # Posts the DB refused: the variable's type was fixed by an earlier post of the other type.
    refused: list[Message] = field(default_factory=list)

    def helm_posts(self, helm_name: str = "pHelmIvP") -> list[Message]:
        return [m for m in self.messages if m.source == helm_name]

    def values(self, var: str) -> list[Value]:
        return [m.value for m in self.messages if m.var == var]

    def last(self, var: str) -> Value | None:
        found = self.values(var)
        return found[-1] if found else None


def run_helm(helm: Helm, script: Script, until: float | None = None) -> HelmRun:
    """Run the helm against the script from t=0 to `until` (default the script's end)."""
    db = MoosDB(helm.config.community)
    run = HelmRun()
    db.observers.append(run.messages.append)
    scheduler = Scheduler(db)
    scheduler.add(ScriptApp(script))
    scheduler.add(helm)
    scheduler.run_until(script.end_time if until is None else until)
    run.refused = list(db.refused)
    return run


def helm_from_bhv(bhv: BehaviorFile, *, domain: HelmConfig | None = None,
                  registry: Registry | None = None) -> tuple[Helm, list[Diagnostic]]:
    config = domain or HelmConfig(domain=DEFAULT_DOMAIN)
    return Helm.build(config, [bhv], registry)


def helm_from_bhv_text(text: str, config: HelmConfig | None = None, registry: Registry | None = None,
                       path: str = "<test>.bhv") -> tuple[Helm, list[Diagnostic]]:
    """Parse .bhv text and build a helm on it (parse diagnostics first)."""
    bhv, diags = parse_bhv(text, path=path)
    helm, more = helm_from_bhv(bhv, domain=config, registry=registry)
    return helm, diags + more


def load_helm(path: str, *, config: HelmConfig | None = None, registry: Registry | None = None,
              defines: Mapping[str, str] | None = None, report_cpu: bool = False,
              post_ipf: bool = True) -> tuple[Helm | None, list[Diagnostic]]:
    """A helm for a `.bhv` (with `config`, default domain speed,course) or a `.moos` file (its
    pHelmIvP block gives the domain, engagement settings and behavior files). None when the
    input has errors."""
    if path.lower().endswith((".moos", ".moos++")):
        mission, diags = load_mission(path, defines)
        if mission is None or has_errors(diags):
            return None, diags
        helm_config, config_diags = helm_config_from_moos(mission.moos, report_cpu=report_cpu, post_ipf=post_ipf)
        diags = diags + config_diags
        if helm_config is None:
            return None, diags
        helm, build_diags = Helm.build(helm_config, mission.behavior_files, registry)
        diags = diags + build_diags
        return (None if has_errors(diags) else helm), diags
    parsed, diags = load_file(path, defines)
    if isinstance(parsed, MoosFile):
        return None, diags + [R010(f"{path} reads as a .moos file; name it *.moos to run its pHelmIvP block",
                                   Span(file=path, line=1), hint="rename the file")]
    if not isinstance(parsed, BehaviorFile) or has_errors(diags):
        return None, diags
    base = config or HelmConfig(domain=DEFAULT_DOMAIN)
    if report_cpu or not post_ipf:
        base = dataclasses.replace(base, report_cpu=report_cpu, post_ipf=post_ipf)
    helm, build_diags = Helm.build(base, [parsed], registry)
    diags = diags + build_diags
    return (None if has_errors(diags) else helm), diags
