"""pMissionEval: the mission grades itself.

Modelled on today's app (moos-ivp `ivp/src/pMissionEval/`, its logic in `lib_evalutil/`
LogicTestSequence and LogicAspect, the macros in `lib_mbutil/`); the grade it reaches is read
through `ivpc.runtime.evaluation` (`MissionEval.evaluation()`).

Configuration (lines in file order: the app walks its block from the end of MOOS's reversed list):

* `lead_condition`, `pass_condition`, `fail_condition`: logic conditions grouped into *aspects*.
  Pass and fail lines join the current aspect; a `lead_condition` that follows pass or fail lines
  starts a new aspect. A line that does not parse is dropped (the app's "Unhandled config line").
* `result_flag`, `pass_flag`, `fail_flag`: `VAR=value` posts (`clearall` empties the list so far);
  `mailflag = @KEY#VAR=value` posts `VAR=value` whenever KEY is received (`@ANY`: any mail), with
  `$[CNT]` (mail of that key so far), `$[MCNT]` (all mail-flag mail) and `$[UTC]` macros.
* `report_file`, `report_column` and `prereport_column` (repeatable), `report_line_format`
  (`white`: columns joined by two blanks, the default; `csp`: by `, `), `mission_form` (default
  `mission`) and `mission_mod`.

At every iteration the current aspect is updated: until all its lead conditions hold nothing
happens (MISSION_LCHECK_STAT `unmet_lead_cond: [C]`, C the first that does not hold). Once they
hold, the aspect is evaluated on the spot: a pass condition that does not hold fails it
(`unmet_pass_cond: [C]`), otherwise a fail condition that holds fails it (`met_fail_cond: [C]`),
otherwise it passes (`pass`). A failed aspect fails the mission; a passed one hands over to the
next aspect at the next iteration; the last one passing passes the mission. An aspect without
lead conditions is evaluated at once; with no pass conditions it passes unless a fail condition
holds. Conditions read the latest value of each variable (the helm's LogicCondition; a variable
never posted makes every relation on it false).

Posts: MISSION_RESULT=pending at start-up; MISSION_LCHECK_STAT whenever the status text changes;
on evaluation, once: the result flags, MISSION_EVALUATED=true, MISSION_RESULT=pass|fail, then the
pass or fail flags. String flags and report columns expand macros: `$[GRADE]` (pending, pass,
fail), `$[MISSION_FORM]`, `$[MMOD]`, `$[MHASH_SHORT]` (`[WORD-WORD]` of the latest MISSION_HASH,
`[]` without one), `$[MHASH]`/`$[MISSION_HASH]`, `$[MHASH_LSHORT]`, `$[MHASH_UTC]`, the date and
time macros (`$[MONTH] $[DAY] $[HOUR] $[MIN] $[SEC] $[DATE] $[TIME]`, from the simulated clock;
`$[YEAR]` stays as written, as in today's app, which replaces MONTH when asked for YEAR),
`$[WALL_TIME]` (the mission time: a run has no wall clock), and any `$[VAR]`: the latest value of
that MOOS variable (a double with up to 3 decimals), left as written until VAR is posted.

Report file: when a report file is configured the app appends, before its first evaluation or
as soon as a MISSION_HASH arrives, the pre-report columns followed by two blanks, then at the
evaluation the report line and a newline. The runner keeps these writes
(`Evaluation.writes`); ivpc.runtime.outputs puts them in the run's folder.

Not in today's app: an `active_condition` (the checker reports it as an unknown parameter).
"""

from __future__ import annotations

import random
import time
from dataclasses import dataclass, field

from ivpc.geometry import GeoOrigin
from ivpc.grammar.logic import parse_condition
from ivpc.ir.condition import Condition, variables
from ivpc.ir.evaluate import holds
from ivpc.ir.models import Param, ProcessConfig
from ivpc.ir.values import atof
from ivpc.runtime.apps.base import R102, ConfigProblem, ConfigReader, SimApp
from ivpc.runtime.apps.mission_hash import hash_lshort, hash_short, hash_utc_text
from ivpc.runtime.apps.postings import (
    Posting,
    double_to_string,
    double_to_string_x,
    expand,
    macros_in,
    parse_var_data_pair,
    posting,
)
from ivpc.runtime.evaluation import Decision, Evaluation, Grade, ReportWrite
from ivpc.runtime.moosdb import Message, Value
from ivpc.schemas.apps import MISSION_EVAL

# Macros the app answers itself: never registered as MOOS variables.
_INTERNAL = frozenset({"MHASH_SHORT", "MHASH_UTC", "MISSION_FORM", "WALL_TIME"})
# Every macro the app expands itself (not a variable's value).
_INTERNAL_MACROS = _INTERNAL | {"MHASH", "MISSION_HASH", "MHASH_LSHORT", "MMOD", "GRADE", "YEAR", "MONTH", "DAY",
                                "HOUR", "MIN", "SEC", "DATE", "TIME"}


@dataclass(frozen=True)
class Check:
    """One condition line: its text as the app received it, and the parsed condition."""

    text: str
    condition: Condition


@dataclass
class Aspect:
    """One lead/pass/fail group."""

    lead: list[Check] = field(default_factory=list)
    passes: list[Check] = field(default_factory=list)
    fails: list[Check] = field(default_factory=list)


@dataclass(frozen=True)
class MailFlag:
    key: str
    post: Posting


@dataclass(frozen=True)
class EvalConfig:
    aspects: tuple[Aspect, ...]
    result_flags: tuple[Posting, ...] = ()
    pass_flags: tuple[Posting, ...] = ()
    fail_flags: tuple[Posting, ...] = ()
    mail_flags: tuple[MailFlag, ...] = ()
    report_columns: tuple[str, ...] = ()
    prereport_columns: tuple[str, ...] = ()
    report_file: str = ""
    line_format: str = "white"
    mission_form: str = "mission"
    mission_mod: str = ""
    app_tick: float = 4.0

    def logic_vars(self) -> set[str]:
        names: set[str] = set()
        for aspect in self.aspects:
            for check in (*aspect.lead, *aspect.passes, *aspect.fails):
                if check.condition.root is not None:
                    names.update(variables(check.condition.root))
        return names

    def macro_vars(self) -> list[str]:
        """Every `$[NAME]` of the flags and the (pre-)report columns, sorted (a std::set)."""
        names: set[str] = set()
        for item in (*self.result_flags, *self.pass_flags, *self.fail_flags):
            if isinstance(item.value, str):
                names.update(macros_in(item.value))
        for column in (*self.report_columns, *self.prereport_columns):
            names.update(macros_in(column))
        return sorted(names)


def _first_unmet(checks: list[Check], values: dict[str, Value]) -> Check | None:
    return next((c for c in checks if not holds(c.condition, values)), None)


class MissionEval(SimApp):
    """pMissionEval in simulated time (see the module docstring); an `Evaluator`."""

    def __init__(self, name: str, community: str, config: EvalConfig) -> None:
        super().__init__(name, config.app_tick)
        self.community = community
        self.config = config
        self.values: dict[str, Value] = {"MISSION_FORM": config.mission_form}
        self.macro_vars = config.macro_vars()
        self.result = "un-started"
        self.mission_hash = ""
        self.status = "pending"
        self._status_posted = ""
        self._index = 0  # the aspect being watched
        self._evaluated = False
        self._satisfied = False
        self._decision: Decision | None = None
        self._time: float | None = None
        self._prereport_done = False
        self._results_posted = False
        self._columns: tuple[str, ...] = ()
        self._line: str | None = None
        self._writes: list[ReportWrite] = []
        self._mail_count: dict[str, int] = {}
        self._mail_total = 0

    # --- evaluation API --------------------------------------------------------------------------

    @property
    def evaluated(self) -> bool:
        return self._results_posted

    def evaluation(self) -> Evaluation:
        grade: Grade = "pending"
        decision = self._decision
        columns, line = self._columns, self._line
        if self._results_posted:
            grade = "pass" if self._satisfied else "fail"
        else:
            decision = self._waiting()
            columns = tuple(self.expand_macros(c) for c in self.config.report_columns)
        return Evaluation(self.community, self.name, grade, decision, self._time, columns, line,
                          self.config.report_file or None, tuple(self._writes))

    def reads(self) -> frozenset[str]:
        return frozenset(self.config.logic_vars() | {v for v in self.macro_vars if v not in _INTERNAL_MACROS})

    def _waiting(self) -> Decision | None:
        aspects = self.config.aspects
        if self._index >= len(aspects):
            return None
        aspect = aspects[self._index]
        unmet = _first_unmet(aspect.lead, self.values) or (aspect.lead[0] if aspect.lead else None)
        return Decision("waiting", unmet.text if unmet else "", self._index, self.status)

    # --- MOOS app ----------------------------------------------------------------------------------

    def on_startup(self) -> None:
        self.result = "pending"
        self.notify("MISSION_RESULT", "pending")
        names = self.config.logic_vars() | {v for v in self.macro_vars if v not in _INTERNAL}
        names |= {flag.key for flag in self.config.mail_flags}
        names |= {"MISSION_HASH", "DB_UPTIME"}
        for name in sorted(names):
            self.register(name)

    def on_new_mail(self, mail: list[Message]) -> None:
        flags: list[Posting] = []
        for message in mail:
            flags.extend(self._mail_flags(message.var))
            self.values[message.var] = message.value
            if message.var == "MISSION_HASH" and isinstance(message.value, str):
                self.mission_hash = message.value
                self.values["MHASH_SHORT"] = hash_short(message.value)
                self.values["MHASH_UTC"] = atof(hash_utc_text(message.value))
        self._post_flags(flags)

    def _mail_flags(self, key: str) -> list[Posting]:
        """MailFlagSet.handleMail: the flags of this key (else of ANY), their counters expanded."""
        own = [f for f in self.config.mail_flags if f.key == key]
        chosen = own or [f for f in self.config.mail_flags if f.key == "ANY"]
        if not chosen:
            return []
        self._mail_total += 1
        self._mail_count[key] = self._mail_count.get(key, 0) + 1
        out: list[Posting] = []
        for flag in chosen:
            item = flag.post
            if isinstance(item.value, str):
                text = expand(item.value, "CNT", str(self._mail_count[key]))
                text = expand(text, "MCNT", str(self._mail_total))
                text = expand(text, "UTC", double_to_string_x(self.now(), 2))
                item = Posting(item.var, text)
            out.append(item)
        return out

    def iterate(self) -> None:
        if not self._prereport_done and self.mission_hash:
            self._post_prereport()
        self._update()
        if self._evaluated:
            if not self._prereport_done:
                self._post_prereport()
            self._post_results()
        if self.status != self._status_posted:
            self.notify("MISSION_LCHECK_STAT", self.status)
            self._status_posted = self.status

    # --- the logic test sequence -------------------------------------------------------------------

    def _update(self) -> None:
        """LogicTestSequence.update: one aspect's turn per iteration."""
        if self._evaluated:
            return
        aspects = self.config.aspects
        if self._index >= len(aspects):
            self._evaluated, self._satisfied = True, True
            return
        aspect = aspects[self._index]
        unmet_lead = _first_unmet(aspect.lead, self.values)
        if unmet_lead is not None:
            self.status = f"unmet_lead_cond: [{unmet_lead.text}]"
            return
        unmet_pass = _first_unmet(aspect.passes, self.values)
        met_fail = next((c for c in aspect.fails if holds(c.condition, self.values)), None)
        self._time = self.now()
        if unmet_pass is not None:
            self.status = f"unmet_pass_cond: [{unmet_pass.text}]"
            self._decide(False, Decision("pass", unmet_pass.text, self._index, self.status))
            return
        if met_fail is not None:
            self.status = f"met_fail_cond: [{met_fail.text}]"
            self._decide(False, Decision("fail", met_fail.text, self._index, self.status))
            return
        self.status = "pass"
        lead = " and ".join(c.text for c in aspect.lead) or "(none: evaluated at once)"
        self._decision = Decision("lead", lead, self._index, self.status)
        self._index += 1
        if self._index >= len(aspects):
            self._evaluated, self._satisfied = True, True

    def _decide(self, satisfied: bool, decision: Decision) -> None:
        self._evaluated, self._satisfied, self._decision = True, satisfied, decision

    # --- posting -----------------------------------------------------------------------------------

    def _post_flags(self, flags: list[Posting] | tuple[Posting, ...]) -> None:
        for item in flags:
            if isinstance(item.value, str):
                text = self.expand_macros(item.value.strip())
                if text:
                    self.notify(item.var, text)
            else:
                self.notify(item.var, item.value)

    def _post_results(self) -> None:
        if self._results_posted:
            return
        self._results_posted = True
        cfg = self.config
        self._post_flags(cfg.result_flags)
        self.notify("MISSION_EVALUATED", "true")
        self.result = "pass" if self._satisfied else "fail"
        self.notify("MISSION_RESULT", self.result)
        self._post_flags(cfg.pass_flags if self._satisfied else cfg.fail_flags)
        self._columns = tuple(self.expand_macros(c) for c in cfg.report_columns)
        self._line = self._join(self._columns)
        if cfg.report_file:
            self._writes.append(ReportWrite(self.now(), cfg.report_file, self._line + "\n"))

    def _post_prereport(self) -> None:
        self._prereport_done = True
        cfg = self.config
        if cfg.report_file:
            line = self._join(tuple(self.expand_macros(c) for c in cfg.prereport_columns))
            self._writes.append(ReportWrite(self.now(), cfg.report_file, line + "  "))

    def _join(self, columns: tuple[str, ...]) -> str:
        return (", " if self.config.line_format == "csp" else "  ").join(columns)

    def expand_macros(self, text: str) -> str:
        """MissionEval::expandMacros (see the module docstring)."""
        cfg, mhash = self.config, self.mission_hash
        if "$[MHASH_SHORT]" in text:
            text = expand(text, "MHASH_SHORT", f"[{hash_short(mhash)}]")
        for name in ("MHASH", "MISSION_HASH"):
            if f"$[{name}]" in text:
                text = expand(text, name, mhash)
        if "$[MHASH_LSHORT]" in text:
            text = expand(text, "MHASH_LSHORT", hash_lshort(mhash))
        if "$[MISSION_FORM]" in text:
            text = expand(text, "MISSION_FORM", cfg.mission_form)
        if "$[MMOD]" in text:
            text = expand(text, "MMOD", cfg.mission_mod)
        if "$[GRADE]" in text:
            text = expand(text, "GRADE", self.result)
        if "$[MHASH_UTC]" in text:
            text = expand(text, "MHASH_UTC", hash_utc_text(mhash))
        clock = time.gmtime(max(0.0, self.now()))
        if "$[YEAR]" in text:  # today's app replaces MONTH here (HashUtils quirk), so YEAR stays
            text = expand(text, "MONTH", time.strftime("%y", clock))
        for name, fmt in (("MONTH", "%m"), ("DAY", "%d"), ("HOUR", "%H"), ("MIN", "%M"), ("SEC", "%S"),
                          ("DATE", "%Y:%m:%d"), ("TIME", "%H:%M:%S")):
            if f"$[{name}]" in text:
                text = expand(text, name, time.strftime(fmt, clock))
        if "$[WALL_TIME]" in text:
            text = expand(text, "WALL_TIME", double_to_string(self.now(), 2))
        for name in self.macro_vars:
            value = self.values.get(name)
            if isinstance(value, str):
                text = expand(text, name, value)
            elif isinstance(value, float):
                text = expand(text, name, double_to_string_x(value, 3))
        return text


# ------------------------------------------------------------------------------------ configuration


def _check(r: ConfigReader, p: Param, what: str) -> Check | None:
    condition, diagnostics = parse_condition(p.value, span=p.value_span)
    if condition.root is None:
        why = diagnostics[0].message if diagnostics else "it does not parse"
        r.problem(p, f"{what} dropped: {why}", code=R102, hint=f"write e.g. `{p.name} = MISSION = complete`")
        return None
    return Check(p.value, condition)


def _flag(r: ConfigReader, p: Param, flags: list[Posting]) -> None:
    text = p.value.strip()
    if text == "clearall":
        flags.clear()
        return
    item = parse_var_data_pair(text)
    if item is None:
        r.problem(p, f"`{p.name} = {p.value}` is not VAR=value; the flag is dropped", code=R102,
                  hint=f"write e.g. `{p.name} = EVAL_DONE = true`")
        return
    flags.append(item)


def _mail_flag(r: ConfigReader, p: Param) -> MailFlag | None:
    key, _, rest = p.value.partition("#")
    var, eq, value = rest.partition("=")
    if not key.startswith("@") or not key[1:] or not eq or not var.strip() or not value.strip():
        r.problem(p, f"`{p.name} = {p.value}` is not @KEY#VAR=value; the mail flag is dropped", code=R102,
                  hint="write e.g. `mailflag = @BHV_ERROR # BHV_ERROR_SEEN = true`")
        return None
    return MailFlag(key[1:], posting(var, value))


def mission_eval_config(block: ProcessConfig) -> tuple[EvalConfig, list[ConfigProblem]]:
    r = ConfigReader(block, MISSION_EVAL)
    aspects: list[Aspect] = [Aspect()]
    flags: dict[str, list[Posting]] = {"result_flag": [], "pass_flag": [], "fail_flag": []}
    mail_flags: list[MailFlag] = []
    columns: dict[str, list[str]] = {"report_column": [], "prereport_column": []}
    for p in block.params:
        key = p.key
        if not p.value:
            continue  # MOOS drops a line without a value before the app sees it
        if key == "lead_condition":
            if aspects[-1].passes or aspects[-1].fails:
                aspects.append(Aspect())
            check = _check(r, p, "lead_condition")
            if check is not None:
                aspects[-1].lead.append(check)
        elif key in ("pass_condition", "fail_condition"):
            check = _check(r, p, key)
            if check is not None:
                (aspects[-1].passes if key == "pass_condition" else aspects[-1].fails).append(check)
        elif key in flags:
            _flag(r, p, flags[key])
        elif key == "mailflag":
            mail = _mail_flag(r, p)
            if mail is not None:
                mail_flags.append(mail)
        elif key in columns:
            columns[key].append(p.value)
    for index, aspect in enumerate(aspects):
        if not aspect.lead:
            r.problem(None, f"aspect {index} has no lead_condition: it is evaluated at the first iteration",
                      hint="add `lead_condition = ...` before its pass and fail conditions")
            break
    line_format = "white"
    fmt = r.param("report_line_format")
    if fmt is not None:
        if fmt.value.lower() in ("white", "csp"):
            line_format = fmt.value.lower()
        else:
            r.problem(fmt, f"`{fmt.name} = {fmt.value}` is not white or csp; white is used",
                      hint=f"write `{fmt.name} = csp`")
    words: dict[str, str] = {}
    for name, default in (("mission_form", "mission"), ("mission_mod", "")):
        line = r.param(name)
        words[name] = default
        if line is not None:
            if any(c.isspace() for c in line.value):
                r.problem(line, f"`{line.name} = {line.value}` is not one word; it is ignored",
                          hint=f"write `{line.name} = alpha`")
            else:
                words[name] = line.value
    config = EvalConfig(
        aspects=tuple(aspects),
        result_flags=tuple(flags["result_flag"]),
        pass_flags=tuple(flags["pass_flag"]),
        fail_flags=tuple(flags["fail_flag"]),
        mail_flags=tuple(mail_flags),
        report_columns=tuple(columns["report_column"]),
        prereport_columns=tuple(columns["prereport_column"]),
        report_file=r.text("report_file"),
        line_format=line_format,
        mission_form=words["mission_form"],
        mission_mod=words["mission_mod"],
        app_tick=r.app_tick(),
    )
    return config, r.problems


def build_mission_eval(block: ProcessConfig, community: str, rng: random.Random, *,
                       origin: GeoOrigin | None = None) -> MissionEval | list[ConfigProblem]:
    config, problems = mission_eval_config(block)
    app = MissionEval(block.app, community, config)
    app.config_problems = problems
    return app
