"""uTimerScript: a script of timed (optionally random) posts, as an in-process MOOS app.

Facts from shared/notes/seed-platform.md §15 (manual L9372-10162 and today's app):

* Script time: `elapsed` advances by `dt * TIME_WARP` on every tick where the script is neither
  paused nor held back by a false CONDITION (SCRIPT_ATOMIC: once the first event of a pass is
  posted, conditions are not consulted until the last one is). An event posts once, when
  `elapsed - delay >= time`, `delay` being DELAY_START on the first pass and DELAY_RESET after a
  reset; events due on one tick post in time order (ties in file order).
* Resets: by RESET_VAR (`reset`/`true`), by RESET_TIME (`all-posted`/`end`: when every event is
  posted; N: after N s of script time), by UPON_AWAKE when the conditions turn true. A reset
  clears the script clock and the posted flags, re-draws the warp, the delays, the `at_reset`
  random variables and (SHUFFLE, default true) the random event times, sets COUNT to 0 and counts
  against RESET_MAX; `restart` also zeroes the reset counter, so DELAY_START applies again (the
  GPS proxy of the Delta mission relies on it). The pause state survives resets.
* PAUSE_VAR `true/false/toggle`; FORWARD_VAR `<= 0` jumps to the next event, `> 0` skips that many
  script seconds; UTS_NEXT = `next` jumps to the next event.
* Values: quoted -> always a string; otherwise a number is posted as a double. Macros `$[DBTIME]`,
  `$[UTCTIME]`, `$[COUNT]`, `$[TCOUNT]`, `$[IDX]` (3 digits, the value stays a string), random
  variables `$[NAME]` (also `$(NAME)`, `$$IDX`), and arithmetic `{a op b}` with `+ - * /`,
  nestable, a non-number operand counting as 0.
* Randomness comes from the `random.Random` the runner passes in, so a run is reproducible.
* Status `UTS_STATUS` (STATUS_VAR) on every post, pause, reset and condition change, and at least
  every 5 s (today's interval; the manual says 2 s).

Conditions use the helm's parser and evaluator (`ivpc.grammar.logic`, `ivpc.ir.evaluate`), on the
whitespace-stripped value today's app receives.
"""

from __future__ import annotations

import math
import random
import re
from dataclasses import dataclass, field

from ivpc.geometry import GeoOrigin
from ivpc.grammar.logic import parse_condition
from ivpc.ir.condition import Condition, variables
from ivpc.ir.evaluate import holds
from ivpc.ir.models import Param, ProcessConfig
from ivpc.ir.values import is_number_literal, strip_quotes
from ivpc.runtime.apps.base import (
    R102,
    ConfigProblem,
    ConfigReader,
    SimApp,
    format_value,
)
from ivpc.runtime.moosdb import Message
from ivpc.schemas.apps import TIMER_SCRIPT, RandomVar, TimerEvent, time_span

Value = str | float
Range = tuple[float, float]

STATUS_INTERVAL = 5.0


@dataclass(frozen=True)
class EventSpec:
    var: str
    value: str
    quoted: bool
    time: Range
    index: int
    param: Param | None = None


@dataclass(frozen=True)
class TimerConfig:
    events: tuple[EventSpec, ...] = ()
    conditions: tuple[Condition, ...] = ()
    paused: bool = False
    pause_var: str = "UTS_PAUSE"
    forward_var: str = "UTS_FORWARD"
    reset_var: str = "UTS_RESET"
    reset_time: float | str = "none"  # "none" | "all-posted" | seconds
    reset_max: int | None = None  # None = no limit
    shuffle: bool = True
    upon_awake: str = "n/a"
    atomic: bool = False
    delay_start: Range = (0.0, 0.0)
    delay_reset: Range = (0.0, 0.0)
    time_warp: Range = (1.0, 1.0)
    random_vars: tuple[RandomVar, ...] = ()
    script_name: str = "unnamed"
    status_var: str = "UTS_STATUS"
    app_tick: float = 4.0


# ------------------------------------------------------------------------------------ macros

_MACRO = re.compile(r"\$\[([A-Za-z0-9_]+)\]|\$\(([A-Za-z0-9_]+)\)|\$\$(IDX)")
_INNER_BRACES = re.compile(r"\{([^{}]*)\}")
_NUMBER_PREFIX = re.compile(r"^\s*[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?")


def _operand(text: str) -> float:
    text = text.strip()
    return float(text) if is_number_literal(text) else 0.0


def evaluate_arithmetic(expr: str) -> str | None:
    """`a op b` -> the number as text, or None when `expr` is not such an expression."""
    match = _NUMBER_PREFIX.match(expr)
    if match:
        left, rest = match.group(0), expr[match.end():]
    else:
        at = next((i for i, ch in enumerate(expr) if ch in "+-*/" and i > 0), None)
        if at is None:
            return None
        left, rest = expr[:at], expr[at:]
    rest = rest.lstrip()
    if not rest or rest[0] not in "+-*/":
        return None
    op, right = rest[0], rest[1:]
    a, b = _operand(left), _operand(right)
    if op == "+":
        result = a + b
    elif op == "-":
        result = a - b
    elif op == "*":
        result = a * b
    else:
        result = a / b if b != 0 else 0.0
    return format_value(result) if math.isfinite(result) else "0"


def expand_arithmetic(text: str) -> str:
    """Replace every `{a op b}`, innermost first; a brace group that is no expression stays."""
    while True:
        changed = False

        def repl(match: re.Match[str]) -> str:
            nonlocal changed
            result = evaluate_arithmetic(match.group(1))
            if result is None:
                return "\0" + match.group(1) + "\1"  # leave it, protected from re-matching
            changed = True
            return result

        text = _INNER_BRACES.sub(repl, text)
        if not changed:
            return text.replace("\0", "{").replace("\1", "}")


# ------------------------------------------------------------------------------------ the app


@dataclass
class _Event:
    spec: EventSpec
    time: float
    posted: bool = False


@dataclass
class _State:
    elapsed: float = 0.0
    warp: float = 1.0
    delay: float = 0.0
    delay_start: float = 0.0
    delay_reset: float = 0.0
    resets: int = 0
    count: int = 0
    events: list[_Event] = field(default_factory=list)


class TimerScript(SimApp):
    def __init__(self, name: str, config: TimerConfig, rng: random.Random) -> None:
        super().__init__(name, config.app_tick)
        self.config = config
        self.rng = rng
        self.paused = config.paused
        self.values: dict[str, Value] = {}
        self.random_values: dict[str, float] = {}
        self.total_count = 0
        self.state = _State(events=[_Event(e, 0.0) for e in config.events])
        self.utc_offset = 0.0
        self._last_time: float | None = None
        self._conditions_ok: bool | None = None
        self._atomic_in_progress = False
        self._status_due = True
        self._status_last: float | None = None
        self._pending_reset = False
        self._forward: list[float] = []
        # A reset starts the script clock at the current tick: the time since the previous tick
        # belongs to the old pass.
        self._reset_this_tick = False
        for rv in config.random_vars:
            self._draw(rv)
        self._draw_pass(first=True)

    # --- randomness ------------------------------------------------------------------------------

    def _uniform(self, span: Range) -> float:
        return span[0] if span[0] == span[1] else self.rng.uniform(span[0], span[1])

    def _draw(self, rv: RandomVar) -> None:
        self.random_values[rv.name] = self._uniform((rv.low, rv.high))

    def _draw_pass(self, *, first: bool) -> None:
        cfg, st = self.config, self.state
        st.warp = self._uniform(cfg.time_warp)
        st.delay_start = self._uniform(cfg.delay_start)
        st.delay_reset = self._uniform(cfg.delay_reset)
        if first or cfg.shuffle:
            for event in st.events:
                event.time = self._uniform(event.spec.time)

    # --- mail ------------------------------------------------------------------------------------

    def on_startup(self) -> None:
        cfg = self.config
        names = {cfg.pause_var, cfg.forward_var, cfg.reset_var, "UTS_NEXT"}
        for condition in cfg.conditions:
            if condition.root is not None:
                names.update(variables(condition.root))
        for name in sorted(names):
            self.register(name)

    def on_new_mail(self, mail: list[Message]) -> None:
        cfg = self.config
        for message in mail:
            self.values[message.var] = message.value
            text = str(message.value).strip().lower() if isinstance(message.value, str) else ""
            if message.var == cfg.pause_var:
                before = self.paused
                if text in ("true", "false"):
                    self.paused = text == "true"
                elif text == "toggle":
                    self.paused = not self.paused
                self._status_due |= before != self.paused
            if message.var == cfg.reset_var and text in ("reset", "true"):
                self._pending_reset = True
            if message.var == cfg.forward_var:
                amount = message.value if isinstance(message.value, float) else (
                    float(strip_quotes(message.value)) if is_number_literal(strip_quotes(message.value)) else None)
                if amount is not None:
                    self._forward.append(amount)
            if message.var == "UTS_NEXT" and text == "next":
                self._forward.append(0.0)

    # --- the script ------------------------------------------------------------------------------

    @property
    def delay(self) -> float:
        return self.state.delay_start if self.state.resets == 0 else self.state.delay_reset

    def _eligible(self, event: _Event) -> bool:
        limit = self.config.reset_time
        return not isinstance(limit, float) or event.time <= limit

    def pending(self) -> list[_Event]:
        return sorted((e for e in self.state.events if not e.posted and self._eligible(e)),
                      key=lambda e: (e.time, e.spec.index))

    def reset(self, *, restart: bool = False) -> bool:
        """Start a new pass; False (nothing done) when RESET_MAX is reached."""
        st = self.state
        if restart:
            st.resets = 0
        elif self.config.reset_max is not None and st.resets >= self.config.reset_max:
            return False
        else:
            st.resets += 1
        st.elapsed = 0.0
        st.count = 0
        for event in st.events:
            event.posted = False
        self._atomic_in_progress = False
        for rv in self.config.random_vars:
            if rv.key in ("at_reset", "at_post"):
                self._draw(rv)
        self._draw_pass(first=False)
        self._status_due = True
        self._reset_this_tick = True
        return True

    def _conditions_hold(self) -> bool:
        return all(holds(c, self.values) for c in self.config.conditions)

    def iterate(self) -> None:
        now = self.now()
        dt = 0.0 if self._last_time is None else max(0.0, now - self._last_time)
        self._last_time = now
        cfg, st = self.config, self.state
        self._reset_this_tick = False
        if self._pending_reset:
            self._pending_reset = False
            self.reset()
        ok = self._conditions_hold()
        if self._conditions_ok is not None and ok != self._conditions_ok:
            self._status_due = True
            if ok and not self.paused:
                if cfg.upon_awake == "restart":
                    self.reset(restart=True)
                elif cfg.upon_awake == "reset" and (st.elapsed > 0 or st.count > 0):
                    self.reset()
        self._conditions_ok = ok
        running = not self.paused and (ok or self._atomic_in_progress)
        if running:
            if not self._reset_this_tick:
                st.elapsed += dt * st.warp
            for amount in self._forward:
                if amount > 0:
                    st.elapsed += amount
                else:
                    upcoming = self.pending()
                    if upcoming:
                        st.elapsed = max(st.elapsed, upcoming[0].time + self.delay)
        self._forward = []
        if running:
            self._post_due(now)
            self._maybe_reset_by_time()
        if self._status_due or self._status_last is None or now - self._status_last >= STATUS_INTERVAL:
            self._post_status(now)

    def _post_due(self, now: float) -> None:
        st = self.state
        for event in self.pending():
            if st.elapsed - self.delay < event.time:
                break
            event.posted = True
            st.count += 1
            self.total_count += 1
            var, value = self.render(event.spec, now)
            self.notify(var, value)
            self._status_due = True
            for rv in self.config.random_vars:
                if rv.key == "at_post":
                    self._draw(rv)
        self._atomic_in_progress = self.config.atomic and st.count > 0 and bool(self.pending())

    def _maybe_reset_by_time(self) -> None:
        limit, st = self.config.reset_time, self.state
        if limit == "all-posted":
            if st.events and not self.pending():
                self.reset()
        elif isinstance(limit, float) and st.elapsed - self.delay >= limit:
            self.reset()

    def render(self, spec: EventSpec, now: float) -> tuple[str, Value]:
        """The posted variable and value of an event, macros expanded."""
        st = self.state
        has_idx = False

        def macro(match: re.Match[str]) -> str:
            nonlocal has_idx
            name = match.group(1) or match.group(2) or match.group(3)
            if name == "IDX":
                has_idx = True
                return f"{spec.index:03d}"
            if name == "COUNT":
                return str(st.count)
            if name == "TCOUNT":
                return str(self.total_count)
            if name == "DBTIME":
                return format_value(round(now, 2))
            if name == "UTCTIME":
                return format_value(round(self.utc_offset + now, 2))
            if name in self.random_values:
                return format_value(self.random_values[name])
            return match.group(0)

        text = expand_arithmetic(_MACRO.sub(macro, spec.value))
        var = _MACRO.sub(macro, spec.var)
        if not spec.quoted and not has_idx and is_number_literal(text):
            return var, float(text)
        return var, text

    def _post_status(self, now: float) -> None:
        cfg, st = self.config, self.state
        self._status_due = False
        self._status_last = now
        limit = "any" if cfg.reset_max is None else str(cfg.reset_max)
        pending = len(self.pending())
        status = (f"name={cfg.script_name}, elapsed_time={st.elapsed:.2f}, posted={st.count}, pending={pending}, "
                  f"paused={str(self.paused).lower()}, conditions_ok={str(bool(self._conditions_ok)).lower()}, "
                  f"time_warp={format_value(round(st.warp, 3))}, start_delay={format_value(round(self.delay, 3))}, "
                  f"shuffle={str(cfg.shuffle).lower()}, upon_awake={cfg.upon_awake}, resets={st.resets}/{limit}")
        self.notify(cfg.status_var, status)


# ------------------------------------------------------------------------------------ config


def timer_config(block: ProcessConfig) -> tuple[TimerConfig, list[ConfigProblem]]:
    """Read a uTimerScript block through its schema: events and random variables are the schema's
    typed values; an entry that does not read is dropped (R102), a bad scalar keeps its default."""
    r = ConfigReader(block, TIMER_SCRIPT)
    events: list[EventSpec] = []
    for p, event, problem in r.each("EVENT"):
        if isinstance(event, TimerEvent):
            events.append(EventSpec(event.var, event.value, event.quoted, event.time, len(events), p))
        elif problem is not None:
            r.problem(p, f"EVENT dropped: {problem.message}", code=R102,
                      hint="write `EVENT = var=<VAR>, val=<value>, time=<t>`; quote values that contain commas")
    conditions: list[Condition] = []
    for p in r.all("CONDITION"):
        condition, diagnostics = parse_condition(p.value, span=p.value_span)
        if condition.root is None:
            why = diagnostics[0].message if diagnostics else "it does not parse"
            r.problem(p, f"CONDITION dropped: {why}", code=R102, hint="write e.g. `CONDITION = NAV_DEPTH < 0.2`")
        else:
            conditions.append(condition)
    random_vars: list[RandomVar] = []
    for p, rv, problem in r.each("RAND_VAR"):
        if isinstance(rv, RandomVar):
            random_vars.append(rv)
        elif problem is not None:
            r.problem(p, f"RAND_VAR dropped: {problem.message}", code=R102,
                      hint="write `RAND_VAR = varname=ANG, min=0, max=359, key=at_reset`")
    reset_time = r.value("RESET_TIME")
    reset_max = r.value("RESET_MAX")
    config = TimerConfig(
        events=tuple(events),
        conditions=tuple(conditions),
        paused=r.flag("PAUSED"),
        pause_var=r.text("PAUSE_VAR"),
        forward_var=r.text("FORWARD_VAR"),
        reset_var=r.text("RESET_VAR"),
        reset_time=float(reset_time) if isinstance(reset_time, float) else
        ("all-posted" if reset_time in ("all-posted", "end") else "none"),
        reset_max=reset_max if isinstance(reset_max, int) and not isinstance(reset_max, bool) else None,
        shuffle=r.flag("SHUFFLE"),
        upon_awake=r.text("UPON_AWAKE"),
        atomic=r.flag("SCRIPT_ATOMIC"),
        delay_start=_range(r, "DELAY_START"),
        delay_reset=_range(r, "DELAY_RESET"),
        time_warp=_range(r, "TIME_WARP"),
        random_vars=tuple(random_vars),
        script_name=r.text("SCRIPT_NAME"),
        status_var=r.text("STATUS_VAR"),
        app_tick=r.app_tick(),
    )
    return config, r.problems


def _range(r: ConfigReader, name: str) -> Range:
    value = r.value(name)
    return time_span(value) if isinstance(value, tuple) else (0.0, 0.0)


def build_timer_script(block: ProcessConfig, community: str, rng: random.Random, *,
                       origin: GeoOrigin | None = None) -> TimerScript | list[ConfigProblem]:
    config, problems = timer_config(block)
    app = TimerScript(block.app, config, rng)
    app.config_problems = problems
    return app
