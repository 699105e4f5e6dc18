"""The in-process MOOSDB and scheduler: type locking, subscriptions, mail between iterations,
AppTick scheduling and deterministic order."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from ivpc.runtime.moosdb import Message, MoosApp, MoosDB, Scheduler


class Recorder(MoosApp):
    """Registers for some variables and records (time, mail) at every turn."""

    def __init__(self, name: str, tick: float, watch: tuple[str, ...] = ()) -> None:
        super().__init__(name, tick)
        self.watch = watch
        self.turns: list[tuple[float, list[Message]]] = []

    def on_startup(self) -> None:
        for var in self.watch:
            self.register(var)

    def on_new_mail(self, mail: list[Message]) -> None:
        self.turns.append((self.now(), list(mail)))


class Counter(MoosApp):
    """Posts COUNT = 1, 2, 3, ... once per tick."""

    def __init__(self, name: str, tick: float) -> None:
        super().__init__(name, tick)
        self.count = 0

    def iterate(self) -> None:
        self.count += 1
        self.notify("COUNT", float(self.count))


def test_type_is_locked_by_the_first_write() -> None:
    db = MoosDB("alpha")
    assert db.publish(Message("DEPLOY", "true", "a", 0.0))
    assert not db.publish(Message("DEPLOY", 1.0, "a", 1.0))
    assert db.value("DEPLOY") == "true"
    assert db.refused[0].value == 1.0
    assert db.publish(Message("DEPLOY", "false", "b", 2.0))
    assert db.records["DEPLOY"].source == "b"
    assert db.records["DEPLOY"].writes == 2


def test_only_subscribers_get_mail_and_fetch_empties_the_queue() -> None:
    db = MoosDB()
    db.register("helm", "NAV_X")
    db.add_client("other")
    db.publish(Message("NAV_X", 3.0, "sim", 0.0))
    db.publish(Message("NAV_Y", 4.0, "sim", 0.0))
    assert [m.var for m in db.fetch("helm")] == ["NAV_X"]
    assert db.fetch("helm") == []
    assert db.fetch("other") == []


def test_wildcard_subscription_sees_every_variable_once() -> None:
    db = MoosDB()
    db.register("log", "*")
    db.register("log", "A")
    db.publish(Message("A", 1.0, "x", 0.0))
    db.publish(Message("B", "b", "x", 0.0))
    assert [m.var for m in db.fetch("log")] == ["A", "B"]


def test_apps_run_at_their_app_tick_and_mail_arrives_at_the_next_turn() -> None:
    scheduler = Scheduler()
    counter = scheduler.add(Counter("counter", 2.0))
    reader = scheduler.add(Recorder("reader", 1.0, ("COUNT",)))
    assert isinstance(reader, Recorder) and isinstance(counter, Counter)
    scheduler.run_until(3.0)
    times = [t for t, _ in reader.turns]
    assert times == [0.0, 1.0, 2.0, 3.0]
    # At t=0 the counter (added first) has already posted 1; by t=1 it posted 2 and 3 (t=0.5, 1.0).
    got = [[m.value for m in mail] for _, mail in reader.turns]
    assert got == [[1.0], [2.0, 3.0], [4.0, 5.0], [6.0, 7.0]]
    assert counter.count == 7


def test_apps_due_together_run_in_the_order_they_were_added() -> None:
    scheduler = Scheduler()
    first = scheduler.add(Recorder("first", 4.0, ("COUNT",)))
    scheduler.add(Counter("counter", 4.0))
    assert isinstance(first, Recorder)
    scheduler.run_until(0.5)
    # The reader runs before the counter at each instant, so it sees the previous tick's post.
    assert [[m.value for m in mail] for _, mail in first.turns] == [[], [1.0], [2.0]]


def test_message_carries_source_time_and_community() -> None:
    scheduler = Scheduler(MoosDB("henry"))
    scheduler.add(Counter("counter", 1.0))
    reader = scheduler.add(Recorder("reader", 1.0, ("COUNT",)))
    assert isinstance(reader, Recorder)
    scheduler.run_until(1.0)
    message = reader.turns[1][1][0]
    assert (message.source, message.time, message.community, message.is_double) == ("counter", 1.0, "henry", True)


def test_an_int_is_posted_as_a_double_and_a_bool_is_refused() -> None:
    scheduler = Scheduler()
    app = scheduler.add(MoosApp("app"))
    scheduler.start()
    assert app.notify("N", 3)
    assert scheduler.db.value("N") == 3.0
    try:
        app.notify("B", True)
    except TypeError:
        pass
    else:
        raise AssertionError("a bool must not be posted as a MOOS value")


@settings(max_examples=40, deadline=None)
@given(st.lists(st.sampled_from([1.0, 2.0, 4.0, 5.0, 10.0]), min_size=1, max_size=4), st.floats(0.5, 5.0))
def test_runs_are_deterministic_and_ticks_are_exact(ticks: list[float], end: float) -> None:
    def run() -> list[tuple[float, str, float]]:
        scheduler = Scheduler()
        seen: list[tuple[float, str, float]] = []
        scheduler.db.observers.append(lambda m: seen.append((m.time, m.source, float(m.value))))
        for k, tick in enumerate(ticks):
            scheduler.add(Counter(f"c{k}", tick))
        scheduler.run_until(end)
        return seen

    first = run()
    assert first == run()
    for k, tick in enumerate(ticks):
        mine = [t for t, source, _ in first if source == f"c{k}"]
        # n/f for n = 0.. while <= end: no drift, no missed or extra tick.
        expected = [n / tick for n in range(int(end * tick + 1e-9) + 1) if n / tick <= end]
        assert mine == expected
