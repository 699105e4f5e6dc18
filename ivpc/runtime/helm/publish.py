"""What the helm posts and how: the outbox, the duplication filter, the all-stop, the summary.

Behavior posts are queued in the outbox (renamed or silenced by the behavior's `post_mapping`)
and flushed once an iteration through the duplication filter: a post with the same behavior,
variable and key as an earlier one is dropped when its value has not changed, until
`HELM_MAP_CLEAR` refreshes the filter (at most every 2 s). Flags, warnings and errors are
repeatable (never filtered), as today. Every behavior post lands in the helm's own info buffer,
filtered or not. The all-stop follows today's state machine (`ManualOverride` replaces only
`clear`; the first `NothingToDo` / `MissingDecVars` is tolerated for one iteration), and
IVPHELM_SUMMARY is journaled: a field is posted only when it changed.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass

from ivpc.ir.modes import ModeEntry
from ivpc.runtime.helm.settings import Slot
from ivpc.runtime.infobuffer import InfoBuffer
from ivpc.runtime.ivpfunction import IvPDomain
from ivpc.runtime.moosdb import Value

STATE_CODES = {"idle": 0.0, "running": 1.0, "active": 2.0, "complete": 3.0}
TOLERATED_ALLSTOPS = ("NothingToDo", "MissingDecVars")
INCOMPLETE = "IncompleteOrEmptyDecision"

Notify = Callable[[str, Value, str], object]


@dataclass(slots=True)  # ~9 per helm iteration
class Outgoing:
    var: str
    value: Value
    filter_key: str | None  # None: repeatable, never filtered
    slot: Slot | None


class Publication:
    """The helm's posts: `notify` publishes one (the helm's MOOS `notify`)."""

    def __init__(self, notify: Notify, buffer: InfoBuffer, domain: IvPDomain) -> None:
        self.notify = notify
        self.buffer = buffer
        self.domain = domain
        self.warning_count = 0
        self.refresh_pending = False
        self._outbox: list[Outgoing] = []
        self._filter: dict[str, Value] = {}
        self._last_refresh: float | None = None
        self._allstop_last = ""
        self._mode_posted: dict[str, str] = {}
        self._summary_fields: dict[str, str] = {}
        # PWT_BHV_<NAME> and STATE_BHV_<NAME> per behavior name (posted every iteration)
        self._status_vars: dict[str, tuple[str, str]] = {}

    def publish(self, var: str, value: Value, source_aux: str = "") -> None:
        self.notify(var, value, source_aux)

    # --- the outbox and the duplication filter -------------------------------------------------

    def queue(self, slot: Slot | None, var: str, value: Value, key: str, repeatable: bool) -> None:
        if isinstance(value, bool):
            value = "true" if value else "false"
        elif isinstance(value, int):
            value = float(value)
        if slot is not None:
            mapped = slot.post_mapping.get(var)
            if mapped is not None:
                if mapped.upper() == "SILENT":
                    return
                var = mapped
        filter_key = None if repeatable else f"{slot.name if slot else ''}\x1f{var}\x1f{key}"
        self._outbox.append(Outgoing(var, value, filter_key, slot))

    def refresh_filter(self, now: float) -> None:
        if self.refresh_pending and (self._last_refresh is None or now - self._last_refresh >= 2.0):
            self._filter.clear()
            # The mode variables' change detection uses the same maps, so they are posted again too.
            self._mode_posted.clear()
            self.refresh_pending = False
            self._last_refresh = now

    def flush(self) -> None:
        for out in self._outbox:
            # Every behavior post lands in the helm's own buffer, filtered or not.
            self.buffer.values[out.var] = out.value
            self.buffer.updated[out.var] = self.buffer.now
            if out.filter_key is not None:
                if self._filter.get(out.filter_key) == out.value and out.filter_key in self._filter:
                    continue
                self._filter[out.filter_key] = out.value
            if out.var == "BHV_WARNING":
                self.warning_count += 1
            self.publish(out.var, out.value)
        self._outbox.clear()

    def status(self, slot: Slot) -> None:
        """PWT_BHV_<NAME> (the weight while active, else 0) and STATE_BHV_<NAME>."""
        name = slot.name
        names = self._status_vars.get(name)
        if names is None:
            tag = "BHV_" + name.upper()
            names = self._status_vars[name] = ("PWT_" + tag, "STATE_" + tag)
        active = slot.state == "active"
        self.queue(slot, names[0], slot.behavior.pwt if active else 0.0, "", False)
        self.queue(slot, names[1], STATE_CODES.get(slot.state, 0.0), "", False)

    # --- mode variables, all-stop, summary -----------------------------------------------------

    def mode_vars(self, entries: Sequence[ModeEntry]) -> None:
        """Every mode variable whose value changed."""
        for var in dict.fromkeys(e.var for e in entries):
            value = self.buffer.values.get(var)
            if isinstance(value, str) and self._mode_posted.get(var) != value:
                self._mode_posted[var] = value
                self.publish(var, value, "HELM_MODE")

    def clear_all_stop(self) -> None:
        """Re-engaged after a manual override: the all-stop is `clear` again."""
        if self._allstop_last != "clear":
            self._allstop_last = "clear"
            self.publish("IVPHELM_ALLSTOP", "clear")

    def all_stop(self, reason: str) -> None:
        last = self._allstop_last
        if reason == last:
            return
        if reason == "ManualOverride" and last not in ("", "clear"):
            return  # ManualOverride replaces only `clear` (seed-platform.md §9.2)
        self.publish("IVPHELM_ALLSTOP", reason)
        if reason.startswith(TOLERATED_ALLSTOPS) and last != INCOMPLETE:
            # The first empty or incomplete decision is tolerated for one iteration.
            self._allstop_last = INCOMPLETE
            return
        self._allstop_last = reason
        if reason != "clear":
            for var in self.domain.vars:
                self.publish(desired_name(var.name), 0.0)

    def summary(self, iteration: int, now: float, ipf_count: int, decision: Mapping[str, float], halted: bool,
                create_seconds: float, solve_seconds: float, *, report_cpu: bool, mode_entries: Sequence[ModeEntry],
                slots: Iterable[Slot]) -> None:
        cpu = report_cpu
        fields: list[tuple[str, str]] = [
            ("ofnum", str(ipf_count)),
            ("warnings", str(self.warning_count)),
            ("solve_time", f"{solve_seconds:.2f}" if cpu else "0.00"),
            ("create_time", f"{create_seconds:.2f}" if cpu else "0.00"),
            ("loop_time", f"{create_seconds + solve_seconds:.2f}" if cpu else "0.00"),
        ]
        for var in self.domain.vars:
            shown = _fmt_decision(decision[var.name]) if var.name in decision else "varbalk"
            fields.append((f"var={var.name}", f"var={var.name}:{shown}"))
        modes = "#".join(f"{var}@{self.buffer.values[var]}" for var in dict.fromkeys(e.var for e in mode_entries)
                         if isinstance(self.buffer.values.get(var), str)) or "none"
        fields.append(("halted", "true" if halted else "false"))
        fields.append(("modes", modes))
        groups: dict[str, list[str]] = {"running": [], "active": [], "idle": [], "complete": []}
        for slot in slots:
            updates = f"{slot.upd_ok}/{slot.upd_total}" if slot.updates_var else "n/a"
            in_state = f"{now - slot.state_since:.1f}"
            if slot.state == "active":
                groups["active"].append(f"{slot.name}${in_state}${slot.behavior.pwt:.2f}${slot.pieces}$0.00${updates}")
            elif slot.state in groups:
                groups[slot.state].append(f"{slot.name}${in_state}${updates}")
        for state, label in (("running", "running_bhvs"), ("active", "active_bhvs"), ("idle", "idle_bhvs"),
                             ("complete", "completed_bhvs")):
            fields.append((label, ":".join(groups[state]) or "none"))
        parts = [f"iter={iteration}", f"utc_time={now:.2f}"]
        for key, value in fields:
            text = value if key.startswith("var=") else f"{key}={value}"
            if self._summary_fields.get(key) != text:
                self._summary_fields[key] = text
                parts.append(text)
        self.publish("IVPHELM_SUMMARY", ",".join(parts))


def desired_name(var: str) -> str:
    """`DESIRED_<VAR>`, with course published as DESIRED_HEADING."""
    return "DESIRED_HEADING" if var == "course" else "DESIRED_" + var.upper()


def modeset_description(entries: Sequence[ModeEntry]) -> str:
    """IVPHELM_MODESET (ModeSet::getStringDescription, upstream-parsing.md §5.3)."""
    parts: list[str] = []
    previous_var: str | None = None
    for entry in entries:
        if entry.var != previous_var:
            parts.append(entry.var)
            previous_var = entry.var
        parent = entry.parent or "---"
        parts.append(f"{parent},{entry.value}")
        if entry.else_value:
            parts.append(f"{parent},{entry.else_value}")
    return "#".join(parts)


def _fmt_decision(value: float) -> str:
    text = f"{value:.1f}" if float(value).is_integer() else f"{value:g}"
    return text
