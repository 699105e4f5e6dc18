"""An in-process MOOS community: a MOOSDB, its messages, and a deterministic app scheduler.

Everything runs in one Python process in *simulated* time (shared/notes/seed-platform.md §3):

* a `Message` is a string or a double with its source app, time and source community;
* the `MoosDB` keeps one record per variable and locks its type at the first write (a post of
  the other type is refused, as the real DB does); subscribers get every write to a variable
  they registered for (interval 0: every change), queued until their next turn;
* the `Scheduler` steps each app at its `AppTick` in simulated time. At an app's turn the queued
  mail is handed to `on_new_mail`, then `iterate` runs; what it publishes reaches the DB at once
  and the subscribers' queues, to be read at *their* next turn (mail is delivered between
  iterations, never inside one). Apps due at the same instant run in the order they were added,
  so a run is a pure function of its inputs. `MOOSTimeWarp` has no meaning here and is ignored.

The app interface (`MoosApp`: `on_startup`, `on_new_mail`, `iterate`, plus `notify`/`register`/
`now` services) is what the helm, the simulator, the node reporter, the timer script and the
contact manager implement; see docs/runtime.md.
"""

from __future__ import annotations

import heapq
from collections.abc import Callable, Iterable
from dataclasses import dataclass

Value = str | float


@dataclass(frozen=True, slots=True)
class Message:
    """One MOOS notification. `value` is a `str` (STRING) or a `float` (DOUBLE)."""

    var: str
    value: Value
    source: str
    time: float
    community: str = ""
    source_aux: str = ""

    @property
    def is_double(self) -> bool:
        return isinstance(self.value, float)

    @property
    def is_string(self) -> bool:
        return isinstance(self.value, str)

    def as_json(self) -> dict[str, object]:
        return {"t": self.time, "var": self.var, "value": self.value, "source": self.source}


def _message_init(self: Message, var: str, value: Value, source: str, time: float, community: str = "",
                  source_aux: str = "") -> None:
    # The generated frozen __init__ goes through object.__setattr__ per field; a community posts
    # ~175 messages per simulated second, so the slots are filled through their descriptors.
    _SET_VAR(self, var)
    _SET_VALUE(self, value)
    _SET_SOURCE(self, source)
    _SET_TIME(self, time)
    _SET_COMMUNITY(self, community)
    _SET_SOURCE_AUX(self, source_aux)


_SET_VAR, _SET_VALUE, _SET_SOURCE, _SET_TIME, _SET_COMMUNITY, _SET_SOURCE_AUX = (
    getattr(Message, name).__set__ for name in ("var", "value", "source", "time", "community", "source_aux")
)
Message.__init__ = _message_init  # type: ignore[method-assign]


@dataclass(slots=True)
class VarRecord:
    """The DB's view of one variable: its locked type and latest write."""

    is_double: bool
    value: Value
    source: str
    time: float
    community: str
    writes: int = 1


class MoosDB:
    """The variable table and the per-subscriber mail queues of one community."""

    def __init__(self, community: str = "") -> None:
        self.community = community
        self.records: dict[str, VarRecord] = {}
        self._subscribers: dict[str, list[str]] = {}
        self._queues: dict[str, list[Message]] = {}
        self._wildcard: list[str] = []
        # Who gets a write of each variable, in delivery order; rebuilt after any registration.
        self._targets: dict[str, tuple[str, ...]] = {}
        # Observers see every accepted message in publication order (logs, `ivpc helm` output).
        self.observers: list[Callable[[Message], None]] = []
        self.refused: list[Message] = []

    def add_client(self, name: str) -> None:
        self._queues.setdefault(name, [])

    def register(self, client: str, var: str) -> None:
        """Subscribe `client` to every write of `var` (`*` = every variable)."""
        self.add_client(client)
        self._targets.clear()
        if var == "*":
            if client not in self._wildcard:
                self._wildcard.append(client)
            return
        subs = self._subscribers.setdefault(var, [])
        if client not in subs:
            subs.append(client)

    def publish(self, message: Message) -> bool:
        """Write a message; False when the DB refuses it (its type differs from the first write)."""
        var = message.var
        value = message.value
        record = self.records.get(var)
        is_double = isinstance(value, float)
        if record is None:
            self.records[var] = VarRecord(is_double, value, message.source, message.time, message.community)
        else:
            if record.is_double != is_double:
                self.refused.append(message)
                return False
            record.value = value
            record.source = message.source
            record.time = message.time
            record.community = message.community
            record.writes += 1
        for observer in self.observers:
            observer(message)
        targets = self._targets.get(var)
        if targets is None:
            targets = self._delivery_targets(var)
        if targets:
            queues = self._queues
            for client in targets:
                queues[client].append(message)
        return True

    def _delivery_targets(self, var: str) -> tuple[str, ...]:
        # Subscribers first, then wildcard clients that did not also subscribe by name.
        subscribers = self._subscribers.get(var, [])
        targets = (*subscribers, *(c for c in self._wildcard if c not in subscribers))
        self._targets[var] = targets
        return targets

    def fetch(self, client: str) -> list[Message]:
        """Take the client's queued mail, oldest first."""
        mail = self._queues.get(client)
        if not mail:
            return []
        self._queues[client] = []
        return mail

    def value(self, var: str) -> Value | None:
        record = self.records.get(var)
        return None if record is None else record.value


class MoosApp:
    """Base class of an in-process MOOS app.

    Subclasses override `on_startup` (read configuration, register variables), `on_new_mail`
    (handle the mail queued since the last turn) and `iterate` (do the work of one tick). The
    scheduler connects the app to a DB before `on_startup`; `notify`, `register` and `now` are the
    app's only ways to talk to the community.
    """

    def __init__(self, name: str, app_tick: float = 4.0) -> None:
        self.name = name
        self.app_tick = app_tick
        self._db: MoosDB | None = None
        self._clock: Callable[[], float] = lambda: 0.0

    # --- services ------------------------------------------------------------------------------

    def connect(self, db: MoosDB, clock: Callable[[], float]) -> None:
        self._db = db
        self._clock = clock
        db.add_client(self.name)

    @property
    def db(self) -> MoosDB:
        if self._db is None:
            raise RuntimeError(f"app {self.name} is not connected to a MOOSDB")
        return self._db

    def now(self) -> float:
        """Simulated MOOS time in seconds."""
        return self._clock()

    def notify(self, var: str, value: Value, source_aux: str = "") -> bool:
        """Publish `var = value` now (an int is published as a double)."""
        kind = value.__class__
        if kind is not float and kind is not str:
            if isinstance(value, bool):
                raise TypeError("MOOS values are strings or doubles; post 'true'/'false' for a flag")
            if isinstance(value, int):
                value = float(value)
        # `db` and `now()` inlined, since every post of every app comes through here: a post is
        # stamped with the scheduler's clock even if a subclass overrides `now()`.
        db = self._db
        if db is None:
            raise RuntimeError(f"app {self.name} is not connected to a MOOSDB")
        return db.publish(Message(var, value, self.name, self._clock(), db.community, source_aux))

    def register(self, var: str) -> None:
        self.db.register(self.name, var)

    # --- hooks ---------------------------------------------------------------------------------

    def on_startup(self) -> None:
        """Called once before the first tick."""

    def on_new_mail(self, mail: list[Message]) -> None:
        """Called at the app's turn with the mail queued since its last turn (possibly empty)."""

    def iterate(self) -> None:
        """Called once per tick, after `on_new_mail`."""

    def next_wakeup(self, now: float) -> float | None:
        """For an event-driven app (`EVENT_DRIVEN = True`): the next time it must run, or None
        for never again. Periodic apps (the default) run at their AppTick and ignore this."""
        return None

    EVENT_DRIVEN = False


class Scheduler:
    """Steps apps at their AppTick in simulated time, deterministically.

    An app with AppTick f runs at t = start + n/f for n = 0, 1, 2, ..., each time computed from n
    (never accumulated, so no drift; n/f of two equal rationals with integral rates is the same
    double, so apps at 4 Hz and 10 Hz meet exactly at 0.5 s). Ties run in the order the apps were
    added. An AppTick of 0 ("as fast as possible") runs at `fast_tick` Hz. An event-driven app
    runs at t = 0 and then whenever its `next_wakeup` says.
    """

    def __init__(self, db: MoosDB | None = None, *, start_time: float = 0.0, fast_tick: float = 100.0) -> None:
        self.db = db or MoosDB()
        self.apps: list[MoosApp] = []
        self._start = float(start_time)
        self._time = float(start_time)
        # (due time, order added, ticks so far, app): (time, order) is unique per app, so the
        # heap never compares apps; plain tuples compare much faster than dataclasses.
        self._queue: list[tuple[float, int, int, MoosApp]] = []
        self._fast_tick = fast_tick
        self._started = False

    @property
    def time(self) -> float:
        return self._time

    def add(self, app: MoosApp) -> MoosApp:
        if any(a.name == app.name for a in self.apps):
            raise ValueError(f"an app named {app.name} is already in the community")
        app.connect(self.db, lambda: self._time)
        self.apps.append(app)
        return app

    def start(self) -> None:
        if self._started:
            return
        self._started = True
        for app in self.apps:
            app.on_startup()
        for order, app in enumerate(self.apps):
            heapq.heappush(self._queue, (self._start, order, 0, app))

    def run_until(self, end_time: float, *, stop: Callable[[], bool] | None = None) -> None:
        """Run every tick due at or before `end_time` (all apps started first)."""
        self.start()
        end = float(end_time)
        queue = self._queue
        fetch = self.db.fetch
        while queue and queue[0][0] <= end:
            due_time, order, ticks, app = heapq.heappop(queue)
            self._time = due_time
            app.on_new_mail(fetch(app.name))
            app.iterate()
            ticks += 1
            if app.EVENT_DRIVEN:
                wake = app.next_wakeup(self._time)
                if wake is not None:
                    heapq.heappush(queue, (max(wake, self._time), order, ticks, app))
            else:
                rate = app.app_tick if app.app_tick > 0 else self._fast_tick
                heapq.heappush(queue, (self._start + ticks / rate, order, ticks, app))
            if stop is not None and stop():
                return
        self._time = max(self._time, end)

    def run_apps(self, apps: Iterable[MoosApp], end_time: float) -> None:
        for app in apps:
            self.add(app)
        self.run_until(end_time)
